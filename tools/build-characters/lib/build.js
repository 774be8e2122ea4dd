// The character build: anny wheel → shaped MakeHuman heads → rigged, skinned GLBs.
import { readFileSync } from 'node:fs';
import { gunzipSync } from 'node:zlib';
import sharp from 'sharp';
import { openZip } from './wheel.js';
import { MPFB, DATA, parseObj, parseTarget, addTarget, macroTargets, rigPoint, groupIndices } from './makehuman.js';
import { JOINT_NAMES, placeJoints, mapDefWeights, smoothWeights, limitLidFolds, packWeights } from './rig.js';
import { CANVASES } from './setup.js';
import { vertexNormals } from './geometry.js';
import { fitSphere, makeEyeball } from './eyes.js';
import { writeGlb } from './glb.js';
import { catmullClark, applyStencil } from './subdivide.js';

// Faces of the body kept for the head: all their vertices on or above the slanted plane
// y + 0.4·z = 5.97 dm of the base mesh, which is where one of hm08's neck edge loops runs
// (4 cm under the chin in front, higher at the nape). The loop's remaining zig-zag is then
// flattened onto the plane, so the cut is clean.
export const NECK_CUT = { slope: 0.4, height: 5.97 };
const DM_TO_M = 0.1;
// A 10 mm move of one joint must flip no triangle: weight gradients stay below 1/0.01 m,
// with margin.
export const WEIGHT_GRADIENT_LIMIT = 95;
// Weight smoothing (rig.js smoothWeights): geodesic Gaussian blur, Lipschitz envelope per joint
// (per metre along edges), local relaxation of what is still too steep, then 4 influences.
// The lightest smoothing that meets the limit keeps the most of each joint's own weight under
// it: with (3 mm, 80 /m) a blink's lid margin follows its joints by 71–111 % (was 21–94 % with
// (5 mm, 50 /m)), so the eye closes.
export const WEIGHT_SMOOTHING = { sigma: 0.003, envelope: 80, limit: WEIGHT_GRADIENT_LIMIT };
// A closing lid may squash a corner triangle to 1 − LID_FOLD_MARGIN of its height, never turn it
// over (rig.js limitLidFolds).
export const LID_FOLD_MARGIN = 0.9;

const toLinear = (c) => c.map((v) => Math.pow(v, 2.2));

export function loadSources(wheelPath) {
  const zip = openZip(readFileSync(wheelPath));
  const obj = parseObj(zip.readText(`${MPFB}/3dobjs/base.obj`));
  const groups = JSON.parse(zip.readText(`${MPFB}/mesh_metadata/basemesh_vertex_groups.json`));
  const bones = JSON.parse(zip.readText(`${MPFB}/rigs/rigify/rig.human.json`)).bones;
  const defWeights = JSON.parse(zip.readText(`${MPFB}/rigs/rigify/weights.human_toes.json`)).weights;
  const faceUnitNames = zip.names
    .filter((n) => n.startsWith(`${DATA}/faceunits01/targets/faceunits/`) && n.endsWith('.target'))
    .sort();
  const faceUnits = faceUnitNames.map((n) => ({ name: n.split('/').pop().replace('.target', ''), target: parseTarget(zip.readText(n)) }));
  const targetCache = new Map();
  const target = (rel) => {
    if (!targetCache.has(rel)) targetCache.set(rel, parseTarget(zip.readText(`${MPFB}/targets/${rel}`)));
    return targetCache.get(rel);
  };
  const masks = {};
  for (const m of ['lips', 'inside-mouth', 'eyelids']) masks[m] = zip.read(`${MPFB}/textures/mpfb_${m}.jpg`);
  return { zip, obj, groups, bones, defWeights, faceUnits, target, masks };
}

