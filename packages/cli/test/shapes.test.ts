import { beforeAll, describe, expect, it } from 'vitest';
import { existsSync, readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { validateBytes } from 'gltf-validator';
import { Vector3, type SkinnedMesh } from 'three';
import { loadGltfInThree } from '../../three/test/support/play-gltf-clip.ts';
import { ARKIT_SHAPES } from '@sketch-express/core';
import { readModelBytes } from '../src/model/read-model.ts';
import { REPO_ROOT } from '../src/repo-root.ts';
import { FIXTURES, runCli, tempDir } from './run-cli.ts';

const AVA = join(REPO_ROOT, 'assets/characters/ava.glb');
const SETUP = join(REPO_ROOT, 'assets/setups/makehuman-face.xml');
const POSES = join(REPO_ROOT, 'assets/poses');
const ROCKETBOX = join(FIXTURES, 'Male_Adult_08.glb');
const HAVE = existsSync(AVA) && existsSync(SETUP) && existsSync(join(POSES, 'index.json'));
if (!HAVE) console.warn('skipped shapes tests: the bundled cast or starter poses are absent');
const STARTERS = HAVE ? (JSON.parse(readFileSync(join(POSES, 'index.json'), 'utf8')).poses as { id: string; pose: string }[]) : [];

describe.skipIf(!HAVE)('shapes: poses as blendshapes', () => {
  let dir = '';
  let out: { morphTargets: string[]; movedVertices: number[] };
  beforeAll(async () => {
    dir = tempDir();
    writeFileSync(join(dir, 'mine.json'), JSON.stringify({ ...JSON.parse(readFileSync(join(POSES, 'smile.json'), 'utf8')), name: '' }));
    const r = await runCli(['shapes', '--model', AVA, '--setup', SETUP, '--starters', 'mine.json', '--out', 'ava-shapes.glb', '--json'], dir);
    expect(r.stderr).toBe('');
    expect(r.code).toBe(0);
    out = JSON.parse(r.stdout);
  });

  it('--starters: one target per starter pose named by its id, then the given poses named by their file; after the character\'s own 52', async () => {
    expect(out.morphTargets).toEqual([...STARTERS.map((p) => p.id), 'mine']);
    expect(out.movedVertices.every((n) => n > 100)).toBe(true);
    const model = await readModelBytes(new Uint8Array(readFileSync(join(dir, 'ava-shapes.glb'))), 'ava-shapes.glb');
    const skin = model.document.getRoot().listMeshes().find((m) => m.getName() === 'skin')!;
    const names = (skin.getExtras() as { targetNames: string[] }).targetNames;
    expect(names).toHaveLength(52 + STARTERS.length + 1);
    expect(names.slice(52)).toEqual(out.morphTargets);
    expect(names.slice(0, 52)).toContain('jawOpen');
    // the model stays at rest
    const rest = await readModelBytes(new Uint8Array(readFileSync(AVA)), 'ava.glb');
    for (const [n, p] of rest.joints) expect(model.joints.get(n), n).toEqual(p);
  });

  it('passes the Khronos validator with 0 errors', async () => {
    const report = await validateBytes(new Uint8Array(readFileSync(join(dir, 'ava-shapes.glb'))), { maxIssues: 20 });
    expect(report.issues.numErrors).toBe(0);
  });

  it('each target at weight 1, the skeleton at rest (three.js), is the skin `solve --pose … --out` poses', async () => {
    const gltf = await loadGltfInThree(new Uint8Array(readFileSync(join(dir, 'ava-shapes.glb'))));
    let mesh: SkinnedMesh | undefined;
    gltf.scene.traverse((o) => { if ((o as SkinnedMesh).isSkinnedMesh && o.name === 'skin') mesh = o as SkinnedMesh; });
    gltf.scene.updateMatrixWorld(true);
    let worst = 0;
    for (const id of ['smile', 'blink', 'mouthO']) {
      const s = await runCli(['solve', '--model', AVA, '--setup', SETUP, '--pose', join(POSES, `${id}.json`), '--out', `${id}.glb`], dir);
      expect(s.code).toBe(0);
      const posed = (await readModelBytes(new Uint8Array(readFileSync(join(dir, `${id}.glb`))), id)).meshes.find((m) => m.name === 'skin')!;
      mesh!.morphTargetInfluences!.fill(0);
      mesh!.morphTargetInfluences![mesh!.morphTargetDictionary![id]] = 1;
      const v = new Vector3();
      for (let i = 0; i < posed.positions.length / 3; i++) {
        mesh!.getVertexPosition(i, v);
        for (let a = 0; a < 3; a++) worst = Math.max(worst, Math.abs(v.getComponent(a) - posed.positions[3 * i + a]));
      }
    }
    expect(worst).toBeLessThan(5e-6);
  });

  it.skipIf(!existsSync(ROCKETBOX))('any rig the setup fits: the starter set on Rocketbox through its auto-setup (--transfer), each target moving its skin', async () => {
    const s = await runCli(['setup', 'suggest', ROCKETBOX, '--out', 'rb.xml'], dir);
    expect(s.code).toBe(0);
    const refused = await runCli(['shapes', '--model', ROCKETBOX, '--setup', 'rb.xml', '--starters', '--out', 'rb.glb'], dir);
    expect(refused.code).toBe(1);
    expect(refused.stderr).toMatch(/^error: .*smile\.json: .*--transfer/);
    expect(existsSync(join(dir, 'rb.glb'))).toBe(false);
    const r = await runCli(['shapes', '--model', ROCKETBOX, '--setup', 'rb.xml', '--starters', '--transfer', '--out', 'rb.glb', '--json'], dir);
    expect(r.code).toBe(0);
    const { morphTargets, movedVertices } = JSON.parse(r.stdout);
    expect(morphTargets).toEqual(STARTERS.map((p) => p.id));
    expect(movedVertices.every((n: number) => n > 10)).toBe(true);
  });

  it.skipIf(!existsSync(ROCKETBOX))('--arkit: the 52 ARKit blendshapes for a bone rig that has none, each read as curves on the default character', async () => {
    if (!existsSync(join(dir, 'rb.xml'))) expect((await runCli(['setup', 'suggest', ROCKETBOX, '--out', 'rb.xml'], dir)).code).toBe(0);
    const r = await runCli(['shapes', '--model', ROCKETBOX, '--setup', 'rb.xml', '--arkit', '--transfer', '--out', 'rb-arkit.glb', '--json'], dir);
    expect(r.stderr).toBe('');
    expect(r.code).toBe(0);
    const { morphTargets, movedVertices } = JSON.parse(r.stdout) as { morphTargets: string[]; movedVertices: number[] };
    expect(morphTargets).toEqual([...ARKIT_SHAPES]);
    const moved = Object.fromEntries(morphTargets.map((n, i) => [n, movedVertices[i]]));
    // where the eyes look is a gaze (the eyes turn), and the tongue has no canvas: nothing on the
    // skin — not even the cheeks, whose two joints sit elsewhere in Ava's window than in this rig's
    for (const n of morphTargets.filter((k) => /^eyeLook|tongueOut/.test(k))) expect(moved[n], n).toBe(0);
    for (const n of ['jawOpen', 'mouthSmileLeft', 'eyeBlinkLeft', 'browInnerUp', 'cheekPuff']) expect(moved[n], n).toBeGreaterThan(20);
    const bytes = new Uint8Array(readFileSync(join(dir, 'rb-arkit.glb')));
    expect((await validateBytes(bytes, { maxIssues: 20 })).issues.numErrors).toBe(0);
    // three.js: jawOpen lowers the chin, eyeBlinkLeft closes the character's left eye (x > 0) only
    const gltf = await loadGltfInThree(bytes);
    // (three.js makes one SkinnedMesh per primitive: body, head, …)
    const meshes: SkinnedMesh[] = [];
    gltf.scene.traverse((o) => { if ((o as SkinnedMesh).isSkinnedMesh && (o as SkinnedMesh).morphTargetDictionary?.jawOpen !== undefined) meshes.push(o as SkinnedMesh); });
    expect(meshes.length).toBeGreaterThan(0);
    gltf.scene.updateMatrixWorld(true);
    const shift = (shape: string) => meshes.flatMap((mesh) => {
      const n = mesh.geometry.getAttribute('position').count;
      // in world space: this mesh's node turns its Z-up bind space to Y-up
      const at = (w: number) => { mesh.morphTargetInfluences!.fill(0); mesh.morphTargetInfluences![mesh.morphTargetDictionary![shape]] = w; return Array.from({ length: n }, (_, i) => mesh.getVertexPosition(i, new Vector3()).applyMatrix4(mesh.matrixWorld)); };
      const [rest, on] = [at(0), at(1)];
      mesh.morphTargetInfluences!.fill(0);
      return rest.map((p, i) => ({ p, d: on[i].clone().sub(p) }));
    });
    const jaw = shift('jawOpen');
    expect(Math.min(...jaw.map((v) => v.d.y))).toBeLessThan(-0.005);
    const blink = shift('eyeBlinkLeft').filter((v) => v.d.length() > 1e-4);
    expect(blink.length).toBeGreaterThan(10);
    expect(blink.every((v) => v.p.x > 0)).toBe(true);
    expect(Math.min(...blink.map((v) => v.d.y))).toBeLessThan(-0.003);
    // a model that has them already is refused: the names would clash
    const again = await runCli(['shapes', '--model', 'rb-arkit.glb', '--setup', 'rb.xml', '--arkit', '--transfer', '--out', 'twice.glb'], dir);
    expect(again.code).toBe(1);
    expect(again.stderr).toMatch(/^error: rb-arkit\.glb: its skin already has ARKit blendshapes \(browDownLeft, browDownRight, browInnerUp, … 52 in all\)/);
    expect(existsSync(join(dir, 'twice.glb'))).toBe(false);
  });

  it('--out-dir: sketch once, use many — the starter set and a pose file (--pose) on the whole cast; a bad model is reported, the others written', async () => {
    const cast = (JSON.parse(readFileSync(join(REPO_ROOT, 'assets/characters/index.json'), 'utf8')) as { model: string }[]).map((c) => join(REPO_ROOT, c.model));
    writeFileSync(join(dir, 'broken.glb'), 'not a glb');
    const r = await runCli(['shapes', '--setup', SETUP, '--starters', '--pose', 'mine.json', '--out-dir', 'cast', ...cast, 'broken.glb', '--json'], dir);
    expect(r.code).toBe(1);
    const { results } = JSON.parse(r.stdout) as { results: ({ model: string; out: string; morphTargets: string[] } | { model: string; error: string })[] };
    expect(results).toHaveLength(cast.length + 1);
    for (const [i, file] of cast.entries()) {
      const ok = results[i] as { out: string; morphTargets: string[] };
      expect(ok.morphTargets).toEqual([...STARTERS.map((p) => p.id), 'mine']);
      expect(ok.out).toBe(join('cast', file.split('/').pop()!));
      expect((await validateBytes(new Uint8Array(readFileSync(join(dir, ok.out))), { maxIssues: 5 })).issues.numErrors).toBe(0);
    }
    expect((results.at(-1) as { error: string }).error).toMatch(/^broken\.glb: /);
    expect(r.stderr.trim().split('\n')).toHaveLength(1);
    expect(existsSync(join(dir, 'cast', 'broken.glb'))).toBe(false);
    // usage: models go after the flags, poses with --pose
    const mixed = await runCli(['shapes', '--model', AVA, '--setup', SETUP, '--starters', '--out-dir', 'cast'], dir);
    expect(mixed.code).toBe(2);
    expect(mixed.stderr).toMatch(/^error: shapes: with --out-dir give the models as A\.glb B\.glb \.\.\. and the poses with --pose P\.json/);
  });

  it('usage and bad input: nothing to bake exits 2; a broken pose file exits 1 naming it, no output', async () => {
    const none = await runCli(['shapes', '--model', AVA, '--setup', SETUP, '--out', 'x.glb'], dir);
    expect(none.code).toBe(2);
    expect(none.stderr).toMatch(/^error: shapes: give the poses to bake/);
    writeFileSync(join(dir, 'broken.json'), '{"format": "sketch-express-pose", "version": 1, "canvases": ');
    const bad = await runCli(['shapes', '--model', AVA, '--setup', SETUP, 'broken.json', '--out', 'x.glb'], dir);
    expect(bad.code).toBe(1);
    expect(bad.stderr.trim().split('\n')).toHaveLength(1);
    expect(bad.stderr).toMatch(/^error: broken\.json: /);
    expect(existsSync(join(dir, 'x.glb'))).toBe(false);
  });
});
