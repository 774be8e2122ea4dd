import { Matrix4, Vector3 } from 'three';
import type { Node } from '@gltf-transform/core';
import type { Vec3 } from '@sketch-express/core';
import type { Model } from './describe-document.ts';
import { skinJoints } from './skin-joints.ts';

/**
 * Moves joints of the model's document to posed world positions by changing their local
 * translation (rotation and scale stay). Parents are set before children, so a posed joint
 * under another posed joint (lips under the jaw) still lands exactly where it was solved.
 */
export function poseModel(model: Model, posed: Record<string, Vec3>): void {
  const nodes = jointNodes(model);
  const depth = (n: Node): number => {
    let d = 0;
    for (let p = n.getParentNode(); p; p = p.getParentNode()) d++;
    return d;
  };
  const order = Object.keys(posed)
    .map((name) => nodes.get(name))
    .filter((n): n is Node => !!n)
    .sort((a, b) => depth(a) - depth(b));
  const inv = new Matrix4();
  const t = new Vector3();
  for (const node of order) {
    const target = posed[node.getName()];
    const parent = node.getParentNode();
    t.set(target[0], target[1], target[2]);
    if (parent) t.applyMatrix4(inv.fromArray(parent.getWorldMatrix()).invert());
    node.setTranslation([t.x, t.y, t.z]);
  }
}

/** Each joint node by name (of two of one name, the first in the scene: skinJoints). */
export function jointNodes(model: Model): Map<string, Node> {
  return skinJoints(model.document).nodes;
}
