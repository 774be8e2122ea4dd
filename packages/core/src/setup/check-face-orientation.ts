import type { Vec3 } from '../math.ts';
import { jointSide, mirrorJointName } from './mirror-canvas.ts';

/**
 * Which way a rig's face looks, from its facial joints: the character's left from the joints
 * named in left/right pairs (brow.L − brow.R, "Bip01 LMouthCorner" − "…RMouthCorner"), its up
 * from the brows over the mouth, and its forward from the two (left × up). The engine, the app's
 * views and the drawing window expect glTF's convention — looking along +Z, +Y up, the
 * character's left on +X — so a face that looks elsewhere (a model exported facing −Z, or Z-up)
 * gets one sentence saying where it looks and what to do; null when it faces +Z with +Y up, or
 * when its joints do not tell (no pairs, no brows and mouth).
 */
export function checkFaceOrientation(joints: readonly { name: string; position: Vec3 }[]): string | null {
  const byName = new Map(joints.map((j) => [j.name, j.position]));
  const left: Vec3 = [0, 0, 0];
  let pairs = 0;
  for (const j of joints) {
    if (jointSide(j.name) !== 'L') continue;
    const twin = mirrorJointName(j.name);
    const p = twin !== null ? byName.get(twin) : undefined;
    if (!p) continue;
    const d = sub(j.position, p);
    const n = Math.hypot(...d);
    if (!(n > 0)) continue;
    for (let k = 0; k < 3; k++) left[k] += d[k] / n;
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
  const l = pairs ? unit(left) : null;
  if (!up && !l) return null;
  const upright = !up || up[1] > 0.7;
  const leftOnPlusX = !l || l[0] > 0.7;
  if (upright && leftOnPlusX) return null;
  const forward = up && l ? unit(cross(l, up)) : null;
  const said = [forward && `looks along ${axis(forward)}`, up && `has ${axis(up)} up`, l && `its left on ${axis(l)}`].filter(Boolean).join(', ');
  return `the face ${said} (from its left and right joints and its brows over its mouth), but the app and the CLI expect it to look along +Z with +Y up and its left on +X, as glTF has it: the drawing window and the views would show it turned and left and right swapped; rotate the model in your 3D tool (Blender: apply the rotation, export glTF with +Y up) and import it again`;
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
function axis(v: Vec3): string {
  const k = [0, 1, 2].reduce((a, b) => (Math.abs(v[b]) > Math.abs(v[a]) ? b : a));
  return `${v[k] >= 0 ? '+' : '−'}${'XYZ'[k]}`;
}
