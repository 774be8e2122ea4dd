// Gaze (where the eyes look): `solve --gaze`, a pose's gaze, and the gaze of animation keys, written
// as the eye blendshapes' weights of the default character.
import { describe, expect, it } from 'vitest';
import { existsSync, readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { NodeIO, type Document, type Mesh } from '@gltf-transform/core';
import { GAZE_SHAPES, gazeWeights, parsePose } from '@sketch-express/core';
import { Matrix4, PropertyBinding, Quaternion, Vector3 } from 'three';
import { FIXTURES, runCli, tempDir } from './run-cli.ts';
import { atClipTime, loadGltfInThree } from '../../three/test/support/play-gltf-clip.ts';
import { REPO_ROOT } from '../src/repo-root.ts';

const CAST = join(REPO_ROOT, 'assets/characters/ava.glb');
const SETUP = join(REPO_ROOT, 'assets/setups/makehuman-face.xml');

const read = async (file: string): Promise<Document> => new NodeIO().readBinary(new Uint8Array(readFileSync(file)));
const meshNamed = (doc: Document, name: string): Mesh => doc.getRoot().listMeshes().find((m) => m.getName() === name)!;
/** A mesh's default weights by target name. */
const weightsOf = (mesh: Mesh): Record<string, number> => {
  const names = (mesh.getExtras() as { targetNames: string[] }).targetNames;
  return Object.fromEntries(names.map((n, i) => [n, mesh.getWeights()[i] ?? 0]));
};

describe('gaze', () => {
  it('solve --gaze writes the eye shapes into the posed GLB and the pose; the pose carries it to retarget', async () => {
    const dir = tempDir();
    writeFileSync(join(dir, 'none.strokes.json'), JSON.stringify({ strokes: [] }));
    const r = await runCli(['solve', '--model', CAST, '--setup', SETUP, '--strokes', 'none.strokes.json', '--gaze', '0.8,-0.25', '--out', 'look.glb', '--pose-out', 'look.pose.json'], dir);
    expect(r.code, r.stderr).toBe(0);
    const doc = await read(join(dir, 'look.glb'));
    expect(weightsOf(meshNamed(doc, 'eye.L'))).toEqual({ eyeLookDownLeft: 0.25, eyeLookInLeft: 0, eyeLookOutLeft: 0.8, eyeLookUpLeft: 0 });
    expect(weightsOf(meshNamed(doc, 'eye.R'))).toEqual({ eyeLookDownRight: 0.25, eyeLookInRight: 0.8, eyeLookOutRight: 0, eyeLookUpRight: 0 });
    const skin = weightsOf(meshNamed(doc, 'skin'));
    expect(skin.eyeLookOutLeft).toBeCloseTo(0.8, 6); // the lids follow the eyes
    expect(skin.jawOpen).toBe(0);
    expect(parsePose(readFileSync(join(dir, 'look.pose.json'), 'utf8')).gaze).toEqual([0.8, -0.25]);

    const rt = await runCli(['retarget', '--pose', 'look.pose.json', '--setup', SETUP, '--out-dir', 'out', join(REPO_ROOT, 'assets/characters/pip.glb')], dir);
    expect(rt.code, rt.stderr).toBe(0);
    expect(weightsOf(meshNamed(await read(join(dir, 'out', 'pip.glb')), 'eye.R')).eyeLookInRight).toBeCloseTo(0.8, 6);

    const json = await runCli(['solve', '--model', CAST, '--setup', SETUP, '--pose', 'look.pose.json', '--json'], dir);
    expect(JSON.parse(json.stdout).gaze).toEqual([0.8, -0.25]);
  });

  it('animate: the keys\' gaze becomes weights channels of the eye shapes in the same clip, equal to the gaze at every key', async () => {
    const dir = tempDir();
    const key = (time: number, gaze: [number, number]) => ({ time, pose: { version: 1, canvases: {}, gaze } });
    writeFileSync(join(dir, 'glance.json'), JSON.stringify({ version: 1, fps: 10, interpolation: 'linear', keys: [key(0, [-1, 0]), key(0.5, [0, 0.5]), key(1, [1, 0])] }));
    const r = await runCli(['animate', '--model', CAST, '--setup', SETUP, '--animation', 'glance.json', '--out', 'glance.glb', '--json'], dir);
    expect(r.code, r.stderr).toBe(0);
    const result = JSON.parse(r.stdout);
    expect(result.gazeChannels).toBe(3); // both eyes and the skin (its lids)
    const doc = await read(join(dir, 'glance.glb'));
    const clip = doc.getRoot().listAnimations().find((a) => a.getName() === 'glance')!;
    const eyeL = clip.listChannels().find((c) => c.getTargetPath() === 'weights' && c.getTargetNode()!.getName() === 'eye.L')!;
    const names = (meshNamed(doc, 'eye.L').getExtras() as { targetNames: string[] }).targetNames;
    const times = Array.from(eyeL.getSampler()!.getInput()!.getArray() as Float32Array);
    const out = eyeL.getSampler()!.getOutput()!.getArray()!;
    expect(times).toHaveLength(11);
    for (const [t, g] of [[0, [-1, 0]], [0.5, [0, 0.5]], [0.7, [0.4, 0.3]], [1, [1, 0]]] as const) {
      const f = times.findIndex((x) => Math.abs(x - t) < 1e-6);
      const want = gazeWeights(g);
      names.forEach((n, i) => expect(out[f * names.length + i], `${n} at ${t} s`).toBeCloseTo(want[GAZE_SHAPES.indexOf(n as never)], 6));
    }
    // the validator accepts the file
    const v = await runCli(['validate', join(dir, 'glance.glb')], dir);
    expect(v.code, v.stderr).toBe(0);
  });

  it('a bad --gaze is a usage error naming the flag', async () => {
    const r = await runCli(['solve', '--model', CAST, '--setup', SETUP, '--strokes', 'x.json', '--gaze', '2,0']);
    expect(r.code).toBe(2);
    expect(r.stderr).toMatch(/^error: solve: --gaze must be X,Y with both in \[-1, 1\] \(0,0 looks straight ahead\), got "2,0"\n/);
  });
});

const ROCKETBOX = join(FIXTURES, 'Male_Adult_08.glb');
describe.skipIf(!existsSync(ROCKETBOX))('gaze on a rig without eye shapes: its eye joints turn (Rocketbox)', () => {
  /** World rotation of a node as a three.js quaternion. */
  const worldQ = (doc: Document, name: string) => {
    const node = doc.getRoot().listNodes().find((n) => n.getName() === name)!;
    const q = new Quaternion();
    new Matrix4().fromArray(Array.from(node.getWorldMatrix())).decompose(new Vector3(), q, new Vector3());
    return q;
  };
  it('setup suggest names the eyes; solve --gaze turns them 30° toward the character\'s left in world space; animate adds rotation channels', async () => {
    const dir = tempDir();
    const s = await runCli(['setup', 'suggest', ROCKETBOX], dir);
    expect(s.stdout).toContain('<eyes left="Bip01 LEye" right="Bip01 REye"/>');
    writeFileSync(join(dir, 'auto.xml'), s.stdout);
    writeFileSync(join(dir, 'none.strokes.json'), JSON.stringify({ strokes: [] }));
    const r = await runCli(['solve', '--model', ROCKETBOX, '--setup', 'auto.xml', '--strokes', 'none.strokes.json', '--gaze', '1,0', '--out', 'look.glb'], dir);
    expect(r.code, r.stderr).toBe(0);
    const rest = await read(ROCKETBOX);
    const posed = await read(join(dir, 'look.glb'));
    const want = new Quaternion().setFromAxisAngle(new Vector3(0, 1, 0), Math.PI / 6);
    for (const eye of ['Bip01 LEye', 'Bip01 REye']) {
      const turn = worldQ(posed, eye).multiply(worldQ(rest, eye).invert()); // world after · world before⁻¹
      expect(turn.angleTo(want), eye).toBeLessThan(1e-5);
    }
    // animate: rotation channels on both eyes, straight ahead at 0 s, the full turn at 1 s
    const key = (time: number, gaze: [number, number]) => ({ time, pose: { version: 1, canvases: {}, gaze } });
    writeFileSync(join(dir, 'glance.json'), JSON.stringify({ version: 1, fps: 10, interpolation: 'linear', keys: [key(0, [0, 0]), key(1, [0, 1])] }));
    const a = await runCli(['animate', '--model', ROCKETBOX, '--setup', 'auto.xml', '--animation', 'glance.json', '--out', 'glance.glb', '--json'], dir);
    expect(a.code, a.stderr).toBe(0);
    expect(JSON.parse(a.stdout).gazeChannels).toBe(2);
    const v = await runCli(['validate', join(dir, 'glance.glb')], dir);
    expect(v.code, v.stderr).toBe(0);
    const gltf = await loadGltfInThree(new Uint8Array(readFileSync(join(dir, 'glance.glb'))));
    const clip = gltf.animations.find((c) => c.name === 'glance')!;
    const up = new Quaternion().setFromAxisAngle(new Vector3(1, 0, 0), (-25 * Math.PI) / 180);
    const eyeWorld = (t: number) => atClipTime(gltf, clip, t, () => gltf.scene.getObjectByName(PropertyBinding.sanitizeNodeName('Bip01 LEye'))!.getWorldQuaternion(new Quaternion()));
    const q0 = worldQ(rest, 'Bip01 LEye');
    expect(eyeWorld(0).angleTo(q0)).toBeLessThan(1e-4);
    expect(eyeWorld(1).angleTo(up.clone().multiply(q0))).toBeLessThan(1e-4);
  });
});
