// The app and the CLI must feed the engine the same character: what a user sees while drawing is
// what `sketch-express solve` writes in a batch. The app reads a GLB with three's GLTFLoader
// (which splits a mesh of several primitives into three.js meshes "skin", "skin_1", …); the CLI
// with glTF-Transform. Oracle: the CLI's reader and solver, on the same file, setup and strokes.
import { existsSync, readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { beforeAll, describe, expect, it } from 'vitest';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { parseSetup, type Setup, type Solver } from '@sketch-express/core';
import { describeRig, faceRootFront, meshName, tagGltfMeshes } from '@sketch-express/three';
import { createModelSolver, findSetupSkin } from '@sketch-express/three/gltf';
import { main } from '../../cli/src/main.ts';
import { createIO, readModelBytes, type Model } from '../../cli/src/model/read-model.ts';
import { REPO_ROOT } from '../../cli/src/repo-root.ts';
import { splitSkinPrimitive, stripToBlendshapeHead } from '../../cli/test/blendshape-head.ts';
import { FIXTURES } from '../../cli/test/fixtures.ts';
import { tempDir } from '../../cli/test/run-cli.ts';
import { buildCharacter, mergeWorld, type Character } from '../src/three/character.ts';

interface Case { label: string; file: string; primitives: number; skin: string; turnOf?: string }

const dir = tempDir();
const rigs = ['Male_Adult_08.glb', 'makehuman_default_rig.glb'].filter((f) => existsSync(FIXTURES + f));
if (rigs.length < 2) console.warn(`app–CLI parity on third-party rigs skipped: no ${FIXTURES}{Male_Adult_08,makehuman_default_rig}.glb (../shared/fixtures/rigs)`);

/** Pip with its bones taken off and its skin split at the mouth into two primitives (the lower lip's own material). */
async function splitHead(): Promise<string> {
  const file = join(REPO_ROOT, 'assets/characters/pip.glb');
  const m = await readModelBytes(new Uint8Array(readFileSync(file)), file);
  splitSkinPrimitive(stripToBlendshapeHead(m.document), -0.022);
  const out = join(dir, 'pip-split.glb');
  writeFileSync(out, await (await createIO()).writeBinary(m.document));
  return out;
}

/**
 * A fixture as exported by a tool with other axes: its scene under one more node, rotated by the
 * quaternion `q` and moved by `t` (a head facing −Z, or lying Z-up).
 */
async function turnedRig(file: string, name: string, q: [number, number, number, number], t: [number, number, number]): Promise<string> {
  const io = await createIO();
  const doc = await io.read(FIXTURES + file);
  const scene = doc.getRoot().listScenes()[0];
  const top = doc.createNode('Exported').setRotation(q).setTranslation(t);
  for (const c of scene.listChildren()) top.addChild(c);
  scene.addChild(top);
  const out = join(dir, name);
  writeFileSync(out, await io.writeBinary(doc));
  return out;
}

async function appCharacter(file: string, setup: Setup): Promise<Character> {
  const bytes = readFileSync(file);
  const gltf = await new GLTFLoader().parseAsync(bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength) as ArrayBuffer, '');
  tagGltfMeshes(gltf);
  // as the app's importer does (inspectImportedRig): a face looking elsewhere turned to the front
  faceRootFront(gltf.scene, describeRig(gltf.scene).joints);
  return buildCharacter({ name: 'x', model: file, setup: '(test)', description: '' }, gltf.scene, setup);
}

/** The CLI's auto-setup for a model (`setup suggest`), parsed. */
async function suggest(file: string): Promise<Setup> {
  let err = '';
  const out = join(dir, `${file.split('/').pop()}.xml`);
  const code = await main(['setup', 'suggest', file, '--out', out], { stdout: () => {}, stderr: (t) => (err += t), cwd: dir });
  if (code !== 0) throw new Error(err);
  return parseSetup(readFileSync(out, 'utf8'), { fileName: out });
}

/** The same strokes, canvas by canvas, on a solver: a U on each canvas (its pixels), then solved. */
function drawEverywhere(solver: Solver): void {
  for (const c of solver.setup.canvases) {
    const pts: number[] = [];
    for (let i = 0; i <= 24; i++) {
      const u = i / 24;
      pts.push(c.width * (0.1 + 0.8 * u), c.height * (0.2 + 0.6 * Math.sin(Math.PI * u)));
    }
    solver.setStroke(c.id, pts);
  }
  solver.solve();
}

function worst(a: ArrayLike<number>, b: ArrayLike<number>): number {
  let w = 0;
  for (let i = 0; i < a.length; i++) w = Math.max(w, Math.abs(a[i] - b[i]));
  return w;
}

