// Eyeballs: the hm08 eye helpers are 72-vertex proxies, too coarse to read as eyes, so each
// eye is rebuilt as a sphere fitted to its helper (centroid, mean radius), looking along +Z,
// with vertex-coloured sclera, iris and pupil in separate bands so the edges stay crisp.
export function fitSphere(positions, indices) {
  const c = [0, 0, 0];
  for (const i of indices) for (let k = 0; k < 3; k++) c[k] += positions[3 * i + k] / indices.length;
  let r = 0;
  for (const i of indices) r += Math.hypot(positions[3 * i] - c[0], positions[3 * i + 1] - c[1], positions[3 * i + 2] - c[2]) / indices.length;
  return { center: c, radius: r };
}

const toLinear = (c) => c.map((v) => Math.pow(v, 2.2));

/** → { positions, normals, colors (0..1 linear RGB), indices } */
export function makeEyeball({ center, radius }, iris, { segments = 32 } = {}) {
  const pupilA = 0.17, irisA = 0.5; // radians from the gaze axis
  const irisLin = toLinear(iris);
  const dark = irisLin.map((v) => v * 0.35);
  const bands = [
    { from: 0, to: pupilA, rings: 3, color: () => [0.005, 0.005, 0.006] },
    { from: pupilA, to: irisA, rings: 5, color: (t) => { const k = Math.pow(t, 1.6); return irisLin.map((v, i) => v * (1 - k) + dark[i] * k); } },
    { from: irisA, to: Math.PI, rings: 14, color: (t) => { const s = 0.78 - 0.12 * Math.exp(-t * 8); return toLinear([s + 0.08, s + 0.06, s + 0.05]); } },
  ];
  const pos = [], nor = [], col = [], idx = [];
  for (const b of bands) {
    const base = pos.length / 3;
    const rings = [];
    for (let r = 0; r <= b.rings; r++) {
      const t = r / b.rings;
      const a = b.from + t * (b.to - b.from);
      // the cornea bulges a little over the iris, which catches highlights
      const bulge = a < irisA ? 1 + 0.06 * Math.pow(Math.cos((a / irisA) * Math.PI / 2), 2) : 1;
      const ring = [];
      const n = a === 0 || a === Math.PI ? 1 : segments;
      for (let s = 0; s < n; s++) {
        const phi = (2 * Math.PI * s) / segments;
        const d = [Math.sin(a) * Math.cos(phi), Math.sin(a) * Math.sin(phi), Math.cos(a)];
        ring.push(pos.length / 3);
        pos.push(center[0] + radius * bulge * d[0], center[1] + radius * bulge * d[1], center[2] + radius * bulge * d[2]);
        nor.push(...d);
        col.push(...b.color(t));
      }
      rings.push(ring);
    }
    for (let r = 0; r < rings.length - 1; r++) {
      const A = rings[r], B = rings[r + 1];
      for (let s = 0; s < segments; s++) {
        const s1 = (s + 1) % segments;
        if (A.length === 1) idx.push(A[0], B[s], B[s1]);
        else if (B.length === 1) idx.push(A[s], B[0], A[s1]);
        else idx.push(A[s], B[s], B[s1], A[s], B[s1], A[s1]);
      }
    }
    void base;
  }


  return { positions: Float64Array.from(pos), normals: Float64Array.from(nor), colors: Float64Array.from(col), indices: Uint32Array.from(idx) };
}
