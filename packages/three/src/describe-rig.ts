import { Bone, Box3, Matrix4, Mesh, Quaternion, SkinnedMesh, Vector3, type Object3D } from 'three';
import { faceOrientation, faceTurnNote, SketchExpressError, suggestSetup, type RigJoint, type SetupSuggestion, type Vec3 } from '@sketch-express/core';
import { gltfName, gltfPrimitives, meshName, meshPartName } from './gltf-mesh.ts';

export interface RigDescription {
  /** Every bone used by a skin, with rest world position and parent bone name. */
  joints: RigJoint[];
  /**
   * Names of all triangle meshes (skin, eyes, teeth…) as glTF names them: a mesh of several
   * primitives once, followed by its parts by material (`"mesh/eye"`) when it has them.
   */
  meshes: string[];
  /** World bounds at rest of the eye meshes (and mesh parts) by name: where the auto-setup finds the eyes. */
  meshBounds: Record<string, { min: Vec3; max: Vec3 }>;
  /** The skinned glTF meshes, their triangles and joints' summed weights: which one the auto-setup takes for the skin. */
  skins?: { name: string; triangles: number; weights: Record<string, number> }[];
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
  const eyeParts = new Map<string, Mesh[]>();
  root.traverse((o) => {
    if ((o as SkinnedMesh).isSkinnedMesh) {
      const sm = o as SkinnedMesh;
      skinnedMeshes.push(sm);
      for (const b of sm.skeleton.bones) bones.add(b);
    }
    if ((o as Mesh).isMesh) {
      const name = meshName(o as Mesh);
      const part = meshPartName(o as Mesh);
      // (only the eyes' bounds are used: measuring the skin, vertex by vertex, would be wasted)
      for (const n of [name, part]) if (n && /eye/i.test(n)) eyeParts.set(n, [...(eyeParts.get(n) ?? []), o as Mesh]);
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
  // In scene order, as the character looks bones up by name: of two bones of one name, the
  // first is the one a setup's name poses (and the one suggestSetup keeps).
  const joints: RigJoint[] = [];
  const seen = new Set<Object3D>();
  root.traverse((o) => {
    const b = o as Bone;
    if (!bones.has(b)) return;
    seen.add(b);
    b.getWorldPosition(_p);
    const parent = b.parent && (bones.has(b.parent as Bone) || (b.parent as Bone).isBone) ? gltfName(b.parent) : null;
    joints.push({ name: gltfName(b), position: [_p.x, _p.y, _p.z], parent });
  });
  for (const b of bones) {
    // (a skeleton's bone outside the scene: last, as before)
    if (seen.has(b)) continue;
    b.getWorldPosition(_p);
    joints.push({ name: gltfName(b), position: [_p.x, _p.y, _p.z], parent: b.parent ? gltfName(b.parent) : null });
  }
  const meshBounds: RigDescription['meshBounds'] = {};
  const box = new Box3();
  for (const [name, list] of eyeParts) {
    box.makeEmpty();
    // precise: through the skin (getVertexPosition), so a skinned eye is where it is drawn
    for (const m of list) box.expandByObject(m, true);
    if (!box.isEmpty()) meshBounds[name] = { min: [box.min.x, box.min.y, box.min.z], max: [box.max.x, box.max.y, box.max.z] };
  }
  return { joints, meshes, meshBounds, skins: skinWeights(skinnedMeshes), skinnedMeshes };
}

/** Per glTF mesh (as named in `meshes`) of the skinned ones: its triangles and each joint's summed skin weight. */
function skinWeights(list: SkinnedMesh[]): NonNullable<RigDescription['skins']> {
  const out = new Map<string, { name: string; triangles: number; weights: Record<string, number> }>();
  for (const sm of list) {
    const name = meshName(sm);
    const entry = out.get(name) ?? { name, triangles: 0, weights: {} };
    out.set(name, entry);
    const g = sm.geometry;
    entry.triangles += (g.index?.count ?? g.getAttribute('position')?.count ?? 0) / 3;
    const index = g.getAttribute('skinIndex');
    const weight = g.getAttribute('skinWeight');
    if (!index || !weight) continue;
    const bones = sm.skeleton.bones.map((b) => (b ? gltfName(b) : ''));
    for (let v = 0; v < index.count; v++) {
      for (let k = 0; k < 4; k++) {
        const w = weight.getComponent(v, k);
        const bone = bones[index.getComponent(v, k)];
        if (w > 0 && bone) entry.weights[bone] = (entry.weights[bone] ?? 0) + w;
      }
    }
  }
  return [...out.values()];
}

/**
 * Checks an imported model before it replaces anything in the session, and proposes a setup.
 * Throws SketchExpressError naming the file for: too large, no skin, no facial joints.
 */
/**
 * Turns a loaded glTF scene whose face does not look along +Z with +Y up (faceOrientation, from
 * its joints at rest) to face the front, as the CLI turns the document (faceFront): the quarter
 * turn on the loader's root group, which is not in the file, so joint translations read and
 * written stay in the file's own frame. Returns the note to show, or null (nothing turned).
 */
export function faceRootFront(root: Object3D, joints: RigJoint[]): string | null {
  const o = faceOrientation(joints);
  if (!o?.turn) return null;
  const m = o.turn;
  root.quaternion.premultiply(new Quaternion().setFromRotationMatrix(new Matrix4().set(m[0], m[1], m[2], 0, m[3], m[4], m[5], 0, m[6], m[7], m[8], 0, 0, 0, 0, 1)));
  root.updateMatrixWorld(true);
  return faceTurnNote(o);
}

export function inspectImportedRig(root: Object3D, byteLength: number, fileName: string): { rig: RigDescription; suggestion: SetupSuggestion } {
  if (byteLength > MAX_IMPORT_BYTES) {
    throw new SketchExpressError(`${fileName}: ${(byteLength / 2 ** 20).toFixed(1)} MiB is over the ${MAX_IMPORT_BYTES / 2 ** 20} MiB limit`, { file: fileName });
  }
  let rig = describeRig(root);
  if (rig.skinnedMeshes.length === 0 || rig.joints.length === 0) {
    throw new SketchExpressError(`${fileName}: the model has no skin (no skinned mesh with joints), so there is nothing to pose`, { file: fileName });
  }
  const turned = faceRootFront(root, rig.joints);
  if (turned) rig = describeRig(root);
  try {
    const suggestion = suggestSetup({ joints: rig.joints, meshes: rig.meshes, meshBounds: rig.meshBounds, skins: rig.skins, name: `Auto-setup for ${fileName}` });
    if (turned) suggestion.notes.unshift(turned);
    return { rig, suggestion };
  } catch (e) {
    throw new SketchExpressError(`${fileName}: ${(e as Error).message}`, { file: fileName });
  }
}
