/** locateOnCurve's answer when x is beyond the polyline's reach. */
const OFF = -1;
const xScratch = new Float64Array(1);
const heightScratch = new Float64Array(1);

/**
 * Where x = xs[xi] falls on a polyline: the posed joints `order` of another canvas (indices into
 * flat x,y,z `positions`, left to right) joined in XY. Returns segment i (between order[i] and
 * order[i + 1]); past either end, −(k + 2) for the end joint order[k], whose height holds for a
 * quarter of the polyline's width (where two lids meet at the eye corners, each curve's end
 * joints lie a little beyond the other's), or for `reach` when that is more (a curve of one
 * joint, as a Rocketbox lid, has no width: its height holds that far to either side); further out OFF. Integers in and out: this runs per
 * event, and a number passed to or returned from a call that is not inlined is boxed on the heap.
 */
function locateOnCurve(positions: ArrayLike<number>, order: ArrayLike<number>, xs: ArrayLike<number>, xi: number, reach: number): number {
  const x = xs[xi];
  let minX = Infinity;
  let maxX = -Infinity;
  let kMin = -1;
  let kMax = -1;
  for (let i = 0; i < order.length; i++) {
    const px = positions[3 * order[i]];
    if (px < minX) {
      minX = px;
      kMin = i;
    }
    if (px > maxX) {
      maxX = px;
      kMax = i;
    }
  }
  for (let i = 0; i + 1 < order.length; i++) {
    const xa = positions[3 * order[i]];
    const xb = positions[3 * order[i + 1]];
    if (x >= Math.min(xa, xb) && x <= Math.max(xa, xb)) return i;
  }
  const margin = Math.max(0.25 * (maxX - minX), reach);
  // (≤, ≥: a curve of one joint has no segment, and x may be exactly its joint's)
  if (x <= minX && x >= minX - margin) return -(kMin + 2);
  if (x >= maxX && x <= maxX + margin) return -(kMax + 2);
  return OFF;
}

/** Writes to out[0] the polyline's height at x = xs[xi], located by locateOnCurve; NaN when OFF. */
function writeCurveHeight(positions: ArrayLike<number>, order: ArrayLike<number>, at: number, xs: ArrayLike<number>, xi: number, out: Float64Array): void {
  if (at === OFF) {
    out[0] = NaN;
    return;
  }
  if (at < 0) {
    out[0] = positions[3 * order[-at - 2] + 1];
    return;
  }
  const a = order[at];
  const b = order[at + 1];
  const xa = positions[3 * a];
  const xb = positions[3 * b];
  const ya = positions[3 * a + 1];
  const yb = positions[3 * b + 1];
  out[0] = Math.abs(xb - xa) < 1e-12 ? Math.min(ya, yb) : ya + ((yb - ya) * (xs[xi] - xa)) / (xb - xa);
}

/**
 * Height of a polyline at x: the posed joints `order` of another canvas (indices into flat x,y,z
 * `positions`, left to right) joined in XY. Past either end the end's height holds for a quarter
 * of the polyline's width (where two lids meet at the eye corners, each curve's end joints lie a
 * little beyond the other's); further out the result is NaN.
 */
export function curveHeightAt(positions: ArrayLike<number>, order: ArrayLike<number>, x: number, reach = 0): number {
  xScratch[0] = x;
  writeCurveHeight(positions, order, locateOnCurve(positions, order, xScratch, 0, reach), xScratch, 0, heightScratch);
  return heightScratch[0];
}

/**
 * Which side of another canvas's rest curve a joint starts on: +1 above, −1 below, 0 when the
 * curve does not span the joint's X (then it is never constrained).
 */
export function restSide(restPositions: ArrayLike<number>, joint: number, order: ArrayLike<number>, reach = 0): number {
  const y = curveHeightAt(restPositions, order, restPositions[3 * joint], reach);
  if (Number.isNaN(y)) return 0;
  return restPositions[3 * joint + 1] >= y ? 1 : -1;
}

/**
 * Contact between two facial curves (lower lip under upper lip, upper lid above lower lid): the
 * height the joint may have at most (side −1) or at least (side +1), given the other canvas's
 * posed joints and a gap. Returns the clamped height, or y itself when it is on its side.
 */
export function clampToCurveSide(positions: ArrayLike<number>, order: ArrayLike<number>, x: number, y: number, side: number, gap: number): number {
  if (side === 0) return y;
  const c = curveHeightAt(positions, order, x);
  if (Number.isNaN(c)) return y;
  if (side < 0 && y > c - gap) return c - gap;
  if (side > 0 && y < c + gap) return c + gap;
  return y;
}

/**
 * clampToCurveSide for a joint of `positions` in place (the solver's per-event path): its height
 * becomes the clamped one. `gap` is read from `collision.distance`. Returns whether it moved.
 */
export function clampJointToCurveSide(
  positions: Float64Array,
  order: ArrayLike<number>,
  joint: number,
  side: number,
  collision: { readonly distance: number },
  reach = 0,
): boolean {
  if (side === 0) return false;
  const at = locateOnCurve(positions, order, positions, 3 * joint, reach);
  if (at === OFF) return false;
  writeCurveHeight(positions, order, at, positions, 3 * joint, heightScratch);
  const y = positions[3 * joint + 1];
  const c = heightScratch[0];
  const gap = collision.distance;
  if (side < 0 && y > c - gap) positions[3 * joint + 1] = c - gap;
  else if (side > 0 && y < c + gap) positions[3 * joint + 1] = c + gap;
  else return false;
  return true;
}
