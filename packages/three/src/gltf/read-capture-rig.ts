import { anchorJoints, createCaptureRig, type CaptureRig } from '@sketch-express/core';
import type { Model, ModelMesh } from './describe-document.ts';
import { readBlendshapeHead } from './read-blendshape-head.ts';

/**
 * The CaptureRig of a model: its skin's morph targets (named by the mesh's `extras.targetNames`,
 * the glTF convention) read at the setup joints' skin points (`skinPoints`: the solver's
 * restSkinPoints, the skin under each joint), in world units. Throws when the
 * skin has no named morph targets — a face capture needs blendshapes to map from (the bundled
 * characters carry the 52 ARKit-named Face Units).
 */
export function readCaptureRig(model: Model, skin: ModelMesh, skinPoints: ArrayLike<number>): CaptureRig {
  const head = readBlendshapeHead(
    model,
    skin,
    'a face capture maps blendshapes (ARKit names such as jawOpen) to the curves, so capture on a character that has them, such as the bundled cast',
  );
  const anchors = anchorJoints(skin.positions, skin.index, skinPoints);
  return createCaptureRig(anchors, head.shapes.map((s) => s.name), (shape, vertex, out) => {
    const d = head.shapes[shape].deltas;
    out[0] = d[3 * vertex];
    out[1] = d[3 * vertex + 1];
    out[2] = d[3 * vertex + 2];
  });
}
