// Folded (flipped) skin triangles at the extreme strokes of every canvas: the measure of how well a
// setup's limits keep a stroke pulled far past any expression from folding the skin.
import type { Setup, Solver } from '@sketch-express/core';
import { createModelSolver, findSkinMesh, type Model } from '@sketch-express/three/gltf';
// @ts-expect-error -- plain JS geometry helper of the character build
import { flippedTriangles } from '../../../tools/build-characters/lib/geometry.js';

/**
 * Counts the skin's triangles turned over by a solver's pose, skinned by translation as the app
 * poses a rig: each driven joint at its solved world position, every other joint following its
 * nearest driven ancestor; over every triangle primitive of the skin.
 */
export function foldCounter(model: Model, setup: Setup): (s: Solver) => number {
  const skin = findSkinMesh(model, setup.skinMesh);
  const skinJoints = skin.node.getSkin()!.listJoints().map((j) => j.getName());
  const influences: number[] = [];
  for (const prim of skin.node.getMesh()!.listPrimitives()) {
    const J = prim.getAttribute('JOINTS_0')!, W = prim.getAttribute('WEIGHTS_0')!;
    for (let v = 0, a = [0, 0, 0, 0], b = [0, 0, 0, 0]; v < J.getCount(); v++) { J.getElement(v, a); W.getElement(v, b); influences.push(...a, ...b); }
  }
  const nv = skin.positions.length / 3;
  if (influences.length !== 8 * nv) throw new Error(`${model.file}: ${influences.length / 8} skinned vertices, ${nv} positions`);
  return (s) => {
    const own = new Map(s.jointNames.map((n, i) => [n, [0, 1, 2].map((a) => s.positions[3 * i + a] - s.restPositions[3 * i + a])]));
    const offset = skinJoints.map((n) => {
      for (let p: string | null = n; p; p = model.jointParents.get(p) ?? null) if (own.has(p)) return own.get(p)!;
      return null;
    });
    const posed = Float64Array.from(skin.positions);
    for (let v = 0; v < nv; v++) {
      for (let k = 0; k < 4; k++) {
        const o = offset[influences[8 * v + k]];
        const w = influences[8 * v + 4 + k];
        if (o && w) for (let a = 0; a < 3; a++) posed[3 * v + a] += w * o[a];
      }
    }
    return flippedTriangles(skin.positions, posed, skin.index).length;
  };
}

/**
 * Folded triangles summed over the 8 extreme strokes of every canvas (all edit points in one
 * corner or at the middle of one edge), with the setup's limits (`on`) and without (`off`).
 */
export function extremeFolds(model: Model, setup: Setup): { on: number; off: number } {
  const folded = foldCounter(model, setup);
  const on = createModelSolver(model, setup);
  const off = createModelSolver(model, setup, { limits: false });
  const total = { on: 0, off: 0 };
  for (const c of setup.canvases) {
    for (const [u, v] of [[0, 0], [1, 0], [0, 1], [1, 1], [0.5, 0], [0.5, 1], [0, 0.5], [1, 0.5]]) {
      for (const [s, key] of [[on, 'on'], [off, 'off']] as const) {
        s.reset();
        s.setEditPoints(c.id, c.jointNames.flatMap(() => [u * c.width, v * c.height]));
        s.solve();
        total[key] += folded(s);
      }
    }
  }
  return total;
}
