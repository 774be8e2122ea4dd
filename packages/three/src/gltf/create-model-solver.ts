import { createSolver, type Setup, type Solver, type SolverOptions, type Surface } from '@sketch-express/core';
import { createBvhSurface } from '../create-bvh-surface.ts';
import { findSkinMesh, type Model } from './describe-document.ts';

/**
 * Wires a model to the engine: its skin as the reference mesh, the setup's collider meshes,
 * its rest joints. `bvh: false` uses three's brute-force raycast (benchmark baseline).
 */
export function createModelSolver(model: Model, setup: Setup, options: Partial<SolverOptions> = {}, bvh = true): Solver {
  const skinMesh = findSkinMesh(model, setup.skinMesh);
  const skin = createBvhSurface(skinMesh, { bvh });
  const colliders: Record<string, Surface> = {};
  for (const c of setup.canvases) {
    for (const name of c.colliders) {
      if (colliders[name]) continue;
      const m = model.meshes.find((k) => k.name === name || k.nodeName === name);
      if (m) colliders[name] = createBvhSurface(m, { bvh });
    }
  }
  return createSolver({ setup, restJoints: model.joints, skin, colliders }, options);
}
