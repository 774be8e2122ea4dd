// packGltf: a .gltf with its .bin and textures, given together, becomes the one GLB the importer reads.
import { mkdtempSync, readdirSync, readFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { beforeAll, describe, expect, it } from 'vitest';
import { NodeIO } from '@gltf-transform/core';
import fc from 'fast-check';
import { SketchExpressError } from '@sketch-express/core';
import { readModelBytes } from '../../cli/src/model/read-model.ts';
import { REPO_ROOT } from '../../cli/src/repo-root.ts';
import { packGltf, type GivenFile } from '../src/three/pack-gltf.ts';

const AVA = join(REPO_ROOT, 'assets/characters/ava.glb');

/** Ava written the way Blender's "glTF Separate" does: ava.gltf, ava.bin and the texture files. */
async function separate(): Promise<GivenFile[]> {
  const dir = mkdtempSync(join(tmpdir(), 'sketch-express-gltf-'));
  const io = new NodeIO();
  await io.write(join(dir, 'ava.gltf'), await io.read(AVA));
  return readdirSync(dir).map((name) => ({ name, bytes: new Uint8Array(readFileSync(join(dir, name))) }));
}

describe('packGltf', () => {
  let files: GivenFile[];
  beforeAll(async () => { files = await separate(); });

  it('packs ava.gltf with its .bin and textures into a GLB with the same joints, meshes and images', async () => {
    expect(files.map((f) => f.name)).toContain('ava.bin');
    const packed = await packGltf(files);
    expect(packed.fileName).toBe('ava.gltf');
    expect(packed.notes).toEqual([]);
    expect(new TextDecoder().decode(packed.bytes.subarray(0, 4))).toBe('glTF');
    const [got, want] = await Promise.all([readModelBytes(packed.bytes, 'packed.glb'), readModelBytes(new Uint8Array(readFileSync(AVA)), 'ava.glb')]);
    expect([...got.joints.keys()]).toEqual([...want.joints.keys()]);
    for (const [n, p] of want.joints) expect(got.joints.get(n)).toEqual(p);
    expect(got.meshes.map((m) => [m.name, m.positions.length])).toEqual(want.meshes.map((m) => [m.name, m.positions.length]));
    const images = (m: typeof got) => m.document.getRoot().listTextures().map((t) => t.getImage()?.byteLength);
    expect(images(got)).toEqual(images(want));
  });

  it('a lone .glb passes through; files in a folder are found by their path', async () => {
    const glb = new Uint8Array(readFileSync(AVA));
    expect((await packGltf([{ name: 'ava.glb', bytes: glb }, { name: 'notes.txt', bytes: new Uint8Array(3) }])).bytes).toBe(glb);
    const json = JSON.parse(new TextDecoder().decode(files.find((f) => f.name === 'ava.gltf')!.bytes));
    json.buffers[0].uri = 'data/ava%20mesh.bin';
    const nested: GivenFile[] = [
      { name: 'ava.gltf', path: 'head/ava.gltf', bytes: new TextEncoder().encode(JSON.stringify(json)) },
      { name: 'ava mesh.bin', path: 'head/data/ava mesh.bin', bytes: files.find((f) => f.name === 'ava.bin')!.bytes },
      ...files.filter((f) => !/\.(gltf|bin)$/.test(f.name)),
    ];
    const packed = await packGltf(nested);
    expect((await readModelBytes(packed.bytes, 'nested.glb')).joints.size).toBeGreaterThan(30);
  });

  it('a missing .bin is an error naming it; a missing texture is blank and noted; no model, or two, is refused', async () => {
    await expect(packGltf(files.filter((f) => f.name !== 'ava.bin'))).rejects.toThrow(/^ava\.gltf: its data ava\.bin was not given: pick or drop the \.gltf together with that file/);
    // A texture the .gltf names ("textures/skin.png"): packed when given, blank and noted when not.
    const json = JSON.parse(new TextDecoder().decode(files.find((f) => f.name === 'ava.gltf')!.bytes));
    Object.assign(json, { images: [{ uri: 'textures/skin.png' }], textures: [{ source: 0 }] });
    const gltf = { name: 'ava.gltf', bytes: new TextEncoder().encode(JSON.stringify(json)) };
    const bin = files.find((f) => f.name === 'ava.bin')!;
    const png = { name: 'skin.png', path: 'textures/skin.png', bytes: new Uint8Array(readFileSync(join(REPO_ROOT, 'docs/app-main.png'))) };
    const withTexture = await packGltf([gltf, bin, png]);
    expect(withTexture.notes).toEqual([]);
    const imageBytes = async (bytes: Uint8Array) => (await readModelBytes(bytes, 'x.glb')).document.getRoot().listTextures().map((t) => t.getImage()!.byteLength);
    expect(await imageBytes(withTexture.bytes)).toEqual([png.bytes.byteLength]);
    const without = await packGltf([gltf, bin]);
    expect(without.notes).toEqual(['its texture textures/skin.png was not given, so the face shows untextured there (and an export has blank images)']);
    const blank = await imageBytes(without.bytes);
    expect(blank).toHaveLength(1);
    expect(blank[0]).toBeLessThan(100); // the 1×1 stand-in
    await expect(packGltf([{ name: 'a.bin', bytes: new Uint8Array(4) }])).rejects.toThrow(/none of these is a glTF model/);
    await expect(packGltf([...files, { name: 'other.glb', bytes: new Uint8Array(4) }])).rejects.toThrow(/give one model at a time/);
    await expect(packGltf([{ name: 'x.gltf', bytes: new TextEncoder().encode('{"asset": ') }, files.find((f) => f.name === 'ava.bin')!])).rejects.toThrow(/^x\.gltf: the glTF JSON is damaged/);
  });

  it('fuzz (seeded): a truncated .gltf or .bin is packed or refused with a message naming the .gltf, never another error', async () => {
    const gltf = files.find((f) => f.name === 'ava.gltf')!;
    const bin = files.find((f) => f.name === 'ava.bin')!;
    await fc.assert(fc.asyncProperty(fc.boolean(), fc.double({ min: 0, max: 1, noNaN: true }), async (cutGltf, at) => {
      const cut = (f: GivenFile) => ({ ...f, bytes: f.bytes.subarray(0, Math.floor(at * f.bytes.byteLength)) });
      try {
        const packed = await packGltf(cutGltf ? [cut(gltf), bin] : [gltf, cut(bin)]);
        expect(new TextDecoder().decode(packed.bytes.subarray(0, 4))).toBe('glTF');
      } catch (e) {
        expect(e).toBeInstanceOf(SketchExpressError);
        expect((e as Error).message).toMatch(/^ava\.gltf: /);
      }
    }), { seed: 7, numRuns: 40 });
  });
});
