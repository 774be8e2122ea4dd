import { SketchExpressError } from '../errors.ts';
import { checkFaceOrientation } from './face-orientation.ts';
import type { Vec3 } from '../math.ts';
import type { Canvas, JointLimit, Setup, ZMode } from './setup.ts';

/** One joint of a rig as the auto-setup sees it: name, rest world position, parent name. */
export interface RigJoint {
  name: string;
  position: Vec3;
  parent: string | null;
}

export interface SuggestSetupInput {
  joints: RigJoint[];
  /**
   * Mesh names in the model, to pick colliders (eyes for lids, teeth for lips); parts of a mesh
   * by material as `"mesh/material"` (a one-object head's eye and teeth materials).
   */
  meshes?: string[];
  /**
   * World bounds at rest of meshes (by the names in `meshes`), model units. The eye meshes' bounds
   * place the eyes, so joints with names that say nothing are told lid from brow by how far they
   * sit from an eyeball's centre, and upper from lower lid by their height against it.
   */
  meshBounds?: Record<string, { min: Vec3; max: Vec3 }>;
  /**
   * The skinned meshes (by the names in `meshes`), their triangles and, per joint name, the sum
   * of the skin weights their vertices give it: the mesh most of the proposal's joints move is the
   * skin, named in the setup when it is not the one of most triangles (a head as its own mesh
   * beside the body, which app and CLI would otherwise take for the skin).
   */
  skins?: { name: string; triangles: number; weights: Record<string, number> }[];
  name?: string;
}

export type FaceRegion =
  | 'brows' | 'browR' | 'browL' | 'upperLidR' | 'upperLidL' | 'lowerLidR' | 'lowerLidL'
  | 'nose' | 'cheekR' | 'cheekL' | 'upperLip' | 'lowerLip' | 'jaw';

export interface SetupSuggestion {
  setup: Setup;
  /** Region each assigned joint went to, and why (a name rule or its position). */
  assigned: { joint: string; region: FaceRegion; by: 'name' | 'position' }[];
  /** Facial joints left out, with the reason (coincident with another, an eyeball, …). */
  skipped: { joint: string; reason: string }[];
  /**
   * The face's size the proposal is scaled by, model units: the larger of the facial joints'
   * height (chin to brow) and width.
   */
  faceSize: number;
  /**
   * Names that several joints of the rig share, with how many: a setup names joints, so only the
   * first of `joints` with that name is used (the others are left out and stay at rest).
   */
  duplicates: { joint: string; count: number }[];
  /** What a user should know about the proposal, as sentences (duplicate names, joints placed by position). */
  notes: string[];
}

interface Slot {
  label: string;
  x: number;
  y: number;
  width: number;
  height: number;
  z: ZMode;
}

/** Where each region's canvas sits on a 600 × 760 drawing window over a front view of the face; no two overlap. */
const SLOTS: Record<FaceRegion, Slot> = {
  brows: { label: 'Brows', x: 40, y: 60, width: 520, height: 100, z: 'tangent' },
  browR: { label: 'Right brow', x: 40, y: 60, width: 230, height: 100, z: 'tangent' },
  browL: { label: 'Left brow', x: 330, y: 60, width: 230, height: 100, z: 'tangent' },
  upperLidR: { label: 'Right upper lid', x: 80, y: 175, width: 180, height: 70, z: 'tangent' },
  upperLidL: { label: 'Left upper lid', x: 340, y: 175, width: 180, height: 70, z: 'tangent' },
  lowerLidR: { label: 'Right lower lid', x: 80, y: 255, width: 180, height: 60, z: 'tangent' },
  lowerLidL: { label: 'Left lower lid', x: 340, y: 255, width: 180, height: 60, z: 'tangent' },
  nose: { label: 'Nose', x: 230, y: 325, width: 140, height: 120, z: 'tangent' },
  cheekR: { label: 'Right cheek', x: 40, y: 330, width: 170, height: 140, z: 'tangent' },
  cheekL: { label: 'Left cheek', x: 390, y: 330, width: 170, height: 140, z: 'tangent' },
  upperLip: { label: 'Upper lip', x: 170, y: 480, width: 260, height: 90, z: 'tangent' },
  lowerLip: { label: 'Lower lip', x: 190, y: 580, width: 220, height: 80, z: 'tangent' },
  jaw: { label: 'Jaw', x: 230, y: 670, width: 140, height: 75, z: 'none' },
};
const ORDER = Object.keys(SLOTS) as FaceRegion[];

