import { Matrix3, Matrix4, Vector3 } from 'three';
import { ARKIT_SHAPES, shapeKey, SketchExpressError, type BlendshapeHead } from '@sketch-express/core';
import type { Model, ModelMesh } from './describe-document.ts';
import { vertexMatrices } from './describe-document.ts';

/**
 * A mesh's morph targets as a core BlendshapeHead: rest world positions (the ModelMesh's) and
 * each named target's world displacement per vertex (the target's POSITION through the vertex's
 * rest matrix). Names come from `mesh.extras.targetNames`, the glTF convention. Throws a message
 * naming the file when the mesh has no named targets.
 */
export function readBlendshapeHead(
  model: Model,
  skin: ModelMesh,
  why = 'blendshapes need names (ARKit names such as jawOpen) to be mapped to the curves',
): BlendshapeHead {
  const node = skin.node;
  const mesh = node.getMesh()!;
  const prims = mesh.listPrimitives().filter((p) => p.getMode() === 4);
  const names = targetNames(model, skin, why);
  const shapes = names.map((name) => ({ name, deltas: new Float32Array(skin.positions.length) }));
  const m = new Matrix4();
  const linear = new Matrix3();
  const v = new Vector3();
  const e = [0, 0, 0];
  let start = 0;
  for (const p of prims) {
    const count = p.getAttribute('POSITION')!.getCount();
    const matrixAt = vertexMatrices(node, p);
    const targets = p.listTargets().map((t) => t.getAttribute('POSITION'));
    for (let i = 0; i < count; i++) {
      linear.setFromMatrix4(matrixAt(i, m));
      for (let s = 0; s < shapes.length; s++) {
        const attr = targets[s];
        if (!attr) continue;
        v.fromArray(attr.getElement(i, e));
        if (v.x === 0 && v.y === 0 && v.z === 0) continue;
        v.applyMatrix3(linear).toArray(shapes[s].deltas, 3 * (start + i));
      }
    }
    start += count;
  }
  return { positions: skin.positions, index: skin.index, shapes };
}

/** The names of a mesh's morph targets (`mesh.extras.targetNames`); throws when it has none or they are unnamed. */
export function targetNames(model: Model, skin: ModelMesh, why: string): string[] {
  const mesh = skin.node.getMesh();
  const names = (mesh?.getExtras() as { targetNames?: unknown } | undefined)?.targetNames;
  const targetCount = mesh?.listPrimitives()[0]?.listTargets().length ?? 0;
  if (!targetCount || !Array.isArray(names) || names.length !== targetCount || !names.every((n) => typeof n === 'string' && n)) {
    throw new SketchExpressError(
      `${model.file}: the skin mesh "${skin.name}" has ${targetCount ? `${targetCount} morph targets but no names for them (mesh.extras.targetNames)` : 'no morph targets'}; ${why}`,
      { file: model.file },
    );
  }
  return names as string[];
}

const ARKIT_KEYS = new Set(ARKIT_SHAPES.map(shapeKey));

/**
 * The mesh a head's blendshapes live on: of the meshes with named morph targets, the one with most
 * ARKit names (ties: most triangles) — the head of a Ready Player Me-style body, not its teeth.
 * Null when no mesh has a named ARKit target.
 */
export function findBlendshapeMesh(model: Model): ModelMesh | null {
  let best: ModelMesh | null = null;
  let bestScore = 0;
  for (const m of model.meshes) {
    const names = (m.node.getMesh()?.getExtras() as { targetNames?: unknown } | undefined)?.targetNames;
    if (!Array.isArray(names)) continue;
    const arkit = names.filter((n) => typeof n === 'string' && ARKIT_KEYS.has(shapeKey(n))).length;
    const score = arkit * 1e7 + m.index.length;
    if (arkit > 0 && score > bestScore) [best, bestScore] = [m, score];
  }
  return best;
}
