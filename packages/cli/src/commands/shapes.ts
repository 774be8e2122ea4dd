import { basename, join } from 'node:path';
import { ARKIT_SHAPES, arkitShapePoses, shapeKey, SketchExpressError, solveShape, Z_MODES, type Pose, type Setup, type SolverOptions, type ZMode } from '@sketch-express/core';
import { addKeyMorphTargets, createModelSolver } from '@sketch-express/three/gltf';
import { oneOf, outputFile, parseCommandArgs, requireOption } from '../args.ts';
import { readText, report, UsageError, writeAtomic, type CliIO } from '../io.ts';
import { loadModel, loadPose, loadSetup } from '../load.ts';
import { findSkinMesh, writeModel } from '../model/read-model.ts';
import { REPO_ROOT } from '../repo-root.ts';
import { transferHint } from './solve.ts';
import { aboutModel, overModels } from '../over-models.ts';
import { loadCaptureCharacter } from '../capture-character.ts';

export const SHAPES_USAGE = `sketch-express shapes --model M.glb --setup S.xml --out shapes.glb [--starters] [--arkit] [P.json ...]
    [--transfer] [--z tangent|normal|none] [--collisions on|off] [--limits on|off] [--json]   (poses as blendshapes)
    or --out-dir D [--pose P.json ...] [...] A.glb B.glb ...   (the same shapes on many models)`;

/** Relative to the face size, as `animate`'s. */
const MOVE_TOLERANCE = 1e-6;

export interface ShapesResult {
  model: string;
  out: string;
  /** The new morph targets, in order (a name already on the skin gets ".2", ".3", …). */
  morphTargets: string[];
  /** Skin vertices each target moves. */
  movedVertices: number[];
  bytes: number;
}

/**
 * Poses as blendshapes (the paper's §3: poses saved "for blendshape or keyframe animation"): each
 * pose is solved on the character from rest (less what its neutral curves give there:
 * solveShape) and baked into a morph target of its skin, named after the pose; the model itself
 * stays at rest. `--starters` adds the bundled starter poses (eleven expressions and six mouth
 * shapes for lip sync, named by id) and `--arkit` the 52 ARKit face-tracking shapes
 * (arkitShapePoses) before the given ones — a ready blendshape set for a game engine, from any rig
 * the setup fits.
 */
export async function shapesCommand(argv: string[], io: CliIO): Promise<number> {
  const { values, positionals } = parseCommandArgs('shapes', argv, {
    model: { type: 'string' },
    setup: { type: 'string' },
    out: { type: 'string' },
    'out-dir': { type: 'string' },
    pose: { type: 'string', multiple: true },
    starters: { type: 'boolean' },
    arkit: { type: 'boolean' },
    transfer: { type: 'boolean' },
    z: { type: 'string' },
    collisions: { type: 'string' },
    limits: { type: 'string' },
    json: { type: 'boolean' },
  }, true);
  outputFile('shapes', 'out', values.out, '.glb');
  const setupFile = requireOption('shapes', values.setup, 'setup');
  if (!values.out === !values['out-dir']) throw new UsageError('shapes: give exactly one of --out (one model) or --out-dir (many models)');
  // One model: --model, the poses as positionals. Many: the models as positionals, the poses with --pose.
  const many = values['out-dir'] !== undefined;
  if (!many && !values.model) throw new UsageError('shapes: missing --model');
  if (many && values.model) throw new UsageError('shapes: with --out-dir give the models as A.glb B.glb ... and the poses with --pose P.json');
  if (many && positionals.length === 0) throw new UsageError('shapes: give at least one model (A.glb B.glb ...)');
  const poseFiles = many ? (values.pose ?? []) : [...(values.pose ?? []), ...positionals];
  if (!values.starters && !values.arkit && poseFiles.length === 0) {
    throw new UsageError(`shapes: give the poses to bake (${many ? '--pose P.json, once per pose' : 'P.json ... or --pose P.json'}), --starters, --arkit, or several`);
  }
  const z = oneOf<ZMode>('shapes', 'z', values.z, Z_MODES) ?? null;
  const collisions = oneOf('shapes', 'collisions', values.collisions, ['on', 'off'] as const);
  const limits = oneOf('shapes', 'limits', values.limits, ['on', 'off'] as const) !== 'off';

  const poses: { file: string; pose: Pose }[] = [];
  if (values.starters) poses.push(...(await readStarterPoses(io)));
  if (values.arkit) poses.push(...(await readArkitPoses(io)));
  for (const file of poseFiles) {
    const pose = await loadPose(io, file);
    poses.push({ file, pose: { ...pose, name: pose.name || basename(file).replace(/(\.pose)?\.json$/i, '') } });
  }
  const o: ShapesOptions = { setupFile, poses, arkit: !!values.arkit, transfer: !!values.transfer, solverOptions: { z, collisions: collisions === undefined ? null : collisions === 'on', limits } };

  if (!many) {
    const r = await shapesOne(io, values.model!, values.out!, null, o);
    report(io, values.json ? JSON.stringify(r) + '\n' : summary(r));
    return 0;
  }
  // Many models (sketch once, use many): one bad model is reported and the others are still written.
  const setup = await loadSetup(io, setupFile);
  return overModels(io, positionals, values['out-dir']!, values.json, (file, out) => shapesOne(io, file, out, setup, o), summary);
}

