import { Bone, Mesh, SkinnedMesh, Vector3, type Object3D } from 'three';
import { SketchExpressError, suggestSetup, type RigJoint, type SetupSuggestion } from '@sketch-express/core';
import { gltfName, gltfPrimitives, meshName, meshPartName } from './gltf-mesh.ts';

export interface RigDescription {
  /** Every bone used by a skin, with rest world position and parent bone name. */
  joints: RigJoint[];
  /**
   * Names of all triangle meshes (skin, eyes, teeth…) as glTF names them: a mesh of several
   * primitives once, followed by its parts by material (`"mesh/eye"`) when it has them.
   */
  meshes: string[];
  skinnedMeshes: SkinnedMesh[];
}

/** Same limit as the CLI: larger files are refused before parsing. */
export const MAX_IMPORT_BYTES = 100 * 1024 * 1024;

const _p = new Vector3();

/**
 * Reads a loaded glTF scene (three's GLTFLoader) as the auto-setup sees a rig: joints at rest in
 * world space with their parents, and mesh names. Call before posing anything.
 */
export function describeRig(root: Object3D): RigDescription {
  root.updateMatrixWorld(true);
  const bones = new Set<Bone>();
  const skinnedMeshes: SkinnedMesh[] = [];
  const meshes: string[] = [];
  root.traverse((o) => {
    if ((o as SkinnedMesh).isSkinnedMesh) {
      const sm = o as SkinnedMesh;
      skinnedMeshes.push(sm);
      for (const b of sm.skeleton.bones) bones.add(b);
    }
    if ((o as Mesh).isMesh && !meshes.includes(meshName(o as Mesh))) {
      // the mesh, then its parts by material (as the CLI lists them)
      meshes.push(meshName(o as Mesh));
      for (const p of gltfPrimitives(o as Mesh)) {
        const part = meshPartName(p);
        if (part && !meshes.includes(part)) meshes.push(part);
      }
    }
  });
  const joints: RigJoint[] = [...bones].map((b) => {
    b.getWorldPosition(_p);
    const parent = b.parent && (bones.has(b.parent as Bone) || (b.parent as Bone).isBone) ? gltfName(b.parent) : null;
    return { name: gltfName(b), position: [_p.x, _p.y, _p.z], parent };
  });
  return { joints, meshes, skinnedMeshes };
}

/**
 * Checks an imported model before it replaces anything in the session, and proposes a setup.
 * Throws SketchExpressError naming the file for: too large, no skin, no facial joints.
 */
export function inspectImportedRig(root: Object3D, byteLength: number, fileName: string): { rig: RigDescription; suggestion: SetupSuggestion } {
  if (byteLength > MAX_IMPORT_BYTES) {
    throw new SketchExpressError(`${fileName}: ${(byteLength / 2 ** 20).toFixed(1)} MiB is over the ${MAX_IMPORT_BYTES / 2 ** 20} MiB limit`, { file: fileName });
  }
  const rig = describeRig(root);
  if (rig.skinnedMeshes.length === 0 || rig.joints.length === 0) {
    throw new SketchExpressError(`${fileName}: the model has no skin (no skinned mesh with joints), so there is nothing to pose`, { file: fileName });
  }
  try {
    return { rig, suggestion: suggestSetup({ joints: rig.joints, meshes: rig.meshes, name: `Auto-setup for ${fileName}` }) };
  } catch (e) {
    throw new SketchExpressError(`${fileName}: ${(e as Error).message}`, { file: fileName });
  }
}