/**
 * Each region's proposed limit (how far a joint may move from rest), as the bundled MakeHuman
 * setup's (assets/setups/makehuman-face.xml, tuned on the cast's starter poses and extreme
 * strokes) in metres over the face size this auto-setup measures on its default character Ava
 * (0.1159 m): scaled by the rig's own face size, so a proposal limits an imported face as the
 * bundled setup limits the cast. [x min, x max], [y min, y max], soft, spacing.
 */
const LIMIT_FACE = 0.1159;
const LIMITS_M: Record<'brow' | 'upperLid' | 'lowerLid' | 'nose' | 'cheek' | 'upperLip' | 'lowerLip' | 'jaw', [[number, number], [number, number], number, number]> = {
  brow: [[-0.006, 0.006], [-0.013, 0.016], 0.25, 0.35],
  upperLid: [[-0.004, 0.004], [-0.045, 0.007], 0.25, 0],
  lowerLid: [[-0.004, 0.004], [-0.004, 0.005], 0.25, 0],
  nose: [[-0.005, 0.005], [-0.008, 0.016], 0.25, 0.35],
  cheek: [[-0.005, 0.005], [-0.006, 0.01], 0.25, 0.35],
  upperLip: [[-0.017, 0.017], [-0.008, 0.02], 0.25, 0.12],
  lowerLip: [[-0.014, 0.014], [-0.017, 0.011], 0.25, 0.12],
  jaw: [[-0.005, 0.005], [-0.026, 0.004], 0.25, 0.35],
};

/**
 * The bundled setup's d of each region, metres on the same face (LIMIT_FACE): the least d an
 * auto-setup gives that region's canvas, scaled by the rig's face size. A window sized from its
 * joints' spread alone is a few mm for a jaw or a lid of one joint, which cannot open the mouth or
 * close the eye — nor reach what a pose sketched on the cast asks (its d are carried in proportion).
 */
const D_M: Record<RegionKey, [number, number]> = {
  brow: [0.008, 0.012], upperLid: [0.004, 0.03], lowerLid: [0.004, 0.005], nose: [0.006, 0.006],
  cheek: [0.008, 0.008], upperLip: [0.01, 0.008], lowerLip: [0.01, 0.01], jaw: [0.008, 0.02],
};
type RegionKey = keyof typeof LIMITS_M;

function regionKey(r: FaceRegion): RegionKey {
  return r.startsWith('brow') ? 'brow' : r.startsWith('cheek') ? 'cheek' : (r.replace(/[LR]$/, '') as RegionKey);
}

/** The proposed limit of a region's canvas on a face of this size (see LIMITS_M). */
function regionLimit(r: FaceRegion, size: number): JointLimit {
  const [x, y, soft, spacing] = LIMITS_M[regionKey(r)];
  const k = size / LIMIT_FACE;
  return { x: [round(x[0] * k), round(x[1] * k)], y: [round(y[0] * k), round(y[1] * k)], soft, spacing };
}

/**
 * A head found by the rig's shape when no joint is named so (Blender's "Bone.034"): the joint
 * with the most joints hanging from it directly, at least HUB_CHILDREN — a facial rig hangs its
 * face from the head, where hands and feet hold five fingers or toes —, the higher of two.
 */
function hubJoint(joints: RigJoint[]): RigJoint | undefined {
  const children = new Map<string, number>();
  for (const j of joints) if (j.parent !== null) children.set(j.parent, (children.get(j.parent) ?? 0) + 1);
  let best: RigJoint | undefined;
  for (const j of joints) {
    const n = children.get(j.name) ?? 0;
    if (n < HUB_CHILDREN) continue;
    const m = best ? children.get(best.name)! : 0;
    if (!best || n > m || (n === m && j.position[1] > best.position[1])) best = j;
  }
  return best;
}

const HUB_CHILDREN = 6;

/**
 * The face frame of some joints: the centre line at their median x, their vertical extent (chin →
 * brow), and the face's size (that extent or their width, whichever is larger).
 */
function faceFrame(ps: readonly Vec3[]): { cx: number; y0: number; y1: number; size: number } {
  const xs = ps.map((p) => p[0]).sort((a, b) => a - b);
  const ys = ps.map((p) => p[1]);
  const y0 = Math.min(...ys);
  const y1 = Math.max(...ys);
  return { cx: xs[xs.length >> 1], y0, y1, size: Math.max(y1 - y0, xs[xs.length - 1] - xs[0], 1e-6) };
}

