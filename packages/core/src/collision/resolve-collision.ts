import { createHit, createRay, RAY_FAR, RAY_NEAR, segmentHitsBox, type Surface } from '../ray/surface.ts';

export interface CollisionOptions {
  /** Gap kept before the hit (the paper's collision distance), model units. */
  distance: number;
  /** Lift of the self-collision ray along the joint's normal (the paper's collision height). */
  height: number;
}

const hit = createHit();
const ray = createRay();

/**
 * Collision detection (paper §4.2, Figures 6–7), without memory: the joint travels from `from`
 * (its rest position) toward `to`; along s = to − from a ray is cast against each collider. The
 * first hit p_i, less the collision distance, is the collision point p_c, and the joint stops
 * there. Self-collision (`self`, the skin) looks ahead from the target instead (see below).
 * `skip` is the index of a collider the joint slides on (Z-tangent over an opening): that one is
 * its surface, not an obstacle. The result
 * depends only on the pose, so re-solving, retargeting and animation give the same answer.
 * Because the ray covers the whole path, a joint that starts outside a closed collider never
 * ends inside it. Returns true when the joint was stopped; `out` gets the final position.
 */
export function resolveCollision(
  from: ArrayLike<number>,
  to: ArrayLike<number>,
  normal: ArrayLike<number>,
  colliders: readonly Surface[],
  self: Surface | null,
  options: CollisionOptions,
  out: Float64Array,
  offset = 0,
  skip = -1,
): boolean {
  const sx = to[0] - from[0];
  const sy = to[1] - from[1];
  const sz = to[2] - from[2];
  const len = Math.sqrt(sx * sx + sy * sy + sz * sz); // Math.hypot boxes its result: this runs per event
  out[offset] = to[0];
  out[offset + 1] = to[1];
  out[offset + 2] = to[2];
  if (len < 1e-12) return false;
  ray[0] = from[0];
  ray[1] = from[1];
  ray[2] = from[2];
  ray[3] = sx / len;
  ray[4] = sy / len;
  ray[5] = sz / len;
  ray[RAY_NEAR] = 0;
  ray[RAY_FAR] = len + options.distance;
  let allowed = len;
  for (let i = 0; i < colliders.length; i++) {
    if (i === skip) continue;
    const c = colliders[i];
    if (c.bounds && !segmentHitsBox(ray, c.bounds, 0)) continue;
    if (c.raycast(ray, hit)) allowed = Math.min(allowed, hit.distance - options.distance);
  }
  if (self) {
    // Self-collision looks ahead from the target, as in the paper: p_aux = j1 + n·height, a ray
    // along s; skin closer than the collision distance pushes the joint back by the overlap. The
    // lift keeps the ray off the skin the joint slides on; a path test would hit every concave
    // fold of the face (mouth corners, nostrils) and freeze the joint.
    ray[0] = to[0] + normal[0] * options.height;
    ray[1] = to[1] + normal[1] * options.height;
    ray[2] = to[2] + normal[2] * options.height;
    ray[RAY_FAR] = options.distance;
    if (self.raycast(ray, hit)) allowed = Math.min(allowed, len - (options.distance - hit.distance));
  }
  if (allowed >= len) return false;
  const s = Math.max(0, allowed);
  out[offset] = from[0] + ray[3] * s;
  out[offset + 1] = from[1] + ray[4] * s;
  out[offset + 2] = from[2] + ray[5] * s;
  return true;
}

/**
 * The paper's rule for strokes after a collision: with collision vector c = −s (s the direction
 * that hit), a new direction s′ is refused when the angle between s′ and c exceeds 90°, i.e.
 * when it would push further into the collision region. Interactive tools use it to freeze a
 * stopped joint until the user draws away from the obstacle.
 */
export function isStrokeAllowedAfterCollision(s: ArrayLike<number>, sNew: ArrayLike<number>): boolean {
  const dot = -(s[0] * sNew[0] + s[1] * sNew[1] + (s.length > 2 ? s[2] * sNew[2] : 0));
  return dot >= 0;
}
