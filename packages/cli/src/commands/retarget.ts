import { basename, extname, join } from 'node:path';
import { SketchExpressError } from '@sketch-express/core';
import { parseCommandArgs, requireOption } from '../args.ts';
import { UsageError, writeAtomic, type CliIO } from '../io.ts';
import { loadModel, loadPose, loadSetup } from '../load.ts';
import { applyPose, createModelSolver, fitBlendshapes, showGaze } from '@sketch-express/three/gltf';
import { createIO } from '../model/read-model.ts';
import { TRANSFER_HINT, transferNotes } from './solve.ts';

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
  const results: { model: string; out?: string; error?: string }[] = [];
  for (const file of positionals) {
    try {
      const model = await loadModel(io, file);
      let solver;
      try {
        solver = createModelSolver(model, setup);
        const report = solver.loadPose(pose, { transfer: !!values.transfer });
        if (!values.json) transferNotes(io, report, `${file}: `);
      } catch (e) {
        throw new SketchExpressError(`${file}: ${(e as Error).message}${values.transfer ? '' : TRANSFER_HINT}`, { file });
      }
      solver.solve();
      applyPose(model, solver, fitBlendshapes(model, solver));
      if (pose.gaze) showGaze(model, setup, pose.gaze);
      const out = join(outDir, basename(file, extname(file)) + '.glb');
      await writeAtomic(io, out, await (await createIO()).writeBinary(model.document));
      results.push({ model: file, out });
      if (!values.json) io.stdout(`${file} → ${out}\n`);
    } catch (e) {
      if (!(e instanceof SketchExpressError)) throw e;
      results.push({ model: file, error: e.message });
      io.stderr(`error: ${e.message}\n`);
    }
  }
  if (values.json) io.stdout(JSON.stringify({ results }) + '\n');
  return results.some((r) => r.error) ? 1 : 0;
}
