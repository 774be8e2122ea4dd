import { createHit, createRay, RAY_FAR, RAY_NEAR, type Ray, type Surface } from '../ray/surface.ts';
import type { JointFrame } from './joint-frame.ts';

const hit = createHit();
const ray = createRay();
/**
 * Meshes a joint slides over where the skin has an opening, and the gap it keeps above them:
 * `gap`, rising by SLIDE_RISE of the distance the joint has moved from rest, up to `maxGap`.
 */
export interface SlideSurfaces {
  meshes: readonly Surface[];
  gap: number;
  maxGap: number;
}
const NO_SLIDE: SlideSurfaces = { meshes: [], gap: 0, maxGap: 0 };
/** How fast the slide gap rises with the distance a joint has moved from rest (Canvas.slideGap). */
export const SLIDE_RISE = 0.25;
/** The retry ray starts 4h above the joint in Z and looks this many h down (to h below it). */
export const RETRY_FAR = 5;

/**
 * Stage 2, Z-tangent (paper §4.1, Figure 5). j1 is the joint after Stage 1 (new X, Y, rest Z).
 * p_aux = j1 + n·h; a ray from p_aux along −n meets the reference mesh at the skin point below
 * the new X, Y; the joint goes there plus its rest offset along n. h (frame.height) is the
 * canvas's ray height plus the joint's rest depth, so the ray starts outside the skin even for
 * joints inside the head, and is the same ray that measured the rest offset. If that ray finds
 * nothing (the skin at the new X, Y rises above p_aux), a second ray looks straight down the view
 * axis (−Z) from 4h above j1, and the joint keeps its rest depth under the skin along Z
 * (frame.depthZ): the new X, Y is kept exactly, where a long ray along a tilted normal would meet
 * another part of the face.
 *
 * Over an opening of the skin (an eye, the mouth) the ray finds no skin within 2h. Then the same
 * ray is tried on the `slide` meshes (the canvas's colliders: eyeballs, teeth) before the retry,
 * and the joint slides over the first one hit, `slide.gap` above it along that mesh's normal (plus
 * SLIDE_RISE of its distance from rest, up to `slide.maxGap`): a lid drawn down glides over the
 * eyeball and can close, the skin it pulls along staying outside the eyeball. The retry is tried
 * on them too. A ray that found no skin because the skin rose just over p_aux (coveredByRisenSkin)
 * is no opening: the retry meets that skin first. Hits
 * that land more than h away from the new X, Y count as misses (driftsAway). If nothing is hit
 * the joint stays at j1 (the new X, Y at its rest depth). Returns −1 for that fallback, 0 for the skin, k + 1 for slide mesh k;
 * the result is always finite.
 */
export function castZTangent(
  j1: ArrayLike<number>,
  frame: JointFrame,
  skin: Surface,
  out: Float64Array,
  offset = 0,
  slide: SlideSurfaces = NO_SLIDE,
): number {
  const n = frame.normal;
  // First with the rest height, so a neutral stroke casts the very ray that measured the offset;
  // if the skin at the new X, Y rises above p_aux (the ray then starts inside the head), again
  // straight down the view axis from 4h above. A short ray keeps the hit near j1: a long one
  // along a tilted normal can land on the cheek or the nose.
  // Hits far below the expected depth are another layer (the inside of the mouth, the back of
  // the head) seen through a hole: treat them as misses.
  for (let attempt = 0; attempt < 2; attempt++) {
    aimZTangentRay(ray, j1, frame, attempt);
    if (skin.raycast(ray, hit) && (attempt === 1 || !driftsAway(hit.point, j1, frame))) {
      if (attempt === 0) {
        out[offset] = hit.point[0] + n[0] * frame.offset;
        out[offset + 1] = hit.point[1] + n[1] * frame.offset;
        out[offset + 2] = hit.point[2] + n[2] * frame.offset;
        if (slide.maxGap > slide.gap) return liftOffSlide(j1, frame, out, offset, slide);
      } else {
        // The retry looks straight down the view axis from 4h above: it keeps the new X, Y
        // exactly, where a long ray along a tilted normal (a raised mouth corner's) would land on
        // another part of the face. The joint keeps its rest depth under the skin along Z.
        out[offset] = j1[0];
        out[offset + 1] = j1[1];
        out[offset + 2] = hit.point[2] + frame.depthZ;
      }
      return 0;
    }
    // No skin on the ray because the skin rose over p_aux (a lid raised under the brow), not
    // because of an opening: the retry meets that skin, and an eyeball behind must not catch the
    // joint (Walter's upper lid raised 6 mm went 7 mm back onto its eyeball).
    if (attempt === 0 && coveredByRisenSkin(j1, frame, skin)) continue;
    // Over an opening: the same ray against the slide meshes (before the retry, which could reach
    // skin through the opening); the nearest hit wins: each hit shortens the ray, so a later mesh
    // must be nearer.
    aimZTangentRay(ray, j1, frame, attempt);
    let best = -1;
    const meshes = slide.meshes;
    const moved = Math.hypot(j1[0] - frame.rest[0], j1[1] - frame.rest[1]);
    const gap = Math.min(Math.max(slide.maxGap, slide.gap), slide.gap + SLIDE_RISE * moved);
    for (let k = 0; k < meshes.length; k++) {
      if (meshes[k].raycast(ray, hit) && hit.distance <= ray[RAY_FAR] && !driftsAway(hit.point, j1, frame)) {
        best = k;
        ray[RAY_FAR] = hit.distance;
        const lift = Math.max(frame.offset, gap);
        out[offset] = hit.point[0] + hit.normal[0] * lift;
        out[offset + 1] = hit.point[1] + hit.normal[1] * lift;
        out[offset + 2] = hit.point[2] + hit.normal[2] * lift;
      }
    }
    if (best >= 0) return best + 1;
  }
  // Nothing under the new X, Y: keep Stage 1's position (rest depth). Cheap and continuous
  // enough at an opening's rim, where the skin sits at about the joint's rest depth.
  out[offset] = j1[0];
  out[offset + 1] = j1[1];
  out[offset + 2] = j1[2];
  return -1;
}

