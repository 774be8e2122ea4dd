import { SketchExpressError } from '../errors.ts';
import { resampleStroke } from '../stroke/resample-stroke.ts';

/**
 * Transfer across rigs (beyond the paper; its future work: "transferring strokes to different
 * rigs"): the edit points of a canvas drawn on one rig, for the canvas of the same id on a rig
 * with another number of joints there. What carries over is the drawing's displacement from the
 * source's neutral curve: Δ_i = ep_i − neutral_i, resampled to the target's joint count with the
 * paper's Eq. 1 (index mode, fractional indices linear between neighbours; one source point moves
 * every target point alike), then added to the target's neutral curve. So the neutral curve gives
 * the target's rest face exactly, and a smile stays a smile whatever the joint counts.
 *
 * All arrays are flat (u, v) pairs in the same units (canvas-normalised, or canvas pixels of
 * canvases of the same size). `editPoints` and `sourceNeutral` have the same length; the result
 * has `targetNeutral`'s length (written into `out` when given).
 */
export function transferEditPoints(
  editPoints: ArrayLike<number>,
  sourceNeutral: ArrayLike<number>,
  targetNeutral: ArrayLike<number>,
  out: Float64Array = new Float64Array(targetNeutral.length),
): Float64Array {
  const n = editPoints.length >> 1;
  const k = targetNeutral.length >> 1;
  if (n < 1 || editPoints.length % 2 !== 0) throw new SketchExpressError(`transferEditPoints: expected flat u,v pairs, got ${editPoints.length} numbers`);
  if (sourceNeutral.length !== editPoints.length) {
    throw new SketchExpressError(`transferEditPoints: the source neutral curve has ${sourceNeutral.length >> 1} points for ${n} edit points`);
  }
  if (k < 1 || targetNeutral.length % 2 !== 0) throw new SketchExpressError(`transferEditPoints: the target neutral curve needs at least one u,v pair, got ${targetNeutral.length} numbers`);
  if (out.length < 2 * k) throw new SketchExpressError(`transferEditPoints: out holds ${out.length >> 1} points, need ${k}`);
  const delta = new Float64Array(Math.max(2 * n, 4));
  for (let i = 0; i < 2 * n; i++) delta[i] = editPoints[i] - sourceNeutral[i];
  if (n === 1) {
    // one source point: the same displacement for every target point (a stroke of two equal points)
    delta[2] = delta[0];
    delta[3] = delta[1];
  }
  resampleStroke(delta, k, 'index', out, Math.max(n, 2));
  for (let i = 0; i < 2 * k; i++) out[i] += targetNeutral[i];
  return out;
}
