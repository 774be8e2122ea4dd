import { ANIMATION_FORMAT, MAX_ANIMATION_KEYS, MAX_ANIMATION_SECONDS, type Animation } from '../animation/animation.ts';
import type { Interpolation, Keyframe } from '../animation/keyframe.ts';
import { reduceKeys } from '../animation/reduce-keys.ts';
import { SketchExpressError } from '../errors.ts';
import { GAZE_SHAPES, gazeFromWeights } from '../gaze/gaze.ts';
import { mapFromWindow } from '../mapping/map-to-window.ts';
import { POSE_FORMAT, type CanvasPose, type Pose } from '../pose/pose.ts';
import type { Solver } from '../solver/create-solver.ts';
import { computeDeformationWindow } from '../window/deformation-window.ts';
import type { CaptureRig } from './capture-rig.ts';
import type { FaceCapture } from './face-capture.ts';

export type CaptureSolver = Pick<
  Solver,
  'setup' | 'jointNames' | 'restPositions' | 'restNormals' | 'positions' | 'collided' | 'getCanvasOptions' | 'neutralEditPoints' | 'loadPose' | 'solve' | 'reset'
>;

export interface CaptureToAnimationOptions {
  /** Key rate of the animation (the capture is resampled to it). Default 30. */
  fps: number;
  name: string;
  interpolation: Interpolation;
  /** A canvas whose d is too small for the capture's motion gets that motion plus this fraction. Default 0.1. */
  margin: number;
  /**
   * Corrections per key for Z-tangent canvases (default 2): the ray along the tilted rest normal
   * lands a little off the stroke's X, Y, so each key is solved and its edit points moved by the
   * remaining X, Y error (joints stopped by a collision are left alone).
   */
  refine: number;
  /**
   * Key reduction: keys that linear interpolation of the keys kept around them reproduces within
   * this much (any edit point, any canvas, in canvas units: 0.002 = 0.2 % of the canvas) are
   * dropped (Ramer–Douglas–Peucker over time). 0 (default) keeps a key per frame.
   */
  tolerance: number;
  /**
   * Temporal smoothing of the capture before it is keyed: a Gaussian of this standard deviation
   * in seconds over each blendshape's weights (face tracking jitters). 0 (default): none.
   */
  smooth: number;
}

export interface CaptureConversion {
  animation: Animation;
  /** Captured shapes the character has as morph targets (they drive the curves)… */
  used: string[];
  /** …and those it lacks (their columns have no effect). */
  missing: string[];
  /** Canvases the capture moves (the others stay at rest and are left out of the poses). */
  canvases: string[];
  /** Canvases whose d was widened so that no edit point leaves its canvas: the d used. */
  widened: Record<string, [number, number]>;
}

/** A joint moving less than this (model units) in the whole capture leaves its canvas at rest. */
const STILL = 1e-5;

/**
 * Maps a face capture to the curves (the paper's future work: motion capture → strokes →
 * retargeting). For each key time the capture's blendshape weights (linearly resampled) move
 * each joint's skin point to rest + Σ weight · delta (the character's own morph targets, read
 * at the joints: CaptureRig); the stroke that puts the joint there is read back through the
 * deformation window (the inverse of Stage 1). Tangent and none canvases take the target's X, Y
 * (tangent ones then corrected by solving, see `refine`); a normal canvas takes its displacement
 * along the joint's rest normal, as the vertical offset castZNormal reads. Z is the method's:
 * the skin's at the new X, Y, not the blendshape's. The result is an ordinary animation in
 * stroke space: solving it gives the capture on this character, and it retargets to any other
 * like a drawn one. The solver is left at rest.
 */
