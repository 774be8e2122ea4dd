import { closestPointOnTriangle, createTrianglePoint } from './closest-point-on-triangle.ts';
import { computeBounds, RAY_FAR, RAY_NEAR, type Surface, type SurfaceHit } from './surface.ts';

const EPS = 1e-9;

/**
 * Tests every triangle: the oracle for BVH surfaces, and a fallback for tiny meshes.
 * positions: flat x,y,z; index: three per triangle (omit for a triangle soup); normals: optional
 * per-vertex normals, interpolated at hits.
 */
export function createBruteForceSurface(
  positions: ArrayLike<number>,
  index?: ArrayLike<number> | null,
  normals?: ArrayLike<number> | null,
): Surface {
  const triCount = index ? Math.floor(index.length / 3) : Math.floor(positions.length / 9);
  const vid = (t: number, k: number) => (index ? index[3 * t + k] : 3 * t + k);
  const best = createTrianglePoint();
  return {
    bounds: computeBounds(positions),
    raycast(ray, out) {
      const ox = ray[0], oy = ray[1], oz = ray[2];
      const dx = ray[3], dy = ray[4], dz = ray[5];
      const near = ray[RAY_NEAR];
      let found = false;
      let bestT = ray[RAY_FAR];
      let bu = 0;
      let bv = 0;
      let bTri = -1;
      for (let t = 0; t < triCount; t++) {
        const a = vid(t, 0);
        const b = vid(t, 1);
        const c = vid(t, 2);
        // Möller–Trumbore, both sides.
        const ax = positions[3 * a], ay = positions[3 * a + 1], az = positions[3 * a + 2];
        const e1x = positions[3 * b] - ax, e1y = positions[3 * b + 1] - ay, e1z = positions[3 * b + 2] - az;
        const e2x = positions[3 * c] - ax, e2y = positions[3 * c + 1] - ay, e2z = positions[3 * c + 2] - az;
        const px = dy * e2z - dz * e2y, py = dz * e2x - dx * e2z, pz = dx * e2y - dy * e2x;
        const det = e1x * px + e1y * py + e1z * pz;
        if (Math.abs(det) < 1e-20) continue;
        const inv = 1 / det;
        const tx = ox - ax, ty = oy - ay, tz = oz - az;
        const u = (tx * px + ty * py + tz * pz) * inv;
        // A hair of tolerance keeps rays through shared edges and vertices from slipping between triangles.
        if (u < -EPS || u > 1 + EPS) continue;
        const qx = ty * e1z - tz * e1y, qy = tz * e1x - tx * e1z, qz = tx * e1y - ty * e1x;
        const v = (dx * qx + dy * qy + dz * qz) * inv;
        if (v < -EPS || u + v > 1 + EPS) continue;
        const s = (e2x * qx + e2y * qy + e2z * qz) * inv;
        if (s < near || s > bestT) continue;
        bestT = s;
        bu = u;
        bv = v;
        bTri = t;
        found = true;
      }
      if (!found) return false;
      out.distance = bestT;
      out.point[0] = ox + dx * bestT;
      out.point[1] = oy + dy * bestT;
      out.point[2] = oz + dz * bestT;
      writeNormal(bTri, 1 - bu - bv, bu, bv, out);
      return true;
    },
    closestPoint(p, out) {
      let bestD = Infinity;
      for (let t = 0; t < triCount; t++) {
        closestPointOnTriangle(p, positions, vid(t, 0), vid(t, 1), vid(t, 2), best);
        if (best.distance < bestD) {
          bestD = best.distance;
          out.distance = best.distance;
          out.point[0] = best.point[0];
          out.point[1] = best.point[1];
          out.point[2] = best.point[2];
          writeNormal(t, best.barycentric[0], best.barycentric[1], best.barycentric[2], out);
        }
      }
      return bestD < Infinity;
    },
  };

  function writeNormal(t: number, w0: number, w1: number, w2: number, out: SurfaceHit): void {
    const a = vid(t, 0), b = vid(t, 1), c = vid(t, 2);
    let nx: number, ny: number, nz: number;
    if (normals) {
      nx = normals[3 * a] * w0 + normals[3 * b] * w1 + normals[3 * c] * w2;
      ny = normals[3 * a + 1] * w0 + normals[3 * b + 1] * w1 + normals[3 * c + 1] * w2;
      nz = normals[3 * a + 2] * w0 + normals[3 * b + 2] * w1 + normals[3 * c + 2] * w2;
    } else {
      const e1x = positions[3 * b] - positions[3 * a], e1y = positions[3 * b + 1] - positions[3 * a + 1], e1z = positions[3 * b + 2] - positions[3 * a + 2];
      const e2x = positions[3 * c] - positions[3 * a], e2y = positions[3 * c + 1] - positions[3 * a + 1], e2z = positions[3 * c + 2] - positions[3 * a + 2];
      nx = e1y * e2z - e1z * e2y;
      ny = e1z * e2x - e1x * e2z;
      nz = e1x * e2y - e1y * e2x;
    }
    const len = Math.hypot(nx, ny, nz) || 1;
    out.normal[0] = nx / len;
    out.normal[1] = ny / len;
    out.normal[2] = nz / len;
  }
}
