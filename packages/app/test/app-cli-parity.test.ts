// The app and the CLI must feed the engine the same character: what a user sees while drawing is
// what `sketch-express solve` writes in a batch. The app reads a GLB with three's GLTFLoader
// (which splits a mesh of several primitives into three.js meshes "skin", "skin_1", …); the CLI
// with glTF-Transform. Oracle: the CLI's reader and solver, on the same file, setup and strokes.
import { existsSync, readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { beforeAll, describe, expect, it } from 'vitest';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { parseSetup, type Setup, type Solver } from '@sketch-express/core';
import { meshName, tagGltfMeshes } from '@sketch-express/three';
import { createModelSolver, findSetupSkin } from '@sketch-express/three/gltf';
import { main } from '../../cli/src/main.ts';
import { createIO, readModelBytes, type Model } from '../../cli/src/model/read-model.ts';
import { REPO_ROOT } from '../../cli/src/repo-root.ts';
import { splitSkinPrimitive, stripToBlendshapeHead } from '../../cli/test/blendshape-head.ts';
import { FIXTURES } from '../../cli/test/fixtures.ts';
import { tempDir } from '../../cli/test/run-cli.ts';
import { buildCharacter, mergeWorld, type Character } from '../src/three/character.ts';

interface Case { label: string; file: string; primitives: number; skin: string }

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

async function appCharacter(file: string, setup: Setup): Promise<Character> {
  const bytes = readFileSync(file);
  const gltf = await new GLTFLoader().parseAsync(bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength) as ArrayBuffer, '');
  tagGltfMeshes(gltf);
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
    }
  });
});
