import type { Animation } from '../animation/animation.ts';
import { sampleAnimation, type AnimationSolver } from '../animation/sample-animation.ts';
import type { CaptureRig } from './capture-rig.ts';
import type { FaceCapture } from './face-capture.ts';
import { createBlendshapeFit, type FitBlendshapesOptions } from './fit-blendshapes.ts';
import { ARKIT_SHAPES } from './face-capture.ts';
import { GAZE_SHAPES, gazeWeights } from '../gaze/gaze.ts';
import { shapeKey } from '../blendshape/blendshape-head.ts';
import type { BlendshapeDriver } from '../blendshape/create-blendshape-driver.ts';

export interface AnimationToCaptureOptions extends FitBlendshapesOptions {
  /** Frames per second of the capture. Default: the animation's. */
  fps: number;
  /** Keys made on another rig are fitted to this setup first (transferPose). */
  transfer: boolean;
}

/**
 * The reverse of captureToAnimation: an animation (drawn or captured) as blendshape weights per
 * frame, for characters driven by ARKit coefficients (Live Link, VRM, game engines). Each frame is
 * solved on a character that has the blendshapes (sampleAnimation), and the weights that best
 * reproduce its joints' displacements are fitted (createBlendshapeFit). Only frames on the frame
 * grid are kept (an importer expects whole timecode frames); a last key between frames is held
 * on to the next one.
 *
 * With a `driver` (a head posed by blendshapes, whose setup is skin points), the weights are the
 * driver's — exactly what the head shows and its GLB animates — for its ARKit-named shapes,
 * written with the ARKit spelling (mouthSmile_L → mouthSmileLeft).
 */
export function animationToCapture(
  animation: Animation,
  solver: AnimationSolver & { restPositions: Float64Array },
  rig: CaptureRig,
  options: Partial<AnimationToCaptureOptions> = {},
  driver?: Pick<BlendshapeDriver, 'shapes' | 'update'>,
): FaceCapture {
  const fps = options.fps ?? animation.fps;
  const samples = sampleAnimation(animation, solver, { fps, transfer: options.transfer });
  const J = samples.jointNames.length;
  const fit = driver ? null : createBlendshapeFit(rig, options);
  const canonical = new Map(ARKIT_SHAPES.map((n) => [shapeKey(n), n]));
  // driver shapes → ARKit names (others, such as visemes, are not written)
  const columns = driver ? driver.shapes.map((n, i) => [i, canonical.get(shapeKey(n))] as const).filter((c): c is readonly [number, string] => !!c[1]) : [];
  const shapes = driver ? columns.map((c) => c[1]) : rig.shapes.slice();
  if (samples.gaze) for (const n of GAZE_SHAPES) if (!shapes.includes(n)) shapes.push(n);
  const S = shapes.length;
  const gazeColumns = GAZE_SHAPES.map((n, i) => [shapes.indexOf(n), i] as const);
  const g = new Float64Array(8);
  const frames: number[] = [];
  // Frames are k / fps; a key's own time (stored to the µs) stands in for the frame it is on.
  const onGrid = (t: number) => Math.abs(t * fps - Math.round(t * fps)) <= 2e-6 * fps;
  samples.timesSec.forEach((t, f) => { if (onGrid(t)) frames.push(f); });
  // The last key between two frames (a capture keyed at its own times) is held on to the next
  // frame, so the take ends on it rather than a frame before.
  const end = samples.timesSec.length - 1;
  const heldEnd = end > 0 && !onGrid(samples.timesSec[end]);
  if (heldEnd) frames.push(end);
  const times = new Float64Array(frames.length);
  const weights = new Float32Array(frames.length * S);
  const d = new Float64Array(3 * J);
  const w = new Float32Array(S);
  frames.forEach((f, r) => {
    if (driver) {
      const dw = driver.update(samples.positions.subarray(3 * J * f, 3 * J * (f + 1)), solver.restPositions);
      columns.forEach(([i], c) => (weights[r * S + c] = dw[i]));
    } else {
      for (let i = 0; i < 3 * J; i++) d[i] = samples.positions[3 * J * f + i] - solver.restPositions[i];
      fit!.fit(d, w);
      weights.set(w, r * S);
    }
    // where the eyes look: the gaze's own shapes, over what the fit made of the lids
    if (samples.gaze) {
      gazeWeights([samples.gaze[2 * f], samples.gaze[2 * f + 1]], g);
      gazeColumns.forEach(([c, i]) => (weights[r * S + c] = g[i]));
    }
    times[r] = (heldEnd && f === end ? Math.ceil(samples.timesSec[f] * fps) : Math.round(samples.timesSec[f] * fps)) / fps;
  });
  return { times, shapes, weights, fps, ignored: [], clamped: 0 };
}

/** Live Link Face's head and eye rotation columns, written as 0 (the curves do not move them). */
const ROTATIONS = ['HeadYaw', 'HeadPitch', 'HeadRoll', 'LeftEyeYaw', 'LeftEyePitch', 'LeftEyeRoll', 'RightEyeYaw', 'RightEyePitch', 'RightEyeRoll'];

/**
 * A face capture as a Live Link Face CSV: `Timecode,BlendShapeCount,<shapes in PascalCase>,…`,
 * one row per frame, timecodes HH:MM:SS:FF.mmm from 00:00:00:00 at the capture's rate (frames
 * rounded to the nearest), then the nine head and eye rotations as 0. parseFaceCapture reads it.
 */
export function serializeFaceCapture(capture: FaceCapture): string {
  const fps = capture.fps;
  const S = capture.shapes.length;
  const header = ['Timecode', 'BlendShapeCount', ...capture.shapes.map((s) => s[0].toUpperCase() + s.slice(1)), ...ROTATIONS];
  const zeros = ROTATIONS.map(() => '0').join(',');
  const lines = [header.join(',')];
  const pad = (n: number) => String(n).padStart(2, '0');
  for (let r = 0; r < capture.times.length; r++) {
    const frame = Math.round(capture.times[r] * fps);
    const sec = Math.floor(frame / fps);
    const ff = frame - sec * fps;
    const tc = `${pad(Math.floor(sec / 3600))}:${pad(Math.floor(sec / 60) % 60)}:${pad(sec % 60)}:${pad(Math.floor(ff))}.${String(Math.round((ff % 1) * 1000)).padStart(3, '0')}`;
    const row = [tc, String(S + ROTATIONS.length)];
    for (let s = 0; s < S; s++) row.push(String(Math.round(capture.weights[r * S + s] * 1e6) / 1e6));
    lines.push(`${row.join(',')},${zeros}`);
  }
  return lines.join('\n') + '\n';
}
