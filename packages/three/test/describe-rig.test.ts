import { describe, expect, it } from 'vitest';
import { existsSync, readFileSync } from 'node:fs';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { Bone, BufferGeometry, Group, Mesh, Skeleton, SkinnedMesh } from 'three';
import { describeRig, inspectImportedRig } from '../src/index.ts';

import { FIXTURES as RIGS } from '../../cli/test/fixtures.ts';

async function load(path: string) {
  const bytes = readFileSync(path);
  const ab = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
  const gltf = await new GLTFLoader().parseAsync(ab, '');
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
