import { createHit, type Surface } from '../ray/surface.ts';
import type { JointFrame } from './joint-frame.ts';

const hit = createHit();
const origin = [0, 0, 0];
const dir = [0, 0, 0];

/**
 * Stage 2, Z-tangent (paper §4.1, Figure 5). j1 is the joint after Stage 1 (new X, Y, rest Z).
 * p_aux = j1 + n·h; a ray from p_aux along −n meets the reference mesh at the skin point below
 * the new X, Y; the joint goes there plus its rest offset along n. h (frame.height) is the
 * canvas's ray height plus the joint's rest depth, so the ray starts outside the skin even for
 * joints inside the head, and is the same ray that measured the rest offset.
 *
 * When the ray misses within 2h (over the mouth or an eye opening, beyond the silhouette) the
 * joint stays at j1: the new X, Y at its rest depth. Returns false in that case; the result is
 * always finite.
 */
export function castZTangent(
  j1: ArrayLike<number>,
  frame: JointFrame,
  skin: Surface,
  out: Float64Array,
  offset = 0,
): boolean {
  const n = frame.normal;
  // The same height as at rest, so a neutral stroke casts the very ray that measured the offset.
  const h = frame.height;
  origin[0] = j1[0] + n[0] * h;
  origin[1] = j1[1] + n[1] * h;
  origin[2] = j1[2] + n[2] * h;
  dir[0] = -n[0];
  dir[1] = -n[1];
  dir[2] = -n[2];
  // Hits far below the expected depth are another layer (the inside of the mouth, the back of
  // the head) seen through a hole: treat them as misses.
  if (skin.raycast(origin, dir, 0, 2 * h, hit)) {
    out[offset] = hit.point[0] + n[0] * frame.offset;
    out[offset + 1] = hit.point[1] + n[1] * frame.offset;
    out[offset + 2] = hit.point[2] + n[2] * frame.offset;
    return true;
  }
  // No skin under the new X, Y: keep Stage 1's position (rest depth). Cheap and continuous
  // enough at an opening's rim, where the skin sits at about the joint's rest depth.
  out[offset] = j1[0];
  out[offset + 1] = j1[1];
  out[offset + 2] = j1[2];
  return false;
}

/**
 * Stage 2, Z-normal (the paper's Pinocchio nose, Figure 4): the joint moves only along its rest
 * normal, by `displacement` model units (positive = outward). The solver takes the displacement
 * from the stroke's vertical motion: drawing an edit point above its neutral height pushes the
 * joint out by that height difference mapped through the window; below pulls it in.
 */
export function castZNormal(rest: ArrayLike<number>, frame: JointFrame, displacement: number, out: Float64Array, offset = 0): void {
  out[offset] = rest[0] + frame.normal[0] * displacement;
  out[offset + 1] = rest[1] + frame.normal[1] * displacement;
  out[offset + 2] = rest[2] + frame.normal[2] * displacement;
}
