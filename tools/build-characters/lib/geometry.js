// Small geometry kernels shared by the build and its tests (plain arrays, metres).

export function sub(a, b) { return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]; }
export function dot(a, b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
export function cross(a, b) {
  return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
}
export function len(a) { return Math.hypot(a[0], a[1], a[2]); }

function vget(pos, i) { return [pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]]; }

/** Closest point to p on triangle abc (Ericson, Real-Time Collision Detection 5.1.5). */
export function closestPointOnTriangle(p, a, b, c) {
  const ab = sub(b, a), ac = sub(c, a), ap = sub(p, a);
  const d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const bp = sub(p, b), d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) { const v = d1 / (d1 - d3); return [a[0] + v * ab[0], a[1] + v * ab[1], a[2] + v * ab[2]]; }
  const cp = sub(p, c), d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) { const w = d2 / (d2 - d6); return [a[0] + w * ac[0], a[1] + w * ac[1], a[2] + w * ac[2]]; }
  const va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {
    const w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return [b[0] + w * (c[0] - b[0]), b[1] + w * (c[1] - b[1]), b[2] + w * (c[2] - b[2])];
  }
  const denom = 1 / (va + vb + vc), v = vb * denom, w = vc * denom;
  return [a[0] + ab[0] * v + ac[0] * w, a[1] + ab[1] * v + ac[1] * w, a[2] + ab[2] * v + ac[2] * w];
}

/** Closest point on an indexed triangle mesh (brute force; meshes here are a few thousand triangles). */
export function closestPointOnMesh(p, positions, indices) {
  let best = null, bestD = Infinity, bestTri = -1;
  for (let t = 0; t < indices.length; t += 3) {
    const q = closestPointOnTriangle(p, vget(positions, indices[t]), vget(positions, indices[t + 1]), vget(positions, indices[t + 2]));
    const d = len(sub(p, q));
    if (d < bestD) { bestD = d; best = q; bestTri = t / 3; }
  }
  return { point: best, distance: bestD, triangle: bestTri };
}

export function vertexNormals(positions, indices) {
  const n = new Float64Array(positions.length);
  for (let t = 0; t < indices.length; t += 3) {
    const [i, j, k] = [indices[t], indices[t + 1], indices[t + 2]];
    const f = cross(sub(vget(positions, j), vget(positions, i)), sub(vget(positions, k), vget(positions, i)));
    for (const v of [i, j, k]) { n[3 * v] += f[0]; n[3 * v + 1] += f[1]; n[3 * v + 2] += f[2]; }
  }
  for (let v = 0; v < n.length; v += 3) {
    const l = Math.hypot(n[v], n[v + 1], n[v + 2]) || 1;
    n[v] /= l; n[v + 1] /= l; n[v + 2] /= l;
  }
  return n;
}

/**
 * Linear blend skinning for pure translations: posed = rest + Σ_j w_j · offset_j.
 * joints/weights: per-vertex 4-tuples (flat arrays); offsets: Map jointIndex → [dx,dy,dz].
 */
export function skinTranslate(positions, joints, weights, offsets) {
  const out = Float64Array.from(positions);
  const nv = positions.length / 3;
  for (let v = 0; v < nv; v++) {
    for (let k = 0; k < 4; k++) {
      const w = weights[4 * v + k];
      if (!w) continue;
      const o = offsets.get(joints[4 * v + k]);
      if (!o) continue;
      out[3 * v] += w * o[0]; out[3 * v + 1] += w * o[1]; out[3 * v + 2] += w * o[2];
    }
  }
  return out;
}

/** Triangles whose normal turns by more than 90° between two poses of the same mesh. */
export function flippedTriangles(rest, posed, indices) {
  const flipped = [];
  for (let t = 0; t < indices.length; t += 3) {
    const [i, j, k] = [indices[t], indices[t + 1], indices[t + 2]];
    const n0 = cross(sub(vget(rest, j), vget(rest, i)), sub(vget(rest, k), vget(rest, i)));
    const n1 = cross(sub(vget(posed, j), vget(posed, i)), sub(vget(posed, k), vget(posed, i)));
    if (dot(n0, n1) <= 0) flipped.push(t / 3);
  }
  return flipped;
}

/**
 * Largest tangential gradient |∇w| (per metre) of a per-vertex scalar over each triangle.
 * A translation of D metres along d moves vertex v by w(v)·D·d; a triangle flips exactly
 * when 1 + D·(∇w·d) ≤ 0, so |∇w| < 1/D guarantees no flip for any direction.
 */
export function triangleGradient(positions, indices, t, w0, w1, w2) {
  const i = indices[3 * t], j = indices[3 * t + 1], k = indices[3 * t + 2];
  const e1 = sub(vget(positions, j), vget(positions, i));
  const e2 = sub(vget(positions, k), vget(positions, i));
  const a = dot(e1, e1), b = dot(e1, e2), c = dot(e2, e2);
  const det = a * c - b * b;
  if (det <= 1e-30) return Infinity;
  const d1 = w1 - w0, d2 = w2 - w0;
  const x = (c * d1 - b * d2) / det, y = (a * d2 - b * d1) / det;
  return len([x * e1[0] + y * e2[0], x * e1[1] + y * e2[1], x * e1[2] + y * e2[2]]);
}

/**
 * The tangential gradient ∇w (per metre, a vector in the triangle's plane) of a per-vertex scalar
 * over triangle t, into `out`; [0, 0, 0] on a degenerate triangle. Under a translation D of the
 * weights w the triangle flips exactly when 1 + ∇w·D ≤ 0 (triangleGradient bounds |∇w| for any
 * direction; this is for one known direction).
 */
export function triangleGradientVector(positions, indices, t, w0, w1, w2, out = [0, 0, 0]) {
  const i = indices[3 * t], j = indices[3 * t + 1], k = indices[3 * t + 2];
  const e1 = sub(vget(positions, j), vget(positions, i));
  const e2 = sub(vget(positions, k), vget(positions, i));
  const a = dot(e1, e1), b = dot(e1, e2), c = dot(e2, e2);
  const det = a * c - b * b;
  if (det <= 1e-30) { out[0] = out[1] = out[2] = 0; return out; }
  const d1 = w1 - w0, d2 = w2 - w0;
  const x = (c * d1 - b * d2) / det, y = (a * d2 - b * d1) / det;
  for (let m = 0; m < 3; m++) out[m] = x * e1[m] + y * e2[m];
  return out;
}
