import { SketchExpressError } from '../errors.ts';
import { EDIT_POINT_MAX, EDIT_POINT_MIN } from '../pose/parse-pose.ts';
import { resolveCollision, type CollisionOptions } from '../collision/resolve-collision.ts';
import { clampJointToCurveSide, restSide } from '../collision/stop-at-curve.ts';
import { startsInside } from '../collision/starts-inside.ts';
import { castZNormal, castZTangent, type SlideSurfaces } from '../mapping/cast-z-tangent.ts';
import { computeJointFrame, type JointFrame } from '../mapping/joint-frame.ts';
import { mapFromWindow, mapToWindow } from '../mapping/map-to-window.ts';
import { applyJointLimit, limitScale } from '../limit/apply-joint-limit.ts';
import { keepJointSpacing } from '../limit/keep-joint-spacing.ts';
import type { Surface } from '../ray/surface.ts';
import type { Canvas, Setup, ZMode } from '../setup/setup.ts';
import { checkSetupScale } from '../setup/check-setup-scale.ts';
import { repairStrokeInto, type StrokeRepairStats } from '../stroke/repair-stroke.ts';
import { resampleStroke } from '../stroke/resample-stroke.ts';
import type { ResampleMode } from '../stroke/stroke.ts';
import { transferPose, type PoseTransferReport } from '../retarget/transfer-pose.ts';
import { computeDeformationWindow, type DeformationWindow } from '../window/deformation-window.ts';
import { POSE_FORMAT, type Pose } from '../pose/pose.ts';
import { poseD } from '../pose/pose-d.ts';
import type { Vec3 } from '../math.ts';

/** Steps of the surface path when a collider stop must be confirmed (see collideAlongPath). */
const PATH_STEPS = 8;
/** d may be at most this many times the larger of the face's size and the canvas's setup d. */
const MAX_D_TIMES = 1000;
const NO_SURFACES: readonly Surface[] = [];

export type RestJoints = Record<string, ArrayLike<number>> | Map<string, ArrayLike<number>>;

export interface SolverInput {
  setup: Setup;
  /** Rest world position of every joint the setup names (more are fine). */
  restJoints: RestJoints;
  /** The reference mesh: an untouched rest copy of the skin, world space. */
  skin: Surface;
  /** Collider meshes by name (eyeballs, teeth), world space, rest. */
  colliders?: Record<string, Surface>;
}

export interface SolverOptions {
  resample: ResampleMode;
  /** Overrides every canvas's mode when set (CLI --z). */
  z: ZMode | null;
  /** Overrides every canvas's collision switch when set (CLI --collisions). */
  collisions: boolean | null;
  /** false = ignore every canvas's `<limit>` (CLI --limits off). */
  limits: boolean;
}

export const SOLVE_DEFAULTS: SolverOptions = { resample: 'index', z: null, collisions: null, limits: true };

export interface CanvasOptions {
  dx: number;
  dy: number;
  z: ZMode;
  collisions: boolean;
  /** Whether the canvas's `<limit>` applies (it has none: no effect). */
  limits: boolean;
}

interface CanvasState {
  canvas: Canvas;
  joints: Int32Array;
  rest: Float64Array;
  editPoints: Float64Array;
  active: boolean;
  dirty: boolean;
  /** Set during solve(): dirty, or the canvas it stops at moved. */
  moved: boolean;
  options: CanvasOptions;
  window: DeformationWindow;
  mapped: Float64Array;
  /** Scratch of the limit stage: X before the spacing, and keepJointSpacing's 3 per joint. */
  unlimitedX: Float64Array;
  limitScratch: Float64Array;
  /** Per joint, the colliders it keeps out of (the canvas's, less any it sits inside at rest). */
  colliders: Surface[][];
  /** Collision distance and height, as resolveCollision takes them (built once: no allocation per event). */
  collision: CollisionOptions;
  /** Per joint, its colliders and the collision distance, as castZTangent slides over them. */
  slide: SlideSurfaces[];
  /** How errors name a stroke on this canvas (built once, not per event). */
  strokeName: string;
  /** The canvas this one stops at (setup stopAt), its joints left to right, and each joint's rest side of it. */
  stopAt: CanvasState | null;
  sides: Int8Array;
  /**
   * Its joints as solveCanvas left them, before the stop at the other canvas (x,y,z and the
   * collided flag per joint): when only the other canvas moved, the stop is applied again to
   * these instead of solving this canvas again (same result, a fraction of the ray casts).
   */
  unstopped: Float64Array;
  unstoppedCollided: Uint8Array;
}

