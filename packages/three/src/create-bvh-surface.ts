import { BufferAttribute, BufferGeometry, DoubleSide, Mesh, MeshBasicMaterial, Ray, Raycaster, Triangle, Vector3 } from 'three';
import { MeshBVH, SAH } from 'three-mesh-bvh';
import { computeBounds, RAY_FAR, RAY_NEAR, type Surface, type SurfaceHit } from '@sketch-express/core';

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

  const indexArray = geometry.index ? (geometry.index.array as ArrayLike<number>) : null;
  /** Vertex k (0, 1, 2) of a triangle of the BVH's (reordered) geometry. */
  function vertexOf(face: number, k: number): number {
    return indexArray ? indexArray[3 * face + k] : 3 * face + k;
  }
  const P = pos.array as ArrayLike<number>;
  const N = nor ? (nor.array as ArrayLike<number>) : null;

  /**
   * The unit normal at out.point on a triangle: vertex normals blended by the point's barycentric
   * coordinates, else the face normal. Plain arithmetic on the arrays: this runs for every hit on
   * the per-event path, and numbers returned from calls that are not inlined (BufferAttribute.getX,
   * Triangle.getBarycoord's helpers) are heap allocations there.
   */
  function writeNormal(face: number, out: SurfaceHit): void {
    const px = out.point[0], py = out.point[1], pz = out.point[2];
    const a = 3 * vertexOf(face, 0);
    const b = 3 * vertexOf(face, 1);
    const c = 3 * vertexOf(face, 2);
    const e1x = P[b] - P[a], e1y = P[b + 1] - P[a + 1], e1z = P[b + 2] - P[a + 2];
    const e2x = P[c] - P[a], e2y = P[c + 1] - P[a + 1], e2z = P[c + 2] - P[a + 2];
    let nx = e1y * e2z - e1z * e2y;
    let ny = e1z * e2x - e1x * e2z;
    let nz = e1x * e2y - e1y * e2x;
    if (N) {
      // Barycentric coordinates (Ericson, Real-Time Collision Detection §3.4).
      const qx = px - P[a], qy = py - P[a + 1], qz = pz - P[a + 2];
      const d00 = e1x * e1x + e1y * e1y + e1z * e1z;
      const d01 = e1x * e2x + e1y * e2y + e1z * e2z;
      const d11 = e2x * e2x + e2y * e2y + e2z * e2z;
      const d20 = qx * e1x + qy * e1y + qz * e1z;
      const d21 = qx * e2x + qy * e2y + qz * e2z;
      const den = d00 * d11 - d01 * d01;
      if (den > 0) {
        const v = (d11 * d20 - d01 * d21) / den;
        const w = (d00 * d21 - d01 * d20) / den;
        const u = 1 - v - w;
        nx = N[a] * u + N[b] * v + N[c] * w;
        ny = N[a + 1] * u + N[b + 1] * v + N[c + 1] * w;
        nz = N[a + 2] * u + N[b + 2] * v + N[c + 2] * w;
      }
    }
    const len = Math.sqrt(nx * nx + ny * ny + nz * nz) || 1;
    out.normal[0] = nx / len;
    out.normal[1] = ny / len;
    out.normal[2] = nz / len;
  }

  return {
    bounds: computeBounds(mesh.positions),
    raycast(ray, out) {
      _ray.origin.set(ray[0], ray[1], ray[2]);
      _ray.direction.set(ray[3], ray[4], ray[5]);
      const near = ray[RAY_NEAR];
      const far = ray[RAY_FAR];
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
      writeNormal(face, out);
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
          _tri.set(_a.fromBufferAttribute(pos, vertexOf(f, 0)), _b.fromBufferAttribute(pos, vertexOf(f, 1)), _c.fromBufferAttribute(pos, vertexOf(f, 2)));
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
      writeNormal(face, out);
      return true;
    },
  };
}