async function decodeMask(jpg) {
  const { data, info } = await sharp(jpg).greyscale().raw().toBuffer({ resolveWithObject: true });
  return (u, v) => {
    const x = Math.min(info.width - 1, Math.max(0, Math.round(u * (info.width - 1))));
    const y = Math.min(info.height - 1, Math.max(0, Math.round((1 - v) * (info.height - 1))));
    return data[y * info.width + x] / 255;
  };
}

/** Triangulated faces of the given obj groups, as full-mesh vertex indices + one uv per vertex. */
function groupTriangles(obj, accept) {
  const tris = [];
  const uvOf = new Map();
  for (const f of obj.faces) {
    if (!accept(f)) continue;
    f.v.forEach((v, k) => { if (!uvOf.has(v)) uvOf.set(v, f.vt[k]); });
    if (f.v.length === 4) {
      // split quads along the shorter diagonal (of the base mesh): fewer slivers, whose
      // tiny altitudes would turn small weight differences into flips
      const P = (i) => [obj.positions[3 * i], obj.positions[3 * i + 1], obj.positions[3 * i + 2]];
      const d = (a, b) => Math.hypot(P(a)[0] - P(b)[0], P(a)[1] - P(b)[1], P(a)[2] - P(b)[2]);
      const [a, b, c, e] = f.v;
      if (d(a, c) <= d(b, e)) tris.push(a, b, c, a, c, e);
      else tris.push(a, b, e, b, c, e);
    } else for (let k = 1; k + 1 < f.v.length; k++) tris.push(f.v[0], f.v[k], f.v[k + 1]);
  }
  return { tris, uvOf };
}

// Edge flips on the shaped mesh: a triangle with an angle over 140° (a sliver, left by hm08's
// triangles and poles) has its long edge flipped when that makes both new triangles fatter and
// the pair is nearly flat. Slivers turn small weight differences into steep gradients, i.e.
// flips under skinning.
function flipSlivers(tris, P) {
  const pt = (i) => [P[3 * i], P[3 * i + 1], P[3 * i + 2]];
  const angleAt = (a, b, c) => { // angle at a
    const u = pt(b).map((v, k) => v - P[3 * a + k]), w = pt(c).map((v, k) => v - P[3 * a + k]);
    return Math.acos(Math.max(-1, Math.min(1, (u[0] * w[0] + u[1] * w[1] + u[2] * w[2]) / (Math.hypot(...u) * Math.hypot(...w)))));
  };
  const normal = (a, b, c) => {
    const u = pt(b).map((v, k) => v - P[3 * a + k]), w = pt(c).map((v, k) => v - P[3 * a + k]);
    const n = [u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]];
    const l = Math.hypot(...n) || 1;
    return n.map((v) => v / l);
  };
  const minAngle = (a, b, c) => Math.min(angleAt(a, b, c), angleAt(b, c, a), angleAt(c, a, b));
  for (let round = 0; round < 4; round++) {
    const edgeTris = new Map();
    const key = (a, b) => (a < b ? `${a},${b}` : `${b},${a}`);
    for (let t = 0; t < tris.length; t += 3) for (let k = 0; k < 3; k++) {
      const kk = key(tris[t + k], tris[t + (k + 1) % 3]);
      if (!edgeTris.has(kk)) edgeTris.set(kk, []);
      edgeTris.get(kk).push(t);
    }
    let flips = 0;
    const done = new Set();
    for (let t = 0; t < tris.length; t += 3) {
      if (done.has(t)) continue;
      const v = [tris[t], tris[t + 1], tris[t + 2]];
      for (let k = 0; k < 3; k++) {
        const a = v[k], b = v[(k + 1) % 3], c = v[(k + 2) % 3]; // edge a-b, opposite c
        if (angleAt(c, a, b) < (140 * Math.PI) / 180) continue;
        const other = (edgeTris.get(key(a, b)) ?? []).filter((x) => x !== t);
        if (other.length !== 1 || done.has(other[0])) continue;
        const o = other[0];
        const d = [tris[o], tris[o + 1], tris[o + 2]].find((x) => x !== a && x !== b);
        // new triangles (c, a, d) and (c, d, b) keep the winding of (a, b, c)
        const n0 = normal(a, b, c), n1 = normal(c, a, d), n2 = normal(c, d, b);
        const flat = (x, y) => x[0] * y[0] + x[1] * y[1] + x[2] * y[2];
        if (flat(n0, n1) < 0.9 || flat(n0, n2) < 0.9) continue;
        if (Math.min(minAngle(c, a, d), minAngle(c, d, b)) <= Math.min(minAngle(a, b, c), minAngle(...[tris[o], tris[o + 1], tris[o + 2]]))) continue;
        tris.splice(t, 3, c, a, d);
        tris.splice(o, 3, c, d, b);
        done.add(t); done.add(o); flips++;
        break;
      }
    }
    if (!flips) break;
  }
  return tris;
}

