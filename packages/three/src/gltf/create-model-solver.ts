import { createSolver, SketchExpressError, type Setup, type Solver, type SolverOptions, type Surface } from '@sketch-express/core';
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
  // A model with no skin: it is the model that is wrong, not each joint the setup names.
  if (!setup.skinPoints && model.joints.size === 0 && setup.canvases.some((c) => c.jointNames.length)) throw noSkinError(model.file);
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

/** The model has no skin to pose, but the setup names joints (`setupFile`, when known, is named too). */
export function noSkinError(modelFile: string, setupFile?: string): SketchExpressError {
  return new SketchExpressError(`${modelFile}: has no skin (no joints to pose), and the setup${setupFile ? ` ${setupFile}` : ''} poses joints; export the model with its armature (skin) — a head posed by ARKit blendshapes instead takes the setup "setup suggest" proposes for it`, { file: modelFile });
}
