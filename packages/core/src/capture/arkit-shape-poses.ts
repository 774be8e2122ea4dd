import { SketchExpressError } from '../errors.ts';
import type { Pose } from '../pose/pose.ts';
import type { CaptureRig } from './capture-rig.ts';
import { captureToAnimation, type CaptureSolver } from './capture-to-animation.ts';
import { ARKIT_SHAPES, type FaceCapture } from './face-capture.ts';

/**
 * The 52 ARKit blendshapes as poses, named after them (beyond the paper: a bone rig gets the
 * face-tracking standard's shapes — `sketch-express shapes --arkit`, the app's *+ ARKit 52*):
 * each read as curves on a character that has them as morph targets (`rig`), through
 * captureToAnimation of a capture holding one shape at weight 1 per second. The eyeLook shapes are
 * where the eyes look: their poses carry a gaze and leave the canvases at their neutral curves.
 * The solver is left at rest.
 */
export function arkitShapePoses(rig: CaptureRig, solver: CaptureSolver): Pose[] {
  const n = ARKIT_SHAPES.length;
  const weights = new Float32Array(n * n);
  for (let i = 0; i < n; i++) weights[i * n + i] = 1;
  const capture: FaceCapture = { times: Float64Array.from({ length: n }, (_, i) => i), shapes: [...ARKIT_SHAPES], weights, fps: 1, ignored: [], clamped: 0 };
  const { animation } = captureToAnimation(capture, rig, solver, { fps: 1, interpolation: 'linear', name: 'arkit' });
  if (animation.keys.length !== n) throw new SketchExpressError(`reading the ARKit shapes gave ${animation.keys.length} poses, expected ${n}`);
  return animation.keys.map((k, i) => ({ ...k.pose, name: ARKIT_SHAPES[i] }));
}