interface ShapesOptions {
  setupFile: string;
  poses: { file: string; pose: Pose }[];
  arkit: boolean;
  transfer: boolean;
  solverOptions: Partial<SolverOptions>;
}

/** One model: its copy at rest with the poses as morph targets, written to `out`. */
async function shapesOne(io: CliIO, modelFile: string, out: string, sharedSetup: Setup | null, o: ShapesOptions): Promise<ShapesResult> {
  const model = await loadModel(io, modelFile);
  // One model: check the setup against it for line numbers (like solve); many: name the model.
  const setup = sharedSetup ?? (await loadSetup(io, o.setupFile, model));
  if (setup.skinPoints) {
    throw new SketchExpressError(`${modelFile}: this head is posed by its own blendshapes (${o.setupFile} drives skin points); a pose of it is a mix of those, not a new shape to bake`, { file: modelFile });
  }
  if (o.arkit) {
    // the names as the app reads them (shapeKey: eyeBlink_L, Face.jawOpen and jaw_open count too)
    const names = (findSkinMesh(model, setup.skinMesh).node.getMesh()?.getExtras() as { targetNames?: unknown } | undefined)?.targetNames;
    const keys = new Set(Array.isArray(names) ? names.filter((m): m is string => typeof m === 'string').map(shapeKey) : []);
    const has = ARKIT_SHAPES.filter((n) => keys.has(shapeKey(n)));
    if (has.length) {
      throw new SketchExpressError(`${modelFile}: its skin already has ARKit blendshapes (${has.slice(0, 3).join(', ')}${has.length > 3 ? `, … ${has.length} in all` : ''}); --arkit adds them to a rig that has none`, { file: modelFile });
    }
  }
  let solver;
  try {
    solver = createModelSolver(model, setup, o.solverOptions);
  } catch (e) {
    if (!(e instanceof SketchExpressError) || !sharedSetup) throw e;
    throw aboutModel(modelFile, e);
  }
  for (const w of solver.warnings) io.stderr(`warning: ${modelFile}: ${w}\n`);
  const solved = o.poses.map(({ file, pose }) => {
    let at: Float64Array;
    try {
      at = solveShape(solver, pose, (p) => { solver.loadPose(p, { transfer: o.transfer }); });
    } catch (e) {
      if (!(e instanceof SketchExpressError)) throw e;
      throw new SketchExpressError(`${sharedSetup ? `${modelFile}: ` : ''}${file}: ${e.message}${o.transfer ? '' : transferHint(e)}`, { file });
    }
    const posed: Record<string, [number, number, number]> = {};
    solver.jointNames.forEach((n, i) => { posed[n] = [at[3 * i], at[3 * i + 1], at[3 * i + 2]]; });
    return { name: pose.name, posed };
  });
  const report = addKeyMorphTargets(model, findSkinMesh(model, setup.skinMesh), solved, MOVE_TOLERANCE * solver.faceSize);
  const bytes = await writeModel(model);
  await writeAtomic(io, out, bytes);
  return { model: modelFile, out, morphTargets: report.names, movedVertices: report.movedVertices, bytes: bytes.byteLength };
}

function summary(r: ShapesResult): string {
  const still = r.morphTargets.filter((_, i) => r.movedVertices[i] === 0);
  return `${r.model} → ${r.out}: ${r.morphTargets.length} morph targets (${r.morphTargets.map((n) => `"${n}"`).join(', ')}) on the skin, the model at rest` +
    (still.length ? `; ${still.map((n) => `"${n}"`).join(', ')} move${still.length === 1 ? 's' : ''} no vertex (at rest on this character)` : '') + '\n';
}

/** The 52 ARKit blendshapes as poses (arkitShapePoses), read on the default character. */
async function readArkitPoses(io: CliIO): Promise<{ file: string; pose: Pose }[]> {
  const { modelFile, solver, rig } = await loadCaptureCharacter(io, {});
  try {
    return arkitShapePoses(rig, solver).map((pose) => ({ file: `${modelFile} (ARKit ${pose.name})`, pose }));
  } catch (e) {
    if (!(e instanceof SketchExpressError)) throw e;
    throw new SketchExpressError(`${modelFile}: ${e.message}`, { file: modelFile });
  }
}

/** The bundled starter poses (assets/poses/index.json), each named by its id. */
async function readStarterPoses(io: CliIO): Promise<{ file: string; pose: Pose }[]> {
  const dir = join(REPO_ROOT, 'assets/poses');
  const indexFile = join(dir, 'index.json');
  let index: { poses?: { id?: unknown; pose?: unknown }[] };
  try {
    index = JSON.parse(await readText(io, indexFile));
  } catch (e) {
    throw new SketchExpressError(`${indexFile}: the starter poses cannot be read (${(e as Error).message})`, { file: indexFile });
  }
  if (!Array.isArray(index.poses)) throw new SketchExpressError(`${indexFile}: expected {"poses": [...]}`, { file: indexFile });
  return Promise.all(index.poses.map(async (e, i) => {
    if (typeof e.id !== 'string' || typeof e.pose !== 'string') throw new SketchExpressError(`${indexFile}: starter pose ${i} has no id or pose file`, { file: indexFile });
    const file = join(dir, e.pose);
    return { file, pose: { ...(await loadPose(io, file)), name: e.id } };
  }));
}
