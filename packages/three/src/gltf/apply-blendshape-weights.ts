import type { Mesh } from '@gltf-transform/core';
import { shapeKey } from '@sketch-express/core';
import type { Model } from './describe-document.ts';

/**
 * Every mesh of the model with named morph targets, and for each of its targets the index of the
 * same-named shape in `shapes` (or -1): a jawOpen fitted on the skin also opens the teeth and
 * tongue meshes that have a jawOpen of their own.
 */
export function meshesWithShapes(model: Model, shapes: readonly string[]): { mesh: Mesh; map: number[] }[] {
  const index = new Map(shapes.map((s, i) => [shapeKey(s), i]));
  const out: { mesh: Mesh; map: number[] }[] = [];
  for (const mesh of model.document.getRoot().listMeshes()) {
    const names = (mesh.getExtras() as { targetNames?: unknown }).targetNames;
    if (!Array.isArray(names)) continue;
    const map = names.map((n) => (typeof n === 'string' ? index.get(shapeKey(n)) ?? -1 : -1));
    if (map.some((i) => i >= 0)) out.push({ mesh, map });
  }
  return out;
}

/** Sets the meshes' default morph weights (glTF `mesh.weights`) to fitted blendshape weights, by name. */
export function applyBlendshapeWeights(model: Model, shapes: readonly string[], weights: ArrayLike<number>): void {
  for (const { mesh, map } of meshesWithShapes(model, shapes)) mesh.setWeights(map.map((i) => (i >= 0 ? weights[i] : 0)));
}
