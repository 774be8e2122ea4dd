// The shared facial joint rig: where each joint sits (as Rigify metarig points, so it follows
// any MakeHuman shape), how the Rigify DEF weights are redistributed onto the joints, and the
// smoothing that keeps every joint's weight field gentle enough for 10 mm translations.
import { rigPoint } from './makehuman.js';
import { closestPointOnMesh, triangleGradient } from './geometry.js';

const SIDES = [['L', 1], ['R', -1]];

// Joint placement. `at: [end, bone]` = that end of a metarig bone; `along: [chain, t]` = the
// point at arc-length fraction t of a polyline of metarig points. Every joint is then snapped
// onto the skin surface.
function jointSpecs() {
  const specs = [];
  for (const [s] of SIDES) {
    specs.push(
      { name: `brow.T.${s}.001`, at: ['head', `brow.T.${s}.001`] },
      { name: `brow.T.${s}.002`, at: ['head', `brow.T.${s}.002`] },
      { name: `brow.T.${s}.003`, at: ['head', `brow.T.${s}.003`] },
      { name: `lid.T.${s}.001`, at: ['head', `lid.T.${s}.001`] },
      { name: `lid.T.${s}.002`, at: ['head', `lid.T.${s}.002`] },
      { name: `lid.T.${s}.003`, at: ['head', `lid.T.${s}.003`] },
      { name: `lid.B.${s}.001`, at: ['head', `lid.B.${s}.001`] },
      { name: `lid.B.${s}.002`, at: ['head', `lid.B.${s}.002`] },
      { name: `lid.B.${s}.003`, at: ['head', `lid.B.${s}.003`] },
      { name: `nose.${s}.001`, at: ['head', `nose.${s}.001`] },
      { name: `cheek.T.${s}`, at: ['tail', `cheek.T.${s}`] },
      { name: `cheek.B.${s}`, at: ['tail', `cheek.B.${s}`] },
      { name: `lip.T.${s}`, along: [[['head', `lip.T.${s}`], ['tail', `lip.T.${s}`], ['tail', `lip.T.${s}.001`]], 1 / 3] },
      { name: `lip.T.${s}.001`, along: [[['head', `lip.T.${s}`], ['tail', `lip.T.${s}`], ['tail', `lip.T.${s}.001`]], 2 / 3] },
      { name: `lips.${s}`, at: ['tail', `lip.T.${s}.001`] },
      { name: `lip.B.${s}`, along: [[['head', `lip.B.${s}`], ['tail', `lip.B.${s}`], ['tail', `lip.B.${s}.001`]], 1 / 3] },
      { name: `lip.B.${s}.001`, along: [[['head', `lip.B.${s}`], ['tail', `lip.B.${s}`], ['tail', `lip.B.${s}.001`]], 2 / 3] },
      { name: `chin.${s}`, at: ['head', `chin.${s}`] },
    );
  }
  specs.push(
    { name: 'nose', at: ['head', 'nose.002'] }, // the tip (Rigify's nose.002 head)
    { name: 'lip.T', at: ['head', 'lip.T.L'] },
    { name: 'lip.B', at: ['head', 'lip.B.L'] },
    { name: 'jaw', at: ['tail', 'jaw'] }, // the chin point the jaw bone ends on
  );
  return specs;
}

export const FACE_JOINTS = jointSpecs().map((s) => s.name);
export const JOINT_NAMES = ['head', ...FACE_JOINTS];

function metarigPoint(bones, [end, bone], positions, groups) {
  const b = bones[bone];
  if (!b) throw new Error(`metarigPoint: no bone "${bone}" in rig.human.json`);
  return rigPoint(b[end], positions, groups);
}

function alongPolyline(pts, t) {
  const seg = [];
  let total = 0;
  for (let i = 1; i < pts.length; i++) {
    const l = Math.hypot(...pts[i].map((v, k) => v - pts[i - 1][k]));
    seg.push(l); total += l;
  }
  let s = t * total;
  for (let i = 0; i < seg.length; i++) {
    if (s <= seg[i] || i === seg.length - 1) {
      const u = seg[i] ? Math.min(1, s / seg[i]) : 0;
      return pts[i].map((v, k) => v + u * (pts[i + 1][k] - v));
    }
    s -= seg[i];
  }
  return pts.at(-1);
}

