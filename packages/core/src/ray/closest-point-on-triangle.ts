/** A point on a triangle: where, how far from the query, and its barycentric weights (a, b, c). */
export interface TrianglePoint {
  point: [number, number, number];
  barycentric: [number, number, number];
  distance: number;
}

export function createTrianglePoint(): TrianglePoint {
  return { point: [0, 0, 0], barycentric: [1, 0, 0], distance: Infinity };
}

/**
 * The point of triangle (a, b, c) — vertex indices into flat x,y,z `positions` — closest to p
 * (Ericson, Real-Time Collision Detection §5.1.5), with its barycentric weights.
 */
export function closestPointOnTriangle(
  p: ArrayLike<number>,
  positions: ArrayLike<number>,
  a: number,
  b: number,
  c: number,
  out: TrianglePoint,
): TrianglePoint {
  const ax = positions[3 * a], ay = positions[3 * a + 1], az = positions[3 * a + 2];
  const bx = positions[3 * b], by = positions[3 * b + 1], bz = positions[3 * b + 2];
  const cx = positions[3 * c], cy = positions[3 * c + 1], cz = positions[3 * c + 2];
  const abx = bx - ax, aby = by - ay, abz = bz - az;
  const acx = cx - ax, acy = cy - ay, acz = cz - az;
  const apx = p[0] - ax, apy = p[1] - ay, apz = p[2] - az;
  const d1 = abx * apx + aby * apy + abz * apz;
  const d2 = acx * apx + acy * apy + acz * apz;
  const bpx = p[0] - bx, bpy = p[1] - by, bpz = p[2] - bz;
  const d3 = abx * bpx + aby * bpy + abz * bpz;
  const d4 = acx * bpx + acy * bpy + acz * bpz;
  const cpx = p[0] - cx, cpy = p[1] - cy, cpz = p[2] - cz;
  const d5 = abx * cpx + aby * cpy + abz * cpz;
  const d6 = acx * cpx + acy * cpy + acz * cpz;
  const vc = d1 * d4 - d3 * d2;
  const vb = d5 * d2 - d1 * d6;
  const va = d3 * d6 - d5 * d4;
  let u: number, v: number, w: number;
  if (d1 <= 0 && d2 <= 0) {
    u = 1; v = 0; w = 0;
  } else if (d3 >= 0 && d4 <= d3) {
    u = 0; v = 1; w = 0;
  } else if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const s = d1 / (d1 - d3);
    u = 1 - s; v = s; w = 0;
  } else if (d6 >= 0 && d5 <= d6) {
    u = 0; v = 0; w = 1;
  } else if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const s = d2 / (d2 - d6);
    u = 1 - s; v = 0; w = s;
  } else if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {
    const s = (d4 - d3) / (d4 - d3 + (d5 - d6));
    u = 0; v = 1 - s; w = s;
  } else {
    const den = 1 / (va + vb + vc);
    v = vb * den;
    w = vc * den;
    u = 1 - v - w;
  }
  const qx = ax * u + bx * v + cx * w, qy = ay * u + by * v + cy * w, qz = az * u + bz * v + cz * w;
  out.point[0] = qx;
  out.point[1] = qy;
  out.point[2] = qz;
  out.distance = Math.hypot(p[0] - qx, p[1] - qy, p[2] - qz);
  out.barycentric[0] = u;
  out.barycentric[1] = v;
  out.barycentric[2] = w;
  return out;
}
