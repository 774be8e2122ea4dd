import { Matrix3, Matrix4, Vector3 } from 'three';
import { anchorJoints, createCaptureRig, SketchExpressError, type CaptureRig } from '@sketch-express/core';
import type { Model, ModelMesh } from './describe-document.ts';
import { vertexMatrices } from './describe-document.ts';

/**
 * The CaptureRig of a model: its skin's morph targets (named by the mesh's `extras.targetNames`,
 * the glTF convention) read at the setup joints' skin points, in world units. Throws when the
 * skin has no named morph targets — a face capture needs blendshapes to map from (the bundled
 * characters carry the 52 ARKit-named Face Units).
 */
export function readCaptureRig(model: Model, skin: ModelMesh, restPositions: ArrayLike<number>): CaptureRig {
  const node = model.document.getRoot().listNodes().find((n) => n.getName() === skin.nodeName && n.getMesh());
  const mesh = node?.getMesh();
  if (!node || !mesh) throw new SketchExpressError(`${model.file}: the skin mesh "${skin.name}" has no node`, { file: model.file });
  const prims = mesh.listPrimitives().filter((p) => p.getMode() === 4);
  const names = (mesh.getExtras() as { targetNames?: unknown }).targetNames;
  const targetCount = prims[0]?.listTargets().length ?? 0;
  if (!targetCount || !Array.isArray(names) || names.length !== targetCount || !names.every((n) => typeof n === 'string' && n)) {
    throw new SketchExpressError(
      `${model.file}: the skin mesh "${skin.name}" has ${targetCount ? `${targetCount} morph targets but no names for them (mesh.extras.targetNames)` : 'no morph targets'}; ` +
        'a face capture maps blendshapes (ARKit names such as jawOpen) to the curves, so capture on a character that has them, such as the bundled cast',
      { file: model.file },
    );
  }
  // Merged vertex → (primitive, local vertex), in describeDocument's order.
  const starts: number[] = [];
  let count = 0;
  for (const p of prims) {
    starts.push(count);
    count += p.getAttribute('POSITION')!.getCount();
  }
  const matrices = prims.map((p) => vertexMatrices(node, p));
  const targets = prims.map((p) => p.listTargets().map((t) => t.getAttribute('POSITION')));
  const m = new Matrix4();
  const linear = new Matrix3();
  const v = new Vector3();
  const e = [0, 0, 0];
  const anchors = anchorJoints(skin.positions, skin.index, restPositions);
  return createCaptureRig(anchors, names as string[], (shape, vertex, out) => {
    let p = prims.length - 1;
    while (p > 0 && starts[p] > vertex) p--;
    const local = vertex - starts[p];
    const attr = targets[p][shape];
    if (!attr) {
      out[0] = out[1] = out[2] = 0;
      return;
    }
    v.fromArray(attr.getElement(local, e)).applyMatrix3(linear.setFromMatrix4(matrices[p](local, m)));
    out[0] = v.x;
    out[1] = v.y;
    out[2] = v.z;
  });
}
