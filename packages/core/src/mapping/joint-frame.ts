import { createHit, createRay, setRay, type Surface } from '../ray/surface.ts';
import { aimZTangentRay, driftsAway } from './cast-z-tangent.ts';

/**
 * What Stage 2 needs to know about a joint at rest: its outward surface normal n and its rest
 * offset along n (0 for a joint on the skin, negative for one inside the head). Keeping the
 * offset is what makes the neutral stroke give back the neutral face exactly, even for rigs
 * whose joints sit under the skin.
 */
export interface JointFrame {
  normal: [number, number, number];
  offset: number;
  /** Height of p_aux above the joint along n: the canvas's ray height plus the joint's depth under the skin. */
  height: number;
  /**
   * For Z-tangent's retry ray, cast along −Z (the view axis) from 4h above the joint: the joint's
   * rest Z minus the Z of the skin that ray meets at rest (0 on the skin, negative inside).
   */
  depthZ: number;
  /** The joint's rest position (how far it has moved decides how high it slides over a collider). */
  rest: [number, number, number];
}

const hit = createHit();
const ray = createRay();

/**
 * The normal is the skin normal at the closest skin point. The offset is measured along that
 * normal with the same ray the solver casts (from rest + n·h toward −n), so a neutral solve hits
 * the same point and lands on the rest position to rounding; if that ray finds no skin, the
 * offset is the signed distance to the closest point. depthZ is measured the same way with the
 * retry ray (along −Z).
 */
export function computeJointFrame(rest: ArrayLike<number>, skin: Surface, rayHeight: number, out: JointFrame): JointFrame {
  out.rest[0] = rest[0];
  out.rest[1] = rest[1];
  out.rest[2] = rest[2];
  if (!skin.closestPoint(rest, hit)) {
    out.normal[0] = 0;
    out.normal[1] = 0;
    out.normal[2] = 1;
    out.offset = 0;
    out.height = rayHeight;
    out.depthZ = 0;
    return out;
  }
  const nx = hit.normal[0], ny = hit.normal[1], nz = hit.normal[2];
  out.normal[0] = nx;
  out.normal[1] = ny;
  out.normal[2] = nz;
  const signed = (rest[0] - hit.point[0]) * nx + (rest[1] - hit.point[1]) * ny + (rest[2] - hit.point[2]) * nz;
  // inside its closest skin, that is its depth; outside it, it may still be under another layer
  const h = rayHeight + (signed < 0 ? -signed : layerAbove(rest, out.normal, skin, rayHeight));
  out.height = h;
  // Exactly the rays castZTangent casts, so that a neutral stroke finds the same skin point and
  // lands on the rest position: along −n from h (hits near the joint's X, Y only), and the retry
  // along −Z from 4h.
  out.offset = signed;
  if (skin.raycast(aimZTangentRay(ray, rest, out, 0), hit) && !driftsAway(hit.point, rest, out)) out.offset = hit.distance - h;
  out.depthZ = signed * nz;
  if (skin.raycast(aimZTangentRay(ray, rest, out, 1), hit)) out.depthZ = rest[2] - hit.point[2];
  return out;
}

/** How far above a joint (in ray heights) layerAbove looks for skin over it. */
export const LAYER_REACH = 2;

/**
 * The depth of a joint outside its closest skin under another layer of it: the distance along n to
 * the first skin the ray from the joint meets within LAYER_REACH · rayHeight, when the ray leaves
 * the skin there (the hit faces along n); else 0. A lid bone can sit 1 mm outside the eyeball
 * modelled in the skin (Rocketbox's) and 5.6 mm under the lid: its closest point is the eyeball,
 * so without this p_aux would start just under the lid, the rest ray would meet the eyeball, and
 * the lower lid raised 1 mm would meet the lid instead and jump 5.6 mm forward. With it p_aux
 * starts above the lid and the rest ray meets the lid, as every later one does. Skin the ray
 * enters (a nose beside a cheek joint) faces against n and is not a layer over the joint.
 */
function layerAbove(rest: ArrayLike<number>, n: readonly number[], skin: Surface, rayHeight: number): number {
  if (!skin.raycast(setRay(ray, rest, n, 0, LAYER_REACH * rayHeight), hit)) return 0;
  const leaves = hit.normal[0] * n[0] + hit.normal[1] * n[1] + hit.normal[2] * n[2] > 0;
  return leaves ? hit.distance : 0;
}
