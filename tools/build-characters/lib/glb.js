// Writes one character as a GLB with @gltf-transform/core: a flat skeleton (head → facial
// joints), one skin shared by every mesh, vertex colours, sparse Face Unit morph targets.
import { Document, NodeIO } from '@gltf-transform/core';

function floatAccessor(doc, buffer, type, array) {
  return doc.createAccessor().setType(type).setArray(Float32Array.from(array)).setBuffer(buffer);
}

function colorAccessor(doc, buffer, colors) {
  const n = colors.length / 3;
  const out = new Uint8Array(n * 4);
  for (let i = 0; i < n; i++) {
    for (let k = 0; k < 3; k++) out[4 * i + k] = Math.max(0, Math.min(255, Math.round(colors[3 * i + k] * 255)));
    out[4 * i + 3] = 255;
  }
  return doc.createAccessor().setType('VEC4').setArray(out).setNormalized(true).setBuffer(buffer);
}

/**
 * character: { name, joints: Map name → [x,y,z] (world, metres), jointNames (head first),
 *   meshes: [{ name, positions, normals, colors, indices, joints (Uint8 ×4), weights (Float32 ×4),
 *              material: {color, roughness}, targets?: [{ name, delta: Float32Array }] }],
 *   extras }
 */
export async function writeGlb(character) {
  const doc = new Document();
  doc.getRoot().getAsset().generator = 'sketch-express tools/build-characters';
  const buffer = doc.createBuffer();
  const scene = doc.createScene(character.name);
  doc.getRoot().setDefaultScene(scene);

  const [rootName, ...faceNames] = character.jointNames;
  const rootPos = character.joints.get(rootName);
  const head = doc.createNode(rootName).setTranslation(rootPos);
  const nodes = [head];
  for (const n of faceNames) {
    const p = character.joints.get(n);
    const node = doc.createNode(n).setTranslation([p[0] - rootPos[0], p[1] - rootPos[1], p[2] - rootPos[2]]);
    head.addChild(node);
    nodes.push(node);
  }
  scene.addChild(head);
  const ibm = new Float32Array(16 * nodes.length);
  character.jointNames.forEach((n, i) => {
    const p = character.joints.get(n);
    ibm.set([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -p[0], -p[1], -p[2], 1], 16 * i);
  });
  const skin = doc.createSkin('face')
    .setSkeleton(head)
    .setInverseBindMatrices(doc.createAccessor().setType('MAT4').setArray(ibm).setBuffer(buffer));
  for (const n of nodes) skin.addJoint(n);

  for (const m of character.meshes) {
    const mat = doc.createMaterial(m.name)
      .setBaseColorFactor([...m.material.color, 1])
      .setRoughnessFactor(m.material.roughness)
      .setMetallicFactor(0);
    const nv = m.positions.length / 3;
    const prim = doc.createPrimitive()
      .setMaterial(mat)
      .setIndices(doc.createAccessor().setType('SCALAR').setArray(nv < 65536 ? Uint16Array.from(m.indices) : Uint32Array.from(m.indices)).setBuffer(buffer))
      .setAttribute('POSITION', floatAccessor(doc, buffer, 'VEC3', m.positions))
      .setAttribute('NORMAL', floatAccessor(doc, buffer, 'VEC3', m.normals))
      .setAttribute('COLOR_0', colorAccessor(doc, buffer, m.colors))
      .setAttribute('JOINTS_0', doc.createAccessor().setType('VEC4').setArray(m.joints).setBuffer(buffer))
      .setAttribute('WEIGHTS_0', floatAccessor(doc, buffer, 'VEC4', m.weights));
    const mesh = doc.createMesh(m.name).addPrimitive(prim);
    if (m.targets?.length) {
      for (const t of m.targets) {
        const acc = floatAccessor(doc, buffer, 'VEC3', t.delta);
        // sparse needs at least one non-zero entry; an all-zero target is stored dense
        if (t.delta.some((v) => v !== 0)) acc.setSparse(true);
        prim.addTarget(doc.createPrimitiveTarget(t.name).setAttribute('POSITION', acc));
      }
      mesh.setWeights(m.targets.map(() => 0)).setExtras({ targetNames: m.targets.map((t) => t.name) });
    }
    scene.addChild(doc.createNode(m.name).setMesh(mesh).setSkin(skin));
  }
  if (character.extras) scene.setExtras(character.extras);
  return new NodeIO().writeBinary(doc);
}