/**
 * Joint rest positions on a shaped full-body mesh (any units): metarig points snapped onto
 * the given skin triangles (positions/indices of the output skin, same units).
 */
export function placeJoints(bones, fullPositions, groups, toSkin, skinPositions, skinIndices) {
  const out = new Map();
  for (const spec of jointSpecs()) {
    let p;
    if (spec.at) p = metarigPoint(bones, spec.at, fullPositions, groups);
    else p = alongPolyline(spec.along[0].map((e) => metarigPoint(bones, e, fullPositions, groups)), spec.along[1]);
    const q = closestPointOnMesh(toSkin(p), skinPositions, skinIndices).point;
    out.set(spec.name, q);
  }
  return out;
}

// How each Rigify DEF bone's weight is handed to our joints: `to` candidates share the
// weight by a Gaussian of the distance to each (sigma in metres), `f` is the share that goes
// to the joints at all (the rest stays on `head`). Unlisted bones go to `head`.
function weightMap() {
  const m = new Map();
  const put = (bones, to, f = 1, sigma = 0.008) => { for (const b of bones) m.set(b, { to, f, sigma }); };
  for (const [s] of SIDES) {
    const brows = [`brow.T.${s}.001`, `brow.T.${s}.002`, `brow.T.${s}.003`];
    put([`brow.T.${s}`, `brow.T.${s}.001`, `brow.T.${s}.002`, `brow.T.${s}.003`], brows, 1, 0.012);
    put([`brow.B.${s}`, `brow.B.${s}.001`, `brow.B.${s}.002`, `brow.B.${s}.003`], brows, 0.7, 0.012);
    put([`brow.B.${s}.004`], [`brow.T.${s}.003`], 0.4);
    put([`forehead.${s}`, `forehead.${s}.001`, `forehead.${s}.002`], brows, 0.35, 0.015);
    put([`lid.T.${s}`, `lid.T.${s}.001`, `lid.T.${s}.002`, `lid.T.${s}.003`], [`lid.T.${s}.001`, `lid.T.${s}.002`, `lid.T.${s}.003`], 1, 0.006);
    put([`lid.B.${s}`, `lid.B.${s}.001`, `lid.B.${s}.002`, `lid.B.${s}.003`], [`lid.B.${s}.001`, `lid.B.${s}.002`, `lid.B.${s}.003`], 1, 0.006);
    put([`nose.${s}`], [`nose.${s}.001`], 0.4);
    put([`nose.${s}.001`], [`nose.${s}.001`, 'nose'], 1, 0.008);
    put([`cheek.T.${s}`, `cheek.T.${s}.001`], [`cheek.T.${s}`, `cheek.B.${s}`], 0.9, 0.012);
    put([`cheek.B.${s}`, `cheek.B.${s}.001`], [`cheek.B.${s}`, `cheek.T.${s}`, `lips.${s}`], 1, 0.012);
    put([`lip.T.${s}`, `lip.T.${s}.001`], ['lip.T', `lip.T.${s}`, `lip.T.${s}.001`, `lips.${s}`], 1, 0.006);
    put([`lip.B.${s}`, `lip.B.${s}.001`], ['lip.B', `lip.B.${s}`, `lip.B.${s}.001`, `lips.${s}`], 1, 0.006);
    put([`chin.${s}`], [`chin.${s}`, 'jaw'], 1, 0.012);
    put([`jaw.${s}.001`], [`chin.${s}`, 'jaw'], 0.8, 0.015);
    put([`jaw.${s}`], ['jaw'], 0.4);
  }
  put(['nose', 'nose.001'], ['nose'], 0.3);
  put(['nose.002', 'nose.003'], ['nose', 'nose.L.001', 'nose.R.001'], 1, 0.008);
  put(['nose.004'], ['nose'], 0.6);
  put(['chin', 'chin.001'], ['jaw', 'chin.L', 'chin.R'], 1, 0.012);
  put(['jaw', 'jaw_master', 'teeth.B', 'tongue', 'tongue.001', 'tongue.002'], ['jaw']);
  return m;
}