/**
 * Unnamed joints under the head that strokes should not pose, taken out of `candidates` (into
 * `skipped`, saying why): those that move no vertex of any skin (helpers, the roots of chains),
 * when the skins' weights are known, and those deep in the head — more than DEEP of the face's
 * size behind the joints in front of them (within a sixth of its size across: the face curves) —: an eye, the
 * tongue, a muscle's pivot. Of the deep ones, a pair either side of the face, level, in its upper
 * half, is taken for the eyes (turned by the gaze), and the one on the centre line in its lower
 * half that moves the most skin for the jaw, which a stroke opens (kept, for the jaw canvas).
 */
function sortUnnamed(
  candidates: { joint: RigJoint; rule: (typeof RULES)[number] | null }[],
  skins: SuggestSetupInput['skins'],
  skipped: SetupSuggestion['skipped'],
): { eyes?: [RigJoint, RigJoint]; jaw?: RigJoint } {
  const weight = (n: string): number | null => (skins?.length ? skins.reduce((sum, s) => sum + (s.weights[n] ?? 0), 0) : null);
  const drop = (c: (typeof candidates)[number], reason: string) => {
    candidates.splice(candidates.indexOf(c), 1);
    skipped.push({ joint: c.joint.name, reason });
  };
  for (const c of candidates.filter((k) => !k.rule && weight(k.joint.name) === 0)) drop(c, 'moves no vertex of the skin (a helper, or the root of a chain)');
  if (candidates.length < 3) return {};
  const ps = candidates.map((c) => c.joint.position);
  const { cx, y0, y1, size } = faceFrame(ps);
  const midY = (y0 + y1) / 2;
  const depth = (p: Vec3) => Math.max(...ps.filter((q) => Math.hypot(q[0] - p[0], q[1] - p[1]) < size / 6).map((q) => q[2])) - p[2];
  const deep = candidates.filter((c) => !c.rule && depth(c.joint.position) > DEEP * size);
  if (!deep.length) return {};
  const out: { eyes?: [RigJoint, RigJoint]; jaw?: RigJoint } = {};
  // the eyes: the widest level pair in the upper half
  let pair: [RigJoint, RigJoint] | null = null;
  for (const a of deep) for (const b of deep) {
    const [l, r] = [a.joint, b.joint];
    if (!(l.position[0] - cx > 0.1 * size && cx - r.position[0] > 0.1 * size && l.position[1] > midY)) continue;
    if (Math.abs(l.position[1] - r.position[1]) > 0.03 * size || Math.abs(l.position[0] + r.position[0] - 2 * cx) > 0.05 * size) continue;
    if (!pair || l.position[0] - r.position[0] > pair[0].position[0] - pair[1].position[0]) pair = [l, r];
  }
  const jaw = deep
    .filter((c) => Math.abs(c.joint.position[0] - cx) < 0.05 * size && c.joint.position[1] < midY)
    .sort((a, b) => (weight(b.joint.name) ?? 0) - (weight(a.joint.name) ?? 0))[0];
  for (const c of deep) {
    if (pair && (c.joint === pair[0] || c.joint === pair[1])) drop(c, 'an eye (deep in the head, a level pair at the lids\' height): turned by the gaze, not posed by strokes');
    else if (c === jaw) out.jaw = c.joint;
    else drop(c, `deep in the head (${Math.round((depth(c.joint.position) / size) * 100)}% of the face's size behind the joints in front of it): the tongue or a pivot, not posed by strokes (give it a canvas in the wizard if it moves the face)`);
  }
  if (pair) out.eyes = pair;
  return out;
}

/**
 * The mouth's corners among unnamed joints (see suggestSetup): the level pair (height within 3% of
 * the face's size, mirrored about the centre line within 5%) under `belowY` with the most joints
 * between them within MOUTH_BAND of their height, the wider of two; null without such a pair
 * holding at least one joint between.
 */
function mouthCorners(joints: RigJoint[], cx: number, belowY: number, size: number): { y: number; halfWidth: number } | null {
  let best: { y: number; halfWidth: number; between: number } | null = null;
  for (const l of joints) for (const r of joints) {
    const [a, b] = [l.position, r.position];
    if (!(a[0] - cx > 0.05 * size && cx - b[0] > 0.05 * size && a[1] < belowY)) continue;
    if (Math.abs(a[1] - b[1]) > 0.03 * size || Math.abs(a[0] + b[0] - 2 * cx) > 0.05 * size) continue;
    const y = (a[1] + b[1]) / 2;
    const between = joints.filter((k) => k.position[0] < a[0] && k.position[0] > b[0] && k !== l && k !== r && Math.abs(k.position[1] - y) <= MOUTH_BAND * size).length;
    const halfWidth = (a[0] - b[0]) / 2;
    if (between > 0 && (!best || between > best.between || (between === best.between && halfWidth > best.halfWidth))) best = { y, halfWidth, between };
  }
  return best && { y: best.y, halfWidth: best.halfWidth };
}

