import { basename, extname } from 'node:path';
import {
  parseAnimation,
  sampleAnimation,
  SketchExpressError,
  Z_MODES,
  MAX_ANIMATION_FPS,
  type Animation,
  type Setup,
  type SolverOptions,
  type ZMode,
} from '@sketch-express/core';
import { oneOf, outputFile, parseCommandArgs, positiveNumber, requireOption } from '../args.ts';
import { readText, report, UsageError, writeAtomic, type CliIO } from '../io.ts';
import { loadModel, loadSetup } from '../load.ts';
import { addAnimationClip, addFittedBlendshapeClip, addGazeToClip, addKeyMorphTargets, createModelSolver, posedPositions } from '@sketch-express/three/gltf';
import { findSkinMesh, writeModel } from '../model/read-model.ts';
import { transferHint } from './solve.ts';
import { aboutModel, overModels } from '../over-models.ts';

export const ANIMATE_USAGE = `sketch-express animate --model M.glb --setup S.xml --animation A.json --out anim.glb
    [--fps N] [--blendshapes keys|none] [--z tangent|normal|none] [--collisions on|off] [--limits on|off] [--transfer] [--json]
    or --out-dir D [...] A.glb B.glb ...   (the same animation on many models)`;

/** Relative to the face size: 1e-6 of a 0.2 m face is 0.2 µm, far below float32 precision at 1 m. */
const MOVE_TOLERANCE = 1e-6;

interface AnimateOptions {
  setupFile: string;
  animationFile: string;
  animation: Animation;
  fps: number | undefined;
  blendshapes: boolean;
  /** Keys made on another rig are carried over by canvas id (transferPose). */
  transfer: boolean;
  solverOptions: Partial<SolverOptions>;
}

export interface AnimateResult {
  model: string;
  out: string;
  clip: string;
  fps: number;
  samples: number;
  durationSec: number;
  channels: number;
  /** What the channels animate: joint translations (bone rigs) or morph weights (heads posed by blendshapes). */
  channelKind: 'translation' | 'weights';
  /** Channels for the keys' gaze beside joint translations (bone rigs): eye blendshape weights, else eye joint rotations. */
  gazeChannels: number;
  morphTargets: string[];
  bytes: number;
}

/**
 * Keyframe animation (paper §5, Facial Animation) exported for real players: the animation's key
 * poses are interpolated in stroke space, solved on the character at every frame and written into
 * the character's GLB as a named glTF clip of joint translations; optionally every key pose also
 * becomes a morph target on the skin mesh.
 */
export async function animateCommand(argv: string[], io: CliIO): Promise<number> {
  const { values, positionals } = parseCommandArgs(
    'animate',
    argv,
    {
      model: { type: 'string' },
      setup: { type: 'string' },
      animation: { type: 'string' },
      fps: { type: 'string' },
      out: { type: 'string' },
      'out-dir': { type: 'string' },
      blendshapes: { type: 'string' },
      z: { type: 'string' },
      collisions: { type: 'string' },
      limits: { type: 'string' },
      json: { type: 'boolean' },
      transfer: { type: 'boolean' },
    },
    true,
  );
  outputFile('animate', 'out', values.out, '.glb');
  const setupFile = requireOption('animate', values.setup, 'setup');
  const animationFile = requireOption('animate', values.animation, 'animation');
  if (!values.out === !values['out-dir']) throw new UsageError('animate: give exactly one of --out (one model) or --out-dir (many models)');
  const models = [...(values.model ? [values.model] : []), ...positionals];
  if (values.out !== undefined) {
    if (!values.model) throw new UsageError('animate: missing --model');
    if (positionals.length) throw new UsageError(`animate: --out writes one model; use --out-dir for ${models.length} models`);
  } else if (models.length === 0) throw new UsageError('animate: give at least one model (--model M.glb or A.glb B.glb ...)');
  const fps = positiveNumber('animate', 'fps', values.fps, MAX_ANIMATION_FPS);
  const blendshapes = (oneOf('animate', 'blendshapes', values.blendshapes, ['keys', 'none'] as const) ?? 'none') === 'keys';
  const z = oneOf<ZMode>('animate', 'z', values.z, Z_MODES) ?? null;
  const collisions = oneOf('animate', 'collisions', values.collisions, ['on', 'off'] as const);
  const limits = oneOf('animate', 'limits', values.limits, ['on', 'off'] as const) !== 'off';

  const animation = parseAnimation(await readText(io, animationFile), animationFile);
  const options: AnimateOptions = {
    setupFile,
    animationFile,
    animation,
    fps,
    blendshapes,
    transfer: !!values.transfer,
    solverOptions: { z, collisions: collisions === undefined ? null : collisions === 'on', limits },
  };

  if (values.out !== undefined) {
    const r = await animateOne(io, values.model!, values.out, null, options);
    report(io, values.json ? JSON.stringify(r) + '\n' : summary(r));
    return 0;
  }
  // Many models: like retarget, one bad model is reported and the others are still written.
  const setup = await loadSetup(io, setupFile);
  return overModels(io, models, values['out-dir']!, values.json, (file, out) => animateOne(io, file, out, setup, options), summary);
}