export function captureToAnimation(
  capture: FaceCapture,
  rig: CaptureRig,
  solver: CaptureSolver,
  options: Partial<CaptureToAnimationOptions> = {},
): CaptureConversion {
  const fps = options.fps ?? 30;
  const margin = options.margin ?? 0.1;
  const refine = options.refine ?? 2;
  if (!(fps > 0 && fps <= 1000)) throw new SketchExpressError(`fps must be in (0, 1000], got ${fps}`);
  // Key reduction keeps what linear blending reproduces; held (stepped) keys would lose the rest.
  if (options.interpolation === 'step' && options.tolerance) throw new SketchExpressError('fewer keys (a tolerance) needs linear or smooth interpolation; a stepped capture keeps a key per frame');
  const J = solver.jointNames.length;
  if (rig.deltas.length !== rig.shapes.length * 3 * J) {
    throw new SketchExpressError(`the capture rig has ${rig.deltas.length} delta values; expected ${rig.shapes.length} shapes × ${J} joints × 3`);
  }
  const rigIndex = new Map(rig.shapes.map((s, i) => [s.toLowerCase(), i]));
  const used: string[] = [];
  const missing: string[] = [];
  const pairs: [number, number][] = []; // capture column, rig shape
  // Where the eyes look goes to the keys' gaze, not to the curves (a character shows it by its
  // own eye shapes, so the lids' share of eyeLook* is not counted twice).
  const gazeColumn = new Map<string, number>();
  capture.shapes.forEach((s, c) => {
    if ((GAZE_SHAPES as readonly string[]).includes(s)) {
      gazeColumn.set(s, c);
      used.push(s);
      return;
    }
    const r = rigIndex.get(s.toLowerCase());
    if (r === undefined) missing.push(s);
    else {
      used.push(s);
      pairs.push([c, r]);
    }
  });
  if (!pairs.length && !gazeColumn.size) {
    throw new SketchExpressError(
      `none of the capture's ${capture.shapes.length} blendshapes is a morph target of this character` +
        (rig.shapes.length ? ` (it has ${rig.shapes.slice(0, 5).join(', ')}${rig.shapes.length > 5 ? ', …' : ''})` : ' (it has no named morph targets)'),
    );
  }

  if (options.smooth !== undefined && !(options.smooth >= 0 && options.smooth <= 10)) throw new SketchExpressError(`smooth must be 0 … 10 seconds, got ${options.smooth}`);
  if (options.tolerance !== undefined && !(options.tolerance >= 0 && options.tolerance < 1)) throw new SketchExpressError(`tolerance must be in [0, 1) of a canvas, got ${options.tolerance}`);
  const weights = options.smooth ? smoothWeights(capture, options.smooth) : capture.weights;
  const frames = capture.times.length;
  const duration = capture.times[frames - 1];
  // (counted before any key is made: a capture of 1e7 s at 30 fps is no array to build)
  if (duration > MAX_ANIMATION_SECONDS) {
    throw new SketchExpressError(`the capture lasts ${duration.toFixed(1)} s; an animation lasts at most ${MAX_ANIMATION_SECONDS} s: cut the capture`);
  }
  const last = Math.floor(duration * fps + 1e-9);
  const count = last + 1 + (duration - last / fps > 1e-4 ? 1 : 0);
  if (count > MAX_ANIMATION_KEYS) {
    throw new SketchExpressError(`the capture lasts ${duration.toFixed(1)} s: ${count} keys at ${fps} fps, more than the ${MAX_ANIMATION_KEYS} an animation may have; use a lower fps (${Math.floor((MAX_ANIMATION_KEYS - 1) / duration)} or less)`);
  }
  const times: number[] = [];
  for (let i = 0; i <= last; i++) times.push(i / fps);
  if (count > last + 1) times.push(duration);

  // Window-space X, Y of every joint at every key, and which joints move at all.
  const S = capture.shapes.length;
  const rest = solver.restPositions;
  const normals = solver.restNormals;
  const zOf = new Map(solver.setup.canvases.map((c) => [c.id, solver.getCanvasOptions(c.id)]));
  const normalJoint = new Uint8Array(J);
  const jointOf = new Map(solver.jointNames.map((n, i) => [n, i]));
  for (const c of solver.setup.canvases) if (zOf.get(c.id)!.z === 'normal') for (const n of c.jointNames) normalJoint[jointOf.get(n)!] = 1;
  const xy = new Float64Array(times.length * 2 * J);
  const travel = new Float64Array(J);
  const w = new Float64Array(S);
  const target = [0, 0, 0];
  let f = 0;
  const gazes: [number, number][] = [];
  for (let k = 0; k < times.length; k++) {
    const t = times[k];
    while (f + 1 < frames - 1 && capture.times[f + 1] <= t) f++;
    const t0 = capture.times[f];
    const t1 = frames > 1 ? capture.times[f + 1] : t0;
    const a = t1 > t0 ? Math.min(1, Math.max(0, (t - t0) / (t1 - t0))) : 0;
    for (let s = 0; s < S; s++) {
      const w0 = weights[f * S + s];
      w[s] = frames > 1 ? w0 + a * (weights[(f + 1) * S + s] - w0) : w0;
    }
    if (gazeColumn.size) {
      const [gx, gy] = gazeFromWeights((shape) => { const c = gazeColumn.get(shape); return c === undefined ? 0 : w[c]; });
      gazes.push([round(gx), round(gy)]);
    }
    for (let j = 0; j < J; j++) {
      target[0] = rest[3 * j];
      target[1] = rest[3 * j + 1];
      target[2] = rest[3 * j + 2];
      for (const [c, r] of pairs) {
        const weight = w[c];
        if (weight === 0) continue;
        const o = (r * J + j) * 3;
        target[0] += weight * rig.deltas[o];
        target[1] += weight * rig.deltas[o + 1];
        target[2] += weight * rig.deltas[o + 2];
      }
      const dx = target[0] - rest[3 * j], dy = target[1] - rest[3 * j + 1], dz = target[2] - rest[3 * j + 2];
      travel[j] = Math.max(travel[j], Math.sqrt(dx * dx + dy * dy + dz * dz));
      const o = (k * J + j) * 2;
      if (normalJoint[j]) {
        xy[o] = rest[3 * j];
        xy[o + 1] = rest[3 * j + 1] + dx * normals[3 * j] + dy * normals[3 * j + 1] + dz * normals[3 * j + 2];
      } else {
        xy[o] = target[0];
        xy[o + 1] = target[1];
      }
    }
  }

  // Per moving canvas: the d that keeps every key's edit points on the canvas.
  interface Plan { id: string; joints: number[]; names: string[]; window: ReturnType<typeof computeDeformationWindow>; d: [number, number]; setupD: [number, number]; z: CanvasPose['z']; neutral: [number, number][] }
  const plans: Plan[] = [];
  const widened: Record<string, [number, number]> = {};
  for (const c of solver.setup.canvases) {
    const joints = c.jointNames.map((n) => jointOf.get(n)!);
    if (!joints.some((j) => travel[j] > STILL)) continue;
    const opts = zOf.get(c.id)!;
    const restXY = new Float64Array(3 * joints.length);
    joints.forEach((j, i) => restXY.set(rest.subarray(3 * j, 3 * j + 3), 3 * i));
    const box = computeDeformationWindow(restXY, 0, 0);
    let needX = 0, needY = 0;
    for (let k = 0; k < times.length; k++) {
      for (const j of joints) {
        const o = (k * J + j) * 2;
        needX = Math.max(needX, box.min[0] - xy[o], xy[o] - box.max[0]);
        needY = Math.max(needY, box.min[1] - xy[o + 1], xy[o + 1] - box.max[1]);
      }
    }
    const d: [number, number] = [Math.max(opts.dx, needX * (1 + margin)), Math.max(opts.dy, needY * (1 + margin))];
    if (d[0] > opts.dx || d[1] > opts.dy) widened[c.id] = d;
    const nPx = solver.neutralEditPoints(c.id, d);
    const neutral: [number, number][] = joints.map((_, i) => [round(nPx[2 * i] / c.width), round(nPx[2 * i + 1] / c.height)]);
    plans.push({ id: c.id, joints, names: [...c.jointNames], window: computeDeformationWindow(restXY, d[0], d[1]), d, setupD: [c.dx, c.dy], z: opts.z, neutral });
  }

  const keys: Keyframe[] = [];
  const pair = new Float64Array(2);
  const uv = new Float64Array(2);
  const goal = xy.slice();
  const poseAt = (k: number): Pose => {
    const canvases: Record<string, CanvasPose> = {};
    for (const p of plans) {
      const editPoints: [number, number][] = p.joints.map((j) => {
        const o = (k * J + j) * 2;
        pair[0] = xy[o];
        pair[1] = xy[o + 1];
        mapFromWindow(pair, 1, 1, p.window, uv);
        // (within the canvas's size beyond its edges, the range a pose may hold: a capture past it is held there)
        return [round(Math.min(2, Math.max(-1, uv[0]))), round(Math.min(2, Math.max(-1, uv[1])))];
      });
      canvases[p.id] = { editPoints, d: p.d, setupD: p.setupD, z: p.z, neutral: p.neutral, joints: p.names };
    }
    return { format: POSE_FORMAT, version: 1, name: '', canvases };
  };
  const tangent = plans.filter((p) => p.z === 'tangent');
  for (let k = 0; k < times.length; k++) {
    let pose = poseAt(k);
    for (let pass = 0; pass < refine && tangent.length; pass++) {
      solver.loadPose(pose);
      solver.solve();
      for (const p of tangent) {
        for (const j of p.joints) {
          if (solver.collided[j]) continue;
          const o = (k * J + j) * 2;
          xy[o] += goal[o] - solver.positions[3 * j];
          xy[o + 1] += goal[o + 1] - solver.positions[3 * j + 1];
        }
      }
      pose = poseAt(k);
    }
    if (gazes.length) pose.gaze = gazes[k];
    keys.push({ timeSec: round(times[k]), pose });
  }
  if (refine && tangent.length) solver.reset();
  const kept = options.tolerance ? reduceKeys(keys, options.tolerance) : keys;
  const animation: Animation = {
    format: ANIMATION_FORMAT,
    version: 1,
    name: options.name ?? '',
    fps,
    interpolation: options.interpolation ?? 'linear',
    keys: kept,
  };
  return { animation, used, missing, canvases: plans.map((p) => p.id), widened };
}

/** Each shape's weights blurred over time by a Gaussian of `sigma` seconds (cut at 3 sigma). */
function smoothWeights(capture: FaceCapture, sigma: number): Float32Array {
  const { times, weights } = capture;
  const S = capture.shapes.length;
  const n = times.length;
  const out = new Float32Array(weights.length);
  let lo = 0;
  let hi = 0;
  for (let i = 0; i < n; i++) {
    while (times[i] - times[lo] > 3 * sigma) lo++;
    while (hi + 1 < n && times[hi + 1] - times[i] <= 3 * sigma) hi++;
    let sum = 0;
    for (let j = lo; j <= hi; j++) {
      const g = Math.exp(-((times[j] - times[i]) ** 2) / (2 * sigma * sigma));
      sum += g;
      for (let s = 0; s < S; s++) out[i * S + s] += g * weights[j * S + s];
    }
    for (let s = 0; s < S; s++) out[i * S + s] /= sum;
  }
  return out;
}

/** Six decimals: a millionth of a canvas (nanometres on a face) keeps the files small. */
function round(v: number): number {
  return Math.round(v * 1e6) / 1e6;
}
