import { basename, extname } from 'node:path';
import { SketchExpressError, serializePose, Z_MODES, type Gaze, type Pose, type PoseTransferReport, type ResampleMode, type Solver, type ZMode } from '@sketch-express/core';
import { oneOf, outputFile, parseCommandArgs, requireOption } from '../args.ts';
import { report, UsageError, writeAllAtomic, type CliIO } from '../io.ts';
import { loadModel, loadPose, loadSetup, loadStrokes } from '../load.ts';
import { applyPose, createModelSolver, fitBlendshapes, showGaze, type FittedBlendshapes } from '@sketch-express/three/gltf';
import { writeModel } from '../model/read-model.ts';

export const SOLVE_USAGE = `sketch-express solve --model M.glb --setup S.xml (--strokes T.json | --pose P.json [--transfer])
    [--resample index|arclength] [--z tangent|normal|none] [--collisions on|off] [--limits on|off]
    [--gaze X,Y] [--json] [--out posed.glb] [--pose-out pose.json]`;

export async function solveCommand(argv: string[], io: CliIO): Promise<number> {
  const { values } = parseCommandArgs('solve', argv, {
    model: { type: 'string' },
    setup: { type: 'string' },
    strokes: { type: 'string' },
    pose: { type: 'string' },
    resample: { type: 'string' },
    z: { type: 'string' },
    collisions: { type: 'string' },
    limits: { type: 'string' },
    json: { type: 'boolean' },
    out: { type: 'string' },
    'pose-out': { type: 'string' },
    transfer: { type: 'boolean' },
    gaze: { type: 'string' },
  });
  outputFile('solve', 'out', values.out, '.glb');
  outputFile('solve', 'pose-out', values['pose-out'], '.json');
  const modelFile = requireOption('solve', values.model, 'model');
  const gazeFlag = gazeOption('solve', values.gaze);
  const setupFile = requireOption('solve', values.setup, 'setup');
  if (!values.strokes === !values.pose) throw new UsageError('solve: give exactly one of --strokes or --pose');
  if (values.transfer && !values.pose) throw new UsageError('solve: --transfer applies to --pose (a pose made on another rig)');
  const resample = oneOf<ResampleMode>('solve', 'resample', values.resample, ['index', 'arclength']) ?? 'index';
  const z = oneOf<ZMode>('solve', 'z', values.z, Z_MODES) ?? null;
  const collisions = oneOf('solve', 'collisions', values.collisions, ['on', 'off'] as const);
  const limits = oneOf('solve', 'limits', values.limits, ['on', 'off'] as const) !== 'off';

  const model = await loadModel(io, modelFile);
  const setup = await loadSetup(io, setupFile, model);
  const solver = createModelSolver(model, setup, { resample, z, collisions: collisions === undefined ? null : collisions === 'on', limits });
  for (const w of solver.warnings) io.stderr(`warning: ${w}\n`);

  let poseName = values.strokes ? basename(values.strokes, extname(values.strokes)) : '';
  let loadedGaze: Gaze | undefined;
  if (values.strokes) {
    const strokes = await loadStrokes(io, values.strokes);
    for (const s of strokes) {
      if (!setup.canvases.some((c) => c.id === s.canvas)) {
        throw new SketchExpressError(`${values.strokes}: stroke on unknown canvas "${s.canvas}"; ${setupFile} has ${setup.canvases.map((c) => `"${c.id}"`).join(', ')}`);
      }
      const stats = solver.setStroke(s.canvas, s.points);
      if (stats.reversed && !values.json) io.stderr(`note: stroke on "${s.canvas}" was drawn right to left; reversed\n`);
      if (stats.clamped && !values.json) io.stderr(`note: ${stats.clamped} point(s) of the stroke on "${s.canvas}" were outside the canvas; clamped\n`);
    }
  } else {
    const pose = await loadPose(io, values.pose!);
    poseName = pose.name;
    loadedGaze = pose.gaze;
    try {
      const report = solver.loadPose(pose, { transfer: !!values.transfer });
      if (!values.json) transferNotes(io, report);
    } catch (e) {
      throw new SketchExpressError(`${values.pose}: ${(e as Error).message}${values.transfer ? '' : transferHint(e)}`, { file: values.pose });
    }
  }
  solver.solve();
  const pose = solver.getPose(poseName);
  const gaze = gazeFlag ?? loadedGaze;
  if (gaze) pose.gaze = gaze;
  const blendshapes = fitBlendshapes(model, solver);

  // (both outputs or neither: a --pose-out that cannot be written leaves no --out behind)
  const outputs: [string, Uint8Array | string][] = [];
  if (values.out) {
    applyPose(model, solver, blendshapes);
    if (gaze && !showGaze(model, setup, gaze) && !values.json) io.stderr(`note: ${modelFile} has no eye blendshapes (eyeLook*) and ${setupFile} names no <eyes> joints; the gaze is kept in the pose only\n`);
    outputs.push([values.out, await writeModel(model)]);
  }
  if (values['pose-out']) outputs.push([values['pose-out'], serializePose(pose)]);
  await writeAllAtomic(io, outputs);

  if (values.json) report(io, JSON.stringify({ ...solveReport(solver), ...(blendshapes ? { blendshapes: blendshapeReport(blendshapes) } : {}), ...(gaze ? { gaze } : {}) }) + '\n');
  else report(io, summary(solver, values.out, values['pose-out'], blendshapes));
  return 0;
}