async function animateOne(io: CliIO, file: string, out: string, sharedSetup: Setup | null, o: AnimateOptions): Promise<AnimateResult> {
  const model = await loadModel(io, file);
  // One model: check the setup against it for line numbers (like solve); many: name the model.
  const setup = sharedSetup ?? (await loadSetup(io, o.setupFile, model));
  let solver;
  try {
    solver = createModelSolver(model, setup, o.solverOptions);
  } catch (e) {
    if (!(e instanceof SketchExpressError) || !sharedSetup) throw e;
    throw aboutModel(file, e);
  }
  for (const w of solver.warnings) io.stderr(`warning: ${file}: ${w}\n`);
  let samples;
  try {
    samples = sampleAnimation(o.animation, solver, { transfer: o.transfer, ...(o.fps === undefined ? {} : { fps: o.fps }) });
  } catch (e) {
    if (!(e instanceof SketchExpressError)) throw e;
    throw new SketchExpressError(`${o.animationFile}: ${e.message}${o.transfer ? '' : transferHint(e)}`, { file: o.animationFile });
  }
  const tolerance = MOVE_TOLERANCE * solver.faceSize;
  const clipName = o.animation.name || basename(o.animationFile, extname(o.animationFile));
  if (setup.skinPoints && o.blendshapes) {
    throw new SketchExpressError(`${file}: --blendshapes keys adds key poses as morph targets of a bone rig; this head is posed by its own blendshapes, whose weights the clip animates`, { file });
  }
  const clip = setup.skinPoints ? addFittedBlendshapeClip(model, setup, solver.restPositions, samples, clipName) : addAnimationClip(model, samples, clipName, tolerance);

  let morphTargets: string[] = [];
  if (o.blendshapes) {
    // A pose used by several keys (same name, same strokes) is one target, not one per key.
    const seen = new Set<string>();
    const poses: { name: string; posed: ReturnType<typeof posedPositions> }[] = [];
    o.animation.keys.forEach((k, i) => {
      const name = k.pose.name || `key${i}`;
      const id = JSON.stringify([name, k.pose.canvases]);
      if (seen.has(id)) return;
      seen.add(id);
      solver.loadPose(k.pose, { transfer: o.transfer });
      solver.solve();
      poses.push({ name, posed: posedPositions(solver) });
    });
    solver.reset();
    morphTargets = addKeyMorphTargets(model, findSkinMesh(model, setup.skinMesh), poses, tolerance).names;
  }
  // the keys' gaze: weights channels of the eye shapes in the same clip, once the skin has all its
  // targets (skin points: already in the fitted channels)
  const gazeNodes = addGazeToClip(model, setup, samples, clipName);
  // gltf-transform's size hint about the character's own sparse blendshapes is not for CLI users.
  const bytes = await writeModel(model);
  await writeAtomic(io, out, bytes);
  return {
    model: file,
    out,
    clip: clip.name,
    fps: samples.fps,
    samples: clip.samples,
    durationSec: clip.durationSec,
    // (a still animation is one flat channel in the file: glTF needs one)
    channels: 'nodes' in clip ? clip.nodes.length : Math.max(1, clip.channels.length),
    channelKind: 'nodes' in clip ? 'weights' : 'translation',
    gazeChannels: gazeNodes.length,
    morphTargets,
    bytes: bytes.byteLength,
  };
}

function summary(r: AnimateResult): string {
  let s = `${r.model} → ${r.out}: clip "${r.clip}", ${r.durationSec.toFixed(3)} s, ${r.samples} samples at ${r.fps} fps, ` +
    (r.channelKind === 'weights' ? `${r.channels} morph weight channel${r.channels === 1 ? '' : 's'}` : `${r.channels} joint translation channel${r.channels === 1 ? '' : 's'}`) +
    (r.gazeChannels ? ` and ${r.gazeChannels} gaze channel${r.gazeChannels === 1 ? '' : 's'}` : '');
  if (r.morphTargets.length) s += `, ${r.morphTargets.length} morph targets (${r.morphTargets.map((n) => `"${n}"`).join(', ')})`;
  return s + '\n';
}