/** Compact full-mesh triangles into a standalone mesh; positions mapped by `xf`. */
function compact(tris, full, xf) {
  const toLocal = new Map();
  const order = [];
  const indices = new Uint32Array(tris.length);
  tris.forEach((v, i) => {
    if (!toLocal.has(v)) { toLocal.set(v, order.length); order.push(v); }
    indices[i] = toLocal.get(v);
  });
  const positions = new Float64Array(order.length * 3);
  order.forEach((v, i) => positions.set(xf([full[3 * v], full[3 * v + 1], full[3 * v + 2]]), 3 * i));
  return { positions, indices, toFull: order, toLocal };
}

function boundaryVertices(indices) {
  const count = new Map();
  for (let t = 0; t < indices.length; t += 3) {
    for (let k = 0; k < 3; k++) {
      const a = indices[t + k], b = indices[t + (k + 1) % 3];
      const key = a < b ? `${a},${b}` : `${b},${a}`;
      count.set(key, (count.get(key) ?? 0) + 1);
    }
  }
  const out = new Set();
  for (const [key, c] of count) if (c === 1) for (const v of key.split(',')) out.add(+v);
  return out;
}

function flattenNeckCut(mesh) {
  const P = mesh.positions;
  const minY = Math.min(...Array.from({ length: P.length / 3 }, (_, v) => P[3 * v + 1]));
  const h = (v) => P[3 * v + 1] + NECK_CUT.slope * P[3 * v + 2];
  // the neck loop is the open boundary near the bottom (eye and mouth openings are higher up)
  const loop = [...boundaryVertices(mesh.indices)].filter((v) => P[3 * v + 1] < minY + 0.05);
  const mean = loop.reduce((s, v) => s + h(v), 0) / loop.length;
  for (const v of loop) P[3 * v + 1] += mean - h(v);
}

function distToPolyline(p, pts) {
  let best = Infinity;
  for (let i = 0; i + 1 < pts.length; i++) {
    const a = pts[i], b = pts[i + 1];
    const ab = b.map((v, k) => v - a[k]);
    const t = Math.max(0, Math.min(1, ab.reduce((s, v, k) => s + v * (p[k] - a[k]), 0) / ab.reduce((s, v) => s + v * v, 0)));
    const d = Math.hypot(...p.map((v, k) => v - (a[k] + t * ab[k])));
    if (d < best) best = d;
  }
  return best;
}

function faceUnitDeltas(faceUnits, toLocal, nv, k) {
  return faceUnits.map(({ name, target }) => {
    const delta = new Float32Array(nv * 3);
    for (let i = 0; i < target.index.length; i++) {
      const v = toLocal.get(target.index[i]);
      if (v === undefined) continue;
      for (let c = 0; c < 3; c++) delta[3 * v + c] = target.delta[3 * i + c] * k;
    }
    return { name, delta };
  });
}

