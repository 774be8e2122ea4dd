import { describe, expect, it } from 'vitest';
import { existsSync, readFileSync } from 'node:fs';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { Bone, BufferGeometry, Group, Mesh, Skeleton, SkinnedMesh } from 'three';
import { describeRig, gltfMeshGroups, gltfPrimitives, inspectImportedRig, meshName, meshNodeName, meshPartName, tagGltfMeshes } from '../src/index.ts';

import { FIXTURES as RIGS } from '../../cli/test/fixtures.ts';

async function load(path: string) {
  const bytes = readFileSync(path);
  const ab = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
  const gltf = await new GLTFLoader().parseAsync(ab, '');
  tagGltfMeshes(gltf);
  return { scene: gltf.scene, size: bytes.byteLength };
}

describe('describeRig / inspectImportedRig (three.js importer side)', () => {
  for (const file of ['Male_Adult_08.glb', 'makehuman_default_rig.glb']) {
    it.skipIf(!existsSync(RIGS + file))(`${file}: joints at rest and a proposed setup with lips and brows`, async () => {
      const { scene, size } = await load(RIGS + file);
      const { rig, suggestion } = inspectImportedRig(scene, size, file);
      expect(rig.joints.length).toBeGreaterThan(50);
      const ids = suggestion.setup.canvases.map((c) => c.id);
      expect(ids).toContain('upperLip');
      expect(ids).toContain('lowerLip');
      expect(ids.some((i) => i.startsWith('brow'))).toBe(true);
    });
  }

  it.skipIf(!existsSync(RIGS + 'Male_Adult_08.glb'))('a glTF mesh of several primitives is one mesh by its glTF name, its primitives in order, and its materials its parts', async () => {
    const { scene } = await load(RIGS + 'Male_Adult_08.glb');
    const meshes: Mesh[] = [];
    scene.traverse((o) => { if ((o as Mesh).isMesh) meshes.push(o as Mesh); });
    // GLTFLoader names the primitives apart; the CLI and Blender see one mesh.
    expect(meshes.map((m) => m.name)).toEqual(['m014_hipoly_81_bones_opacity_1', 'm014_hipoly_81_bones_opacity_2', 'm014_hipoly_81_bones_opacity_3']);
    // ... then its parts by material, as the CLI lists them (ModelMesh parts)
    const parts = ['m014_body', 'm014_head', 'm014_opacity'].map((m) => `m014_hipoly_81_bones_opacity/${m}`);
    expect(describeRig(scene).meshes).toEqual(['m014_hipoly_81_bones_opacity', ...parts]);
    expect(meshes.map(meshPartName)).toEqual(parts);
    expect(meshes.map(meshName)).toEqual(Array(3).fill('m014_hipoly_81_bones_opacity'));
    expect(meshNodeName(meshes[2])).toBe('m014_hipoly_81_bones_opacity');
    expect(gltfPrimitives(meshes[2])).toEqual(meshes);
    expect(gltfMeshGroups([meshes[1], meshes[0], meshes[2]])).toEqual([meshes]);
    // Not loaded by GLTFLoader (no tag): a mesh is its own.
    const plain = new Mesh(new BufferGeometry());
    plain.name = 'statue';
    expect([meshName(plain), gltfPrimitives(plain)]).toEqual(['statue', [plain]]);
  });

  it('the bundled default character gives the same joints as the Node reader', async () => {
    const { scene } = await load(new URL('../../../assets/characters/ava.glb', import.meta.url).pathname);
    const rig = describeRig(scene);
    const lips = rig.joints.find((j) => j.name === 'lips.L')!;
    expect(lips.position[0]).toBeGreaterThan(0); // character's left is +X
    expect(lips.parent).toBe('head');
  });

  it('refuses a model without a skin, and one with no facial joints', () => {
    const plain = new Group();
    plain.add(new Mesh(new BufferGeometry()));
    expect(() => inspectImportedRig(plain, 10, 'statue.glb')).toThrow(/^statue\.glb: the model has no skin/);
    const hips = new Bone();
    hips.name = 'Hips';
    const body = new SkinnedMesh(new BufferGeometry());
    body.add(hips);
    body.bind(new Skeleton([hips]));
    const g = new Group();
    g.add(body);
    expect(() => inspectImportedRig(g, 10, 'body.glb')).toThrow(/^body\.glb: no usable facial joints/);
    expect(() => inspectImportedRig(g, 200 * 2 ** 20, 'big.glb')).toThrow(/^big\.glb: 200\.0 MiB is over the 100 MiB limit/);
  });
});
