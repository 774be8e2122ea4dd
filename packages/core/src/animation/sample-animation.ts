import { SketchExpressError } from '../errors.ts';
import type { CanvasPose } from '../pose/pose.ts';
import type { Solver } from '../solver/create-solver.ts';
import { MAX_ANIMATION_FPS, MAX_ANIMATION_FRAMES, type Animation } from './animation.ts';
import type { Keyframe } from './keyframe.ts';
import { samplePose, type NeutralCanvas } from './sample-pose.ts';
import { transferPose } from '../retarget/transfer-pose.ts';

/** What sampling needs from a solver (createSolver's Solver has it all). */
export type AnimationSolver = Pick<Solver, 'setup' | 'jointNames' | 'positions' | 'reset' | 'loadPose' | 'solve' | 'neutralEditPoints' | 'getCanvasOptions'>;

export interface SampleAnimationOptions {
  /** Overrides the animation's fps. */
  fps: number;
  /** Keys made on another rig are fitted to this setup first (transferPose). */
  transfer: boolean;
}

export interface AnimationSamples {
  fps: number;
  /** Sample times in seconds, increasing: every frame k / fps from 0 to the last key, plus every key's own time. */
  timesSec: Float64Array;
  /** The solver's joints, in its order. */
  jointNames: readonly string[];
  /** Solved world positions, frame-major: positions[3 * (f * jointNames.length + j) + axis]. */
  positions: Float64Array;
  /** Where the eyes look at each sample, [x, y] per sample (Gaze), or null when no key has a gaze. */
  gaze: Float64Array | null;
  /**
   * The animation is stepped: each sample holds until the next (a player must not blend between
   * them; glTF writes STEP samplers). Every key's time is a sample, so the steps fall on the keys.
   */
  step: boolean;
  /** The sound the animation was made to (Animation.sound) and when it starts: the clip writers put them in the clip's extras. */
  sound?: string;
  soundStart?: number;
}

/**
 * Neutral canvases of the solver's character at the setup's d (the solver is reset first, since
 * neutral edit points depend on the window, which a loaded pose's d changes).
 */
export function neutralCanvasOf(solver: AnimationSolver): NeutralCanvas {
  solver.reset();
  const neutral = new Map<string, CanvasPose>();
  for (const c of solver.setup.canvases) {
    const ep = solver.neutralEditPoints(c.id);
    const o = solver.getCanvasOptions(c.id);
    const editPoints: [number, number][] = [];
    for (let i = 0; i < ep.length; i += 2) editPoints.push([ep[i] / c.width, ep[i + 1] / c.height]);
    neutral.set(c.id, { editPoints, d: [o.dx, o.dy], setupD: [c.dx, c.dy], z: o.z, neutral: editPoints.map(([u, v]) => [u, v] as [number, number]) });
  }
  return (id) => neutral.get(id) ?? null;
}

/**
 * Times at which an animation is sampled: k / fps for k = 0 … ⌊last key time · fps⌋, with each
 * key's exact time merged in (replacing a frame within 1 µs of it), so a player interpolating
 * linearly between samples still shows every key pose exactly.
 */
export function animationSampleTimes(animation: Pick<Animation, 'keys' | 'fps'>, fps = animation.fps): Float64Array {
  if (!(Number.isFinite(fps) && fps > 0 && fps <= MAX_ANIMATION_FPS)) {
    throw new SketchExpressError(`fps must be a number > 0 and ≤ ${MAX_ANIMATION_FPS}, got ${fps}`);
  }
  if (animation.keys.length === 0) throw new SketchExpressError('the animation has no keys');
  const eps = 1e-6;
  const end = animation.keys[animation.keys.length - 1].timeSec;
  const frames = Math.floor(end * fps + eps) + 1;
  if (frames > MAX_ANIMATION_FRAMES) {
    throw new SketchExpressError(`the animation lasts ${end} s: ${frames} frames at ${fps} fps; the limit is ${MAX_ANIMATION_FRAMES} frames`);
  }
  const out: number[] = [];
  let k = 0;
  for (let f = 0; f < frames; f++) {
    let t = f / fps;
    while (k < animation.keys.length && animation.keys[k].timeSec < t - eps) out.push(animation.keys[k++].timeSec);
    if (k < animation.keys.length && Math.abs(animation.keys[k].timeSec - t) <= eps) t = animation.keys[k++].timeSec;
    out.push(t);
  }
  while (k < animation.keys.length) out.push(animation.keys[k++].timeSec);
  return Float64Array.from(out);
}

/**
 * Samples an animation on one character: at each sample time the pose is interpolated in stroke
 * space (samplePose, with the character's neutral canvases for keys that lack one) and solved.
 * Every key is checked against the solver's setup first; an error names the key
 * (`keys[2].pose: the pose has canvases this setup lacks: "nose"`). Leaves the solver reset.
 */
export function sampleAnimation(animation: Animation, solver: AnimationSolver, options: Partial<SampleAnimationOptions> = {}): AnimationSamples {
  const fps = options.fps ?? animation.fps;
  const timesSec = animationSampleTimes(animation, fps);
  if (options.transfer) {
    solver.reset();
    const fitted = animation.keys.map((k, i) => {
      try {
        return { ...k, pose: transferPose(k.pose, solver).pose };
      } catch (e) {
        if (!(e instanceof SketchExpressError)) throw e;
        throw new SketchExpressError(`keys[${i}].pose: ${e.message}`);
      }
    });
    animation = { ...animation, keys: fitted };
  }
  animation.keys.forEach((k, i) => {
    try {
      solver.loadPose(k.pose);
    } catch (e) {
      if (!(e instanceof SketchExpressError)) throw e;
      throw new SketchExpressError(`keys[${i}].pose: ${e.message}`);
    }
  });
  const neutral = neutralCanvasOf(solver);
  // Every key gets every animated canvas (its own, else the neutral one), which is what
  // samplePose would look up anyway; then each frame needs only the ≤ 4 keys around it, so a
  // long animation costs O(frames + keys), not O(frames · keys).
  const ids = new Set<string>();
  for (const k of animation.keys) for (const id of Object.keys(k.pose.canvases)) ids.add(id);
  const keys: Keyframe[] = animation.keys.map((k) => {
    const canvases: Record<string, CanvasPose> = {};
    for (const id of ids) {
      const c = k.pose.canvases[id] ?? neutral(id);
      if (c) canvases[id] = c;
    }
    return { timeSec: k.timeSec, pose: { ...k.pose, canvases } };
  });
  const J = solver.jointNames.length;
  const positions = new Float64Array(3 * J * timesSec.length);
  const gaze = animation.keys.some((k) => k.pose.gaze) ? new Float64Array(2 * timesSec.length) : null;
  let seg = 0;
  for (let f = 0; f < timesSec.length; f++) {
    const t = timesSec[f];
    while (seg < keys.length - 2 && t >= keys[seg + 1].timeSec) seg++;
    const window = keys.slice(Math.max(0, seg - 1), Math.min(keys.length, seg + 3));
    const sample = samplePose(window, t, animation.interpolation, neutral);
    solver.loadPose(sample);
    solver.solve();
    positions.set(solver.positions.subarray(0, 3 * J), 3 * J * f);
    if (gaze && sample.gaze) gaze.set(sample.gaze, 2 * f);
  }
  solver.reset();
  solver.solve();
  return { fps, timesSec, jointNames: solver.jointNames, positions, gaze, step: animation.interpolation === 'step', ...(animation.sound ? { sound: animation.sound, soundStart: animation.soundStart ?? 0 } : {}) };
}
