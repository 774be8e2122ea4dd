import type { Node } from '@gltf-transform/core';
import type { AnimationSamples } from '@sketch-express/core';
import { jointNodes, poseModel } from './pose-model.ts';
import { distinctFloat32Frames } from './distinct-float32-frames.ts';
import type { Model } from './describe-document.ts';

export interface AnimationClipReport {
  name: string;
  /** Samples written (sample times; float32-equal times are merged). */
  samples: number;
  durationSec: number;
  /** Joint names that got a translation channel, in the solver's order. */
  channels: string[];
}

/**
 * Adds the sampled animation to the model's document as one glTF animation clip: per moved joint
 * a `translation` channel (LINEAR sampler, STEP for a stepped animation; shared time input) holding the joint node's local
 * translation at each sample, computed parents-first exactly like poseModel, so a player that
 * composes the hierarchy puts every joint at its solved world position. A joint gets a channel
 * when its local translation leaves the rest one by more than `tolerance` model units at some
 * sample (a setup joint under a moved parent gets one too: it must stay where it was solved).
 * The nodes' static translations stay at rest. A clip of the same name is replaced.
 */
export function addAnimationClip(model: Model, samples: AnimationSamples, name: string, tolerance: number): AnimationClipReport {
  const doc = model.document;
  const root = doc.getRoot();
  const nodes = jointNodes(model);
  const names = samples.jointNames.filter((n) => nodes.has(n));
  const rest = new Map<string, [number, number, number]>();
  for (const n of names) rest.set(n, nodes.get(n)!.getTranslation().slice() as [number, number, number]);

  const keep = distinctFloat32Frames(samples.timesSec);
  const J = samples.jointNames.length;
  const local = new Map<string, Float32Array>();
  for (const n of names) local.set(n, new Float32Array(3 * keep.length));
  const moved = new Set<string>();
  const posed: Record<string, [number, number, number]> = {};
  try {
    keep.forEach((f, s) => {
      for (let j = 0; j < J; j++) {
        const o = 3 * (f * J + j);
        posed[samples.jointNames[j]] = [samples.positions[o], samples.positions[o + 1], samples.positions[o + 2]];
      }
      poseModel(model, posed);
      for (const n of names) {
        const t = nodes.get(n)!.getTranslation();
        local.get(n)!.set(t, 3 * s);
        const r = rest.get(n)!;
        if (Math.abs(t[0] - r[0]) > tolerance || Math.abs(t[1] - r[1]) > tolerance || Math.abs(t[2] - r[2]) > tolerance) moved.add(n);
      }
    });
  } finally {
    for (const [n, t] of rest) nodes.get(n)!.setTranslation(t);
  }

  for (const old of root.listAnimations()) if (old.getName() === name) disposeAnimation(old);
  const buffer = root.listBuffers()[0] ?? doc.createBuffer();
  const times = new Float32Array(keep.length);
  keep.forEach((f, s) => (times[s] = samples.timesSec[f]));
  const input = doc.createAccessor(`${name}.time`).setType('SCALAR').setArray(times).setBuffer(buffer);
  const clip = doc.createAnimation(name);
  if (samples.sound) clip.setExtras({ sound: samples.sound, soundStart: samples.soundStart ?? 0 }); // for engines pairing the clip with its audio
  const channels = names.filter((n) => moved.has(n));
  for (const n of channels) {
    const node: Node = nodes.get(n)!;
    const output = doc.createAccessor(`${name}.${n}.translation`).setType('VEC3').setArray(local.get(n)!).setBuffer(buffer);
    const sampler = doc.createAnimationSampler().setInput(input).setOutput(output).setInterpolation(samples.step ? 'STEP' : 'LINEAR');
    clip.addSampler(sampler).addChannel(doc.createAnimationChannel().setTargetNode(node).setTargetPath('translation').setSampler(sampler));
  }
  if (channels.length === 0) {
    // glTF needs ≥ 1 channel per animation; a still animation is one flat channel on the first joint.
    const n = names[0];
    if (n) {
      const output = doc.createAccessor(`${name}.${n}.translation`).setType('VEC3').setArray(local.get(n)!).setBuffer(buffer);
      const sampler = doc.createAnimationSampler().setInput(input).setOutput(output).setInterpolation(samples.step ? 'STEP' : 'LINEAR');
      clip.addSampler(sampler).addChannel(doc.createAnimationChannel().setTargetNode(nodes.get(n)!).setTargetPath('translation').setSampler(sampler));
    }
  }
  return { name, samples: keep.length, durationSec: keep.length ? samples.timesSec[keep[keep.length - 1]] : 0, channels };
}

function disposeAnimation(anim: ReturnType<Model['document']['createAnimation']>): void {
  for (const s of anim.listSamplers()) {
    const acc = [s.getInput(), s.getOutput()];
    s.dispose();
    for (const a of acc) if (a && a.listParents().length <= 1) a.dispose();
  }
  anim.dispose();
}
