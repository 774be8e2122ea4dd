import { basename, join } from 'node:path';
import { ARKIT_SHAPES, arkitShapePoses, SketchExpressError, solveShape, Z_MODES, type Pose, type ZMode } from '@sketch-express/core';
import { addKeyMorphTargets, createModelSolver } from '@sketch-express/three/gltf';
import { oneOf, parseCommandArgs, requireOption } from '../args.ts';
import { readText, UsageError, writeAtomic, type CliIO } from '../io.ts';
import { loadModel, loadPose, loadSetup } from '../load.ts';
import { createIO, findSkinMesh } from '../model/read-model.ts';
import { REPO_ROOT } from '../repo-root.ts';
import { TRANSFER_HINT } from './solve.ts';
import { loadCaptureCharacter } from '../capture-character.ts';

export const SHAPES_USAGE = `sketch-express shapes --model M.glb --setup S.xml --out shapes.glb [--starters] [--arkit] [P.json ...]
    [--transfer] [--z tangent|normal|none] [--collisions on|off] [--limits on|off] [--json]   (poses as blendshapes)`;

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
    starters: { type: 'boolean' },
    arkit: { type: 'boolean' },
    transfer: { type: 'boolean' },
    z: { type: 'string' },
    collisions: { type: 'string' },
    limits: { type: 'string' },
    json: { type: 'boolean' },
  }, true);
  const modelFile = requireOption('shapes', values.model, 'model');
  const setupFile = requireOption('shapes', values.setup, 'setup');
  const out = requireOption('shapes', values.out, 'out');
  if (!values.starters && !values.arkit && positionals.length === 0) throw new UsageError('shapes: give the poses to bake (P.json ...), --starters, --arkit, or several');
  const z = oneOf<ZMode>('shapes', 'z', values.z, Z_MODES) ?? null;
  const collisions = oneOf('shapes', 'collisions', values.collisions, ['on', 'off'] as const);
  const limits = oneOf('shapes', 'limits', values.limits, ['on', 'off'] as const) !== 'off';

  const poses: { file: string; pose: Pose }[] = [];
  if (values.starters) poses.push(...(await readStarterPoses(io)));
  if (values.arkit) poses.push(...(await readArkitPoses(io)));
  for (const file of positionals) {
    const pose = await loadPose(io, file);
    poses.push({ file, pose: { ...pose, name: pose.name || basename(file).replace(/(\.pose)?\.json$/i, '') } });
  }

  const model = await loadModel(io, modelFile);
  const setup = await loadSetup(io, setupFile, model);
  if (setup.skinPoints) {
    throw new SketchExpressError(`${modelFile}: this head is posed by its own blendshapes (${setupFile} drives skin points); a pose of it is a mix of those, not a new shape to bake`, { file: modelFile });
  }
  if (values.arkit) {
    const skin = model.document.getRoot().listMeshes().find((m) => m.getName() === findSkinMesh(model, setup.skinMesh).name);
    const names = (skin?.getExtras() as { targetNames?: unknown } | undefined)?.targetNames;
    const has = Array.isArray(names) ? ARKIT_SHAPES.filter((n) => names.some((m) => typeof m === 'string' && m.toLowerCase() === n.toLowerCase())) : [];
    if (has.length) {
      throw new SketchExpressError(`${modelFile}: its skin already has ARKit blendshapes (${has.slice(0, 3).join(', ')}${has.length > 3 ? `, … ${has.length} in all` : ''}); --arkit adds them to a rig that has none`, { file: modelFile });
    }
  }
  const solver = createModelSolver(model, setup, { z, collisions: collisions === undefined ? null : collisions === 'on', limits });
  for (const w of solver.warnings) io.stderr(`warning: ${w}\n`);
  const solved = poses.map(({ file, pose }) => {
    let at: Float64Array;
    try {
      at = solveShape(solver, pose, (p) => { solver.loadPose(p, { transfer: !!values.transfer }); });
    } catch (e) {
      if (!(e instanceof SketchExpressError)) throw e;
      throw new SketchExpressError(`${file}: ${e.message}${values.transfer ? '' : TRANSFER_HINT}`, { file });
    }
    const posed: Record<string, [number, number, number]> = {};
    solver.jointNames.forEach((n, i) => { posed[n] = [at[3 * i], at[3 * i + 1], at[3 * i + 2]]; });
    return { name: pose.name, posed };
  });
  const report = addKeyMorphTargets(model, findSkinMesh(model, setup.skinMesh), solved, MOVE_TOLERANCE * solver.faceSize);
  const bytes = await (await createIO()).writeBinary(model.document);
  await writeAtomic(io, out, bytes);
  const r: ShapesResult = { model: modelFile, out, morphTargets: report.names, movedVertices: report.movedVertices, bytes: bytes.byteLength };
  if (values.json) io.stdout(JSON.stringify(r) + '\n');
  else {
    const still = report.names.filter((_, i) => report.movedVertices[i] === 0);
    io.stdout(`${modelFile} → ${out}: ${report.names.length} morph targets (${report.names.map((n) => `"${n}"`).join(', ')}) on the skin, the model at rest` +
      (still.length ? `; ${still.map((n) => `"${n}"`).join(', ')} move${still.length === 1 ? 's' : ''} no vertex (at rest on this character)` : '') + '\n');
  }
  return 0;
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
