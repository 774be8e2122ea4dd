import type { Setup } from './setup.ts';

/**
 * Above this share of the face's size, a canvas's d is taken for a setup made in smaller units
 * (centimetres on a model in metres): the bundled setup's d are 2–20 % of its faces, and the
 * auto-setup's at most about a third.
 */
const D_TOO_LARGE = 1.5;
/** Below this share of the face's size for every canvas, a setup made in larger units (metres on a model in millimetres or centimetres). */
const D_TOO_SMALL = 0.002;

/**
 * Says, in one sentence, when a setup's deformation windows (its d) look made for a model in other
 * units than the one it is used on — a d larger than the whole face, or every d under a
 * five-hundredth of it — or null when they fit. `faceSize` is the diagonal of the setup joints'
 * rest bounds on that model, in its units; a setup of fewer than three canvases spans too little
 * of a face to tell, and is not judged. The setup still works (strokes move the joints, too
 * much or too little); the sentence is a warning, never an error.
 */
export function checkSetupScale(setup: Setup, faceSize: number): string | null {
  const ds = setup.canvases.map((c) => ({ id: c.id, d: Math.max(c.dx, c.dy) }));
  if (ds.length < 3 || !(faceSize > 0)) return null;
  const sorted = [...ds].sort((a, b) => a.d - b.d);
  const median = sorted[sorted.length >> 1];
  const largest = sorted[sorted.length - 1];
  const f = (v: number) => Number(v.toPrecision(3));
  const tail = `was it made for a model in other units? Scale its d (and collision distances) by the ratio of the units, or make one for this model with the auto-setup`;
  if (median.d > D_TOO_LARGE * faceSize) {
    return `the setup's d (canvas "${median.id}": ${f(median.d)}) is ${f(median.d / faceSize)} times the face's size on this model (${f(faceSize)} model units): ${tail}`;
  }
  if (largest.d > 0 && largest.d < D_TOO_SMALL * faceSize) {
    return `the setup's largest d (canvas "${largest.id}": ${f(largest.d)}) is 1/${f(faceSize / largest.d)} of the face's size on this model (${f(faceSize)} model units), too small for strokes to move the joints visibly: ${tail}`;
  }
  return null;
}