/** An eyeball's radius from its nearest lid joint (Ava's lids lie at 1.05–1.17 radii from its centre). */
const LID_FIT = 1.1;

/** How far above and below its corners the mouth's joints may sit (a share of the face's size). */
const MOUTH_BAND = 0.1;

/** How far behind the joints in front of it (a share of the face's size) an unnamed joint is deep in the head. */
const DEEP = 0.12;

/** Names that are never posed by strokes: eyeballs, tongue, teeth, ears, the head itself, end bones. */
const NOT_FACIAL = /(^|[^a-z])(eye|eyeball|eye_?[lr]|[lr]_?eye)$|tongue|teeth|tooth|^(head|neck)|[._ ]end$|_end$|headtop|ear|temporalis|special|masseter/;

/** Name rules, most specific first: [pattern, region without side, upper/lower hint]. */
const RULES: [RegExp, 'brow' | 'lid' | 'nose' | 'cheek' | 'lip' | 'jaw', 'upper' | 'lower' | null][] = [
  [/lid\.?t|lid_?top|upper_?lid|eyeblinktop|blink_?top|orbicularis03/, 'lid', 'upper'],
  [/lid\.?b|lid_?bot|lower_?lid|eyeblinkbottom|blink_?bot|orbicularis04/, 'lid', 'lower'],
  [/lid|blink|orbicularis/, 'lid', null],
  [/brow\.b/, 'lid', 'upper'],
  [/brow|oculi|forehead/, 'brow', null],
  [/nose|nostril|nasal|levator0[26]/, 'nose', null],
  [/lips\.|corner|lip_?corner|mouthcorner|oris03/, 'lip', 'upper'],
  [/lip\.t|upper_?lip|upperlip|lip_?upper|lip_?top|oris0[456]/, 'lip', 'upper'],
  [/lip\.b|lower_?lip|bottomlip|lip_?lower|lip_?bot|mouthbottom|oris0[127]/, 'lip', 'lower'],
  [/lip|oris|mouth/, 'lip', null],
  [/cheek|levator|risorius|zygomatic|caninus|sneer|buccinator/, 'cheek', null],
  [/jaw|chin|mentalis/, 'jaw', null],
];

/**
 * Auto-setup (issue: bring your own rig): proposes a complete setup from joint names and
 * positions. Names are matched first (Rigify face, the MakeHuman default skeleton, 3ds Max
 * Biped-style facial bones such as Rocketbox's, Mixamo/ARKit-style names); facial joints whose
 * names say nothing go by their position on the face (bands from chin to brow, side by X).
 * Joints at the same position as an already assigned joint are skipped (they cannot be told
 * apart on a canvas). Each canvas lists its joints left to right. Throws when the rig has
 * fewer than 2 joints usable on canvases.
 */
