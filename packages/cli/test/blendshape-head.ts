import type { Document } from '@gltf-transform/core';

/**
 * Turns a bundled character into a head posed by blendshapes only, like an ARKit head from a face
 * tool: the skins and every joint node go, the meshes keep their 52 morph targets. The bundled
 * characters are bound at rest (joint world × inverse bind = identity), so vertices stay put.
 */
export function stripToBlendshapeHead(doc: Document): Document {
  const root = doc.getRoot();
  const joints = new Set(root.listSkins().flatMap((s) => s.listJoints()));
  for (const node of root.listNodes()) node.setSkin(null);
  for (const mesh of root.listMeshes()) {
    for (const p of mesh.listPrimitives()) {
      for (const semantic of ['JOINTS_0', 'WEIGHTS_0']) {
        const a = p.getAttribute(semantic);
        p.setAttribute(semantic, null);
        if (a && a.listParents().length <= 1) a.dispose();
      }
    }
  }
  for (const skin of root.listSkins()) {
    skin.getInverseBindMatrices()?.dispose();
    skin.dispose();
  }
  for (const anim of root.listAnimations()) anim.dispose();
  // Joints go, their mesh-holding children are kept under the scene.
  const scene = root.listScenes()[0];
  for (const j of joints) {
    for (const child of j.listChildren()) if (!joints.has(child)) scene.addChild(child);
  }
  for (const j of joints) j.dispose();
  return doc;
}
