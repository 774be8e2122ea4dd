import type { Vec3 } from '../math.ts';
import { jointSide, mirrorJointName } from './mirror-canvas.ts';

/** Which way a rig's face looks, as faceOrientation reads it from the joints. */
export interface FaceOrientation {
  /** The character's left (unit), from its left/right joint pairs; null without pairs. */
  left: Vec3 | null;
  /** Its up (unit), from its brows over its mouth; null without both. */
  up: Vec3 | null;
  /** Where it looks (left × up); null unless both are known. */
  forward: Vec3 | null;
  /** "looks along −Z, has +Y up, its left on −X" (what is known of it). */
  said: string;
  /**
   * The quarter-turn rotation (row-major 3 × 3, entries 0 and ±1, determinant +1) that makes the
   * face look along +Z with +Y up and its left on +X — world' = turn · world; null when the
   * joints do not tell both its left and its up clearly (each within 45° of an axis, on two
   * different axes).
   */
  turn: number[] | null;
}

/**
 * Which way a rig's face looks, from its joints: the character's left from the joints named in
 * left/right pairs (brow.L − brow.R, "Bip01 LMouthCorner" − "…RMouthCorner"), its up from the
 * brows over the mouth, and its forward from the two (left × up). The engine, the app's views and
 * the drawing window expect glTF's convention — looking along +Z, +Y up, the character's left on
 * +X —; null when the face already looks so (within 45°), or when its joints do not tell (no
 * pairs, no brows and mouth).
 */
export function faceOrientation(joints: readonly { name: string; position: Vec3 }[]): FaceOrientation | null {
  const byName = new Map(joints.map((j) => [j.name, j.position]));
  const sum: Vec3 = [0, 0, 0];
  let pairs = 0;
  for (const j of joints) {
    if (jointSide(j.name) !== 'L') continue;
    const twin = mirrorJointName(j.name);
    const p = twin !== null ? byName.get(twin) : undefined;
    if (!p) continue;
    const d = sub(j.position, p);
    const n = Math.hypot(...d);
    if (!(n > 0)) continue;
    for (let k = 0; k < 3; k++) sum[k] += d[k] / n;
    pairs++;
  }
  const mean = (re: RegExp) => {
    const list = joints.filter((j) => re.test(j.name.toLowerCase()));
    if (!list.length) return null;
    const m: Vec3 = [0, 0, 0];
    for (const j of list) for (let k = 0; k < 3; k++) m[k] += j.position[k] / list.length;
    return m;
  };
  const brows = mean(/brow|oculi/); // (MakeHuman names the brows' muscle, orbicularis oculi)
  const mouth = mean(/lip|mouth|oris|chin|jaw/);
  const up = brows && mouth ? unit(sub(brows, mouth)) : null;
  const left = pairs ? unit(sum) : null;
  if (!up && !left) return null;
  if ((!up || up[1] > 0.7) && (!left || left[0] > 0.7)) return null;
  const forward = up && left ? unit(cross(left, up)) : null;
  const said = [forward && `looks along ${axisName(forward)}`, up && `has ${axisName(up)} up`, left && `its left on ${axisName(left)}`].filter(Boolean).join(', ');
  const l = left && snap(left);
  const u = up && snap(up);
  const turn = l && u && l.findIndex((c) => c !== 0) !== u.findIndex((c) => c !== 0) ? [...l, ...u, ...cross(l, u)].map((v) => v + 0) : null; // (no −0)
  return { left, up, forward, said, turn };
}

/**
 * One sentence on a face that does not look along +Z with +Y up (see faceOrientation), saying
 * where it looks and how to fix the file; null when it faces the front or its joints do not
 * tell. (The app and the CLI turn a face whose orientation has a `turn`, and say so themselves.)
 */
export function checkFaceOrientation(joints: readonly { name: string; position: Vec3 }[]): string | null {
  const o = faceOrientation(joints);
  if (!o) return null;
  return `the face ${o.said} (from its left and right joints and its brows over its mouth), but the app and the CLI expect it to look along +Z with +Y up and its left on +X, as glTF has it: the drawing window and the views would show it turned and left and right swapped; rotate the model in your 3D tool (Blender: apply the rotation, export glTF with +Y up) and import it again`;
}

/** What the app and the CLI say when they turn a face to the front (the orientation has a turn). */
export function faceTurnNote(o: FaceOrientation): string {
  return `the face ${o.said} (from its left and right joints and its brows over its mouth): it is shown, set up and solved turned to look along +Z with +Y up and its left on +X, as glTF has it; the files written keep the model's own axes`;
}

/** The signed axis a direction is within 45° of, as a unit vector; null when it is not. */
function snap(v: Vec3): Vec3 | null {
  const k = [0, 1, 2].reduce((a, b) => (Math.abs(v[b]) > Math.abs(v[a]) ? b : a));
  if (!(Math.abs(v[k]) > Math.SQRT1_2)) return null;
  const out: Vec3 = [0, 0, 0];
  out[k] = Math.sign(v[k]);
  return out;
}

function sub(a: Vec3, b: Vec3): Vec3 {
  return [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
}

function cross(a: Vec3, b: Vec3): Vec3 {
  return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
}

function unit(v: Vec3): Vec3 | null {
  const n = Math.hypot(v[0], v[1], v[2]);
  return n > 0 ? [v[0] / n, v[1] / n, v[2] / n] : null;
}

/** The axis a direction is closest to, as "+Z", "−Y", … */
function axisName(v: Vec3): string {
  const k = [0, 1, 2].reduce((a, b) => (Math.abs(v[b]) > Math.abs(v[a]) ? b : a));
  return `${v[k] >= 0 ? '+' : '−'}${'XYZ'[k]}`;
}
