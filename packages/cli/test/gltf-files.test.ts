// A .gltf with its buffers and textures in files next to it (Blender's "glTF Separate" export) is a
// model like a .glb for every command: read through the files it names, checked by the validator.
import { mkdirSync, readFileSync, renameSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { beforeAll, describe, expect, it } from 'vitest';
import { NodeIO } from '@gltf-transform/core';
import { REPO_ROOT } from '../src/repo-root.ts';
import { runCli, tempDir } from './run-cli.ts';

const WALTER = join(REPO_ROOT, 'assets/characters/walter.glb');
const SETUP = join(REPO_ROOT, 'assets/setups/makehuman-face.xml');
const SMILE = join(REPO_ROOT, 'assets/poses/smile.json');

describe('models as .gltf with separate files', () => {
  let dir: string;
  beforeAll(async () => {
    dir = tempDir();
    const io = new NodeIO();
    await io.write(join(dir, 'walter.gltf'), await io.read(WALTER));
    // its data in a subfolder, under a name with a space (the uri is percent-encoded)
    const json = JSON.parse(readFileSync(join(dir, 'walter.gltf'), 'utf8'));
    mkdirSync(join(dir, 'data'));
    renameSync(join(dir, json.buffers[0].uri), join(dir, 'data', 'walter mesh.bin'));
    json.buffers[0].uri = 'data/walter%20mesh.bin';
    writeFileSync(join(dir, 'walter.gltf'), JSON.stringify(json));
  });

  it('validate runs the Khronos validator over the .gltf and its files, then reads the rig', async () => {
    const r = await runCli(['validate', 'walter.gltf'], dir);
    expect(r.stderr).toBe('');
    expect(r.code).toBe(0);
    expect(r.stdout).toMatch(/^walter\.gltf: valid model \(joints: 41, .*warnings: 0\)/);
  });

  it('solve poses it exactly as the .glb, and writes a .glb', async () => {
    const a = await runCli(['solve', '--model', 'walter.gltf', '--setup', SETUP, '--pose', SMILE, '--json', '--out', 'smile.glb'], dir);
    const b = await runCli(['solve', '--model', WALTER, '--setup', SETUP, '--pose', SMILE, '--json'], dir);
    expect([a.code, b.code]).toEqual([0, 0]);
    expect(JSON.parse(a.stdout).joints).toEqual(JSON.parse(b.stdout).joints);
    expect(readFileSync(join(dir, 'smile.glb')).subarray(0, 4).toString()).toBe('glTF');
    expect((await runCli(['validate', 'smile.glb'], dir)).code).toBe(0);
  });

  it('a missing .bin, or damaged JSON: exit 1, one error line naming the file and what is missing', async () => {
    renameSync(join(dir, 'data', 'walter mesh.bin'), join(dir, 'data', 'moved.bin'));
    try {
      const r = await runCli(['solve', '--model', 'walter.gltf', '--setup', SETUP, '--pose', SMILE], dir);
      expect(r.code).toBe(1);
      expect(r.stderr).toMatch(/^error: walter\.gltf: names data\/walter%20mesh\.bin, which could not be read \(.*no such file\)\); keep the \.gltf next to its \.bin and textures, or export a single \.glb\n$/);
    } finally {
      renameSync(join(dir, 'data', 'moved.bin'), join(dir, 'data', 'walter mesh.bin'));
    }
    writeFileSync(join(dir, 'broken.gltf'), '{"asset": {"version": "2.0"}, "buffers": [');
    const r = await runCli(['setup', 'suggest', 'broken.gltf'], dir);
    expect(r.code).toBe(1);
    expect(r.stderr).toMatch(/^error: broken\.gltf: the glTF JSON is damaged/);
  });
});
