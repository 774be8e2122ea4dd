import { Matrix4, Quaternion, Vector3 } from 'three';
import type { Node } from '@gltf-transform/core';
import { gazeEyeRotation, SketchExpressError, type AnimationSamples, type Setup } from '@sketch-express/core';
import type { Model } from './describe-document.ts';
import { jointNodes } from './pose-model.ts';

type Eyes = NonNullable<Setup['eyes']>;

/** The eye joints' nodes, left then right; throws naming a joint the model lacks. */
function eyeNodes(model: Model, eyes: Eyes): Node[] {
  const nodes = jointNodes(model);
  for (const n of model.document.getRoot().listNodes()) if (!nodes.has(n.getName())) nodes.set(n.getName(), n);
  return [eyes.left, eyes.right].map((name) => {
    const node = nodes.get(name);
    if (!node) throw new SketchExpressError(`${model.file}: the setup's eye joint "${name}" is not in the model`);
    return node;
  });
}

const parentQ = new Quaternion();
const turn = new Quaternion();
const scratch = { m: new Matrix4(), p: new Vector3(), s: new Vector3() };

/**
 * The local rotation of an eye node turned by `gaze` in world space (gazeEyeRotation) on top of
 * its rest rotation `rest`: parent⁻¹ · turn · parent · rest, with `parentWorld` the parent's world
 * matrix (column-major, as glTF-Transform gives it).
 */
function turnedLocal(parentWorld: ArrayLike<number> | null, rest: readonly number[], gaze: readonly [number, number], out: Quaternion): Quaternion {
  const [x, y, z, w] = gazeEyeRotation(gaze);
  turn.set(x, y, z, w);
  if (parentWorld) scratch.m.fromArray(Array.from(parentWorld)).decompose(scratch.p, parentQ, scratch.s);
  else parentQ.identity();
  return out.copy(parentQ).invert().multiply(turn).multiply(parentQ).multiply(new Quaternion(rest[0], rest[1], rest[2], rest[3]));
}

/** Turns the model's eye joints to look where `gaze` says (their local rotation; translation and scale kept). */
export function turnEyes(model: Model, eyes: Eyes, gaze: readonly [number, number]): void {
  const q = new Quaternion();
  for (const node of eyeNodes(model, eyes)) {
    const parent = node.getParentNode();
    turnedLocal(parent ? parent.getWorldMatrix() : null, node.getRotation(), gaze, q);
    node.setRotation([q.x, q.y, q.z, q.w]);
  }
}

/**
 * The gaze of a sampled animation as `rotation` channels (LINEAR) of the eye joints, added to the
 * clip `name` (created when missing). Returns the nodes animated: none without a gaze.
 */
export function addEyeRotationChannels(model: Model, eyes: Eyes, samples: AnimationSamples, name: string): string[] {
  const gaze = samples.gaze;
  if (!gaze) return [];
  const doc = model.document;
  const root = doc.getRoot();
  const nodes = eyeNodes(model, eyes);
  const keep: number[] = [];
  for (let f = 0; f < samples.timesSec.length; f++) {
    if (keep.length === 0 || Math.fround(samples.timesSec[f]) > Math.fround(samples.timesSec[keep[keep.length - 1]])) keep.push(f);
  }
  const buffer = root.listBuffers()[0] ?? doc.createBuffer();
  const clip = root.listAnimations().find((a) => a.getName() === name) ?? doc.createAnimation(name);
  const input = doc.createAccessor(`${name}.eyes.time`).setType('SCALAR').setArray(Float32Array.from(keep, (f) => samples.timesSec[f])).setBuffer(buffer);
  const q = new Quaternion();
  for (const node of nodes) {
    const parent = node.getParentNode();
    const parentWorld = parent ? parent.getWorldMatrix() : null;
    const rest = node.getRotation();
    const out = new Float32Array(4 * keep.length);
    keep.forEach((f, k) => {
      turnedLocal(parentWorld, rest, [gaze[2 * f], gaze[2 * f + 1]], q);
      out.set([q.x, q.y, q.z, q.w], 4 * k);
    });
    const output = doc.createAccessor(`${name}.${node.getName()}.rotation`).setType('VEC4').setArray(out).setBuffer(buffer);
    const sampler = doc.createAnimationSampler().setInput(input).setOutput(output).setInterpolation('LINEAR');
    clip.addSampler(sampler).addChannel(doc.createAnimationChannel().setTargetNode(node).setTargetPath('rotation').setSampler(sampler));
  }
  return nodes.map((n) => n.getName());
}
