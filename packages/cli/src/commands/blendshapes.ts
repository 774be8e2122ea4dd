import { basename } from 'node:path';
import { animationToCapture, MAX_ANIMATION_FPS, parseAnimation, serializeFaceCapture, shapePeaks, SketchExpressError } from '@sketch-express/core';
import { outputFile, parseCommandArgs, positiveNumber, requireOption } from '../args.ts';
import { readText, report, UsageError, writeAtomic, type CliIO } from '../io.ts';
import { checkCaptureCharacterFlags, loadCaptureCharacter } from '../capture-character.ts';
import { transferHint } from './solve.ts';
import { createModelBlendshapeDriver } from '@sketch-express/three/gltf';

export const BLENDSHAPES_USAGE = `sketch-express blendshapes --animation A.json --out weights.csv [--model M.glb --setup S.xml]
    [--fps N] [--transfer] [--json]`;

/**
 * The reverse of `mocap`: an animation (drawn or captured) as ARKit blendshape weights per frame,
 * written as a Live Link Face CSV, for characters driven by those coefficients. The frames are
 * solved on a character that has the blendshapes (default: the first bundled character) and the
 * weights fitted to its joints (animationToCapture).
 */
export async function blendshapesCommand(argv: string[], io: CliIO): Promise<number> {
  const { values, positionals } = parseCommandArgs('blendshapes', argv, {
    animation: { type: 'string' },
    model: { type: 'string' },
    setup: { type: 'string' },
    out: { type: 'string' },
    fps: { type: 'string' },
    transfer: { type: 'boolean' },
    json: { type: 'boolean' },
  }, true);
  if (positionals.length) throw new UsageError(`blendshapes: unexpected ${positionals.map((p) => `"${p}"`).join(' ')}; give the animation with --animation`);
  const animationFile = requireOption('blendshapes', values.animation, 'animation');
  const out = requireOption('blendshapes', values.out, 'out');
  outputFile('blendshapes', 'out', out, '.csv');
  checkCaptureCharacterFlags('blendshapes', values);
  const fps = positiveNumber('blendshapes', 'fps', values.fps, MAX_ANIMATION_FPS);
  const animation = parseAnimation(await readText(io, animationFile), animationFile);
  const { modelFile, model, solver, rig } = await loadCaptureCharacter(io, values);
  let capture;
  try {
    // A head posed by blendshapes writes the weights its own driver gives (what its GLB animates).
    const driver = solver.setup.skinPoints ? createModelBlendshapeDriver(model, solver.setup, solver.jointNames) : undefined;
    capture = animationToCapture(animation, solver, rig, { fps, transfer: !!values.transfer }, driver);
  } catch (e) {
    if (!(e instanceof SketchExpressError)) throw e;
    throw new SketchExpressError(`${animationFile}: ${e.message}${values.transfer ? '' : transferHint(e)}`, { file: animationFile });
  }
  await writeAtomic(io, out, serializeFaceCapture(capture));
  const frames = capture.times.length;
  const S = capture.shapes.length;
  const peak = shapePeaks(capture);
  const result = { animation: animationFile, out, model: modelFile, frames, fps: capture.fps, shapes: S, peaks: Object.fromEntries(peak.map(([n, m]) => [n, Math.round(m * 1000) / 1000])) };
  report(io, values.json
    ? JSON.stringify(result) + '\n'
    : `${animationFile} → ${out}: ${frames} frames at ${capture.fps} fps, ${S} blendshapes fitted on ${basename(modelFile)}; strongest: ${peak.slice(0, 5).map(([n, m]) => `${n} ${m.toFixed(2)}`).join(', ') || 'none (the animation stays at rest)'}\n`);
  return 0;
}
