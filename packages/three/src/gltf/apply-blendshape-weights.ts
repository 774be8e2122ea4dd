import type { Mesh } from '@gltf-transform/core';
import { GAZE_SHAPES, gazeWeights, shapeKey } from '@sketch-express/core';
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

/**
 * Sets the meshes' default morph weights (glTF `mesh.weights`) to fitted blendshape weights, by
 * name; their other targets go to 0, or keep their weights with `keepOthers` (a gaze over a pose).
 */
export function applyBlendshapeWeights(model: Model, shapes: readonly string[], weights: ArrayLike<number>, keepOthers = false): void {
  for (const { mesh, map } of meshesWithShapes(model, shapes)) {
    const old = mesh.getWeights();
    mesh.setWeights(map.map((i, t) => (i >= 0 ? weights[i] : keepOthers ? old[t] ?? 0 : 0)));
  }
}

/** Writes a gaze into the model: the weights of its eye blendshapes (GAZE_SHAPES), other weights kept. */
export function applyGaze(model: Model, gaze: readonly [number, number]): void {
  applyBlendshapeWeights(model, GAZE_SHAPES, gazeWeights(gaze), true);
}

/** Whether any mesh of the model has a target a gaze drives. */
export function hasGazeShapes(model: Model): boolean {
  return meshesWithShapes(model, GAZE_SHAPES).length > 0;
}

/** A gaze per sample ([x, y] pairs) as eye blendshape weights, samples × GAZE_SHAPES, row-major. */
export function gazeWeightTable(gaze: ArrayLike<number>): Float32Array {
  const F = gaze.length / 2;
  const out = new Float32Array(F * GAZE_SHAPES.length);
  const w = new Float64Array(GAZE_SHAPES.length);
  for (let f = 0; f < F; f++) out.set(gazeWeights([gaze[2 * f], gaze[2 * f + 1]], w), f * GAZE_SHAPES.length);
  return out;
}
