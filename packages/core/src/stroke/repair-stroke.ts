import { SketchExpressError } from '../errors.ts';

export interface StrokeRepairStats {
  /** Number of points kept. */
  count: number;
  /** True when the stroke was drawn right to left and has been reversed. */
  reversed: boolean;
  /** How many points lay outside the canvas and were clamped onto its border. */
  clamped: number;
  /** How many points were dropped because a coordinate was not a finite number. */
  dropped: number;
}

export interface StrokeRepair extends StrokeRepairStats {
  /** Points kept, flat x,y in canvas pixels, clamped to the canvas and ordered left to right. */
  points: Float64Array;
}

/**
 * Repairs the "unexpected strokes" the paper lists as a limitation, so any stroke a user can
 * draw gives a sensible pose:
 * - points with a non-finite coordinate are dropped;
 * - points outside the canvas are clamped onto its border (the window then bounds the joints);
 * - a stroke drawn right to left is reversed, so edit point 0 still drives the first (leftmost)
 *   joint of the canvas. Direction is judged on the end points; a stroke whose ends are level
 *   within 1% of the canvas width keeps its order (a vertical stroke is not flipped).
 * Fewer than 2 usable points is an error: one tap carries no shape.
 */
export function repairStroke(points: ArrayLike<number>, width: number, height: number, name = 'stroke'): StrokeRepair {
  const out = new Float64Array(points.length + (points.length % 2));
  const stats: StrokeRepairStats = { count: 0, reversed: false, clamped: 0, dropped: 0 };
  repairStrokeInto(points, width, height, out, stats, name);
  return { ...stats, points: stats.count * 2 === out.length ? out : out.slice(0, 2 * stats.count) };
}

/** repairStroke without allocation: writes kept points to out (capacity ≥ points.length) and stats. */
export function repairStrokeInto(
  points: ArrayLike<number>,
  width: number,
  height: number,
  out: Float64Array,
  stats: StrokeRepairStats,
  name = 'stroke',
): StrokeRepairStats {
  if (points.length % 2 !== 0) {
    throw new SketchExpressError(`${name}: expected flat x,y pairs, got ${points.length} numbers`);
  }
  const n = points.length / 2;
  let k = 0;
  let dropped = 0;
  let clamped = 0;
  for (let i = 0; i < n; i++) {
    let x = points[2 * i];
    let y = points[2 * i + 1];
    if (!Number.isFinite(x) || !Number.isFinite(y)) {
      dropped++;
      continue;
    }
    if (x < 0 || x > width || y < 0 || y > height) {
      clamped++;
      x = x < 0 ? 0 : x > width ? width : x;
      y = y < 0 ? 0 : y > height ? height : y;
    }
    out[2 * k] = x;
    out[2 * k + 1] = y;
    k++;
  }
  if (k < 2) {
    throw new SketchExpressError(
      `${name}: needs at least 2 points with finite coordinates, got ${k}` + (dropped ? ` (${dropped} dropped as non-finite)` : ''),
    );
  }
  const reversed = out[2 * (k - 1)] < out[0] - 0.01 * width;
  if (reversed) reversePoints(out, k);
  stats.count = k;
  stats.reversed = reversed;
  stats.clamped = clamped;
  stats.dropped = dropped;
  return stats;
}

/** Reverses the first `count` flat x,y points of p in place. */
export function reversePoints(p: Float64Array, count = p.length / 2): void {
  for (let i = 0, j = count - 1; i < j; i++, j--) {
    const x = p[2 * i];
    const y = p[2 * i + 1];
    p[2 * i] = p[2 * j];
    p[2 * i + 1] = p[2 * j + 1];
    p[2 * j] = x;
    p[2 * j + 1] = y;
  }
}