function uniform(nv, jointIndex) {
  const joints = new Uint8Array(nv * 4), weights = new Float32Array(nv * 4);
  for (let v = 0; v < nv; v++) { joints[4 * v] = jointIndex; weights[4 * v] = 1; }
  return { joints, weights };
}

// zero-weight slots must name joint 0 (validator: ACCESSOR_JOINTS_USED_ZERO_WEIGHT)
function fixUnusedSlots(joints, weights) {
  for (let i = 0; i < joints.length; i++) if (!(weights[i] > 0)) { joints[i] = 0; weights[i] = 0; }
}

// Cartoon eyes beyond what MakeHuman's eye-scale targets reach: scale everything around an
// eyeball's centre by `factor`, fading out smoothly between 1.1 and 3 eyeball radii, so the
// lids, socket and eyeball grow together and the rest of the face is untouched.
function exaggerateEye(P, groups, group, factor) {
  const { center: c, radius: r } = fitSphere(P, groupIndices(groups, group));
  const r0 = 1.1 * r, r1 = 3 * r;
  for (let v = 0; v < P.length / 3; v++) {
    const d = Math.hypot(P[3 * v] - c[0], P[3 * v + 1] - c[1], P[3 * v + 2] - c[2]);
    if (d >= r1) continue;
    const t = d <= r0 ? 1 : 1 - (d - r0) / (r1 - r0);
    const k = 1 + (factor - 1) * t * t * (3 - 2 * t);
    for (let a = 0; a < 3; a++) P[3 * v + a] = c[a] + (P[3 * v + a] - c[a]) * k;
  }
}

// The Face Units turn hm08's eye helpers (eyeLook*); the same turn, measured as the rotation
// of the helper's front cap direction about the eyeball centre, becomes a morph target of the
// rebuilt eyeball.
function eyeRotationTargets(faceUnits, full, helper, xf, center, eyePositions) {
  const rest = helper.map((v) => xf([full[3 * v], full[3 * v + 1], full[3 * v + 2]]));
  const zMax = Math.max(...rest.map((p) => p[2]));
  const zMin = Math.min(...rest.map((p) => p[2]));
  const cap = helper.map((v, i) => i).filter((i) => rest[i][2] > zMax - 0.15 * (zMax - zMin));
  const dirOf = (pts) => {
    const m = [0, 0, 0];
    for (const i of cap) for (let k = 0; k < 3; k++) m[k] += (pts[i][k] - center[k]) / cap.length;
    const l = Math.hypot(...m);
    return m.map((x) => x / l);
  };
  const d0 = dirOf(rest);
  const out = [];
  for (const { name, target } of faceUnits) {
    const moved = rest.map((p) => p.slice());
    const local = new Map(helper.map((v, i) => [v, i]));
    let touched = false;
    for (let k = 0; k < target.index.length; k++) {
      const i = local.get(target.index[k]);
      if (i === undefined) continue;
      touched = true;
      const q = xf([full[3 * target.index[k]] + target.delta[3 * k], full[3 * target.index[k] + 1] + target.delta[3 * k + 1], full[3 * target.index[k] + 2] + target.delta[3 * k + 2]]);
      moved[i] = q;
    }
    if (!touched) continue;
    const d1 = dirOf(moved);
    // rotation taking d0 to d1 (Rodrigues)
    const axis = [d0[1] * d1[2] - d0[2] * d1[1], d0[2] * d1[0] - d0[0] * d1[2], d0[0] * d1[1] - d0[1] * d1[0]];
    const sin = Math.hypot(...axis), cos = d0[0] * d1[0] + d0[1] * d1[1] + d0[2] * d1[2];
    if (sin < 1e-6) continue;
    const u = axis.map((x) => x / sin);
    const delta = new Float32Array(eyePositions.length);
    for (let v = 0; v < eyePositions.length / 3; v++) {
      const p = [eyePositions[3 * v] - center[0], eyePositions[3 * v + 1] - center[1], eyePositions[3 * v + 2] - center[2]];
      const ux = u[1] * p[2] - u[2] * p[1], uy = u[2] * p[0] - u[0] * p[2], uz = u[0] * p[1] - u[1] * p[0];
      const ud = u[0] * p[0] + u[1] * p[1] + u[2] * p[2];
      const r = [p[0] * cos + ux * sin + u[0] * ud * (1 - cos), p[1] * cos + uy * sin + u[1] * ud * (1 - cos), p[2] * cos + uz * sin + u[2] * ud * (1 - cos)];
      for (let k = 0; k < 3; k++) delta[3 * v + k] = r[k] - p[k];
    }
    out.push({ name, delta });
  }
  return out;
}

