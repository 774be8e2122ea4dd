import { BufferAttribute, BufferGeometry, DoubleSide, Mesh, MeshBasicMaterial, Ray, Raycaster, Triangle, Vector3 } from 'three';
import { MeshBVH, SAH } from 'three-mesh-bvh';
import { computeBounds, type Surface, type SurfaceHit } from '@sketch-express/core';

/** Triangle mesh in world space: flat positions, optional index and vertex normals. */
export interface SurfaceMesh {
  positions: ArrayLike<number>;
  index?: ArrayLike<number> | null;
  normals?: ArrayLike<number> | null;
}

export interface SurfaceOptions {
  /** false = three's built-in brute-force Mesh.raycast (the benchmark baseline). Default true. */
  bvh?: boolean;
}

const _ray = new Ray();
const _p = new Vector3();
const _a = new Vector3();
const _b = new Vector3();
const _c = new Vector3();
const _bary = new Vector3();
const _n = new Vector3();
const _tri = new Triangle();
const _target = { point: new Vector3(), distance: Infinity, faceIndex: -1 };

/**
 * A core `Surface` over three.js: three-mesh-bvh for ray casts and closest points (~100× faster
 * than brute force on a head), or three's own brute-force raycast for comparison. The arrays are
 * copied: building a BVH reorders the triangle index, which must not leak into the caller's
 * mesh. Normals come from the triangle the BVH reports, read from the BVH's own (reordered)
 * geometry, so faceIndex is never looked up in the caller's index.
 */
export function createBvhSurface(mesh: SurfaceMesh, options: SurfaceOptions = {}): Surface {
  const geometry = new BufferGeometry();
  geometry.setAttribute('position', new BufferAttribute(Float32Array.from(mesh.positions), 3));
  // Normals stay out of the BVH's geometry: three-mesh-bvh would interpolate (and allocate) one
  // per hit; we interpolate only the normal we need, from the hit triangle.
  const nor = mesh.normals ? new BufferAttribute(Float32Array.from(mesh.normals), 3) : null;
  const vertexCount = mesh.positions.length / 3;
  if (mesh.index) geometry.setIndex(new BufferAttribute(vertexCount > 65535 ? Uint32Array.from(mesh.index) : Uint16Array.from(mesh.index), 1));
  const useBvh = options.bvh !== false;
  // SAH splits trace ~10–20% faster than the default centre split on a head; building costs a few ms once.
  const bvh = useBvh ? new MeshBVH(geometry, { strategy: SAH }) : null;
  const pos = geometry.attributes.position as BufferAttribute;
  const triangleCount = geometry.index ? geometry.index.count / 3 : pos.count / 3;

  const material = new MeshBasicMaterial({ side: DoubleSide });
  const naiveMesh = useBvh ? null : new Mesh(geometry, material);
  const raycaster = new Raycaster();
  const hits: { distance: number; point: Vector3; faceIndex?: number | null }[] = [];

  function vertexIds(face: number): [number, number, number] {
    const idx = geometry.index;
    return idx ? [idx.getX(3 * face), idx.getX(3 * face + 1), idx.getX(3 * face + 2)] : [3 * face, 3 * face + 1, 3 * face + 2];
  }

  function writeNormal(face: number, point: Vector3, out: SurfaceHit): void {
    const [ia, ib, ic] = vertexIds(face);
    _a.fromBufferAttribute(pos, ia);
    _b.fromBufferAttribute(pos, ib);
    _c.fromBufferAttribute(pos, ic);
    if (nor) {
      _tri.set(_a, _b, _c);
      _tri.getBarycoord(point, _bary);
      _n.set(0, 0, 0);
      _n.addScaledVector(_a.fromBufferAttribute(nor, ia), _bary.x);
      _n.addScaledVector(_b.fromBufferAttribute(nor, ib), _bary.y);
      _n.addScaledVector(_c.fromBufferAttribute(nor, ic), _bary.z);
    } else {
      Triangle.getNormal(_a, _b, _c, _n);
    }
    _n.normalize();
    out.normal[0] = _n.x;
    out.normal[1] = _n.y;
    out.normal[2] = _n.z;
  }

  return {
    bounds: computeBounds(mesh.positions),
    raycast(origin, dir, near, far, out) {
      _ray.origin.set(origin[0], origin[1], origin[2]);
      _ray.direction.set(dir[0], dir[1], dir[2]);
      let distance: number;
      let face: number;
      if (bvh) {
        const hit = bvh.raycastFirst(_ray, DoubleSide, near, far);
        if (!hit) return false;
        distance = hit.distance;
        face = hit.faceIndex ?? 0;
      } else {
        raycaster.ray.copy(_ray);
        raycaster.near = near;
        raycaster.far = far;
        hits.length = 0;
        naiveMesh!.raycast(raycaster, hits as never);
        if (hits.length === 0) return false;
        let best = hits[0];
        for (const h of hits) if (h.distance < best.distance) best = h;
        distance = best.distance;
        face = best.faceIndex ?? 0;
      }
      out.distance = distance;
      _p.copy(_ray.direction).multiplyScalar(distance).add(_ray.origin);
      out.point[0] = _p.x;
      out.point[1] = _p.y;
      out.point[2] = _p.z;
      writeNormal(face, _p, out);
      return true;
    },
    closestPoint(p, out) {
      _p.set(p[0], p[1], p[2]);
      let face = -1;
      if (bvh) {
        const r = bvh.closestPointToPoint(_p, _target);
        if (!r) return false;
        face = _target.faceIndex;
        out.distance = _target.distance;
        out.point[0] = _target.point.x;
        out.point[1] = _target.point.y;
        out.point[2] = _target.point.z;
      } else {
        let best = Infinity;
        for (let f = 0; f < triangleCount; f++) {
          const [ia, ib, ic] = vertexIds(f);
          _tri.set(_a.fromBufferAttribute(pos, ia), _b.fromBufferAttribute(pos, ib), _c.fromBufferAttribute(pos, ic));
          _tri.closestPointToPoint(_p, _n);
          const d = _n.distanceTo(_p);
          if (d < best) {
            best = d;
            face = f;
            _target.point.copy(_n);
          }
        }
        if (face < 0) return false;
        out.distance = best;
        out.point[0] = _target.point.x;
        out.point[1] = _target.point.y;
        out.point[2] = _target.point.z;
      }
      _target.point.set(out.point[0], out.point[1], out.point[2]);
      writeNormal(face, _target.point, out);
      return true;
    },
  };
}
