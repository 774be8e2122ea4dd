import { SketchExpressError } from '@sketch-express/core';
import { parseCommandArgs, requireOption } from '../args.ts';
import { UsageError, writeAtomic, type CliIO } from '../io.ts';
import { loadModel, loadPose, loadSetup } from '../load.ts';
import { applyPose, createModelSolver, fitBlendshapes, showGaze } from '@sketch-express/three/gltf';
import { writeModel } from '../model/read-model.ts';
import { aboutModel, overModels } from '../over-models.ts';
import { transferHint, transferNotes } from './solve.ts';

export const RETARGET_USAGE = `sketch-express retarget --pose P.json --setup S.xml --out-dir D [--transfer] [--json] A.glb B.glb ...`;

/** Sketch once, use many: one pose solved on every model, each written posed to the output folder. */
export async function retargetCommand(argv: string[], io: CliIO): Promise<number> {
  const { values, positionals } = parseCommandArgs(
    'retarget',
    argv,
    { pose: { type: 'string' }, setup: { type: 'string' }, 'out-dir': { type: 'string' }, json: { type: 'boolean' }, transfer: { type: 'boolean' } },
    true,
  );
  const poseFile = requireOption('retarget', values.pose, 'pose');
  const setupFile = requireOption('retarget', values.setup, 'setup');
  const outDir = requireOption('retarget', values['out-dir'], 'out-dir');
  if (positionals.length === 0) throw new UsageError('retarget: give at least one model (A.glb B.glb ...)');
  const pose = await loadPose(io, poseFile);
  const setup = await loadSetup(io, setupFile);
  return overModels(io, positionals, outDir, values.json, async (file, out) => {
    const model = await loadModel(io, file);
    let solver;
    try {
      solver = createModelSolver(model, setup);
    } catch (e) {
      throw e instanceof SketchExpressError ? aboutModel(file, e) : e;
    }
    for (const w of solver.warnings) io.stderr(`warning: ${file}: ${w}\n`);
    try {
      const report = solver.loadPose(pose, { transfer: !!values.transfer });
      if (!values.json) transferNotes(io, report, `${file}: `);
    } catch (e) {
      // (the pose does not fit this model's setup: the pose file is what to change, or --transfer)
      throw new SketchExpressError(`${poseFile} on ${file}: ${(e as Error).message}${values.transfer ? '' : transferHint(e)}`, { file: poseFile });
    }
    solver.solve();
    applyPose(model, solver, fitBlendshapes(model, solver));
    if (pose.gaze) showGaze(model, setup, pose.gaze);
    await writeAtomic(io, out, await writeModel(model));
    return { model: file, out };
  }, (r) => `${r.model} → ${r.out}\n`);
}