describe('the app reads a character as the CLI does (same skin, normals, setup and solve)', () => {
  const cases: Case[] = [];
  const loaded = new Map<string, { setup: Setup; model: Model; ch: Character }>();
  beforeAll(async () => {
    cases.push({ label: 'Walter (bundled)', file: join(REPO_ROOT, 'assets/characters/walter.glb'), primitives: 1, skin: 'skin' });
    cases.push({ label: 'Pip without bones, skin in two primitives', file: await splitHead(), primitives: 2, skin: 'skin' });
    if (rigs.includes('Male_Adult_08.glb')) cases.push({ label: 'Rocketbox Male_Adult_08 (body, head and hair primitives)', file: FIXTURES + 'Male_Adult_08.glb', primitives: 3, skin: 'm014_hipoly_81_bones_opacity' });
    if (rigs.includes('makehuman_default_rig.glb')) cases.push({ label: 'MakeHuman default rig (six primitives, one vertex array)', file: FIXTURES + 'makehuman_default_rig.glb', primitives: 6, skin: 'MakeHuman_base_hm08' });
    const h = Math.SQRT1_2;
    if (rigs.includes('Male_Adult_08.glb')) {
      cases.push({ label: 'Rocketbox facing −Z, away from the viewer', file: await turnedRig('Male_Adult_08.glb', 'rocketbox-back.glb', [0, 1, 0, 0], [2, 0, -3]), primitives: 3, skin: 'm014_hipoly_81_bones_opacity', turnOf: 'Rocketbox Male_Adult_08 (body, head and hair primitives)' });
    }
    if (rigs.includes('makehuman_default_rig.glb')) {
      cases.push({ label: 'MakeHuman lying Z-up, facing −Y', file: await turnedRig('makehuman_default_rig.glb', 'makehuman-z-up.glb', [h, 0, 0, h], [0, 0, 0]), primitives: 6, skin: 'MakeHuman_base_hm08', turnOf: 'MakeHuman default rig (six primitives, one vertex array)' });
    }
    for (const c of cases) {
      const setup = await suggest(c.file);
      const model = await readModelBytes(new Uint8Array(readFileSync(c.file)), c.file);
      loaded.set(c.label, { setup, model, ch: await appCharacter(c.file, setup) });
    }
  }, 120_000);

  it('the skin is every primitive of the glTF mesh the CLI picks, in order, with the same world positions and normals', () => {
    expect(cases.length).toBeGreaterThanOrEqual(2);
    for (const c of cases) {
      const { setup, model, ch } = loaded.get(c.label)!;
      const cli = findSetupSkin(model, setup);
      expect(cli.name, c.label).toBe(c.skin);
      expect(ch.skinMeshes.length, c.label).toBe(c.primitives);
      expect(ch.skinMeshes.every((m) => meshName(m) === c.skin), c.label).toBe(true);
      const g = mergeWorld(ch.skinMeshes);
      const positions = g.getAttribute('position').array;
      expect(positions.length, c.label).toBe(cli.positions.length);
      expect(worst(positions, cli.positions), c.label).toBeLessThan(1e-6);
      expect(Array.from(g.index!.array), c.label).toEqual(Array.from(cli.index));
      if (cli.normals) expect(worst(g.getAttribute('normal').array, cli.normals), c.label).toBeLessThan(1e-5);
      else expect(g.getAttribute('normal'), c.label).toBeUndefined();
    }
  });

  it('rest joints, the neutral face and a stroke on every canvas solve to the same joint positions (within 0.001 mm)', () => {
    for (const c of cases) {
      const { setup, model, ch } = loaded.get(c.label)!;
      const cli = createModelSolver(model, setup);
      expect(ch.solver.jointNames, c.label).toEqual(cli.jointNames);
      expect(worst(ch.solver.restPositions, cli.restPositions), c.label).toBeLessThan(1e-6);
      ch.solver.solve();
      cli.solve();
      expect(worst(ch.solver.positions, cli.positions), `${c.label}: neutral`).toBeLessThan(1e-6);
      drawEverywhere(ch.solver);
      drawEverywhere(cli);
      expect(worst(cli.positions, cli.restPositions), `${c.label}: the strokes move the face`).toBeGreaterThan(1e-3);
      expect(worst(ch.solver.positions, cli.positions), `${c.label}: drawn`).toBeLessThan(1e-6);
      if (c.turnOf) {
        // turned back to the front: the same face as the rig that faces +Z (but for where it stands)
        const plain = loaded.get(c.turnOf)!;
        expect(setup.canvases, c.label).toEqual(plain.setup.canvases);
        const shift = [0, 1, 2].map((a) => ch.solver.restPositions[a] - plain.ch.solver.restPositions[a]);
        const at = (p: ArrayLike<number>) => Array.from(p, (v, i) => v - shift[i % 3]);
        expect(worst(at(ch.solver.restPositions), plain.ch.solver.restPositions), c.label).toBeLessThan(1e-5);
        expect(worst(at(ch.solver.positions), plain.ch.solver.positions), `${c.label}: drawn`).toBeLessThan(1e-5);
      }
    }
  });
});