/**
 * Dense per-vertex joint weights (Float64Array nv × nj, row-major) for the skin vertices.
 * defWeights: { bone: [[fullVertexIndex, w], ...] }; skinToFull: skin vertex → full index.
 */
export function mapDefWeights(defWeights, skinToFull, skinPositions, joints, scale) {
  const nv = skinToFull.length;
  const nj = JOINT_NAMES.length;
  const jIndex = new Map(JOINT_NAMES.map((n, i) => [n, i]));
  const fullToSkin = new Map(skinToFull.map((f, s) => [f, s]));
  const W = new Float64Array(nv * nj);
  const map = weightMap();
  for (const [bone, list] of Object.entries(defWeights)) {
    const rule = map.get(bone);
    for (const [fi, w] of list) {
      const v = fullToSkin.get(fi);
      if (v === undefined || !(w > 0)) continue;
      if (!rule) { W[v * nj] += w; continue; }
      const p = [skinPositions[3 * v], skinPositions[3 * v + 1], skinPositions[3 * v + 2]];
      const g = rule.to.map((n) => {
        const q = joints.get(n);
        const d2 = (p[0] - q[0]) ** 2 + (p[1] - q[1]) ** 2 + (p[2] - q[2]) ** 2;
        return Math.exp(-d2 / (2 * (rule.sigma * scale) ** 2)) + 1e-12;
      });
      const gs = g.reduce((a, b) => a + b, 0);
      rule.to.forEach((n, k) => { W[v * nj + jIndex.get(n)] += rule.f * w * g[k] / gs; });
      W[v * nj] += (1 - rule.f) * w;
    }
  }
  for (let v = 0; v < nv; v++) {
    let s = 0;
    for (let j = 0; j < nj; j++) s += W[v * nj + j];
    if (s <= 1e-9) { W[v * nj] = 1; continue; }
    for (let j = 0; j < nj; j++) W[v * nj + j] /= s;
  }
  return W;
}

function adjacency(nv, indices) {
  const nb = Array.from({ length: nv }, () => new Set());
  for (let t = 0; t < indices.length; t += 3) {
    const [a, b, c] = [indices[t], indices[t + 1], indices[t + 2]];
    nb[a].add(b).add(c); nb[b].add(a).add(c); nb[c].add(a).add(b);
  }
  return nb.map((s) => Int32Array.from([...s].sort((x, y) => x - y)));
}

// Keeps the 4 largest influences by subtracting the 5th largest from them (a soft threshold):
// unlike plain truncation this is continuous in the weights, so an influence that drops out
// fades to zero instead of leaving a step between neighbouring vertices.
function keepTop4(W, nv, nj) {
  const idx = Array.from({ length: nj }, (_, j) => j);
  for (let v = 0; v < nv; v++) {
    const row = v * nj;
    const sorted = idx.slice().sort((a, b) => W[row + b] - W[row + a] || a - b);
    const fifth = W[row + sorted[4]];
    let s = 0;
    for (let k = 0; k < nj; k++) {
      const j = sorted[k];
      W[row + j] = k < 4 ? Math.max(0, W[row + j] - fifth) : 0;
      s += W[row + j];
    }
    if (s <= 1e-12) { W.fill(0, row, row + nj); W[row + sorted[0]] = 1; continue; }
    for (let j = 0; j < nj; j++) W[row + j] /= s;
  }
}

/** Max over joints and triangles of the tangential weight gradient, and the offending vertices. */
export function weightSteepness(W, nj, positions, indices, limit) {
  let worst = 0;
  const bad = new Set();
  const badTriangles = [];
  const nt = indices.length / 3;
  for (let t = 0; t < nt; t++) {
    const [a, b, c] = [indices[3 * t], indices[3 * t + 1], indices[3 * t + 2]];
    for (let j = 0; j < nj; j++) {
      const wa = W[a * nj + j], wb = W[b * nj + j], wc = W[c * nj + j];
      if (wa === wb && wb === wc) continue;
      const g = triangleGradient(positions, indices, t, wa, wb, wc);
      if (g > worst) worst = g;
      if (g > limit) { bad.add(a); bad.add(b); bad.add(c); if (badTriangles.at(-1) !== t) badTriangles.push(t); }
    }
  }
  return { worst, bad, badTriangles };
}