export interface Solver {
  readonly setup: Setup;
  /** Every joint of the setup, in setup order (canvas by canvas). */
  readonly jointNames: readonly string[];
  /** Solved world positions, x,y,z per joint in jointNames order; valid after solve(). */
  readonly positions: Float64Array;
  /** Rest world positions in the same order. */
  readonly restPositions: Float64Array;
  /** Rest outward skin normal at each joint (Z-normal moves along it), x,y,z in jointNames order. */
  readonly restNormals: Float64Array;
  /**
   * The skin point under each joint at rest, x,y,z in jointNames order: where Stage 2's rest ray
   * meets the skin (rest − n · offset), the point a joint follows on the skin. For a joint on the
   * skin it is the joint; for one under a layer (a lid bone outside an eyeball modelled in the
   * skin) it is that layer, not the closest skin (the eyeball). A face capture reads its shapes
   * there.
   */
  readonly restSkinPoints: Float64Array;
  /** 1 where the last solve stopped the joint at a collision. */
  readonly collided: Uint8Array;
  /** 1 where the last solve held the joint back at its canvas's limit (setup `<limit>`). */
  readonly limited: Uint8Array;
  /** Face size used for automatic distances: diagonal of the box around all setup joints. */
  readonly faceSize: number;
  /** Problems that did not stop the solver (e.g. a collider mesh this character lacks). */
  readonly warnings: readonly string[];
  /** What the solver adapted that is no problem (a joint inside a collider at rest does not collide with it). */
  readonly notes: readonly string[];
  jointIndex(name: string): number;
  window(canvasId: string): DeformationWindow;
  /**
   * Edit points (canvas px, flat x,y) that give the rest face: the neutral curve, for the
   * canvas's current d, or for `d` when given.
   */
  neutralEditPoints(canvasId: string, d?: readonly [number, number]): Float64Array;
  /** Resamples a stroke (canvas px, flat x,y; repaired first) into the canvas's edit points. */
  setStroke(canvasId: string, points: ArrayLike<number>, mode?: ResampleMode): StrokeRepairStats;
  /** Sets edit points directly (canvas px); null puts the canvas back to rest. */
  setEditPoints(canvasId: string, editPoints: ArrayLike<number> | null): void;
  getEditPoints(canvasId: string): Float64Array | null;
  setCanvasOptions(canvasId: string, options: Partial<CanvasOptions>): void;
  getCanvasOptions(canvasId: string): CanvasOptions;
  /** Re-solves the canvases changed since the last call. Returns how many were solved. */
  solve(): number;
  /** Every canvas back to rest, options back to the setup's. */
  reset(): void;
  getPose(name?: string): Pose;
  /**
   * Replaces every canvas's state from a pose; canvases the pose lacks return to rest. By default
   * the pose must fit the setup (its canvases exist, one edit point per joint). With `transfer`,
   * a pose made on another rig applies too (transferPose): canvases this setup lacks are
   * skipped, and a canvas with another edit point count is carried by its neutral curve.
   * Returns which canvases were transferred and skipped.
   */
  loadPose(pose: Pose, options?: { transfer?: boolean }): PoseTransferReport;
  /** Solved world position of a joint as a new array. */
  getJointPosition(name: string): Vec3;
}

