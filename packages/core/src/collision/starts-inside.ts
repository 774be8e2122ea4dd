import { createHit, type Surface, type SurfaceHit } from '../ray/surface.ts';

/**
 * Whether point p lies inside a closed surface (an eyeball): the closest surface point's outward
 * normal faces away from p. A joint that starts inside a collider cannot be kept out of it — some
 * rigs put a lid bone at the centre of the eye it turns — so the solver leaves that collider out
 * for the joint's canvas (and says so) rather than throw the joint to its surface.
 */
export function startsInside(surface: Surface, p: ArrayLike<number>, hit: SurfaceHit = createHit()): boolean {
  if (!surface.closestPoint(p, hit)) return false;
  const dx = p[0] - hit.point[0];
  const dy = p[1] - hit.point[1];
  const dz = p[2] - hit.point[2];
  return dx * hit.normal[0] + dy * hit.normal[1] + dz * hit.normal[2] < 0;
}