/** The fitted shapes' weights by name, rounded to 1e-4. */
export function blendshapeReport(b: FittedBlendshapes): Record<string, number> {
  const out: Record<string, number> = {};
  for (const name of b.fitted) out[name] = Math.round(b.weights[b.shapes.indexOf(name)] * 1e4) / 1e4;
  return out;
}

/** `--gaze X,Y`: where the eyes look, both in [-1, 1] (x toward the character's left, y up). */
export function gazeOption(command: string, value: string | undefined): Gaze | undefined {
  if (value === undefined) return undefined;
  const parts = value.split(',').map((v) => v.trim());
  const g = parts.map(Number);
  if (parts.length !== 2 || parts.some((p) => p === '') || g.some((v) => !Number.isFinite(v) || v < -1 || v > 1)) {
    throw new UsageError(`${command}: --gaze must be X,Y with both in [-1, 1] (0,0 looks straight ahead), got "${value}"`);
  }
  return [g[0], g[1]];
}

/** Appended to a pose that does not fit: the way to use it anyway. */
/** The hint for a pose that does not fit the setup (its canvases or their joint counts): made on another rig? Nothing for other errors. */
export function transferHint(e: unknown): string {
  const m = e instanceof Error ? e.message : String(e);
  return /canvases this setup lacks|edit points; this setup's canvas has|was made on another rig/.test(m) ? ' (made on another rig? --transfer carries it over by canvas id)' : '';
}

/** What --transfer did, on stderr. */
export function transferNotes(io: CliIO, report: PoseTransferReport, prefix = ''): void {
  if (report.transferred.length) io.stderr(`note: ${prefix}transferred ${report.transferred.map((c) => `"${c}"`).join(', ')} to this setup's joint counts\n`);
  if (report.skipped.length) io.stderr(`note: ${prefix}skipped ${report.skipped.map((c) => `"${c}"`).join(', ')}: not in this setup\n`);
}

export function solveReport(solver: Solver) {
  const joints: Record<string, { rest: number[]; posed: number[]; held?: 'limit' | 'collision' }> = {};
  solver.jointNames.forEach((n, i) => {
    joints[n] = { rest: Array.from(solver.restPositions.subarray(3 * i, 3 * i + 3)), posed: Array.from(solver.positions.subarray(3 * i, 3 * i + 3)) };
    // a joint the solve held back: at the setup's limit, or stopped by a collision
    if (solver.limited[i]) joints[n].held = 'limit';
    else if (solver.collided[i]) joints[n].held = 'collision';
  });
  const canvases: Record<string, { editPoints: number[][]; window: { min: number[]; max: number[] } }> = {};
  for (const c of solver.setup.canvases) {
    const ep = solver.getEditPoints(c.id) ?? solver.neutralEditPoints(c.id);
    const pts: number[][] = [];
    for (let i = 0; i < ep.length; i += 2) pts.push([ep[i], ep[i + 1]]);
    const w = solver.window(c.id);
    canvases[c.id] = { editPoints: pts, window: { min: [...w.min], max: [...w.max] } };
  }
  return { joints, canvases };
}

function summary(solver: Solver, out?: string, poseOut?: string, blendshapes?: FittedBlendshapes | null): string {
  let moved = 0;
  let max = 0;
  let maxName = '';
  solver.jointNames.forEach((n, i) => {
    const d = Math.hypot(
      solver.positions[3 * i] - solver.restPositions[3 * i],
      solver.positions[3 * i + 1] - solver.restPositions[3 * i + 1],
      solver.positions[3 * i + 2] - solver.restPositions[3 * i + 2],
    );
    if (d > 1e-7) moved++;
    if (d > max) [max, maxName] = [d, n];
  });
  const collided = solver.collided.reduce((a, b) => a + b, 0);
  let s = `solved ${solver.setup.canvases.length} canvases, ${solver.jointNames.length} joints: ${moved} moved`;
  // glTF units are metres.
  if (moved) s += `, largest move ${(max * 1000).toFixed(2)} mm (${maxName})`;
  if (collided) s += `, ${collided} stopped by collisions`;
  const limited = solver.limited.reduce((a, b) => a + b, 0);
  if (limited) s += `, ${limited} held by the setup's limits`;
  if (blendshapes) {
    const top = Object.entries(blendshapeReport(blendshapes)).filter(([, w]) => w >= 0.01).sort((a, b) => b[1] - a[1]);
    s += `; blendshapes: ${top.length ? top.slice(0, 6).map(([n, w]) => `${n} ${w.toFixed(2)}`).join(', ') + (top.length > 6 ? `, … (${top.length} in all)` : '') : 'none (rest)'}`;
  }
  s += '\n';
  if (out) s += `wrote ${out}\n`;
  if (poseOut) s += `wrote ${poseOut}\n`;
  return s;
}