/**
 * Builds the solver for one character: precomputes each canvas's deformation window and each
 * joint's surface frame, then maps edit points to joints (Stage 1 XY, limits, Stage 2 Z, collisions).
 * Per-event work (setStroke + solve of one canvas) allocates nothing.
 */
export function createSolver(input: SolverInput, options: Partial<SolverOptions> = {}): Solver {
  const o = { ...SOLVE_DEFAULTS, ...options };
  const { setup, skin } = input;
  const restOf = (name: string): ArrayLike<number> | undefined =>
    input.restJoints instanceof Map ? input.restJoints.get(name) : Object.prototype.hasOwnProperty.call(input.restJoints, name) ? input.restJoints[name] : undefined;

  const jointNames: string[] = [];
  const missing: string[] = [];
  for (const c of setup.canvases) {
    for (const j of c.jointNames) {
      jointNames.push(j);
      const r = restOf(j);
      if (!r || r.length < 3 || !Number.isFinite(r[0]) || !Number.isFinite(r[1]) || !Number.isFinite(r[2])) missing.push(j);
    }
  }
  if (missing.length) {
    throw new SketchExpressError(
      `the character lacks ${missing.length} joint${missing.length > 1 ? 's' : ''} the setup needs: ${missing.map((m) => `"${m}"`).join(', ')}`,
    );
  }
  const J = jointNames.length;
  const index = new Map<string, number>();
  jointNames.forEach((n, i) => index.set(n, i));
  const restPositions = new Float64Array(3 * J);
  jointNames.forEach((n, i) => {
    const r = restOf(n)!;
    restPositions[3 * i] = r[0];
    restPositions[3 * i + 1] = r[1];
    restPositions[3 * i + 2] = r[2];
  });
  const positions = restPositions.slice();
  const collided = new Uint8Array(J);
  const limited = new Uint8Array(J);

  let lo = [Infinity, Infinity, Infinity];
  let hi = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < J; i++) {
    for (let k = 0; k < 3; k++) {
      lo[k] = Math.min(lo[k], restPositions[3 * i + k]);
      hi[k] = Math.max(hi[k], restPositions[3 * i + k]);
    }
  }
  const faceSize = Math.max(Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]), 1e-6);

  /**
   * A finite edit point (canvas px), held within a canvas's size beyond its edges (EDIT_POINT_MIN…MAX
   * of the canvas): farther is no drawing, and would fling the joints away. Files are refused there
   * by parsePose; here, what reaches the solver (an app's live state) is held, never thrown on late.
   */
  const holdEditPoint = (id: string, c: Canvas, i: number, value: number): number => {
    if (!Number.isFinite(value)) throw new SketchExpressError(`canvas "${id}": edit point ${i >> 1} is not finite (${value})`);
    const size = i % 2 === 0 ? c.width : c.height;
    return Math.min(EDIT_POINT_MAX * size, Math.max(EDIT_POINT_MIN * size, value));
  };
  /** d must be finite and ≥ 0; the most it may be: MAX_D_TIMES the larger of the face's size and the setup's d (a typo's 1e300 would fling the joints: the limits grow with d). */
  const checkD = (id: string, dx: number, dy: number) => {
    if (!(dx >= 0 && dy >= 0 && Number.isFinite(dx) && Number.isFinite(dy))) {
      throw new SketchExpressError(`canvas "${id}": d must be finite and ≥ 0, got (${dx}, ${dy})`);
    }
  };
  const maxD = (c: Canvas) => MAX_D_TIMES * Math.max(faceSize, c.dx, c.dy);

  const warnings: string[] = [];
  const scale = checkSetupScale(setup, faceSize);
  if (scale) warnings.push(scale);
  const notes: string[] = [];
  const frames: JointFrame[] = [];
  const states = new Map<string, CanvasState>();
  /** The same states in setup order: solve() walks this (a Map iterator is an allocation per loop). */
  const stateList: CanvasState[] = [];
  for (const c of setup.canvases) {
    const joints = Int32Array.from(c.jointNames, (n) => index.get(n)!);
    const rest = new Float64Array(3 * joints.length);
    joints.forEach((j, i) => rest.set(restPositions.subarray(3 * j, 3 * j + 3), 3 * i));
    const colliders: Surface[] = [];
    for (const m of c.colliders) {
      const s = input.colliders?.[m];
      if (!s) {
        warnings.push(`canvas "${c.id}": collider mesh "${m}" not found; collisions with it are off`);
        continue;
      }
      colliders.push(s);
    }
    // A joint inside a collider at rest (a lid bone at the centre of the eye it turns) cannot be
    // kept out of it: that joint leaves the collider out, its canvas's other joints keep it.
    const jointColliders = c.jointNames.map((name, i) => {
      const p = rest.subarray(3 * i, 3 * i + 3);
      const own = colliders.filter((s) => !startsInside(s, p));
      if (own.length === colliders.length) return colliders;
      c.colliders.filter((m) => input.colliders?.[m] && startsInside(input.colliders[m], p))
        .forEach((m) => notes.push(`canvas "${c.id}": joint "${name}" sits inside collider mesh "${m}" at rest, so it does not collide with it`));
      return own;
    });
    const rayHeight = c.rayHeight ?? 0.03 * faceSize;
    for (let i = 0; i < joints.length; i++) {
      frames[joints[i]] = computeJointFrame(rest.subarray(3 * i, 3 * i + 3), skin, rayHeight, { normal: [0, 0, 1], offset: 0, height: rayHeight, depthZ: 0, rest: [0, 0, 0] });
    }
    const collisionDistance = c.collisionDistance ?? 0.01 * faceSize;
    const st: CanvasState = {
      canvas: c,
      joints,
      rest,
      editPoints: new Float64Array(2 * joints.length),
      active: false,
      dirty: true,
      moved: false,
      options: { dx: c.dx, dy: c.dy, z: o.z ?? c.z, collisions: o.collisions ?? c.collisions, limits: o.limits },
      window: { min: [0, 0], max: [0, 0] },
      mapped: new Float64Array(2 * joints.length),
      unlimitedX: new Float64Array(joints.length),
      limitScratch: new Float64Array(3 * joints.length),
      colliders: jointColliders,
      collision: { distance: collisionDistance, height: c.collisionHeight ?? 0.015 * faceSize },
      slide: jointColliders.map((meshes) => ({ meshes, gap: collisionDistance, maxGap: Math.max(collisionDistance, c.slideGap ?? 0) })),
      strokeName: `stroke on canvas "${c.id}"`,
      stopAt: null,
      sides: new Int8Array(joints.length),
      unstopped: new Float64Array(3 * joints.length),
      unstoppedCollided: new Uint8Array(joints.length),
    };
    computeDeformationWindow(rest, st.options.dx, st.options.dy, st.window);
    states.set(c.id, st);
    stateList.push(st);
  }

  const restNormals = new Float64Array(3 * J);
  frames.forEach((f, j) => restNormals.set(f.normal, 3 * j));
  const restSkinPoints = new Float64Array(3 * J);
  frames.forEach((f, j) => { for (let k = 0; k < 3; k++) restSkinPoints[3 * j + k] = restPositions[3 * j + k] - f.normal[k] * f.offset; });

  for (const st of states.values()) {
    const other = st.canvas.stopAt ? states.get(st.canvas.stopAt) : undefined;
    if (!other) continue;
    st.stopAt = other;
    // (the other curve's end heights hold at least its setup d beyond its ends: a lid of one joint has no width)
    st.joints.forEach((j, i) => (st.sides[i] = restSide(restPositions, j, other.joints, other.canvas.dx)));
  }

  const state = (id: string): CanvasState => {
    const s = states.get(id);
    if (!s) throw new SketchExpressError(`unknown canvas "${id}"; the setup has ${[...states.keys()].map((k) => `"${k}"`).join(', ')}`);
    return s;
  };

  let scratch = new Float64Array(1024);
  const stats: StrokeRepairStats = { count: 0, reversed: false, clamped: 0, dropped: 0 };
  const j1 = new Float64Array(3);
  const target = new Float64Array(3);
  const restTmp = new Float64Array(3);

  const free = new Float64Array(3);
  const prev = new Float64Array(3);
  const step = new Float64Array(3);
  const stepXY = new Float64Array(3);

  /**
   * Walks the joint from rest to its target in PATH_STEPS equal XY steps, each projected onto the
   * skin (or slid over a collider), and stops it on the first step whose chord meets a collider.
   * Writes the end position into `out`; returns whether it was stopped. The polyline starts
   * outside every collider and no chord of it enters one, so the joint never ends inside.
   */
  function collideAlongPath(
    restP: Float64Array,
    goal: Float64Array,
    frame: JointFrame,
    st: CanvasState,
    options: CollisionOptions,
    out: Float64Array,
    target: Float64Array,
    i: number,
  ): boolean {
    prev.set(restP);
    for (let k = 1; k <= PATH_STEPS; k++) {
      const f = k / PATH_STEPS;
      stepXY[0] = restP[0] + (goal[0] - restP[0]) * f;
      stepXY[1] = restP[1] + (goal[1] - restP[1]) * f;
      stepXY[2] = restP[2];
      const slid = castZTangent(stepXY, frame, skin, step, 0, st.slide[i]) - 1;
      if (resolveCollision(prev, step, frame.normal, st.colliders[i], null, options, out, 0, slid)) return true;
      prev.set(step);
    }
    out.set(target);
    return false;
  }

  function solveCanvas(st: CanvasState): void {
    const { joints, rest, options: opt } = st;
    if (!st.active) {
      for (let i = 0; i < joints.length; i++) {
        const j = joints[i];
        positions[3 * j] = rest[3 * i];
        positions[3 * j + 1] = rest[3 * i + 1];
        positions[3 * j + 2] = rest[3 * i + 2];
        collided[j] = 0;
        limited[j] = 0;
      }
      return;
    }
    mapToWindow(st.editPoints, st.canvas.width, st.canvas.height, st.window, st.mapped);
    // Limits (between Stage 1 and Stage 2): spacing first, then each joint's box, which keeps
    // the order and the gaps the spacing made (limitOffset is monotonic with slope ≤ 1).
    const limit = opt.limits ? st.canvas.limit : null;
    for (let i = 0; i < joints.length; i++) limited[joints[i]] = 0;
    if (limit) {
      if (limit.spacing > 0) {
        for (let i = 0; i < joints.length; i++) st.unlimitedX[i] = st.mapped[2 * i];
        if (keepJointSpacing(st.mapped, rest, joints.length, limit.spacing, st.limitScratch)) {
          for (let i = 0; i < joints.length; i++) if (st.mapped[2 * i] !== st.unlimitedX[i]) limited[joints[i]] = 1;
        }
      }
      const sx = limitScale(st.canvas.dx, opt.dx);
      const sy = limitScale(st.canvas.dy, opt.dy);
      for (let i = 0; i < joints.length; i++) {
        if (applyJointLimit(st.mapped, 2 * i, rest[3 * i], rest[3 * i + 1], limit, sx, sy)) limited[joints[i]] = 1;
      }
    }
    for (let i = 0; i < joints.length; i++) {
      const j = joints[i];
      const frame = frames[j];
      restTmp[0] = rest[3 * i];
      restTmp[1] = rest[3 * i + 1];
      restTmp[2] = rest[3 * i + 2];
      j1[0] = st.mapped[2 * i];
      j1[1] = st.mapped[2 * i + 1];
      j1[2] = restTmp[2];
      let slid = -1;
      if (opt.z === 'tangent') slid = castZTangent(j1, frame, skin, target, 0, st.slide[i]) - 1;
      else if (opt.z === 'normal') castZNormal(restTmp, frame, j1[1] - restTmp[1], target);
      else target.set(j1);
      collided[j] = 0;
      const cols = st.colliders[i];
      if (opt.collisions && (cols.length > 0 || st.canvas.selfCollision)) {
        const options = st.collision;
        let stopped = false;
        free.set(target);
        if (cols.length > 0) {
          stopped = resolveCollision(restTmp, target, frame.normal, cols, null, options, free, 0, slid);
          // A joint sliding over the skin follows a curve, and the straight chord from rest can
          // dip into a collider the curve never touches (a lid over the eyeball). Confirm the
          // stop along the surface path: PATH_STEPS short chords between Z-tangent positions.
          if (stopped && opt.z === 'tangent') stopped = collideAlongPath(restTmp, j1, frame, st, options, free, target, i);
        }
        // Self-collision looks ahead from wherever the joint ended up.
        if (st.canvas.selfCollision) stopped = resolveCollision(restTmp, free, frame.normal, NO_SURFACES, skin, options, positions, 3 * j) || stopped;
        else {
          positions[3 * j] = free[0];
          positions[3 * j + 1] = free[1];
          positions[3 * j + 2] = free[2];
        }
        collided[j] = stopped ? 1 : 0;
      } else {
        positions[3 * j] = target[0];
        positions[3 * j + 1] = target[1];
        positions[3 * j + 2] = target[2];
      }
    }
  }

  function keepUnstopped(st: CanvasState): void {
    for (let i = 0; i < st.joints.length; i++) {
      const j = st.joints[i];
      st.unstopped[3 * i] = positions[3 * j];
      st.unstopped[3 * i + 1] = positions[3 * j + 1];
      st.unstopped[3 * i + 2] = positions[3 * j + 2];
      st.unstoppedCollided[i] = collided[j];
    }
  }

  function restoreUnstopped(st: CanvasState): void {
    for (let i = 0; i < st.joints.length; i++) {
      const j = st.joints[i];
      positions[3 * j] = st.unstopped[3 * i];
      positions[3 * j + 1] = st.unstopped[3 * i + 1];
      positions[3 * j + 2] = st.unstopped[3 * i + 2];
      collided[j] = st.unstoppedCollided[i];
    }
  }

  /**
   * Keeps the canvas's joints on their rest side of the other canvas's posed curve, a collision
   * distance apart (after both are solved, in setup order). A clamped joint is re-projected onto
   * the skin at its new height in tangent mode.
   */
  function applyStopAt(st: CanvasState): void {
    const other = st.stopAt!;
    for (let i = 0; i < st.joints.length; i++) {
      const j = st.joints[i];
      if (!clampJointToCurveSide(positions, other.joints, j, st.sides[i], st.collision, other.canvas.dx)) continue;
      collided[j] = 1;
      if (st.options.z === 'tangent') {
        j1[0] = positions[3 * j];
        j1[1] = positions[3 * j + 1];
        j1[2] = st.rest[3 * i + 2];
        castZTangent(j1, frames[j], skin, target, 0, st.slide[i]);
        positions[3 * j] = target[0];
        positions[3 * j + 1] = target[1];
        positions[3 * j + 2] = target[2];
      }
    }
  }

  const solver: Solver = {
    setup,
    jointNames,
    positions,
    restPositions,
    restNormals,
    restSkinPoints,
    collided,
    limited,
    faceSize,
    warnings,
    notes,
    jointIndex(name) {
      const i = index.get(name);
      if (i === undefined) throw new SketchExpressError(`unknown joint "${name}"; it is in no canvas of the setup`);
      return i;
    },
    window: (id) => state(id).window,
    neutralEditPoints(id, d) {
      const st = state(id);
      const xy = new Float64Array(2 * st.joints.length);
      for (let i = 0; i < st.joints.length; i++) {
        xy[2 * i] = st.rest[3 * i];
        xy[2 * i + 1] = st.rest[3 * i + 1];
      }
      const window = d ? computeDeformationWindow(st.rest, d[0], d[1]) : st.window;
      return mapFromWindow(xy, st.canvas.width, st.canvas.height, window, new Float64Array(xy.length));
    },
    setStroke(id, points, mode = o.resample) {
      const st = state(id);
      if (scratch.length < points.length) scratch = new Float64Array(Math.max(points.length, 2 * scratch.length));
      repairStrokeInto(points, st.canvas.width, st.canvas.height, scratch, stats, st.strokeName);
      resampleStroke(scratch, st.joints.length, mode, st.editPoints, stats.count);
      st.active = true;
      st.dirty = true;
      return stats;
    },
    setEditPoints(id, ep) {
      const st = state(id);
      if (ep === null) {
        st.active = false;
      } else {
        if (ep.length !== st.editPoints.length) {
          throw new SketchExpressError(`canvas "${id}" has ${st.joints.length} joint${st.joints.length === 1 ? '' : 's'}, got ${ep.length / 2} edit points`);
        }
        for (let i = 0; i < ep.length; i++) st.editPoints[i] = holdEditPoint(id, st.canvas, i, ep[i]);
        st.active = true;
      }
      st.dirty = true;
    },
    getEditPoints(id) {
      const st = state(id);
      return st.active ? st.editPoints.slice() : null;
    },
    setCanvasOptions(id, next) {
      const st = state(id);
      const opt = st.options;
      if (next.dx !== undefined || next.dy !== undefined) {
        const dx = next.dx ?? opt.dx;
        const dy = next.dy ?? opt.dy;
        checkD(id, dx, dy);
        // (held, not refused: what the app's controls and samples give reaches here after its state changed)
        const most = maxD(st.canvas);
        opt.dx = Math.min(dx, most);
        opt.dy = Math.min(dy, most);
        computeDeformationWindow(st.rest, opt.dx, opt.dy, st.window);
      }
      if (next.z !== undefined) opt.z = next.z;
      if (next.collisions !== undefined) opt.collisions = next.collisions;
      if (next.limits !== undefined) opt.limits = next.limits;
      st.dirty = true;
    },
    getCanvasOptions: (id) => ({ ...state(id).options }),
    solve() {
      // A canvas moves when it changed or when the canvas it stops at moves (chains included).
      for (let i = 0; i < stateList.length; i++) stateList[i].moved = stateList[i].dirty;
      for (let changed = true; changed; ) {
        changed = false;
        for (let i = 0; i < stateList.length; i++) {
          const st = stateList[i];
          if (!st.moved && st.stopAt?.moved) st.moved = changed = true;
        }
      }
      let n = 0;
      for (let i = 0; i < stateList.length; i++) {
        const st = stateList[i];
        if (st.dirty) {
          solveCanvas(st);
          if (st.stopAt) keepUnstopped(st);
          n++;
        } else if (st.moved) {
          // Only the canvas it stops at moved: back to its own solve, then the stop again below.
          restoreUnstopped(st);
        }
      }
      for (let i = 0; i < stateList.length; i++) {
        const st = stateList[i];
        if (st.moved && st.stopAt && st.options.collisions && st.options.z !== 'normal') applyStopAt(st);
      }
      for (let i = 0; i < stateList.length; i++) stateList[i].dirty = stateList[i].moved = false;
      return n;
    },
    reset() {
      for (const st of states.values()) {
        st.active = false;
        st.dirty = true;
        st.options = { dx: st.canvas.dx, dy: st.canvas.dy, z: o.z ?? st.canvas.z, collisions: o.collisions ?? st.canvas.collisions, limits: o.limits };
        computeDeformationWindow(st.rest, st.options.dx, st.options.dy, st.window);
      }
    },
    getPose(name = '') {
      const canvases: Pose['canvases'] = {};
      for (const [id, st] of states) {
        if (!st.active) continue;
        const eps: [number, number][] = [];
        for (let i = 0; i < st.joints.length; i++) {
          eps.push([st.editPoints[2 * i] / st.canvas.width, st.editPoints[2 * i + 1] / st.canvas.height]);
        }
        const neutral = solver.neutralEditPoints(id);
        const nrm: [number, number][] = [];
        for (let i = 0; i < st.joints.length; i++) nrm.push([neutral[2 * i] / st.canvas.width, neutral[2 * i + 1] / st.canvas.height]);
        canvases[id] = { editPoints: eps, d: [st.options.dx, st.options.dy], setupD: [st.canvas.dx, st.canvas.dy], z: st.options.z, neutral: nrm, joints: [...st.canvas.jointNames] };
      }
      return { format: POSE_FORMAT, version: 1, name, canvases };
    },
    loadPose(input, { transfer = false } = {}) {
      let report: PoseTransferReport = { transferred: [], skipped: [] };
      let pose = input;
      if (transfer) ({ pose, ...report } = transferPose(input, solver));
      const unknown = Object.keys(pose.canvases).filter((id) => !states.has(id));
      if (unknown.length) {
        throw new SketchExpressError(`the pose has canvases this setup lacks: ${unknown.map((u) => `"${u}"`).join(', ')}`);
      }
      for (const [id, cp] of Object.entries(pose.canvases)) {
        const st = states.get(id)!;
        if (cp.editPoints.length !== st.joints.length) {
          throw new SketchExpressError(`pose canvas "${id}" has ${cp.editPoints.length} edit points; this setup's canvas has ${st.joints.length} joint${st.joints.length === 1 ? '' : 's'}`);
        }
        // Another rig's canvas of the same joint count: its edit points would drive other joints
        // (the cast's cheek.T.R as Rocketbox's RCaninus, 8 mm off), so it must be transferred.
        if (cp.joints && cp.joints.some((n, i) => n !== st.canvas.jointNames[i])) {
          throw new SketchExpressError(`pose canvas "${id}" drove the joints ${cp.joints.map((n) => `"${n}"`).join(', ')}; this setup's canvas has ${st.canvas.jointNames.map((n) => `"${n}"`).join(', ')}, so the pose was made on another rig`);
        }
        // (checked before anything changes: a bad pose leaves the solver as it was)
        cp.editPoints.forEach(([u, v], i) => { holdEditPoint(id, st.canvas, 2 * i, u * st.canvas.width); holdEditPoint(id, st.canvas, 2 * i + 1, v * st.canvas.height); });
        const [dx, dy] = poseD(cp, st.canvas);
        checkD(id, dx, dy);
        if (Math.max(dx, dy) > maxD(st.canvas)) {
          throw new SketchExpressError(`pose canvas "${id}": d (${dx}, ${dy}) is over ${MAX_D_TIMES} times the larger of the face's size and the setup's d (${(maxD(st.canvas) / MAX_D_TIMES).toPrecision(3)} model units): no expression moves a joint that far`);
        }
      }
      for (const [id, st] of states) {
        const cp = pose.canvases[id];
        if (!cp) {
          st.active = false;
          st.dirty = true;
          continue;
        }
        cp.editPoints.forEach(([u, v], i) => {
          st.editPoints[2 * i] = holdEditPoint(id, st.canvas, 2 * i, u * st.canvas.width);
          st.editPoints[2 * i + 1] = holdEditPoint(id, st.canvas, 2 * i + 1, v * st.canvas.height);
        });
        [st.options.dx, st.options.dy] = poseD(cp, st.canvas);
        st.options.z = o.z ?? cp.z;
        computeDeformationWindow(st.rest, st.options.dx, st.options.dy, st.window);
        st.active = true;
        st.dirty = true;
      }
      return report;
    },
    getJointPosition(name) {
      const i = solver.jointIndex(name);
      return [positions[3 * i], positions[3 * i + 1], positions[3 * i + 2]];
    },
  };
  return solver;
}
