import { createBlendshapeDriver, SketchExpressError, type BlendshapeDriver, type BlendshapeHead, type Setup, type Vec3 } from '@sketch-express/core';
import { findSkinMesh, type Model, type ModelMesh } from './describe-document.ts';
import { findBlendshapeMesh, readBlendshapeHead } from './read-blendshape-head.ts';

/**
 * The setup's skin mesh: the one it names; else, for skin points, the mesh with most ARKit
 * blendshapes (an unnamed head on an unnamed body); else the largest skinned mesh.
 */
export function findSetupSkin(model: Model, setup: Setup): ModelMesh {
  if (!setup.skinMesh && setup.skinPoints) {
    const head = findBlendshapeMesh(model);
    if (head) return head;
  }
  return findSkinMesh(model, setup.skinMesh);
}

/**
 * Rest positions of a setup's skin points (`setup.skinPoints`): each joint is a vertex of the
 * skin mesh, at rest in world space. Throws naming the file, the joint and the vertex when one is
 * out of range (a setup made for another mesh).
 */
export function skinPointRest(model: Model, setup: Setup): Map<string, Vec3> {
  const skin = findSetupSkin(model, setup);
  const n = skin.positions.length / 3;
  const out = new Map<string, Vec3>();
  for (const [name, v] of Object.entries(setup.skinPoints ?? {})) {
    if (v >= n) {
      throw new SketchExpressError(
        `${model.file}: skin point "${name}" is vertex ${v}, but the skin mesh "${skin.name}" has ${n} vertices; the setup was made for another mesh`,
        { file: model.file },
      );
    }
    out.set(name, [skin.positions[3 * v], skin.positions[3 * v + 1], skin.positions[3 * v + 2]]);
  }
  return out;
}

/** The driver that poses a model through its skin's blendshapes, for a skin-point setup and its solver's joint order. */
export function createModelBlendshapeDriver(model: Model, setup: Setup, jointNames: readonly string[], head?: BlendshapeHead): BlendshapeDriver {
  if (!setup.skinPoints) throw new SketchExpressError(`${model.file}: the setup poses bones, not skin points; there is nothing to drive by blendshapes`, { file: model.file });
  const skin = findSetupSkin(model, setup);
  try {
    return createBlendshapeDriver(head ?? readBlendshapeHead(model, skin), jointNames, setup.skinPoints);
  } catch (e) {
    if (!(e instanceof SketchExpressError) || e.message.startsWith(model.file)) throw e;
    throw new SketchExpressError(`${model.file}: ${e.message}`, { file: model.file });
  }
}
