import { Matrix4, Quaternion, Vector3 } from 'three';
import type { Node } from '@gltf-transform/core';
import { gazeEyeRotation, SketchExpressError, type AnimationSamples, type Setup } from '@sketch-express/core';
import type { Model } from './describe-document.ts';
import { jointNodes } from './pose-model.ts';
import { distinctFloat32Frames } from './distinct-float32-frames.ts';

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

const turn = new Quaternion();

/** An eye node's parent world rotation and its own rest rotation: what every turned frame starts from. */
function eyeFrame(node: Node): { parent: Quaternion; rest: Quaternion } {
  const parent = new Quaternion();
  const p = node.getParentNode();
  if (p) new Matrix4().fromArray(Array.from(p.getWorldMatrix())).decompose(new Vector3(), parent, new Vector3());
  const [x, y, z, w] = node.getRotation();
  return { parent, rest: new Quaternion(x, y, z, w) };
}

/**
 * The local rotation of an eye node turned by `gaze` in world space (gazeEyeRotation) on top of
 * its rest rotation: parent⁻¹ · turn · parent · rest.
 */
function turnedLocal(frame: { parent: Quaternion; rest: Quaternion }, gaze: readonly [number, number], out: Quaternion): Quaternion {
  const [x, y, z, w] = gazeEyeRotation(gaze);
  turn.set(x, y, z, w);
  return out.copy(frame.parent).invert().multiply(turn).multiply(frame.parent).multiply(frame.rest);
}

/** Turns the model's eye joints to look where `gaze` says (their local rotation; translation and scale kept). */
export function turnEyes(model: Model, eyes: Eyes, gaze: readonly [number, number]): void {
  const q = new Quaternion();
  for (const node of eyeNodes(model, eyes)) {
    turnedLocal(eyeFrame(node), gaze, q);
    node.setRotation([q.x, q.y, q.z, q.w]);
  }
}

/**
 * The gaze of a sampled animation as `rotation` channels (LINEAR; STEP when stepped) of the eye joints, added to the
 * clip `name` (created when missing). Returns the nodes animated: none without a gaze.
 */
export function addEyeRotationChannels(model: Model, eyes: Eyes, samples: AnimationSamples, name: string): string[] {
  const gaze = samples.gaze;
  if (!gaze) return [];
  const doc = model.document;
  const root = doc.getRoot();
  const nodes = eyeNodes(model, eyes);
  const keep = distinctFloat32Frames(samples.timesSec);
  const buffer = root.listBuffers()[0] ?? doc.createBuffer();
  const clip = root.listAnimations().find((a) => a.getName() === name) ?? doc.createAnimation(name);
  const input = doc.createAccessor(`${name}.eyes.time`).setType('SCALAR').setArray(Float32Array.from(keep, (f) => samples.timesSec[f])).setBuffer(buffer);
  const q = new Quaternion();
  for (const node of nodes) {
    const frame = eyeFrame(node);
    const out = new Float32Array(4 * keep.length);
    keep.forEach((f, k) => {
      turnedLocal(frame, [gaze[2 * f], gaze[2 * f + 1]], q);
      out.set([q.x, q.y, q.z, q.w], 4 * k);
    });
    const output = doc.createAccessor(`${name}.${node.getName()}.rotation`).setType('VEC4').setArray(out).setBuffer(buffer);
    const sampler = doc.createAnimationSampler().setInput(input).setOutput(output).setInterpolation(samples.step ? 'STEP' : 'LINEAR');
    clip.addSampler(sampler).addChannel(doc.createAnimationChannel().setTargetNode(node).setTargetPath('rotation').setSampler(sampler));
  }
  return nodes.map((n) => n.getName());
}
