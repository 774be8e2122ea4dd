import { SketchExpressError } from '../errors.ts';

/** The rectangle of model space (X, Y) a canvas maps onto (paper §4, Figure 3). Model units. */
export interface DeformationWindow {
  min: [number, number];
  max: [number, number];
}

/**
 * w0 = r0 − (dx, dy), w1 = r1 + (dx, dy), where r0/r1 are the min/max of the canvas's joints'
 * rest X, Y (flat x,y,z triples in `restJoints`). d expands the window so joints can move
 * outward and exaggerate; d = 0 gives the joints' own bounding box.
 */
export function computeDeformationWindow(
  restJoints: ArrayLike<number>,
  dx: number,
  dy: number,
  out: DeformationWindow = { min: [0, 0], max: [0, 0] },
): DeformationWindow {
  const n = Math.floor(restJoints.length / 3);
  if (n < 1) throw new SketchExpressError('computeDeformationWindow: needs at least one joint');
  if (!(dx >= 0) || !(dy >= 0)) throw new SketchExpressError(`computeDeformationWindow: d must be ≥ 0, got (${dx}, ${dy})`);
  let x0 = Infinity;
  let y0 = Infinity;
  let x1 = -Infinity;
  let y1 = -Infinity;
  for (let i = 0; i < n; i++) {
    const x = restJoints[3 * i];
    const y = restJoints[3 * i + 1];
    if (x < x0) x0 = x;
    if (x > x1) x1 = x;
    if (y < y0) y0 = y;
    if (y > y1) y1 = y;
  }
  out.min[0] = x0 - dx;
  out.min[1] = y0 - dy;
  out.max[0] = x1 + dx;
  out.max[1] = y1 + dy;
  return out;
}
