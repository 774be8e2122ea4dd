import { describe, expect, it } from 'vitest';
import { Document } from '@gltf-transform/core';
import { describeDocument, withoutColliderParts } from '../src/gltf/index.ts';

/** One mesh "head" of three one-triangle primitives: materials "skin", none, and "eye". */
function oneObjectHead(): Document {
  const doc = new Document();
  const buffer = doc.createBuffer();
  const mesh = doc.createMesh('head');
  const materials = [doc.createMaterial('skin'), null, doc.createMaterial('eye')];
  materials.forEach((m, k) => {
    const position = doc.createAccessor().setType('VEC3').setBuffer(buffer).setArray(new Float32Array([k, 0, 0, k + 1, 0, 0, k, 1, 0]));
    const prim = doc.createPrimitive().setAttribute('POSITION', position);
    if (m) prim.setMaterial(m);
    mesh.addPrimitive(prim);
  });
  doc.createScene().addChild(doc.createNode('head').setMesh(mesh));
  return doc;
}

describe('describeDocument: parts of a mesh by material', () => {
  it('lists the named materials as parts after the mesh, and a part made a collider leaves the skin (unnamed ones stay, as in the app)', () => {
    const model = describeDocument(oneObjectHead(), 'head.glb');
    expect(model.meshes.map((m) => m.name)).toEqual(['head', 'head/skin', 'head/eye']);
    const whole = model.meshes[0];
    expect(whole.index.length / 3).toBe(3);
    expect(whole.parts!.map((p) => [p.name, p.partOf, p.index.length / 3])).toEqual([['head/skin', 'head', 1], ['head/eye', 'head', 1]]);
    const skin = withoutColliderParts(whole, { canvases: [{ colliders: ['head/eye'] }] });
    expect(skin.index.length / 3).toBe(2);
    expect(Array.from(skin.positions.filter((_, i) => i % 3 === 0))).toEqual([0, 1, 0, 1, 2, 1]); // the skin and the unnamed triangle
    expect(withoutColliderParts(whole, { canvases: [{ colliders: ['elsewhere'] }] })).toBe(whole);
    expect(withoutColliderParts(whole, { canvases: [{ colliders: ['head/eye'] }], skinPoints: { a: 0 } })).toBe(whole);
  });
});