export function suggestSetup(input: SuggestSetupInput): SetupSuggestion {
  // Two nodes of one name (a renamed copy): a canvas listing the name twice cannot be read back,
  // and the name can mean only one node, so the first is kept and the others are said.
  const byName = new Map<string, RigJoint>();
  const counts = new Map<string, number>();
  for (const j of input.joints) {
    counts.set(j.name, (counts.get(j.name) ?? 0) + 1);
    if (!byName.has(j.name)) byName.set(j.name, j);
  }
  const joints = [...byName.values()];
  const duplicates = [...counts].filter(([, n]) => n > 1).map(([joint, count]) => ({ joint, count }));
  const named = joints.find((j) => /(^|[^a-z])head$/.test(clean(j.name)));
  const head = named ?? hubJoint(joints);
  const under = (j: RigJoint, root: RigJoint): boolean => {
    for (let p = j.parent; p; p = byName.get(p)?.parent ?? null) if (p === root.name) return true;
    return false;
  };
  const skipped: SetupSuggestion['skipped'] = [];
  const candidates: { joint: RigJoint; rule: (typeof RULES)[number] | null }[] = [];
  for (const j of joints) {
    const n = clean(j.name);
    if (NOT_FACIAL.test(n)) {
      if (head && under(j, head) && !/[._ ]end$|_end$|headtop/.test(n)) skipped.push({ joint: j.name, reason: 'not posed by strokes (eye, tongue, teeth, ear or helper)' });
      continue;
    }
    const rule = RULES.find(([re]) => re.test(n)) ?? null;
    if (rule) candidates.push({ joint: j, rule });
    else if (head && under(j, head)) candidates.push({ joint: j, rule: null });
  }
  if (candidates.length === 0) {
    throw new SketchExpressError('no usable facial joints: no joint is named like a face part (brow, lid, nose, cheek, lip, jaw…) or sits under a head joint');
  }
  const found = sortUnnamed(candidates, input.skins, skipped);

  const { cx, y0, y1, size } = faceFrame(candidates.map((c) => c.joint.position));
  const sideOf = (p: Vec3): 'L' | 'R' | 'C' => (p[0] - cx > 0.02 * size ? 'L' : p[0] - cx < -0.02 * size ? 'R' : 'C');

  const assigned: SetupSuggestion['assigned'] = [];
  const regions = new Map<FaceRegion, RigJoint[]>();
  const place = (j: RigJoint, r: FaceRegion, by: 'name' | 'position') => {
    for (const [other, list] of regions) {
      const twin = list.find((k) => dist(k.position, j.position) < 1e-4 * size + 1e-9);
      if (twin) {
        skipped.push({ joint: j.name, reason: `at the same position as "${twin.name}" (${other})` });
        return;
      }
    }
    if (!regions.has(r)) regions.set(r, []);
    regions.get(r)!.push(j);
    assigned.push({ joint: j.name, region: r, by });
  };

  // Lip joints: split upper/lower by the corners' height when the name does not say.
  const inLipBand = (c: (typeof candidates)[number]) => {
    const v = (c.joint.position[1] - y0) / (y1 - y0 || 1);
    return v > 0.12 && v <= 0.42;
  };
  const namedLips = candidates.filter((c) => c.rule?.[1] === 'lip');
  const lipJoints = namedLips.length ? namedLips : candidates.filter((c) => !c.rule && inLipBand(c));
  // With no lip named, the mouth is where its corners are: of the level pairs either side of the
  // face in its lower half, the one with the most joints between them at about their height
  // (the lips' rows), the wider of two — not the chin's pair, nor a muscle's pair over the lip.
  const mouth = namedLips.length ? null : mouthCorners(candidates.filter((c) => !c.rule).map((c) => c.joint), cx, y0 + 0.5 * (y1 - y0), size);
  const corners = mouth ? [] : lipJoints.length ? [...lipJoints].sort((a, b) => Math.abs(b.joint.position[0] - cx) - Math.abs(a.joint.position[0] - cx)).slice(0, 2) : [];
  const cornerY = mouth ? mouth.y : corners.length ? corners.reduce((s, c) => s + c.joint.position[1], 0) / corners.length : y0 + 0.25 * size;
  /** In the mouth's band: within its corners, from a little under them to a little over. */
  const inMouth = (p: Vec3) => !!mouth && Math.abs(p[0] - cx) <= 1.05 * mouth.halfWidth && p[1] >= mouth.y - MOUTH_BAND * size && p[1] <= mouth.y + MOUTH_BAND * size;
  const eyeY = (side: 'L' | 'R'): number | null => {
    const lids = candidates.filter((c) => c.rule?.[1] === 'lid' && sideOf(c.joint.position) === side).map((c) => c.joint.position[1]);
    return lids.length ? lids.reduce((a, b) => a + b, 0) / lids.length : null;
  };

  // A part of a mesh ("head/eye": the primitives of one material) is left out when the whole mesh is listed too.
  const meshes = (input.meshes ?? []).filter((m, _, all) => !(m.includes('/') && all.includes(m.slice(0, m.lastIndexOf('/')))
    && /eye|teeth|tooth/i.test(m.slice(0, m.lastIndexOf('/')))));
  const meshSide = (side: 'L' | 'R') => new RegExp(`(^|[^a-z])${side}([^a-z]|$)|${side === 'L' ? 'left' : 'right'}`, 'i');
  const eyeMeshes = meshes.filter((m) => /eye/i.test(m) && !/lash|brow|lid/i.test(m));
  // Each lid its own eyeball; one mesh (or material) holding both eyes serves both lids.
  const eyeMesh = (side: 'L' | 'R') => {
    const sided = eyeMeshes.filter((m) => meshSide(side).test(m));
    return sided.length ? sided : eyeMeshes.filter((m) => !meshSide('L').test(m) && !meshSide('R').test(m));
  };
  // The eyeballs, from the eye meshes' bounds: a sphere each, or two in one mesh twice as wide as
  // it is high. Lids lie on the eyeball (Ava's 1.05–1.17 radii from its centre), brows above it
  // further out (1.7 and more), so an unnamed joint near the eye is a lid, never a brow.
  const eyeballs: { centre: Vec3; radius: number }[] = [];
  for (const m of eyeMeshes) {
    const b = input.meshBounds?.[m];
    if (!b) continue;
    const w = b.max[0] - b.min[0];
    const h = b.max[1] - b.min[1];
    const r = h / 2;
    if (!(r > 0) || r > 0.25 * size) continue;
    const c: Vec3 = [(b.min[0] + b.max[0]) / 2, (b.min[1] + b.max[1]) / 2, (b.min[2] + b.max[2]) / 2];
    if (w > 3.2 * r) eyeballs.push({ centre: [b.min[0] + r, c[1], c[2]], radius: r }, { centre: [b.max[0] - r, c[1], c[2]], radius: r });
    else eyeballs.push({ centre: c, radius: r });
  }
  // No eye meshes, but eye joints found deep in the head: each an eyeball as far out as the
  // nearest joint in front of it (a lid) over LID_FIT.
  if (!eyeballs.length && found.eyes) {
    for (const e of found.eyes) {
      const near = Math.min(...candidates.filter((c) => c.joint !== e).map((c) => dist(c.joint.position, e.position)));
      if (Number.isFinite(near) && near > 0) eyeballs.push({ centre: e.position, radius: near / LID_FIT });
    }
  }
  const byEye = (p: Vec3): FaceRegion | null => {
    let eye: (typeof eyeballs)[number] | null = null;
    let best = Infinity;
    for (const e of eyeballs) {
      const k = dist(p, e.centre) / e.radius;
      if (k < best) { best = k; eye = e; }
    }
    if (!eye) return null;
    const dy = (p[1] - eye.centre[1]) / eye.radius;
    const side = sideOf(eye.centre) === 'C' ? (p[0] >= cx ? 'L' : 'R') : sideOf(eye.centre);
    if (best < LID_RADII) return `${dy >= 0 ? 'upper' : 'lower'}Lid${side}` as FaceRegion;
    if (dy > 0.3 && best < 4) {
      const s = sideOf(p);
      return s === 'L' ? 'browL' : s === 'R' ? 'browR' : p[0] >= cx ? 'browL' : 'browR';
    }
    return null;
  };

  const sorted = [...candidates].sort((a, b) => (a.rule ? 0 : 1) - (b.rule ? 0 : 1) || a.joint.name.localeCompare(b.joint.name));
  for (const { joint, rule } of sorted) {
    const p = joint.position;
    const side = sideOf(p);
    const s = side === 'C' ? null : side;
    if (rule) {
      const [, kind, hint] = rule;
      if (kind === 'brow') place(joint, s === 'L' ? 'browL' : s === 'R' ? 'browR' : p[0] >= cx ? 'browL' : 'browR', 'name');
      else if (kind === 'lid') {
        const sd = s ?? (p[0] >= cx ? 'L' : 'R');
        const upper = hint ? hint === 'upper' : p[1] >= (eyeY(sd) ?? p[1]);
        place(joint, `${upper ? 'upper' : 'lower'}Lid${sd}` as FaceRegion, 'name');
      } else if (kind === 'nose') place(joint, 'nose', 'name');
      else if (kind === 'cheek') place(joint, s === 'L' ? 'cheekL' : s === 'R' ? 'cheekR' : 'nose', 'name');
      else if (kind === 'lip') place(joint, (hint ? hint === 'upper' : p[1] >= cornerY - 1e-9) ? 'upperLip' : 'lowerLip', 'name');
      else place(joint, 'jaw', 'name');
      continue;
    }
    if (joint === found.jaw) {
      place(joint, 'jaw', 'position');
      continue;
    }
    // Near an eyeball: its lid, or the brow over it. Else position bands, v = 0 at the chin, 1 at
    // the top of the brows (the lid band only when the eyes are not known).
    const v = (p[1] - y0) / (y1 - y0 || 1);
    let r: FaceRegion;
    const near = byEye(p);
    if (near) r = near;
    else if (v > 0.82) r = side === 'L' ? 'browL' : side === 'R' ? 'browR' : p[0] >= cx ? 'browL' : 'browR';
    else if (v > 0.62 && !eyeballs.length) r = `${v > 0.7 ? 'upper' : 'lower'}Lid${side === 'C' ? (p[0] >= cx ? 'L' : 'R') : side}` as FaceRegion;
    else if (mouth && inMouth(p)) r = p[1] >= cornerY - 0.01 * size ? 'upperLip' : 'lowerLip'; // (the corners on the upper lip)
    else if (mouth && p[1] < mouth.y) r = 'jaw';
    else if (v > 0.42 || (mouth && v > 0.12)) r = side === 'C' || Math.abs(p[0] - cx) < 0.12 * size ? 'nose' : side === 'L' ? 'cheekL' : 'cheekR';
    else if (v > 0.12) r = p[1] >= cornerY ? 'upperLip' : 'lowerLip';
    else r = 'jaw';
    place(joint, r, 'position');
  }

  // A brow joint on the centre line means the brows are one row: one canvas across the face.
  if ((regions.get('browL') ?? []).concat(regions.get('browR') ?? []).some((j) => sideOf(j.position) === 'C')) {
    regions.set('brows', [...(regions.get('browR') ?? []), ...(regions.get('browL') ?? [])]);
    regions.delete('browL');
    regions.delete('browR');
    for (const a of assigned) if (a.region === 'browL' || a.region === 'browR') a.region = 'brows';
  }
  // Edit points run left to right, so two joints of one canvas at the same X cannot both follow a
  // stroke: keep the one nearest the canvas's middle height, skip the other.
  for (const [r, list] of regions) {
    const ysSorted = list.map((j) => j.position[1]).sort((a, b) => a - b);
    const midY = ysSorted[ysSorted.length >> 1];
    list.sort((a, b) => Math.abs(a.position[1] - midY) - Math.abs(b.position[1] - midY));
    const kept: RigJoint[] = [];
    for (const j of list) {
      const clash = kept.find((k) => Math.abs(k.position[0] - j.position[0]) < 0.01 * size);
      if (clash) {
        skipped.push({ joint: j.name, reason: `same X as "${clash.name}" on canvas ${r}; give it a canvas of its own in the wizard` });
        assigned.splice(assigned.findIndex((a) => a.joint === j.name), 1);
      } else kept.push(j);
    }
    regions.set(r, kept);
  }

  const teeth = meshes.filter((m) => /teeth|tooth/i.test(m));

  const canvases: Canvas[] = [];
  for (const r of ORDER) {
    const list = regions.get(r);
    if (!list?.length) continue;
    list.sort((a, b) => a.position[0] - b.position[0]);
    const slot = SLOTS[r];
    let minX = Infinity, maxX = -Infinity, minY = Infinity, maxY = -Infinity;
    for (const j of list) {
      minX = Math.min(minX, j.position[0]);
      maxX = Math.max(maxX, j.position[0]);
      minY = Math.min(minY, j.position[1]);
      maxY = Math.max(maxY, j.position[1]);
    }
    const [fx, fy] = D_M[regionKey(r)].map((v) => (v * size) / LIMIT_FACE);
    // The cast's upper lids reach 30 mm down because the lower lid stops them (stopAt). With no
    // lower lid to close onto (a rig whose lower-lid bones coincide with the upper ones) nothing
    // would: such a lid's window is about an eye's opening (7.5 % of the face: 9.8 mm on the
    // MakeHuman rig's 131 mm, where it closes at the canvas's foot; 5 % left a slit of eye).
    const unstopped = r.startsWith('upperLid') && !regions.has(r.replace('upper', 'lower') as FaceRegion);
    const side = r.endsWith('R') ? 'R' : r.endsWith('L') ? 'L' : null;
    const lid = r.includes('Lid');
    const lip = r.endsWith('Lip');
    canvases.push({
      id: r,
      label: slot.label,
      x: slot.x,
      y: slot.y,
      width: slot.width,
      height: slot.height,
      dx: round(Math.max(0.3 * (maxX - minX), fx)),
      dy: round(Math.max(0.6 * (maxY - minY), unstopped ? 0.075 * size : fy)),
      z: slot.z,
      jointNames: list.map((j) => j.name),
      collisions: true,
      collisionDistance: null,
      collisionHeight: null,
      selfCollision: lip,
      colliders: lid && side ? eyeMesh(side) : lip ? teeth : [],
      mirror: side ? (r.slice(0, -1) + (side === 'L' ? 'R' : 'L')) : null,
      rayHeight: null,
      limit: regionLimit(r, size),
    });
  }
  for (const c of canvases) if (c.mirror && !canvases.some((k) => k.id === c.mirror)) c.mirror = null;
  // Curves that touch but must not cross: the lower lip stays under the upper lip, the upper lid
  // above the lower lid (a blink closes onto it).
  const has = (id: string) => canvases.some((k) => k.id === id);
  for (const c of canvases) {
    const twin = c.id === 'lowerLip' ? 'upperLip' : c.id.startsWith('upperLid') ? c.id.replace('upper', 'lower') : null;
    if (twin && has(twin)) c.stopAt = twin;
    // An upper lid over an eyeball mesh rides higher the further it closes (as the bundled
    // setup's 2.5 mm on a 11 cm face), so the lid skin does not cut into the eye.
    if (c.id.startsWith('upperLid') && c.colliders.length) c.slideGap = round(0.022 * size);
  }
  const jointCount = canvases.reduce((s, c) => s + c.jointNames.length, 0);
  if (jointCount < 2) {
    throw new SketchExpressError(`no usable facial joints: only ${jointCount} joint could be placed on a canvas (${assigned.map((a) => `"${a.joint}"`).join(', ') || 'none'})`);
  }
  const setup: Setup = { version: 1, name: input.name ?? 'Auto-setup', drawingWindow: { width: 600, height: 760 }, skinMesh: null, canvases };
  const skinNote = chooseSkin(setup, input.skins);
  // Eye joints (eye.L, LeftEye, "Bip01 LEye"): one each side of the centre line, turned by the gaze.
  const eyes = joints.filter((j) => EYE.test(clean(j.name)));
  const left = eyes.filter((j) => sideOf(j.position) === 'L');
  const right = eyes.filter((j) => sideOf(j.position) === 'R');
  if (left.length === 1 && right.length === 1) setup.eyes = { left: left[0].name, right: right[0].name };
  else if (found.eyes) setup.eyes = { left: found.eyes[0].name, right: found.eyes[1].name };
  const notes: string[] = [];
  for (const d of duplicates) {
    notes.push(`${d.count} nodes of the rig are named "${d.joint}": a setup names joints, so only the first is posed and the other${d.count > 2 ? 's stay' : ' stays'} at rest (rename them apart in your 3D tool to pose each)`);
  }
  if (skinNote) notes.push(skinNote);
  if (head && !named) {
    const n = joints.filter((j) => j.parent === head.name).length;
    notes.push(`no joint is named "head": "${head.name}", the joint with the most joints hanging from it (${n}), is taken for the head, and the joints under it for the face`);
  }
  const facing = checkFaceOrientation(candidates.map((c) => c.joint));
  if (facing) notes.push(facing);
  const byPosition = assigned.filter((a) => a.by === 'position');
  if (byPosition.length) {
    const shown = byPosition.slice(0, 4).map((a) => `"${a.joint}"`).join(', ') + (byPosition.length > 4 ? ', …' : '');
    notes.push(`${byPosition.length} joint${byPosition.length > 1 ? 's were' : ' was'} assigned by position (${shown}): no name says which face part ${byPosition.length > 1 ? 'they move' : 'it moves'}, so review the canvases`);
  }
  return { setup, assigned, skipped, faceSize: size, duplicates, notes };
}

