import { SketchExpressError, type CaptureRig, type Solver } from '@sketch-express/core';
import { createModelSolver, readCaptureRig, type Model } from '@sketch-express/three/gltf';
import { defaultCharacter } from './commands/characters.ts';
import { UsageError, type CliIO } from './io.ts';
import { loadModel, loadSetup } from './load.ts';
import { findSetupSkin } from '@sketch-express/three/gltf';

/** --model and --setup go together; neither means the default character. Checked before any file is read. */
export function checkCaptureCharacterFlags(command: string, values: { model?: string; setup?: string }): void {
  if (!values.model !== !values.setup) throw new UsageError(`${command}: give both --model and --setup, or neither (the default character)`);
}

/**
 * The character a face capture is read on or written from (`mocap`, `blendshapes`): the given
 * model and setup, else the first bundled character; its solver and its blendshapes at the joints.
 */
export async function loadCaptureCharacter(io: CliIO, values: { model?: string; setup?: string }): Promise<{ modelFile: string; model: Model; solver: Solver; rig: CaptureRig }> {
  const files = values.model && values.setup ? { model: values.model, setup: values.setup } : await defaultCharacter(io);
  const model = await loadModel(io, files.model);
  const setup = await loadSetup(io, files.setup, model);
  const solver = createModelSolver(model, setup);
  try {
    return { modelFile: files.model, model, solver, rig: readCaptureRig(model, findSetupSkin(model, setup), solver.restSkinPoints) };
  } catch (e) {
    if (!(e instanceof SketchExpressError)) throw e;
    throw new SketchExpressError(`${e.message} (give --model and --setup of one, or leave them out for the default character)`, { file: files.model });
  }
}