/** Builds one character → { glb: Uint8Array, info } */
export async function buildCharacter(src, ch, masks) {
  const { obj, groups, bones, defWeights, faceUnits, target } = src;
  const full = Float64Array.from(obj.positions);
  for (const [rel, w] of macroTargets(ch.phenotype)) addTarget(full, target(rel), w);
  for (const [rel, w] of Object.entries(ch.targets)) addTarget(full, target(`${rel}.target.gz`), w);

  if (ch.eyeScale) for (const g of ['helper-l-eye', 'helper-r-eye']) exaggerateEye(full, groups, g, ch.eyeScale);
  const scale = (ch.scale ?? 1) * DM_TO_M;
  const headDm = rigPoint({ strategy: 'CUBE', cube_name: 'joint-head' }, full, groups);
  const xf = (p) => [(p[0] - headDm[0]) * scale, (p[1] - headDm[1]) * scale, (p[2] - headDm[2]) * scale];
  const base = obj.positions;

  // skin: body faces above the neck cut (decided on the base mesh, so every character shares one topology)
  const bodyRange = groups.body[0];
  const above = (v) => base[3 * v + 1] + NECK_CUT.slope * base[3 * v + 2] >= NECK_CUT.height;
  const skinSel = groupTriangles(obj, (f) => f.group === 'body' && f.v.every((v) => v >= bodyRange[0] && v <= bodyRange[1] && above(v)));
  const skin = compact(flipSlivers(skinSel.tris, full), full, xf);
  const nv = skin.positions.length / 3;
  flattenNeckCut(skin);
  skin.normals = vertexNormals(skin.positions, skin.indices);

  // joints
  const eyeL = fitSphere(full, groupIndices(groups, 'helper-l-eye'));
  const eyeR = fitSphere(full, groupIndices(groups, 'helper-r-eye'));
  const ipdDm = Math.hypot(eyeL.center[0] - eyeR.center[0], eyeL.center[1] - eyeR.center[1], eyeL.center[2] - eyeR.center[2]);
  const sizeFactor = (ipdDm * scale) / 0.062; // offsets and weight-falloff radii scale with the face
  const joints = placeJoints(bones, full, groups, xf, skin.positions, skin.indices, sizeFactor);
  joints.set('head', [0, 0, 0]);

  // weights
  const W = mapDefWeights(defWeights, skin.toFull, skin.positions, joints, sizeFactor);
  // eyeballs: spheres fitted to hm08's eye helpers (the lid margins rest just outside them)
  const eyeballs = [eyeL, eyeR].map((e) => ({ center: xf(e.center), radius: e.radius * scale }));
  const smooth = process.env.SKETCH_RAW_WEIGHTS // debugging aid: the unsmoothed DEF-derived weights
    ? { passes: 0, worst: NaN, bad: new Set() }
    : smoothWeights(W, skin.positions, skin.indices, { ...WEIGHT_SMOOTHING });
  // A blink takes each upper lid joint down to the lower lid under it (its rest gap: 17–26 mm on
  // Pip, 10–14 mm on Ava) while the lower lid rises up to its canvas's limit; at the eye corners the
  // weights must let both close without folding the skin (rig.js limitLidFolds).
  const lowerReach = CANVASES.find((c) => c.id === 'lowerLidL').limit.y[1];
  const lids = ['L', 'R'].map((s) => {
    const upper = [1, 2, 3].map((k) => `lid.T.${s}.00${k}`), lower = [1, 2, 3].map((k) => `lid.B.${s}.00${k}`);
    const gap = (n) => {
      const p = joints.get(n);
      const under = lower.map((m) => joints.get(m)).reduce((a, b) => (Math.abs(b[0] - p[0]) < Math.abs(a[0] - p[0]) ? b : a));
      return p[1] - under[1];
    };
    return { upper: upper.map((n) => JOINT_NAMES.indexOf(n)), lower: lower.map((n) => JOINT_NAMES.indexOf(n)), up: upper.map(gap), low: lowerReach };
  });
  const lidFolds = process.env.SKETCH_RAW_WEIGHTS ? { passes: 0, folding: 0, steep: 0, worst: NaN, gradient: smooth.worst }
    : limitLidFolds(W, skin.positions, skin.indices, lids, { margin: LID_FOLD_MARGIN, limit: WEIGHT_GRADIENT_LIMIT });
  const packed = packWeights(W, nv);
  fixUnusedSlots(packed.joints, packed.weights);

  // skin colours
  const skinLin = toLinear(ch.skin), lipsLin = toLinear(ch.lips), browLin = toLinear(ch.brows);
  const mouthLin = toLinear([0.45, 0.16, 0.16]);
  // eyebrows: a band along the Rigify brow.T chain, drawn a little towards brow.B
  const browCurve = (s) => {
    const pt = (end, bone) => xf(rigPoint(bones[bone][end], full, groups));
    const mix = (a, b, t) => a.map((v, k) => v + t * (b[k] - v));
    return [
      mix(pt('head', `brow.T.${s}.001`), pt('head', `brow.B.${s}.001`), 0.25),
      mix(pt('head', `brow.T.${s}.002`), pt('head', `brow.B.${s}.002`), 0.2),
      mix(pt('head', `brow.T.${s}.003`), pt('head', `brow.B.${s}.003`), 0.2),
      mix(pt('head', `brow.T.${s}.003`), pt('head', `brow.B.${s}.004`), 0.5),
    ];
  };
  const brows = [browCurve('L'), browCurve('R')];
  const colors = new Float64Array(nv * 3);
  for (let v = 0; v < nv; v++) {
    const fv = skin.toFull[v];
    const t = skinSel.uvOf.get(fv);
    const u = obj.uvs[2 * t], w = obj.uvs[2 * t + 1];
    let c = skinLin.slice();
    const lip = masks.lips(u, w);
    c = c.map((x, k) => x + lip * (lipsLin[k] - x));
    const mouth = masks['inside-mouth'](u, w);
    c = c.map((x, k) => x + mouth * (mouthLin[k] - x));
    const p = [skin.positions[3 * v], skin.positions[3 * v + 1], skin.positions[3 * v + 2]];
    for (const curve of brows) {
      const d = distToPolyline(p, curve);
      const along = Math.min(1, Math.abs(p[0] - curve[0][0]) / Math.abs(curve[3][0] - curve[0][0]));
      const half = (0.0045 - 0.0025 * along) * sizeFactor;
      const k = Math.max(0, Math.min(1, (half - d) / (0.0012 * sizeFactor) + 0.5));
      if (k > 0 && skin.normals[3 * v + 2] > 0.2) c = c.map((x, i) => x + 0.85 * k * (browLin[i] - x));
    }
    colors.set(c, 3 * v);
  }

  const meshes = [];
  const fuScale = scale;
  meshes.push({
    name: 'skin', ...skin, colors, joints: packed.joints, weights: packed.weights,
    material: { color: [1, 1, 1], roughness: 0.6 },
    targets: faceUnitDeltas(faceUnits, skin.toLocal, nv, fuScale),
  });
  for (const [name, s, group] of [['eye.L', eyeballs[0], 'helper-l-eye'], ['eye.R', eyeballs[1], 'helper-r-eye']]) {
    const e = makeEyeball(s, ch.iris);
    const targets = eyeRotationTargets(faceUnits, full, groupIndices(groups, group), xf, s.center, e.positions);
    meshes.push({ name, ...e, ...uniform(e.positions.length / 3, 0), material: { color: [1, 1, 1], roughness: 0.15 }, targets });
  }
  const jawIndex = JOINT_NAMES.indexOf('jaw');
  for (const [name, group, color, jointIndex] of [
    ['teeth.upper', 'helper-upper-teeth', [0.93, 0.9, 0.82], 0],
    ['teeth.lower', 'helper-lower-teeth', [0.93, 0.9, 0.82], jawIndex],
    ['tongue', 'helper-tongue', [0.78, 0.4, 0.42], jawIndex],
  ]) {
    // hm08's proxies are a few dozen quads: two Catmull-Clark levels make them read as teeth
    // and a tongue (the stencil also carries the Face Unit deltas)
    const srcFaces = obj.faces.filter((f) => f.group === group).map((f) => f.v);
    const toLocal = new Map();
    const order = [];
    let faces = srcFaces.map((f) => f.map((v) => { if (!toLocal.has(v)) { toLocal.set(v, order.length); order.push(v); } return toLocal.get(v); }));
    let positions = new Float64Array(order.length * 3);
    order.forEach((v, i) => positions.set(xf([full[3 * v], full[3 * v + 1], full[3 * v + 2]]), 3 * i));
    let targets = faceUnitDeltas(faceUnits, toLocal, order.length, fuScale).filter((t) => t.delta.some((x) => x !== 0));
    for (let level = 0; level < 2; level++) {
      const cc = catmullClark(positions.length / 3, faces);
      positions = applyStencil(cc.stencil, positions, 3);
      targets = targets.map((t) => ({ name: t.name, delta: Float32Array.from(applyStencil(cc.stencil, t.delta, 3)) }));
      faces = cc.faces;
    }
    const indices = Uint32Array.from(faces.flatMap(([a, b, c, d]) => [a, b, c, a, c, d]));
    const n = positions.length / 3;
    const lin = toLinear(color);
    meshes.push({
      name, positions, indices, normals: vertexNormals(positions, indices),
      colors: Float64Array.from({ length: n * 3 }, (_, i) => lin[i % 3]),
      ...uniform(n, jointIndex), material: { color: [1, 1, 1], roughness: name === 'tongue' ? 0.5 : 0.3 },
      targets,
    });
  }

  const mouthWidth = Math.hypot(...joints.get('lips.L').map((v, k) => v - joints.get('lips.R')[k]));
  const ipd = ipdDm * scale;
  const info = {
    id: ch.id, name: ch.name, vertices: nv, triangles: skin.indices.length / 3, joints: JOINT_NAMES.length,
    mouthWidth, interpupillary: ipd, relativeMouthWidth: mouthWidth / ipd,
    weightSmoothing: {
      passes: smooth.passes, maxGradientPerM: Math.max(smooth.worst, lidFolds.gradient), unresolvedVertices: smooth.bad.size + lidFolds.steep + lidFolds.folding,
      lidFoldPasses: lidFolds.passes, lidFoldWorst: lidFolds.worst,
    },
  };
  const glb = await writeGlb({
    name: ch.name, jointNames: JOINT_NAMES, joints, meshes,
    extras: { character: ch.id, description: ch.description, source: 'anny 0.6.2 (MakeHuman hm08, CC0)' },
  });
  return { glb, info, joints, skin, meshes };
}

export async function loadMasks(src) {
  const out = {};
  for (const [k, jpg] of Object.entries(src.masks)) out[k] = await decodeMask(jpg);
  return out;
}
void gunzipSync;
