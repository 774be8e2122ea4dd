import type { Node } from '@gltf-transform/core';
import { GAZE_SHAPES, type AnimationSamples, type Setup } from '@sketch-express/core';
import type { Model } from './describe-document.ts';
import { gazeWeightTable, hasGazeShapes, meshesWithShapes } from './apply-blendshape-weights.ts';
import { createModelBlendshapeDriver } from './create-model-blendshape-driver.ts';
import { distinctFloat32Frames } from './distinct-float32-frames.ts';
import { addEyeRotationChannels } from './turn-eyes.ts';

export interface BlendshapeClipReport {
  name: string;
  samples: number;
  durationSec: number;
  /** Nodes that got a `weights` channel (the skin, and teeth or tongue with same-named targets). */
  nodes: string[];
}

/**
 * Adds a glTF animation clip of morph-target weights: per node whose mesh has targets named like
 * `shapes` and whose weights move, one `weights` channel (LINEAR, or STEP with `step`: a stepped
 * animation; shared time input) with every target's weight at every
 * sample — the glTF way to animate blendshapes, which three.js, Blender and game engines play.
 * `weights` is samples × shapes, row-major. A clip of the same name is replaced, or with `append`
 * gets the channels added (the gaze of a clip of joint translations).
 */
export function addBlendshapeClip(
  model: Model, timesSec: ArrayLike<number>, shapes: readonly string[], weights: ArrayLike<number>, name: string,
  { append = false, step = false, sound, soundStart = 0 }: { append?: boolean; step?: boolean; sound?: string; soundStart?: number } = {},
): BlendshapeClipReport {
  const doc = model.document;
  const root = doc.getRoot();
  const S = shapes.length;
  const keep = distinctFloat32Frames(timesSec);
  const existing = append ? root.listAnimations().find((a) => a.getName() === name) : undefined;
  if (!append) {
    for (const old of root.listAnimations()) {
      if (old.getName() !== name) continue;
      for (const s of old.listSamplers()) s.dispose();
      old.dispose();
    }
  }
  const buffer = root.listBuffers()[0] ?? doc.createBuffer();
  const times = Float32Array.from(keep, (f) => timesSec[f]);
  const input = doc.createAccessor(`${name}.time`).setType('SCALAR').setArray(times).setBuffer(buffer);
  const clip = existing ?? doc.createAnimation(name);
  if (sound && !existing) clip.setExtras({ sound, soundStart }); // for engines pairing the clip with its audio
  const nodes: string[] = [];
  const meshes = meshesWithShapes(model, shapes);
  const tracks: { node: Node; out: Float32Array; moves: boolean }[] = [];
  for (const node of root.listNodes()) {
    const entry = meshes.find((m) => m.mesh === node.getMesh());
    if (!entry) continue;
    const T = entry.map.length;
    const out = new Float32Array(keep.length * T);
    let moves = false;
    keep.forEach((f, s) => {
      for (let t = 0; t < T; t++) {
        const i = entry.map[t];
        out[s * T + t] = i >= 0 ? weights[f * S + i] : 0;
        if (out[s * T + t] !== 0) moves = true;
      }
    });
    tracks.push({ node, out, moves });
  }
  // Meshes whose weights stay 0 (eyes with only gaze targets) get no channel; glTF needs one, so a
  // still clip keeps the first.
  const kept = tracks.some((t) => t.moves) ? tracks.filter((t) => t.moves) : existing ? [] : tracks.slice(0, 1);
  for (const { node, out } of kept) {
    const output = doc.createAccessor(`${name}.${node.getName()}.weights`).setType('SCALAR').setArray(out).setBuffer(buffer);
    const sampler = doc.createAnimationSampler().setInput(input).setOutput(output).setInterpolation(step ? 'STEP' : 'LINEAR');
    clip.addSampler(sampler).addChannel(doc.createAnimationChannel().setTargetNode(node as Node).setTargetPath('weights').setSampler(sampler));
    nodes.push(node.getName());
  }
  return { name, samples: keep.length, durationSec: keep.length ? times[keep.length - 1] : 0, nodes };
}

/**
 * A sampled animation of a head posed by blendshapes (a skin-point setup) as a weights clip:
 * every sample's solved skin points fitted to morph weights (createBlendshapeDriver), then
 * addBlendshapeClip. `rest` is the solver's rest positions (flat, samples.jointNames order).
 */
export function addFittedBlendshapeClip(model: Model, setup: Setup, rest: ArrayLike<number>, samples: AnimationSamples, name: string): BlendshapeClipReport {
  const driver = createModelBlendshapeDriver(model, setup, samples.jointNames);
  const F = samples.timesSec.length;
  const D = driver.shapes.length;
  const J = samples.jointNames.length;
  // The gaze's eye shapes ride along in the same weights channels (one per node in glTF); the
  // driver never fits them, and a later same-named column wins in meshesWithShapes.
  const gaze = samples.gaze ? gazeWeightTable(samples.gaze) : null;
  const shapes = gaze ? [...driver.shapes, ...GAZE_SHAPES] : driver.shapes;
  const S = shapes.length;
  const weights = new Float32Array(F * S);
  for (let f = 0; f < F; f++) {
    weights.set(driver.update(samples.positions.subarray(3 * J * f, 3 * J * (f + 1)), rest), f * S);
    if (gaze) weights.set(gaze.subarray(f * GAZE_SHAPES.length, (f + 1) * GAZE_SHAPES.length), f * S + D);
  }
  return addBlendshapeClip(model, samples.timesSec, shapes, weights, name, { step: samples.step, sound: samples.sound, soundStart: samples.soundStart });
}

/**
 * The gaze of a sampled animation as weights channels of the eye blendshapes, added to the clip
 * `name` (a clip of joint translations; created when missing). Returns the nodes animated: none
 * when the animation has no gaze or the model no eye shapes.
 */
export function addGazeChannels(model: Model, samples: AnimationSamples, name: string): string[] {
  if (!samples.gaze || !hasGazeShapes(model)) return [];
  return addBlendshapeClip(model, samples.timesSec, GAZE_SHAPES, gazeWeightTable(samples.gaze), name, { append: true, step: samples.step }).nodes;
}

/**
 * The gaze of a sampled animation in the clip `name` of a bone rig, as the character shows it:
 * weights channels of its eye blendshapes, else rotation channels of the setup's `<eyes>` joints.
 * Call it once the meshes have all their targets (after addKeyMorphTargets). Returns the channels
 * as `<node>.weights` / `<node>.rotation`; none for a head posed by blendshapes (its fitted
 * channels carry the gaze) or without a gaze.
 */
export function addGazeToClip(model: Model, setup: Setup, samples: AnimationSamples, name: string): string[] {
  if (setup.skinPoints) return [];
  const shapes = addGazeChannels(model, samples, name);
  if (shapes.length || !setup.eyes) return shapes.map((n) => `${n}.weights`);
  return addEyeRotationChannels(model, setup.eyes, samples, name).map((n) => `${n}.rotation`);
}
