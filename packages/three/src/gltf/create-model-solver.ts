import { createSolver, type Setup, type Solver, type SolverOptions, type Surface } from '@sketch-express/core';
import { createBvhSurface } from '../create-bvh-surface.ts';
import { withoutColliderParts, type Model } from './describe-document.ts';
import { findSetupSkin, skinPointRest } from './create-model-blendshape-driver.ts';

export interface ModelSurfaceOptions {
  /** false = three's brute-force raycast (the benchmark baseline). Default true. */
  bvh?: boolean;
  /** Wraps each surface the solver gets (skin and colliders), e.g. to count or record its casts. */
  wrap?: (surface: Surface, meshName: string) => Surface;
}

/**
 * Wires a model to the engine: its skin as the reference mesh, the setup's collider meshes,
 * its rest joints — or, for a setup of skin points (a head posed by blendshapes), the skin
 * vertices it names.
 */
export function createModelSolver(model: Model, setup: Setup, options: Partial<SolverOptions> = {}, surfaces: ModelSurfaceOptions = {}): Solver {
  const { bvh = true, wrap = (s: Surface) => s } = surfaces;
  const skinMesh = withoutColliderParts(findSetupSkin(model, setup), setup);
  const skin = wrap(createBvhSurface(skinMesh, { bvh }), skinMesh.name);
  const colliders: Record<string, Surface> = {};
  for (const c of setup.canvases) {
    for (const name of c.colliders) {
      if (colliders[name]) continue;
      const m = model.meshes.find((k) => k.name === name || k.nodeName === name);
      if (m) colliders[name] = wrap(createBvhSurface(m, { bvh }), name);
    }
  }
  const restJoints = setup.skinPoints ? skinPointRest(model, setup) : model.joints;
  return createSolver({ setup, restJoints, skin, colliders }, options);
}
