import { createHit, type Surface } from '../ray/surface.ts';
import { driftsAway } from './cast-z-tangent.ts';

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
}

const hit = createHit();
const origin = [0, 0, 0];
const dir = [0, 0, 0];

/**
 * The normal is the skin normal at the closest skin point. The offset is measured along that
 * normal with the same ray the solver casts (from rest + n·h toward −n), so a neutral solve hits
 * the same point and lands on the rest position to rounding. If that ray finds no skin, the
 * offset is the signed distance to the closest point.
 */
export function computeJointFrame(rest: ArrayLike<number>, skin: Surface, rayHeight: number, out: JointFrame): JointFrame {
  if (!skin.closestPoint(rest, hit)) {
    out.normal[0] = 0;
    out.normal[1] = 0;
    out.normal[2] = 1;
    out.offset = 0;
    out.height = rayHeight;
    return out;
  }
  const nx = hit.normal[0], ny = hit.normal[1], nz = hit.normal[2];
  out.normal[0] = nx;
  out.normal[1] = ny;
  out.normal[2] = nz;
  const signed = (rest[0] - hit.point[0]) * nx + (rest[1] - hit.point[1]) * ny + (rest[2] - hit.point[2]) * nz;
  const h = rayHeight + Math.max(0, -signed);
  out.height = h;
  dir[0] = -nx;
  dir[1] = -ny;
  dir[2] = -nz;
  // Exactly the rays castZTangent casts (from h, then from 4h down to h, hits near the joint's
  // X, Y only), so that a neutral stroke finds the same skin point and lands on the rest position.
  for (let attempt = 0; attempt < 2; attempt++) {
    const H = attempt === 0 ? h : 4 * h;
    origin[0] = rest[0] + nx * H;
    origin[1] = rest[1] + ny * H;
    origin[2] = rest[2] + nz * H;
    if (skin.raycast(origin, dir, 0, attempt === 0 ? 2 * h : 3 * h, hit) && !driftsAway(hit.point, rest, h)) {
      out.offset = hit.distance - H;
      return out;
    }
  }
  out.offset = signed;
  return out;
}
