/**
 * A drag of one of a canvas's two edit points: the point stays on its own side of the other one
 * along the line between them as they were when pressed, at least `margin` before it. Two edit
 * points make a straight segment; dragged past each other, the first joint would go where the
 * second was and the skin between them would fold (a stroke drawn the other way is reversed for
 * the same reason). `points` is changed in place (canvas px, [x0, y0, x1, y1]).
 */
export function keepSide(points: Float64Array, index: 0 | 1, pressed: ArrayLike<number>, margin: number): void {
  const ux = pressed[2] - pressed[0];
  const uy = pressed[3] - pressed[1];
  const length = Math.hypot(ux, uy);
  if (length < 1e-9) return;
  const ex = ux / length;
  const ey = uy / length;
  const other = 1 - index;
  const ox = points[2 * other];
  const oy = points[2 * other + 1];
  // signed distance past the other point, towards it from the dragged one's side
  const along = (points[2 * index] - ox) * ex + (points[2 * index + 1] - oy) * ey;
  const past = index === 0 ? along + margin : margin - along;
  if (past <= 0) return;
  const sign = index === 0 ? -1 : 1;
  points[2 * index] += sign * past * ex;
  points[2 * index + 1] += sign * past * ey;
}
