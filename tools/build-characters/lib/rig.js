// The shared facial joint rig: where each joint sits (as Rigify metarig points, so it follows
// any MakeHuman shape), how the Rigify DEF weights are redistributed onto the joints, and the
// smoothing that keeps every joint's weight field gentle enough for 10 mm translations.
import { rigPoint } from './makehuman.js';
import { closestPointOnMesh, triangleGradient, triangleGradientVector } from './geometry.js';

const SIDES = [['L', 1], ['R', -1]];

// The metarig's lip and lid chains run along the lip seam and the lid margins, where the skin
// turns into the mouth slit / eye opening and its normal points anywhere. The sketching method
// needs each joint's normal to face the viewer (Z-tangent ray casting, paper §4.1), so these
// joints move to the closest front-facing skin point near an offset of the seam point
// (metres for a 62 mm interpupillary distance; scaled with the face).
const LIP_T = [0, 0.0008, 0.0015];
const LIP_B = [0, -0.0008, 0.0015];
const LID_T = [0, 0.001, 0.001];
const LID_B = [0, -0.001, 0.001];
const FRONT_MIN_NZ = 0.45;

// Joint placement. `at: [end, bone]` = that end of a metarig bone; `along: [chain, t]` = the
// point at arc-length fraction t of a polyline of metarig points. Every joint is then snapped
// onto the skin surface.
function jointSpecs() {
  const specs = [];
  for (const [s, sign] of SIDES) {
    specs.push(
      { name: `brow.T.${s}.001`, at: ['head', `brow.T.${s}.001`] },
      { name: `brow.T.${s}.002`, at: ['head', `brow.T.${s}.002`] },
      { name: `brow.T.${s}.003`, at: ['head', `brow.T.${s}.003`] },
      { name: `lid.T.${s}.001`, at: ['head', `lid.T.${s}.001`], front: LID_T },
      { name: `lid.T.${s}.002`, at: ['head', `lid.T.${s}.002`], front: LID_T },
      { name: `lid.T.${s}.003`, at: ['head', `lid.T.${s}.003`], front: LID_T },
      { name: `lid.B.${s}.001`, at: ['head', `lid.B.${s}.001`], front: LID_B },
      { name: `lid.B.${s}.002`, at: ['head', `lid.B.${s}.002`], front: LID_B },
      { name: `lid.B.${s}.003`, at: ['head', `lid.B.${s}.003`], front: LID_B },
      { name: `nose.${s}.001`, at: ['head', `nose.${s}.001`] },
      { name: `cheek.T.${s}`, at: ['tail', `cheek.T.${s}`] },
      { name: `cheek.B.${s}`, at: ['tail', `cheek.B.${s}`] },
      { name: `lip.T.${s}`, along: [[['head', `lip.T.${s}`], ['tail', `lip.T.${s}`], ['tail', `lip.T.${s}.001`]], 1 / 3], front: LIP_T },
      { name: `lip.T.${s}.001`, along: [[['head', `lip.T.${s}`], ['tail', `lip.T.${s}`], ['tail', `lip.T.${s}.001`]], 2 / 3], front: LIP_T },
      { name: `lips.${s}`, at: ['tail', `lip.T.${s}.001`], front: [-0.0012 * sign, 0, 0.0015] },
      { name: `lip.B.${s}`, along: [[['head', `lip.B.${s}`], ['tail', `lip.B.${s}`], ['tail', `lip.B.${s}.001`]], 1 / 3], front: LIP_B },
      { name: `lip.B.${s}.001`, along: [[['head', `lip.B.${s}`], ['tail', `lip.B.${s}`], ['tail', `lip.B.${s}.001`]], 2 / 3], front: LIP_B },
      { name: `chin.${s}`, at: ['head', `chin.${s}`] },
    );
  }
  specs.push(
    { name: 'nose', at: ['head', 'nose.002'] }, // the tip (Rigify's nose.002 head)
    { name: 'lip.T', at: ['head', 'lip.T.L'], front: LIP_T },
    { name: 'lip.B', at: ['head', 'lip.B.L'], front: LIP_B },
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
export function placeJoints(bones, fullPositions, groups, toSkin, skinPositions, skinIndices, scale = 1) {
  const out = new Map();
  const frontTris = [];
  for (let t = 0; t < skinIndices.length; t += 3) {
    const P = (k) => [skinPositions[3 * skinIndices[t + k]], skinPositions[3 * skinIndices[t + k] + 1], skinPositions[3 * skinIndices[t + k] + 2]];
    const [a, b, c] = [P(0), P(1), P(2)];
    const u = a.map((v, k) => b[k] - v), w = a.map((v, k) => c[k] - v);
    const n = [u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]];
    if (n[2] / Math.hypot(...n) >= FRONT_MIN_NZ) frontTris.push(skinIndices[t], skinIndices[t + 1], skinIndices[t + 2]);
  }
  const front = Uint32Array.from(frontTris);
  for (const spec of jointSpecs()) {
    let p;
    if (spec.at) p = metarigPoint(bones, spec.at, fullPositions, groups);
    else p = alongPolyline(spec.along[0].map((e) => metarigPoint(bones, e, fullPositions, groups)), spec.along[1]);
    let q = toSkin(p);
    const tris = spec.front ? front : skinIndices;
    if (spec.front) q = q.map((v, k) => v + spec.front[k] * scale);
    // joints on the symmetry plane stay on it: closest point on the skin's midline edges
    q = Math.abs(q[0]) < 1e-6 ? closestOnMidline(q, skinPositions, tris) : closestPointOnMesh(q, skinPositions, tris).point;
    out.set(spec.name, q);
  }
  return out;
}

function closestOnMidline(p, P, tris) {
  let best = null, bd = Infinity;
  const onMid = (i) => Math.abs(P[3 * i]) < 1e-5;
  for (let t = 0; t < tris.length; t += 3) {
    for (let k = 0; k < 3; k++) {
      const a = tris[t + k], b = tris[t + (k + 1) % 3];
      if (!onMid(a) || !onMid(b)) continue;
      const A = [P[3 * a], P[3 * a + 1], P[3 * a + 2]], B = [P[3 * b], P[3 * b + 1], P[3 * b + 2]];
      const ab = B.map((v, i) => v - A[i]);
      const l2 = ab[0] ** 2 + ab[1] ** 2 + ab[2] ** 2;
      const u = l2 ? Math.max(0, Math.min(1, ((p[0] - A[0]) * ab[0] + (p[1] - A[1]) * ab[1] + (p[2] - A[2]) * ab[2]) / l2)) : 0;
      const q = A.map((v, i) => v + u * ab[i]);
      const d = Math.hypot(q[0] - p[0], q[1] - p[1], q[2] - p[2]);
      if (d < bd) { bd = d; best = q; }
    }
  }
  return best ?? closestPointOnMesh(p, P, tris).point;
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
    // mhmask-* are MakeHuman's smoothing / volume-preservation masks, not bones
    if (bone.startsWith('mhmask-')) continue;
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

export function adjacency(nv, indices) {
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

// Gaussian blur of every joint's weight over geodesic (edge-path) distance: the mouth slit and
// the eye openings are not crossed, so upper and lower lips / lids stay independent. A step
// blurred with sigma has a largest gradient of 1/(sigma·sqrt(2π)), which is what bounds the
// weight gradients (sigma = 5 mm gives < 80 per metre).
export function geodesicBlur(W, nj, positions, nb, sigma) {
  const nv = positions.length / 3;
  const radius = 3 * sigma;
  const out = new Float64Array(W.length);
  const dist = new Float64Array(nv).fill(Infinity);
  const touched = [];
  const { heap, push, pop } = minHeap();
  const edge = (a, b) => Math.hypot(positions[3 * a] - positions[3 * b], positions[3 * a + 1] - positions[3 * b + 1], positions[3 * a + 2] - positions[3 * b + 2]);
  for (let v = 0; v < nv; v++) {
    dist[v] = 0; touched.push(v); push(0, v);
    let ks = 0;
    while (heap.length) {
      const [d, u] = pop();
      if (d > dist[u]) continue;
      const k = Math.exp(-(d * d) / (2 * sigma * sigma));
      ks += k;
      for (let j = 0; j < nj; j++) out[v * nj + j] += k * W[u * nj + j];
      for (const x of nb[u]) {
        const nd = d + edge(u, x);
        if (nd < dist[x] && nd <= radius) { if (dist[x] === Infinity) touched.push(x); dist[x] = nd; push(nd, x); }
      }
    }
    for (let j = 0; j < nj; j++) out[v * nj + j] /= ks;
    for (const t of touched) dist[t] = Infinity;
    touched.length = 0;
  }
  W.set(out);
}

/**
 * A binary min-heap of [key, value] pairs for the Dijkstra walks below (the order of equal keys is
 * part of what makes rebuilds byte-identical, so both walks share this one).
 */
function minHeap() {
  const heap = [];
  const push = (d, v) => {
    heap.push([d, v]);
    let i = heap.length - 1;
    while (i > 0) { const p = (i - 1) >> 1; if (heap[p][0] <= heap[i][0]) break; [heap[p], heap[i]] = [heap[i], heap[p]]; i = p; }
  };
  const pop = () => {
    const top = heap[0], last = heap.pop();
    if (heap.length) {
      heap[0] = last;
      let i = 0;
      for (;;) {
        const l = 2 * i + 1, r = l + 1;
        let m = i;
        if (l < heap.length && heap[l][0] < heap[m][0]) m = l;
        if (r < heap.length && heap[r][0] < heap[m][0]) m = r;
        if (m === i) break;
        [heap[m], heap[i]] = [heap[i], heap[m]]; i = m;
      }
    }
    return top;
  };
  return { heap, push, pop };
}

// The largest function below each facial joint's weight that changes by at most `L` per metre
// along any mesh edge (a distance transform seeded with the weights); `head` takes what is cut
// off, so the weights still sum to one.
export function lipschitzEnvelope(W, nj, positions, nb, L) {
  const nv = positions.length / 3;
  const edge = (a, b) => Math.hypot(positions[3 * a] - positions[3 * b], positions[3 * a + 1] - positions[3 * b + 1], positions[3 * a + 2] - positions[3 * b + 2]);
  const U = new Float64Array(nv);
  for (let j = 1; j < nj; j++) {
    for (let v = 0; v < nv; v++) U[v] = W[v * nj + j];
    // vertices in increasing order of U; a bucket-free Dijkstra with a sorted array is enough
    const { heap, push, pop } = minHeap();
    for (let v = 0; v < nv; v++) if (U[v] < 1) push(U[v], v);
    while (heap.length) {
      const [d, u] = pop();
      if (d > U[u]) continue;
      for (const x of nb[u]) {
        const nd = d + L * edge(u, x);
        if (nd < U[x]) { U[x] = nd; push(nd, x); }
      }
    }
    for (let v = 0; v < nv; v++) {
      const cut = W[v * nj + j] - U[v];
      W[v * nj + j] = U[v];
      W[v * nj] += cut;
    }
  }
}

// Four influences: \`head\` (joint 0) always keeps a slot, so the envelope can hand it weight,
// plus the three largest facial joints, soft-thresholded by the fourth largest (continuous).
function keepHeadAnd3(W, nv, nj) {
  const idx = Array.from({ length: nj - 1 }, (_, j) => j + 1);
  for (let v = 0; v < nv; v++) {
    const row = v * nj;
    const sorted = idx.slice().sort((a, b) => W[row + b] - W[row + a] || a - b);
    const fourth = W[row + sorted[3]];
    let s = W[row];
    for (let k = 0; k < sorted.length; k++) {
      const j = sorted[k];
      W[row + j] = k < 3 ? Math.max(0, W[row + j] - fourth) : 0;
      s += W[row + j];
    }
    if (s <= 1e-12) { W.fill(0, row, row + nj); W[row] = 1; continue; }
    for (let j = 0; j < nj; j++) W[row + j] /= s;
  }
}

/**
 * Max over the facial joints (index ≥ 1) and triangles of the tangential weight gradient, and the
 * offending vertices. `head` (joint 0) is left out: every facial joint is its child, so moving
 * `head` moves the whole skin rigidly, and a facial joint's move displaces the skin by that
 * joint's weight alone — only the facial weights' gradients can flip a triangle.
 */
export function weightSteepness(W, nj, positions, indices, limit) {
  let worst = 0;
  const bad = new Set();
  const badTriangles = [];
  const nt = indices.length / 3;
  for (let t = 0; t < nt; t++) {
    const [a, b, c] = [indices[3 * t], indices[3 * t + 1], indices[3 * t + 2]];
    for (let j = 1; j < nj; j++) {
      const wa = W[a * nj + j], wb = W[b * nj + j], wc = W[c * nj + j];
      if (wa === wb && wb === wc) continue;
      const g = triangleGradient(positions, indices, t, wa, wb, wc);
      if (g > worst) worst = g;
      if (g > limit) { bad.add(a); bad.add(b); bad.add(c); if (badTriangles.at(-1) !== t) badTriangles.push(t); }
    }
  }
  return { worst, bad, badTriangles };
}

// A triangle the relaxation cannot fix (a sliver at the lip corner or a lid margin): each facial
// joint too steep on it has its weights there pulled towards their smallest value, just enough to
// meet the limit, and `head` takes the difference. Zero weights stay zero (no new influence) and
// only the steep joint and `head` change, so the neighbourhood is barely touched.
function contractSteep(W, nj, positions, indices, triangles, limit) {
  for (const t of triangles) {
    const vs = [indices[3 * t], indices[3 * t + 1], indices[3 * t + 2]];
    for (let j = 1; j < nj; j++) {
      const w = vs.map((v) => W[v * nj + j]);
      if (w[0] === w[1] && w[1] === w[2]) continue;
      const g = triangleGradient(positions, indices, t, w[0], w[1], w[2]);
      if (g <= limit) continue;
      const lo = Math.min(...w), c = (0.98 * limit) / g;
      vs.forEach((v, k) => {
        const next = lo + c * (w[k] - lo);
        W[v * nj] += w[k] - next;
        W[v * nj + j] = next;
      });
    }
  }
}

/**
 * Smooth the weights (geodesic blur, Lipschitz envelope, then local relaxation where still too
 * steep and, for what relaxation cannot fix, `contractSteep`), keeping ≤ 4 influences and unit
 * sums, until no facial joint's weight changes faster than `limit` per metre on any triangle.
 * Returns the final steepness and the number of passes.
 */
export function smoothWeights(W, positions, indices, { sigma = 0, envelope = 0, limit = 95, maxPasses = 300, contractAfter = 40, lambda = 0.5 } = {}) {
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
  const dbg = process.env.SKETCH_DEBUG_WEIGHTS ? (...a) => console.error('[weights]', ...a) : () => {};
  if (sigma > 0) geodesicBlur(W, nj, positions, nb, sigma);
  keepHeadAnd3(W, nv, nj);
  if (envelope > 0) lipschitzEnvelope(W, nj, positions, nb, envelope);
  let st = weightSteepness(W, nj, positions, indices, limit);
  dbg('blur + 4 influences + envelope: worst', st.worst.toFixed(1), 'bad', st.bad.size);
  // what is left (slivers, and where several cut joints meet): relax there, re-cut and
  // re-envelope; after `contractAfter` passes, contract the triangles still too steep
  let passes = 0;
  while (st.bad.size && passes < maxPasses) {
    const region = new Set(st.bad);
    for (const v of st.bad) for (const u of nb[v]) region.add(u);
    if (passes < contractAfter) relax([...region].sort((a, b) => a - b), lambda);
    else contractSteep(W, nj, positions, indices, st.badTriangles, limit);
    keepHeadAnd3(W, nv, nj);
    if (envelope > 0 && passes % 10 === 9 && passes < contractAfter) lipschitzEnvelope(W, nj, positions, nb, envelope);
    st = weightSteepness(W, nj, positions, indices, limit);
    passes++;
  }
  dbg('after', passes, 'passes: worst', st.worst.toFixed(1), 'bad', st.bad.size);
  return { ...st, passes };
}

/**
 * A blink takes each upper lid joint down to the lower lid under it (up to 26 mm on the cartoon
 * Pip, 14 mm on Ava) while the lower lid rises a few millimetres: more than the 10 mm the
 * all-direction gradient limit is made for. Where the skin under an upper lid is joined to it — at
 * the eye corners — that move folds the skin unless the lid weights rise upwards gently enough:
 * with displacement (−Σ_j D_j·w_j + D_low·W_low)·ŷ (D_j: joint j's travel, W_low: the lower lid's
 * summed weight), triangle t flips exactly when f = Σ_j D_j·∂w_j/∂y − D_low·∂W_low/∂y ≥ 1 (in-plane
 * gradients; the moves are parallel, so this is exact). Each triangle with f over `margin` gets
 * the least (L2) lowering of lid weights that brings it to 0.98·margin — the upper lid's on its
 * upper vertices, the lower lid's on its lower ones; `head` takes the difference — alternating with
 * contractSteep so the all-direction limit still holds. Only ever lowers lid weights, and only where
 * skin below an upper lid is joined to it: over the eye opening there is no triangle, so the lid
 * margin keeps its weights except near the corners.
 * lids: [{ upper: joint indices, lower: joint indices, up: each upper joint's travel (m), low: the lower lid's (m) }].
 */
export function limitLidFolds(W, positions, indices, lids, { margin = 0.9, limit = 95, maxPasses = 400 } = {}) {
  const nj = JOINT_NAMES.length;
  const nt = indices.length / 3;
  const a = [0, 0, 0], g = [0, 0, 0];
  const sum = (v, js) => { let s = 0; for (const j of js) s += W[v * nj + j]; return s; };
  let passes = 0, worst = 0, folding = 0, steep = 0, gradient = 0;
  for (; passes < maxPasses; passes++) {
    worst = 0; folding = 0;
    for (let t = 0; t < nt; t++) {
      const vs = [indices[3 * t], indices[3 * t + 1], indices[3 * t + 2]];
      for (const lid of lids) {
        const u = vs.map((v) => sum(v, lid.upper)), l = vs.map((v) => sum(v, lid.lower));
        if (u[0] === u[1] && u[1] === u[2] && l[0] === l[1] && l[1] === l[2]) continue; // lids' weights flat here
        // ∂/∂y of each vertex's barycentric hat function: f = Σ_k a_k (Σ_j D_j w_jk − D_low l_k)
        for (let k = 0; k < 3; k++) a[k] = triangleGradientVector(positions, indices, t, +(k === 0), +(k === 1), +(k === 2), g)[1];
        let f = 0;
        for (let k = 0; k < 3; k++) {
          let F = -lid.low * l[k];
          lid.upper.forEach((j, i) => { F += lid.up[i] * W[vs[k] * nj + j]; });
          f += a[k] * F;
        }
        if (f > worst) worst = f;
        if (f <= margin) continue;
        folding++;
        // the least (L2) lowering of lid weights that brings f to 0.98·margin: the upper lid's where
        // a_k > 0 (up the slope), the lower lid's where a_k < 0
        let n2 = 0;
        for (let k = 0; k < 3; k++) {
          if (a[k] > 0) lid.upper.forEach((j, i) => { if (W[vs[k] * nj + j] > 0) n2 += (a[k] * lid.up[i]) ** 2; });
          else if (a[k] < 0) for (const j of lid.lower) if (W[vs[k] * nj + j] > 0) n2 += (a[k] * lid.low) ** 2;
        }
        if (!n2) continue;
        const lambda = (f - 0.98 * margin) / n2;
        vs.forEach((v, k) => {
          const lower = (j, d) => { const w = W[v * nj + j], next = Math.max(0, w - d); W[v * nj + j] = next; W[v * nj] += w - next; };
          if (a[k] > 0) lid.upper.forEach((j, i) => lower(j, lambda * a[k] * lid.up[i]));
          else if (a[k] < 0) for (const j of lid.lower) lower(j, -lambda * a[k] * lid.low);
        });
      }
    }
    const st = weightSteepness(W, nj, positions, indices, limit);
    steep = st.badTriangles.length; gradient = st.worst;
    if (steep) contractSteep(W, nj, positions, indices, st.badTriangles, limit);
    if (!folding && !steep) break;
  }
  return { passes, worst, folding, steep, gradient };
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