/**
 * Smooth the weights (Laplacian, then locally where still too steep), keeping ≤ 4 influences
 * and unit sums, until no joint's weight changes faster than `limit` per metre on any triangle.
 * `pinned` vertices keep their weights (e.g. none); returns the final steepness.
 */
export function smoothWeights(W, positions, indices, { globalPasses = 4, limit = 80, maxPasses = 400 } = {}) {
  const nj = JOINT_NAMES.length;
  const nv = positions.length / 3;
  const nb = adjacency(nv, indices);
  // inverse-square edge lengths: short edges (where a small weight step is a steep gradient)
  // are equalised hardest
  const nbw = nb.map((n, v) => Float64Array.from(n, (u) => 1 / Math.max(1e-12,
    (positions[3 * u] - positions[3 * v]) ** 2 + (positions[3 * u + 1] - positions[3 * v + 1]) ** 2 + (positions[3 * u + 2] - positions[3 * v + 2]) ** 2)));
  const tmp = new Float64Array(nj);
  const relax = (verts, lambda) => {
    const next = new Float64Array(W);
    for (const v of verts) {
      const n = nb[v], g = nbw[v];
      if (!n.length) continue;
      tmp.fill(0);
      let gs = 0;
      for (let i = 0; i < n.length; i++) {
        const u = n[i];
        gs += g[i];
        for (let j = 0; j < nj; j++) tmp[j] += g[i] * W[u * nj + j];
      }
      for (let j = 0; j < nj; j++) next[v * nj + j] = (1 - lambda) * W[v * nj + j] + lambda * tmp[j] / gs;
    }
    W.set(next);
  };
  const all = Array.from({ length: nv }, (_, i) => i);
  for (let p = 0; p < globalPasses; p++) relax(all, 0.5);
  keepTop4(W, nv, nj);
  let st = weightSteepness(W, nj, positions, indices, limit);
  let passes = 0;
  while (st.bad.size && passes < maxPasses) {
    // the offending vertices and their 2-ring
    let region = new Set(st.bad);
    for (let r = 0; r < 2; r++) {
      const grown = new Set(region);
      for (const v of region) for (const u of nb[v]) grown.add(u);
      region = grown;
    }
    relax([...region].sort((a, b) => a - b), 0.8);
    if (passes >= 100) {
      // what smoothing cannot fix (slivers, whose far vertex also belongs to a smooth region):
      // give the triangle's vertices one common weight
      for (const t of st.badTriangles) {
        const vs = [indices[3 * t], indices[3 * t + 1], indices[3 * t + 2]];
        for (let j = 0; j < nj; j++) {
          const m = (W[vs[0] * nj + j] + W[vs[1] * nj + j] + W[vs[2] * nj + j]) / 3;
          for (const v of vs) W[v * nj + j] = m;
        }
      }
    }
    keepTop4(W, nv, nj);
    st = weightSteepness(W, nj, positions, indices, limit);
    passes++;
  }
  return { ...st, passes };
}

/** Dense weights → per-vertex (JOINTS_0, WEIGHTS_0) 4-tuples, heaviest first. */
export function packWeights(W, nv) {
  const nj = JOINT_NAMES.length;
  const joints = new Uint8Array(nv * 4);
  const weights = new Float32Array(nv * 4);
  for (let v = 0; v < nv; v++) {
    const row = v * nj;
    const order = Array.from({ length: nj }, (_, j) => j).sort((a, b) => W[row + b] - W[row + a] || a - b).slice(0, 4);
    let s = 0;
    for (const j of order) s += Math.fround(W[row + j]);
    order.forEach((j, k) => {
      joints[4 * v + k] = W[row + j] > 0 ? j : 0;
      weights[4 * v + k] = W[row + j] > 0 ? Math.fround(W[row + j] / s) : 0;
    });
  }
  return { joints, weights };
}