describe('a rig exported facing away or lying Z-up is turned to the front, by the app and the CLI alike', () => {
  it.skipIf(rigs.length < 2)('same auto-setup, rest and solved joints as the rig facing +Z; `solve --out` writes the file in its own axes, its joints posed as the original\'s', async () => {
    const h = Math.SQRT1_2;
    for (const [file, name, q] of [['Male_Adult_08.glb', 'back.glb', [0, 1, 0, 0]], ['makehuman_default_rig.glb', 'zup.glb', [h, 0, 0, h]]] as const) {
      const turned = await turnedRig(file, name, [...q], [2, 0, -3]);
      let said = '';
      expect(await main(['setup', 'suggest', turned, '--out', join(dir, `${name}.xml`)], { stdout: () => {}, stderr: (t) => (said += t), cwd: dir })).toBe(0);
      expect(said, name).toMatch(/warning: the face looks along (−Z|−Y), has (\+Y|\+Z) up.*it is shown, set up and solved turned to look along \+Z with \+Y up.*keep the model's own axes/);
      const setups = [join(dir, `${file}.xml`), join(dir, `${name}.xml`)].map((f) => parseSetup(readFileSync(f, 'utf8'), { fileName: f }));
      expect(setups[1].canvases, name).toEqual(setups[0].canvases);
      // the same strokes on both, solved by the CLI and written
      const strokes = join(dir, `${name}.strokes.json`);
      writeFileSync(strokes, JSON.stringify({ strokes: setups[0].canvases.map((c) => ({ canvas: c.id, points: Array.from({ length: 13 }, (_, i) => [c.width * (0.1 + 0.8 * i / 12), c.height * (0.2 + 0.6 * Math.sin(Math.PI * i / 12))]) })) }));
      const outs = [FIXTURES + file, turned].map((m, k) => ({ m, out: join(dir, `${name}.posed${k}.glb`) }));
      for (const { m, out } of outs) expect(await main(['solve', '--model', m, '--setup', join(dir, `${file}.xml`), '--strokes', strokes, '--out', out], { stdout: () => {}, stderr: () => {}, cwd: dir })).toBe(0);
      const io = await createIO();
      const [plain, back, input] = await Promise.all([io.read(outs[0].out), io.read(outs[1].out), io.read(turned)]);
      // the file keeps its own axes: its own top node, no node added
      expect(back.getRoot().listScenes()[0].listChildren().map((n) => [n.getName(), n.getRotation()]), name).toEqual([['Exported', [...q]]]);
      expect(back.getRoot().listNodes().length, name).toBe(input.getRoot().listNodes().length);
      const local = (d: typeof plain) => new Map(d.getRoot().listNodes().map((n) => [n.getName(), n.getTranslation()]));
      const [a, b, rest] = [local(plain), local(back), local(input)];
      let moved = 0;
      for (const [n, t] of a) {
        if (n === 'Exported') continue;
        expect(worst(b.get(n)!, t), `${name}: ${n}`).toBeLessThan(1e-5);
        if (worst(t, rest.get(n)!) > 1e-4) moved++;
      }
      expect(moved, name).toBeGreaterThan(8);
      // morph targets (mesh space) too: `shapes` writes the same deltas for the rig in either frame
      const shaped = [FIXTURES + file, turned].map((m, k) => join(dir, `${name}.shapes${k}.glb`));
      for (const [k, m] of [FIXTURES + file, turned].entries()) {
        expect(await main(['shapes', '--model', m, '--setup', join(dir, `${file}.xml`), '--starters', '--transfer', '--out', shaped[k]], { stdout: () => {}, stderr: () => {}, cwd: dir })).toBe(0);
      }
      const targets = async (f: string): Promise<number[][]> => (await io.read(f)).getRoot().listMeshes().flatMap((m) => m.listPrimitives().flatMap((prim) => prim.listTargets().map((t) => Array.from(t.getAttribute('POSITION')!.getArray()! as ArrayLike<number>))));
      const [ta, tb] = await Promise.all(shaped.map(targets));
      expect(ta.length, name).toBeGreaterThan(10);
      expect(tb.length, name).toBe(ta.length);
      expect(Math.max(...ta.map((t, i) => worst(t, tb[i]))), `${name}: morph targets`).toBeLessThan(1e-6); // (float32 rounding where the rig stands)
      expect(Math.max(...ta.map((t) => Math.max(...t.map(Math.abs)))), `${name}: the shapes move the skin`).toBeGreaterThan(1e-3);
    }
  }, 180_000);
});
