import { SketchExpressError } from '../errors.ts';
import type { EditPoints, ResampleMode } from './stroke.ts';

/**
 * Picks t edit points from a stroke of n ≥ 2 points (flat x,y).
 * - `index` (the paper's Eq. 1): ep_i = S(i·(n−1)/(t−1)); a fractional index is interpolated
 *   linearly between its two neighbouring samples. Spacing follows the drawing speed.
 * - `arclength`: ep_i is the point at arc-length fraction i/(t−1), evenly spaced along the
 *   stroke whatever the drawing speed. A stroke of zero length gives its first point.
 * For t = 1 the single edit point is S((n−1)/2) (index) or the point at half the length.
 * Any n ≥ 2 works for any t (Eq. 1's n > t is not needed). Writes into `out` when given;
 * `count` uses only the first count points of `points` (a reused buffer).
 */
export function resampleStroke(
  points: ArrayLike<number>,
  t: number,
  mode: ResampleMode = 'index',
  out?: EditPoints,
  count?: number,
): EditPoints {
  const n = count ?? points.length >> 1;
  if (n < 2 || (count === undefined && points.length % 2 !== 0) || 2 * n > points.length) {
    throw new SketchExpressError(`resampleStroke: a stroke needs at least 2 points, got ${count ?? points.length / 2}`);
  }
  if (!Number.isInteger(t) || t < 1) {
    throw new SketchExpressError(`resampleStroke: edit point count must be a positive integer, got ${t}`);
  }
  const result = out ?? new Float64Array(2 * t);
  if (result.length < 2 * t) {
    throw new SketchExpressError(`resampleStroke: out holds ${result.length / 2} points, need ${t}`);
  }
  if (mode === 'index') {
    for (let i = 0; i < t; i++) {
      const f = t === 1 ? (n - 1) / 2 : (i * (n - 1)) / (t - 1);
      writeAtIndex(points, n, f, result, i);
    }
    return result;
  }
  if (mode !== 'arclength') {
    throw new SketchExpressError(`resampleStroke: unknown mode "${String(mode)}", expected "index" or "arclength"`);
  }
  let total = 0;
  for (let k = 1; k < n; k++) total += segmentLength(points, k);
  let k = 1; // current segment is [k-1, k]
  let before = 0; // arc length at point k-1
  for (let i = 0; i < t; i++) {
    const target = t === 1 ? total / 2 : i === t - 1 ? total : (total * i) / (t - 1);
    let seg = segmentLength(points, k);
    while (k < n - 1 && before + seg < target) {
      before += seg;
      k++;
      seg = segmentLength(points, k);
    }
    const f = seg > 0 ? Math.min(1, Math.max(0, (target - before) / seg)) : 0;
    writeAtIndex(points, n, k - 1 + f, result, i);
  }
  return result;
}

function segmentLength(p: ArrayLike<number>, k: number): number {
  return Math.hypot(p[2 * k] - p[2 * k - 2], p[2 * k + 1] - p[2 * k - 1]);
}

function writeAtIndex(p: ArrayLike<number>, n: number, f: number, out: Float64Array, i: number): void {
  const k = Math.min(Math.floor(f), n - 2);
  const a = f - k;
  out[2 * i] = p[2 * k] + (p[2 * k + 2] - p[2 * k]) * a;
  out[2 * i + 1] = p[2 * k + 1] + (p[2 * k + 3] - p[2 * k + 1]) * a;
}
