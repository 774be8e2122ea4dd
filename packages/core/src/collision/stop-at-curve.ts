/**
 * Height of a polyline at x: the posed joints `order` of another canvas (indices into flat x,y,z
 * `positions`, left to right) joined in XY. Past either end the end's height holds for a quarter
 * of the polyline's width (where two lids meet at the eye corners, each curve's end joints lie a
 * little beyond the other's); further out the result is NaN.
 */
export function curveHeightAt(positions: ArrayLike<number>, order: ArrayLike<number>, x: number): number {
  let minX = Infinity;
  let maxX = -Infinity;
  let yMin = NaN;
  let yMax = NaN;
  for (let i = 0; i < order.length; i++) {
    const px = positions[3 * order[i]];
    // plain assignments: a destructuring swap builds an array on every call (this runs per event)
    if (px < minX) {
      minX = px;
      yMin = positions[3 * order[i] + 1];
    }
    if (px > maxX) {
      maxX = px;
      yMax = positions[3 * order[i] + 1];
    }
  }
  for (let i = 0; i + 1 < order.length; i++) {
    const a = order[i];
    const b = order[i + 1];
    const xa = positions[3 * a];
    const xb = positions[3 * b];
    const lo = Math.min(xa, xb);
    const hi = Math.max(xa, xb);
    if (x < lo || x > hi) continue;
    const ya = positions[3 * a + 1];
    const yb = positions[3 * b + 1];
    return hi - lo < 1e-12 ? Math.min(ya, yb) : ya + ((yb - ya) * (x - xa)) / (xb - xa);
  }
  const margin = 0.25 * (maxX - minX);
  if (x < minX && x >= minX - margin) return yMin;
  if (x > maxX && x <= maxX + margin) return yMax;
  return NaN;
}

/**
 * Which side of another canvas's rest curve a joint starts on: +1 above, −1 below, 0 when the
 * curve does not span the joint's X (then it is never constrained).
 */
export function restSide(restPositions: ArrayLike<number>, joint: number, order: ArrayLike<number>): number {
  const y = curveHeightAt(restPositions, order, restPositions[3 * joint]);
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