/** How far in front of p_aux (in h) the skin at the new X, Y may be to count as risen over it. */
export const RISEN_SKIN = 0.5;

/**
 * Whether the skin at the new X, Y has risen just over p_aux: the retry ray (along −Z from 4h
 * above j1) meets skin in front of p_aux by less than RISEN_SKIN · h. Attempt 0 then started
 * under the skin and found none for that reason, not over an opening. Skin far in front is
 * another part of the face over the joint (the upper lip in front of a mouth corner pushed 13 mm
 * into the mouth), and the opening rule stands.
 */
function coveredByRisenSkin(j1: ArrayLike<number>, frame: JointFrame, skin: Surface): boolean {
  const auxZ = j1[2] + frame.normal[2] * frame.height;
  if (!skin.raycast(aimZTangentRay(ray, j1, frame, 1), hit)) return false;
  const rise = hit.point[2] - auxZ;
  return rise > 0 && rise < RISEN_SKIN * frame.height;
}

const lifted = new Float64Array(3);
/**
 * A canvas with a rising slide gap (Canvas.slideGap): a joint on the skin that has moved from rest
 * keeps at least SLIDE_RISE of that distance (up to slide.maxGap) above the slide meshes under it,
 * along their normal, when that is further out than the skin point: a closed upper lid lying on
 * the lower lid stands off the eyeball, so the lid skin the weights blend toward the brow does not
 * cut into the eye. At rest the rise is 0, so the neutral face is unchanged. Returns 0 (skin) or
 * k + 1 when slide mesh k lifted the joint.
 */
function liftOffSlide(j1: ArrayLike<number>, frame: JointFrame, out: Float64Array, offset: number, slide: SlideSurfaces): number {
  const moved = Math.hypot(j1[0] - frame.rest[0], j1[1] - frame.rest[1]);
  const lift = Math.min(slide.maxGap, SLIDE_RISE * moved);
  if (lift <= 0) return 0;
  const n = frame.normal;
  let best = -1;
  for (let k = 0; k < slide.meshes.length; k++) {
    aimZTangentRay(ray, j1, frame, 0);
    if (!slide.meshes[k].raycast(ray, hit) || driftsAway(hit.point, j1, frame)) continue;
    lifted[0] = hit.point[0] + hit.normal[0] * lift;
    lifted[1] = hit.point[1] + hit.normal[1] * lift;
    lifted[2] = hit.point[2] + hit.normal[2] * lift;
    const outward = (lifted[0] - out[offset]) * n[0] + (lifted[1] - out[offset + 1]) * n[1] + (lifted[2] - out[offset + 2]) * n[2];
    if (outward <= 0) continue;
    out[offset] = lifted[0];
    out[offset + 1] = lifted[1];
    out[offset + 2] = lifted[2];
    best = k;
  }
  return best + 1;
}

/**
 * Z-tangent's ray for an attempt at joint position j: from p_aux = j + n·h along −n, as far as
 * 2h (attempt 0); or the retry, from 4h above j along −Z as far as RETRY_FAR·h (attempt 1).
 * computeJointFrame aims the same rays at rest, so a neutral stroke meets the same skin points.
 */
export function aimZTangentRay(out: Ray, j: ArrayLike<number>, frame: JointFrame, attempt: number): Ray {
  const n = frame.normal;
  const h = frame.height;
  if (attempt === 0) {
    out[0] = j[0] + n[0] * h;
    out[1] = j[1] + n[1] * h;
    out[2] = j[2] + n[2] * h;
    out[3] = -n[0];
    out[4] = -n[1];
    out[5] = -n[2];
    out[RAY_FAR] = 2 * h;
  } else {
    out[0] = j[0];
    out[1] = j[1];
    out[2] = j[2] + 4 * h;
    out[3] = 0;
    out[4] = 0;
    out[5] = -1;
    out[RAY_FAR] = RETRY_FAR * h;
  }
  out[RAY_NEAR] = 0;
  return out;
}

/**
 * Z-tangent keeps the new X, Y: a hit further than the frame's height h from j1 in X, Y is not
 * the skin under the joint but another part of the face met by a ray along a tilted normal (a
 * raised mouth corner's normal points sideways; its ray from 4h lands 10 mm away on the lower
 * lip). Such hits count as misses. A rest joint's own hit is within its depth under the skin,
 * which is < h.
 */
export function driftsAway(point: ArrayLike<number>, j1: ArrayLike<number>, frame: JointFrame): boolean {
  const dx = point[0] - j1[0];
  const dy = point[1] - j1[1];
  return dx * dx + dy * dy > frame.height * frame.height;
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
