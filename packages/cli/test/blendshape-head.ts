import type { Document } from '@gltf-transform/core';
import { compactPrimitive } from '@gltf-transform/functions';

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

/**
 * Splits the mesh with the most morph targets into two primitives, as a face tool that gives the
 * lips (or any part) their own material writes it: the triangles below `belowY` (world Y of their
 * first vertex, the head at rest unmoved) go to a second primitive with its own material. Both
 * are compacted, each keeps every morph target for its own vertices.
 */
export function splitSkinPrimitive(doc: Document, belowY: number): Document {
  const mesh = doc.getRoot().listMeshes().reduce((a, m) => (m.listPrimitives()[0].listTargets().length > a.listPrimitives()[0].listTargets().length ? m : a));
  const first = mesh.listPrimitives()[0];
  const position = first.getAttribute('POSITION')!.getArray()!;
  const index = first.getIndices()!.getArray()!;
  const upper: number[] = [];
  const lower: number[] = [];
  for (let t = 0; t < index.length; t += 3) (position[3 * index[t] + 1] < belowY ? lower : upper).push(index[t], index[t + 1], index[t + 2]);
  const second = first.clone();
  // (a clone shares its morph targets: give it its own, so compacting one leaves the other's)
  for (const t of second.listTargets()) second.removeTarget(t).addTarget(t.clone());
  first.setIndices(doc.createAccessor().setType('SCALAR').setArray(new Uint32Array(upper)).setBuffer(first.getIndices()!.getBuffer()));
  second.setIndices(doc.createAccessor().setType('SCALAR').setArray(new Uint32Array(lower)).setBuffer(first.getIndices()!.getBuffer()));
  const material = first.getMaterial();
  if (material) second.setMaterial(material.clone().setName(`${material.getName()}-lower`));
  mesh.addPrimitive(second);
  compactPrimitive(first);
  compactPrimitive(second);
  return doc;
}