/**
 * Names the skin in the setup when the mesh most of its joints move (each with at least a whole
 * vertex's weight there: a tongue or teeth moved by the jaw alone is not the face) is not the one
 * of most triangles, which app and CLI take when a setup names none; returns what to say, or null.
 */
function chooseSkin(setup: Setup, skins: SuggestSetupInput['skins']): string | null {
  if (!skins || skins.length < 2) return null;
  const joints = setup.canvases.flatMap((c) => c.jointNames);
  const score = (k: (typeof skins)[number]) => joints.filter((j) => (k.weights[j] ?? 0) >= 1).length;
  const largest = skins.reduce((a, b) => (b.triangles > a.triangles ? b : a));
  const moved = skins.reduce((a, b) => (score(b) > score(a) ? b : a));
  if (moved === largest || !(score(moved) > score(largest))) return null;
  setup.skinMesh = moved.name;
  return `the skin is "${moved.name}", the mesh the facial joints move, not "${largest.name}", the largest: the setup names it (<skin mesh="${moved.name}"/>)`;
}

/** How far from an eyeball's centre, in its radii, an unnamed joint is still taken for a lid. */
const LID_RADII = 1.4;

/** An eye joint's name (after `clean`): eye or eyeball with a side marker before or after. */
const EYE = /^((l|r|left|right)[._ -]?)?eye(ball)?([._ -]?(l|r|left|right))?$/;

/** A joint name lower-cased without a rig's prefix (Biped's Bip01, Mixamo's, Rigify's DEF-/ORG-/MCH-, Auto-Rig Pro's c_). */
function clean(name: string): string {
  return name.toLowerCase().replace(/^(bip0?1|mixamorig\d*|def|org|mch)[ :_-]*|^c_(?=[a-z])/, '').replace(/^bip01 /, '');
}

function dist(a: Vec3, b: Vec3): number {
  return Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
}

function round(v: number): number {
  return Number(v.toPrecision(3));
}
