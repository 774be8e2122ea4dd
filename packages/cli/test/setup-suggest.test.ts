import { describe, expect, it } from 'vitest';
import { existsSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { Document, NodeIO } from '@gltf-transform/core';
import { parseSetup } from '@sketch-express/core';
import { createModelSolver, withoutColliderParts } from '@sketch-express/three/gltf';
import { readModelBytes } from '../src/model/read-model.ts';
import { readFileSync } from 'node:fs';
import { FIXTURES, runCli, tempDir } from './run-cli.ts';
import { REPO_ROOT } from '../src/repo-root.ts';
import { suggestSetup } from '@sketch-express/core';
import type { Model } from '@sketch-express/three/gltf';
import { extremeFolds } from './extreme-folds.ts';

const RIGS = ['Male_Adult_08.glb', 'makehuman_default_rig.glb'].map((f) => join(FIXTURES, f));
const HAVE = RIGS.every(existsSync);
if (!HAVE) console.warn('skipped setup suggest fixture tests: ../shared/fixtures/rigs is absent');

describe.skipIf(!HAVE)('setup suggest on real third-party rigs', () => {
  it('makehuman_default_rig.glb, one mesh of six material slots: its eye and teeth parts become colliders and leave the skin; the lid bones inside the eyes do not collide with them (a note, not a warning)', async () => {
    const file = RIGS[1];
    const model = await readModelBytes(new Uint8Array(readFileSync(file)), file);
    const whole = model.meshes.find((m) => m.name === 'MakeHuman_base_hm08')!;
    const base = 'MakeHuman_base_hm08/';
    expect(whole.parts!.map((p) => p.name)).toEqual(['skin', 'eye', 'teeth', 'tongue'].map((m) => base + m));
    expect(whole.parts!.every((p) => p.partOf === whole.name && model.meshes.includes(p))).toBe(true);
    const triangles = (m: { index: Uint32Array }) => m.index.length / 3;
    expect(whole.parts!.reduce((n, p) => n + triangles(p), 0)).toBe(triangles(whole));
    const s = await runCli(['setup', 'suggest', file]);
    expect(s.code).toBe(0);
    const setup = parseSetup(s.stdout, { fileName: 'auto.xml' });
    const colliders = (id: string) => setup.canvases.find((c) => c.id === id)!.colliders;
    expect(colliders('upperLidR')).toEqual([base + 'eye']);
    expect(colliders('upperLidL')).toEqual([base + 'eye']);
    expect(colliders('upperLip')).toEqual([base + 'teeth']);
    // the surface the joints slide over: the skin and the tongue, without the eyes and teeth
    const skin = withoutColliderParts(whole, setup);
    const part = (m: string) => whole.parts!.find((p) => p.name === base + m)!;
    expect(triangles(skin)).toBe(triangles(part('skin')) + triangles(part('tongue')));
    expect(withoutColliderParts(whole, { canvases: [] })).toBe(whole);
    const solver = createModelSolver(model, setup);
    expect(solver.warnings).toEqual([]);
    expect(solver.notes).toEqual(['R', 'L'].map((side) => `canvas "upperLid${side}": joint "orbicularis03.${side}" sits inside collider mesh "${base}eye" at rest, so it does not collide with it`));
  });

  for (const rig of RIGS) {
    it(`${rig.split('/').pop()}: suggest → solve a smile and a raised brow → the mouth corners and brow rise`, async () => {
      const dir = tempDir();
      const s = await runCli(['setup', 'suggest', rig], dir);
      expect(s.code).toBe(0);
      expect(s.stderr).toMatch(/^note: \d+ canvases/);
      writeFileSync(join(dir, 'auto.xml'), s.stdout);
      const setup = parseSetup(s.stdout, { fileName: 'auto.xml' });
      const lip = setup.canvases.find((c) => c.id === 'upperLip')!;
      const brow = setup.canvases.find((c) => c.id === 'brows' || c.id === 'browL')!;
      expect(lip.jointNames.length).toBeGreaterThanOrEqual(3);
      const smile = { canvas: 'upperLip', points: [[0, 0], [lip.width / 2, lip.height * 0.8], [lip.width, 0]] };
      const raise = { canvas: brow.id, points: [[0, 0], [brow.width, 0]] };
      writeFileSync(join(dir, 'strokes.json'), JSON.stringify({ strokes: [smile, raise] }));
      const r = await runCli(['solve', '--model', rig, '--setup', 'auto.xml', '--strokes', 'strokes.json', '--json'], dir);
      expect(r.stderr).toBe('');
      expect(r.code).toBe(0);
      const joints = JSON.parse(r.stdout).joints as Record<string, { rest: number[]; posed: number[] }>;
      for (const corner of [lip.jointNames[0], lip.jointNames[lip.jointNames.length - 1]]) {
        expect(joints[corner].posed[1]).toBeGreaterThan(joints[corner].rest[1]);
      }
      for (const b of brow.jointNames) expect(joints[b].posed[1]).toBeGreaterThan(joints[b].rest[1]);
    });
  }

  for (const rig of RIGS) {
    it(`${rig.split('/').pop()}: the neutral curve gives the rest face within 0.1 mm with the auto-setup (joints inside the head too)`, async () => {
      // Regression: the MakeHuman lids sit at the eyeball's centre, 12 mm inside; their rest
      // offset was measured with a different ray than the solve cast, and the neutral was 28 mm off.
      const s = await runCli(['setup', 'suggest', rig]);
      const model = await readModelBytes(new Uint8Array(readFileSync(rig)), rig);
      const solver = createModelSolver(model, parseSetup(s.stdout));
      for (const c of solver.setup.canvases) solver.setEditPoints(c.id, solver.neutralEditPoints(c.id));
      solver.solve();
      let worst = 0;
      for (let i = 0; i < solver.positions.length; i++) worst = Math.max(worst, Math.abs(solver.positions[i] - solver.restPositions[i]));
      expect(worst).toBeLessThan(1e-4);
    });
  }

  it('Male_Adult_08.glb: a lower lid raised step by step follows the lid skin (its bone sits 1 mm outside the eyeball modelled in the skin, 5.6 mm under the lid) instead of jumping 5.6 mm forward onto it', async () => {
    const rig = RIGS[0];
    const model = await readModelBytes(new Uint8Array(readFileSync(rig)), rig);
    const solver = createModelSolver(model, parseSetup((await runCli(['setup', 'suggest', rig])).stdout));
    for (const [canvas, joint] of [['lowerLidR', 'Bip01 REyeBlinkBottom'], ['lowerLidL', 'Bip01 LEyeBlinkBottom']]) {
      const c = solver.setup.canvases.find((k) => k.id === canvas)!;
      const ep = solver.neutralEditPoints(canvas);
      let prev = solver.getJointPosition(joint);
      const rest = prev;
      let worst = 0;
      for (let step = 0; step < 20; step++) {
        ep[1] -= c.height / 40; // up: half the canvas in 20 steps (1.1 mm of lid each)
        solver.setEditPoints(canvas, ep);
        solver.solve();
        const p = solver.getJointPosition(joint);
        worst = Math.max(worst, Math.abs(p[2] - prev[2]));
        prev = p;
      }
      expect(prev[1] - rest[1]).toBeGreaterThan(0.003); // it did rise
      expect(worst).toBeLessThan(0.0005); // measured 0.04 mm (5.6 mm before the layer rule)
    }
  });

  const proposal = (model: Model) => suggestSetup({
    joints: [...model.joints].map(([name, position]) => ({ name, position, parent: model.jointParents.get(name) ?? null })),
    meshes: model.meshes.map((m) => m.name),
  });

  for (const rig of RIGS) {
    it(`${rig.split('/').pop()}: the proposal's limits fold far fewer skin triangles than the window alone at the extreme strokes of every canvas`, async () => {
      const model = await readModelBytes(new Uint8Array(readFileSync(rig)), rig);
      const { setup, faceSize } = proposal(model);
      expect(setup.canvases.every((c) => c.limit && c.limit.x && c.limit.y)).toBe(true);
      const json = JSON.parse((await runCli(['setup', 'suggest', rig, '--json'])).stdout);
      expect(json.faceSize).toBe(faceSize);
      expect(json.setup.canvases.map((c: { limit: unknown }) => c.limit)).toEqual(setup.canvases.map((c) => c.limit));
      const total = extremeFolds(model, setup);
      // measured: Male_Adult_08 971 → 126, makehuman_default_rig 5,211 → 1,682
      expect(total.off).toBeGreaterThan(500);
      expect(total.on).toBeLessThan(total.off / 2.5);
    });
  }

  it("on the bundled default character's joints, the proposal's limits are the bundled setup's (the table is that setup over this face's size)", async () => {
    const [ava] = JSON.parse(readFileSync(join(REPO_ROOT, 'assets/characters/index.json'), 'utf8')) as { model: string; setup: string }[];
    const model = await readModelBytes(new Uint8Array(readFileSync(join(REPO_ROOT, ava.model))), ava.model);
    const bundled = parseSetup(readFileSync(join(REPO_ROOT, ava.setup), 'utf8'));
    const { setup, faceSize } = proposal(model);
    expect(faceSize).toBeCloseTo(0.1159, 4);
    for (const c of setup.canvases) {
      const b = bundled.canvases.find((k) => k.id === c.id)!.limit!;
      for (const axis of ['x', 'y'] as const) for (const i of [0, 1]) expect(c.limit![axis]![i], `${c.id} ${axis}`).toBeCloseTo(b[axis]![i], 4);
      expect([c.limit!.soft, c.limit!.spacing]).toEqual([b.soft, b.spacing]);
    }
  });

  it('Male_Adult_08.glb with its head primitives moved into a second skinned mesh (a head beside the body): the auto-setup names that mesh as the skin, and a stroke poses the rig as on the original', async () => {
    const dir = tempDir();
    const io = new NodeIO();
    const doc = await io.read(RIGS[0]);
    const root = doc.getRoot();
    const node = root.listNodes().find((n) => n.getMesh() && n.getSkin())!;
    const mesh = node.getMesh()!;
    const head = doc.createMesh('head_mesh');
    for (const p of mesh.listPrimitives().slice(1)) { mesh.removePrimitive(p); head.addPrimitive(p); }
    root.listScenes()[0].addChild(doc.createNode('Head_skinned').setMesh(head).setSkin(node.getSkin()));
    writeFileSync(join(dir, 'two.glb'), await io.writeBinary(doc));
    const r = await runCli(['setup', 'suggest', 'two.glb', '--out', 'two.xml'], dir);
    expect(r.code, r.stderr).toBe(0);
    expect(r.stderr).toMatch(/warning: the skin is "head_mesh", the mesh the facial joints move, not "[^"]+", the largest/);
    expect(readFileSync(join(dir, 'two.xml'), 'utf8')).toContain('<skin mesh="head_mesh"/>');
    const one = await runCli(['setup', 'suggest', RIGS[0], '--out', 'one.xml'], dir);
    expect(one.stderr).not.toMatch(/the skin is/);
    const smile = { strokes: [{ canvas: 'upperLip', points: [[0, 40], [100, 120], [200, 140], [300, 120], [400, 40]] }] };
    writeFileSync(join(dir, 'smile.json'), JSON.stringify(smile));
    const solved = async (model: string, setup: string) => JSON.parse((await runCli(['solve', '--model', model, '--setup', setup, '--strokes', 'smile.json', '--json'], dir)).stdout).joints as Record<string, { rest: number[]; posed: number[] }>;
    const a = await solved('two.glb', 'two.xml');
    const b = await solved(RIGS[0], 'one.xml');
    let worst = 0;
    let dz = 0;
    for (const [k, j] of Object.entries(b)) {
      for (let i = 0; i < 3; i++) worst = Math.max(worst, Math.abs((a[k].posed[i] - a[k].rest[i]) - (j.posed[i] - j.rest[i])));
      dz = Math.max(dz, Math.abs(a[k].posed[2] - a[k].rest[2]));
    }
    expect(worst, 'as on the single-mesh original').toBeLessThan(1e-6);
    expect(dz, 'Z-tangent moves the joints in depth (they stayed flat with the body taken for the skin)').toBeGreaterThan(1e-3);
  });

  it('Male_Adult_08.glb turned to look along −Z: setup suggest says where the face looked and that it is turned to the front, with the setup of the original; the original gets no such warning', async () => {
    const dir = tempDir();
    const io = new NodeIO();
    const doc = await io.read(RIGS[0]);
    const scene = doc.getRoot().listScenes()[0];
    const turn = doc.createNode('Turned').setRotation([0, 1, 0, 0]); // 180° about Y
    for (const n of scene.listChildren()) { scene.removeChild(n); turn.addChild(n); }
    scene.addChild(turn);
    writeFileSync(join(dir, 'back.glb'), await io.writeBinary(doc));
    const r = await runCli(['setup', 'suggest', 'back.glb', '--out', 'back.xml'], dir);
    expect(r.code, r.stderr).toBe(0);
    expect(r.stderr).toMatch(/warning: the face looks along −Z, has \+Y up, its left on −X .*: it is shown, set up and solved turned to look along \+Z/);
    expect((await runCli(['setup', 'suggest', RIGS[0], '--out', 'front.xml'], dir)).stderr).not.toMatch(/the face looks/);
    const [back, front] = ['back.xml', 'front.xml'].map((f) => readFileSync(join(dir, f), 'utf8').replace(/ name="[^"]*"/, ''));
    expect(back).toBe(front);
  });

  it('Male_Adult_08.glb with every joint renamed Bone.NNN (no name says anything): the head by its shape, the eyes, tongue and jaw pivot by their depth, the mouth by its corners — the canvases of the named rig', async () => {
    const dir = tempDir();
    const io = new NodeIO();
    const doc = await io.read(RIGS[0]);
    const original = new Map<string, string>();
    let k = 0;
    for (const skin of doc.getRoot().listSkins()) for (const node of skin.listJoints()) {
      const generic = `Bone.${String(k++).padStart(3, '0')}`;
      original.set(generic, node.getName());
      node.setName(generic);
    }
    writeFileSync(join(dir, 'generic.glb'), await io.writeBinary(doc));
    const r = await runCli(['setup', 'suggest', 'generic.glb', '--out', 'generic.xml'], dir);
    expect(r.code, r.stderr).toBe(0);
    expect(r.stderr).toMatch(/no joint is named "head": "Bone\.\d+", the joint with the most joints hanging from it \(24\)/);
    const named = await runCli(['setup', 'suggest', RIGS[0], '--out', 'named.xml'], dir);
    expect(named.code).toBe(0);
    const [g, n] = ['generic.xml', 'named.xml'].map((f) => parseSetup(readFileSync(join(dir, f), 'utf8'), { fileName: f }));
    const regionOf = (setup: typeof g, name: (j: string) => string) => new Map(setup.canvases.flatMap((c) => c.jointNames.map((j) => [name(j), c.id] as const)));
    const got = regionOf(g, (j) => original.get(j)!);
    const want = regionOf(n, (j) => j);
    expect(g.eyes && [original.get(g.eyes.left), original.get(g.eyes.right)]).toEqual(['Bip01 LEye', 'Bip01 REye']);
    expect(got.get('Bip01 MJaw')).toBe('jaw');
    expect(got.has('Bip01 MTongue')).toBe(false);
    for (const lip of ['Bip01 RMouthCorner', 'Bip01 RUpperlip', 'Bip01 MUpperLip', 'Bip01 LUpperlip', 'Bip01 LMouthCorner']) expect(got.get(lip), lip).toBe('upperLip');
    for (const lip of ['Bip01 RMouthBottom', 'Bip01 MBottomLip', 'Bip01 LMouthBottom']) expect(got.get(lip), lip).toBe('lowerLip');
    const same = [...want].filter(([j, c]) => got.get(j) === c).length;
    expect(same, 'joints on the canvas the named rig gives them').toBeGreaterThanOrEqual(want.size - 1);
  });

  it('a model without facial joints exits 1 with a clear message', async () => {
    const dir = tempDir();
    const doc = new Document();
    const buffer = doc.createBuffer();
    const hips = doc.createNode('Hips');
    const spine = doc.createNode('Spine').setTranslation([0, 0.3, 0]);
    hips.addChild(spine);
    const skin = doc.createSkin('body').addJoint(hips).addJoint(spine);
    const pos = doc.createAccessor().setType('VEC3').setArray(new Float32Array([0, 0, 0, 1, 0, 0, 0, 1, 0])).setBuffer(buffer);
    const joints = doc.createAccessor().setType('VEC4').setArray(new Uint8Array(12)).setBuffer(buffer);
    const weights = doc.createAccessor().setType('VEC4').setArray(new Float32Array([1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0])).setBuffer(buffer);
    const prim = doc.createPrimitive().setAttribute('POSITION', pos).setAttribute('JOINTS_0', joints).setAttribute('WEIGHTS_0', weights);
    const node = doc.createNode('body').setMesh(doc.createMesh('body').addPrimitive(prim)).setSkin(skin);
    doc.createScene().addChild(hips).addChild(node);
    writeFileSync(join(dir, 'body.glb'), await new NodeIO().writeBinary(doc));
    const r = await runCli(['setup', 'suggest', 'body.glb'], dir);
    expect(r.code).toBe(1);
    expect(r.stderr).toMatch(/^error: body\.glb: no usable facial joints/);
    expect(r.stdout).toBe('');
  });

  it('usage: unknown subcommand exits 2', async () => {
    const r = await runCli(['setup', 'guess', 'x.glb']);
    expect(r.code).toBe(2);
    expect(r.stderr).toMatch(/expected "suggest"/);
  });
});

describe('setup suggest and validate on a rig with two joints of one name', () => {
  it('ava.glb with "lip.T.L.001" renamed "lip.T.L": suggest lists the name once (the XML reads back), says so on stderr and in --json; validate warns', async () => {
    const dir = tempDir();
    const doc = await new NodeIO().read(join(REPO_ROOT, 'assets/characters/ava.glb'));
    const copy = doc.getRoot().listNodes().find((n) => n.getName() === 'lip.T.L.001')!;
    copy.setName('lip.T.L');
    writeFileSync(join(dir, 'dup.glb'), await new NodeIO().writeBinary(doc));
    const r = await runCli(['setup', 'suggest', 'dup.glb', '--json'], dir);
    expect(r.code, r.stderr).toBe(0);
    const out = JSON.parse(r.stdout);
    expect(out.duplicates).toEqual([{ joint: 'lip.T.L', count: 2 }]);
    expect(r.stderr).toMatch(/warning: 2 nodes of the rig are named "lip\.T\.L": a setup names joints, so only the first is posed/);
    const names = out.setup.canvases.flatMap((c: { jointNames: string[] }) => c.jointNames);
    expect(names.filter((n: string) => n === 'lip.T.L')).toHaveLength(1);
    // the XML reads back
    const x = await runCli(['setup', 'suggest', 'dup.glb', '--out', 'dup.xml'], dir);
    expect(x.code, x.stderr).toBe(0);
    expect(() => parseSetup(readFileSync(join(dir, 'dup.xml'), 'utf8'), { fileName: 'dup.xml' })).not.toThrow();
    const v = await runCli(['validate', 'dup.glb', '--json'], dir);
    expect(v.code, v.stderr).toBe(0);
    const report = JSON.parse(v.stdout);
    expect(report.warnings).toBeGreaterThanOrEqual(1);
    expect(report.warningMessages[0]).toMatch(/^DUPLICATE_JOINT_NAME 2 joints of the skin are named "lip\.T\.L": .*only the first in the scene is posed/);
  });
});
