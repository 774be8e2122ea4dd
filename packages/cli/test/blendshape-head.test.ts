import { beforeAll, describe, expect, it } from 'vitest';
import { existsSync, readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { validateBytes } from 'gltf-validator';
import { meshopt, simplify, weld } from '@gltf-transform/functions';
import { MeshoptEncoder, MeshoptSimplifier } from 'meshoptimizer';
import { parseSetup, serializeSetup, suggestBlendshapeSetup, type Setup } from '@sketch-express/core';
import { createBvhSurface } from '@sketch-express/three';
import { findSkinMesh, readBlendshapeHead } from '@sketch-express/three/gltf';
import { createIO, readModelBytes, type Model } from '../src/model/read-model.ts';
import { REPO_ROOT } from '../src/repo-root.ts';
import { stripToBlendshapeHead } from './blendshape-head.ts';
import { FIXTURES, runCli, tempDir } from './run-cli.ts';

const SETUP = join(REPO_ROOT, 'assets/setups/makehuman-face.xml');
const character = (id: string) => join(REPO_ROOT, `assets/characters/${id}.glb`);
const load = async (file: string) => readModelBytes(new Uint8Array(readFileSync(file)), file);

/** A bundled character turned into a head with blendshapes and no bones, written to dir. */
async function blendshapeHead(id: string, dir: string): Promise<string> {
  const m = await load(character(id));
  stripToBlendshapeHead(m.document);
  const file = join(dir, `${id}-blendshapes.glb`);
  writeFileSync(file, await (await createIO()).writeBinary(m.document));
  return file;
}

/** A smile on the upper lip and a raised left brow, in canvas pixels. */
function smileStrokes(setup: Setup) {
  const lip = setup.canvases.find((c) => c.id === 'upperLip')!;
  const brow = setup.canvases.find((c) => c.id === 'browL')!;
  return {
    strokes: [
      { canvas: 'upperLip', points: [[0, lip.height * 0.15], [lip.width * 0.25, lip.height * 0.5], [lip.width / 2, lip.height * 0.6], [lip.width * 0.75, lip.height * 0.5], [lip.width, lip.height * 0.15]] },
      { canvas: 'browL', points: [[0, brow.height * 0.15], [brow.width, brow.height * 0.15]] },
    ],
  };
}

describe('heads posed by blendshapes (no bones): ARKit-named morph targets only', () => {
  let dir: string;
  let pip: string;
  let pipModel: Model;
  beforeAll(async () => {
    dir = tempDir();
    pip = await blendshapeHead('pip', dir);
    pipModel = await load(pip);
    writeFileSync(join(dir, 'none.json'), JSON.stringify({ strokes: [] }));
  });

  it('the stripped head has no joints, and validate calls it a blendshape head', async () => {
    expect(pipModel.joints.size).toBe(0);
    const r = await runCli(['validate', pip, '--json']);
    expect(r.code).toBe(0);
    expect(JSON.parse(r.stdout)).toMatchObject({ valid: true, kind: 'blendshape head', blendshapeMesh: 'skin', blendshapes: 52 });
  });

  it('solve with a setup of joints names the model as what lacks them (no skin), not each joint of the setup', async () => {
    const r = await runCli(['solve', '--model', pip, '--setup', SETUP, '--strokes', join(dir, 'none.json')]);
    expect(r.code).toBe(1);
    expect(r.stderr).toBe(`error: ${pip}: has no skin (no joints to pose), and the setup ${SETUP} poses joints; export the model with its armature (skin) — a head posed by ARKit blendshapes instead takes the setup "setup suggest" proposes for it\n`);
    // over many models too, the model named once (not every joint)
    const smile = join(REPO_ROOT, 'assets/poses/smile.json');
    const many = await runCli(['retarget', '--pose', smile, '--setup', SETUP, '--out-dir', join(dir, 'many'), pip]);
    expect(many.code).toBe(1);
    expect(many.stderr).toBe(`error: ${pip}: has no skin (no joints to pose), and the setup poses joints; export the model with its armature (skin) — a head posed by ARKit blendshapes instead takes the setup "setup suggest" proposes for it\n`);
  });

  it('the auto-setup carries the default setup over: skin points within a few mm of the real rig, moving like it', async () => {
    // Oracle: the bundled Pip's own Rigify joints, placed by the rig on the same skin.
    const ava = await load(character('ava'));
    const setup = parseSetup(readFileSync(SETUP, 'utf8'));
    const template = { setup, rest: ava.joints, head: readBlendshapeHead(ava, findSkinMesh(ava, 'skin')) };
    const skin = findSkinMesh(pipModel, 'skin');
    const s = suggestBlendshapeSetup({ template, head: readBlendshapeHead(pipModel, skin), surface: createBvhSurface(skin), skinMesh: 'skin' });
    const rigged = await load(character('pip'));
    const mm = s.placed.map((p) => {
      const j = rigged.joints.get(p.joint)!;
      return Math.hypot(j[0] - p.position[0], j[1] - p.position[1], j[2] - p.position[2]) * 1000;
    });
    expect(s.placed.length).toBe(setup.canvases.reduce((n, c) => n + c.jointNames.length, 0));
    expect(mm.reduce((a, b) => a + b, 0) / mm.length).toBeLessThan(4); // measured 2.6
    const lips = s.placed.filter((p) => p.canvas === 'upperLip' || p.canvas === 'lowerLip');
    for (const p of lips) expect(p.match).toBeGreaterThan(0.9);
    expect(new Set(s.placed.map((p) => p.vertex)).size).toBe(s.placed.length);
    expect(s.setup.canvases.map((c) => c.id)).toEqual(setup.canvases.map((c) => c.id));
  });

  it('another topology: the head decimated to 40% of its vertices still gets its skin points and smiles', async () => {
    const m = await load(pip);
    await MeshoptSimplifier.ready;
    await m.document.transform(weld(), simplify({ simplifier: MeshoptSimplifier, ratio: 0.4, error: 0.002 }));
    const file = join(dir, 'pip-decimated.glb');
    writeFileSync(file, await (await createIO()).writeBinary(m.document));
    const low = await load(file);
    expect(findSkinMesh(low, 'skin').positions.length / 3).toBeLessThan(0.5 * (findSkinMesh(pipModel, 'skin').positions.length / 3));
    const sug = await runCli(['setup', 'suggest', file, '--json'], dir);
    expect(sug.code).toBe(0);
    const placed = JSON.parse(sug.stdout).placed as { joint: string; position: number[] }[];
    const rigged = await load(character('pip'));
    const mm = placed.map((p) => {
      const j = rigged.joints.get(p.joint)!;
      return Math.hypot(j[0] - p.position[0], j[1] - p.position[1], j[2] - p.position[2]) * 1000;
    });
    expect(mm.reduce((a, b) => a + b, 0) / mm.length).toBeLessThan(7); // measured 5.6
    const setup = JSON.parse(sug.stdout).setup as Setup;
    writeFileSync(join(dir, 'low.xml'), serializeSetup(setup));
    writeFileSync(join(dir, 'smile-low.json'), JSON.stringify(smileStrokes(setup)));
    const r = await runCli(['solve', '--model', file, '--setup', 'low.xml', '--strokes', 'smile-low.json', '--json'], dir);
    expect(r.code).toBe(0);
    const w = JSON.parse(r.stdout).blendshapes as Record<string, number>;
    expect(Math.min(w.mouthSmileLeft, w.mouthSmileRight)).toBeGreaterThan(0.2);
  });

  it('setup suggest → solve a smile: weights for both smiles, the lip corners rise, the GLB carries them', async () => {
    const sug = await runCli(['setup', 'suggest', pip, '--out', 'bs.xml'], dir);
    expect(sug.code).toBe(0);
    expect(sug.stderr).toMatch(/^note: 12 canvases, 40 skin points on "skin", carried over from makehuman-face\.xml by 52 shared blendshapes/);
    const setup = parseSetup(readFileSync(join(dir, 'bs.xml'), 'utf8'));
    expect(Object.keys(setup.skinPoints!).length).toBe(40);
    expect((await runCli(['validate', 'bs.xml'], dir)).stdout).toBe('bs.xml: valid setup of skin points (a head posed by blendshapes) (canvases: 12, skinPoints: 40)\n');
    writeFileSync(join(dir, 'smile.json'), JSON.stringify(smileStrokes(setup)));
    const r = await runCli(['solve', '--model', pip, '--setup', 'bs.xml', '--strokes', 'smile.json', '--json', '--out', 'smile.glb'], dir);
    expect(r.stderr).toBe('');
    expect(r.code).toBe(0);
    const out = JSON.parse(r.stdout) as { joints: Record<string, { rest: number[]; posed: number[] }>; blendshapes: Record<string, number> };
    expect(out.blendshapes.mouthSmileLeft).toBeGreaterThan(0.3);
    expect(out.blendshapes.mouthSmileRight).toBeGreaterThan(0.3);
    expect(out.blendshapes.browOuterUpLeft + out.blendshapes.browInnerUp).toBeGreaterThan(0.2);
    expect(out.blendshapes.eyeLookUpLeft).toBeUndefined(); // gaze is never fitted
    for (const corner of ['lips.L', 'lips.R']) expect(out.joints[corner].posed[1]).toBeGreaterThan(out.joints[corner].rest[1]);

    const bytes = new Uint8Array(readFileSync(join(dir, 'smile.glb')));
    expect((await validateBytes(bytes)).issues.numErrors).toBe(0);
    const posed = await readModelBytes(bytes, 'smile.glb');
    const mesh = findSkinMesh(posed, 'skin').node.getMesh()!;
    const names = (mesh.getExtras() as { targetNames: string[] }).targetNames;
    const w = mesh.getWeights();
    expect(w[names.indexOf('mouthSmileLeft')]).toBeCloseTo(out.blendshapes.mouthSmileLeft, 4);
    // the lower teeth carry jawOpen too: they get the same weight as the skin
    const teeth = posed.meshes.find((m) => m.name === 'teeth.lower')!.node.getMesh()!;
    const tn = (teeth.getExtras() as { targetNames: string[] }).targetNames;
    expect(teeth.getWeights()[tn.indexOf('jawOpen')]).toBeCloseTo(w[names.indexOf('jawOpen')], 6);
  });

  it('a pose made on a bone character retargets to the blendshape head (same canvases and joint names)', async () => {
    const setup = parseSetup(readFileSync(SETUP, 'utf8'));
    writeFileSync(join(dir, 'smile-bones.json'), JSON.stringify(smileStrokes(setup)));
    const made = await runCli(['solve', '--model', character('ava'), '--setup', SETUP, '--strokes', 'smile-bones.json', '--pose-out', 'smile.pose.json'], dir);
    expect(made.code).toBe(0);
    if (!existsSync(join(dir, 'bs.xml'))) await runCli(['setup', 'suggest', pip, '--out', 'bs.xml'], dir);
    const r = await runCli(['solve', '--model', pip, '--setup', 'bs.xml', '--pose', 'smile.pose.json', '--json'], dir);
    expect(r.stderr).toBe('');
    expect(r.code).toBe(0);
    expect(JSON.parse(r.stdout).blendshapes.mouthSmileLeft).toBeGreaterThan(0.3);
  });

  it('animate writes morph weights: a valid clip whose weights at the key times are the key poses\' fits', async () => {
    if (!existsSync(join(dir, 'bs.xml'))) await runCli(['setup', 'suggest', pip, '--out', 'bs.xml'], dir);
    const setup = parseSetup(readFileSync(join(dir, 'bs.xml'), 'utf8'));
    writeFileSync(join(dir, 'smile.json'), JSON.stringify(smileStrokes(setup)));
    await runCli(['solve', '--model', pip, '--setup', 'bs.xml', '--strokes', 'smile.json', '--pose-out', 'k1.json'], dir);
    await runCli(['solve', '--model', pip, '--setup', 'bs.xml', '--strokes', 'none.json', '--pose-out', 'k0.json'], dir);
    const k1 = JSON.parse(readFileSync(join(dir, 'k1.json'), 'utf8'));
    const k0 = JSON.parse(readFileSync(join(dir, 'k0.json'), 'utf8'));
    const anim = { version: 1, fps: 10, interpolation: 'linear', keys: [{ time: 0, pose: k0 }, { time: 1, pose: k1 }, { time: 2, pose: k0 }] };
    writeFileSync(join(dir, 'anim.json'), JSON.stringify(anim));
    const r = await runCli(['animate', '--model', pip, '--setup', 'bs.xml', '--animation', 'anim.json', '--out', 'anim.glb', '--json'], dir);
    expect(r.stderr).toBe('');
    expect(r.code).toBe(0);
    const res = JSON.parse(r.stdout);
    expect(res).toMatchObject({ channelKind: 'weights', samples: 21, fps: 10 });
    expect(res.channels).toBeGreaterThanOrEqual(2); // the skin and the lower teeth at least
    const bytes = new Uint8Array(readFileSync(join(dir, 'anim.glb')));
    const v = await validateBytes(bytes, { maxIssues: 20 });
    expect(v.issues.numErrors).toBe(0);
    const m = await readModelBytes(bytes, 'anim.glb');
    const skinNode = findSkinMesh(m, 'skin').node;
    const channel = m.document.getRoot().listAnimations()[0].listChannels().find((c) => c.getTargetNode() === skinNode)!;
    expect(channel.getTargetPath()).toBe('weights');
    const values = channel.getSampler()!.getOutput()!.getArray()!;
    const names = (skinNode.getMesh()!.getExtras() as { targetNames: string[] }).targetNames;
    const T = names.length;
    const solved = JSON.parse((await runCli(['solve', '--model', pip, '--setup', 'bs.xml', '--pose', 'k1.json', '--json'], dir)).stdout).blendshapes;
    const smile = names.indexOf('mouthSmileLeft');
    expect(values[0 * T + smile]).toBe(0);
    expect(values[10 * T + smile]).toBeCloseTo(solved.mouthSmileLeft, 3);
    expect(values[20 * T + smile]).toBe(0);
    // The ARKit CSV of the same animation on this head carries the same weights (its own driver's).
    const csv = await runCli(['blendshapes', '--animation', 'anim.json', '--model', pip, '--setup', 'bs.xml', '--out', 'anim.csv', '--fps', '10'], dir);
    expect(csv.code).toBe(0);
    const lines = readFileSync(join(dir, 'anim.csv'), 'utf8').trim().split('\n');
    const header = lines[0].split(',');
    const row = lines[11].split(',');
    expect(row[0]).toBe('00:00:01:00.000');
    expect(Number(row[header.indexOf('MouthSmileLeft')])).toBeCloseTo(solved.mouthSmileLeft, 4);
    // all 52 ARKit columns, as Live Link Face writes them; gaze is never fitted, so 0
    expect(header.filter((h) => /^EyeLook/.test(h))).toHaveLength(8);
    for (const l of lines.slice(1)) for (const [i, h] of header.entries()) if (/^EyeLook/.test(h)) expect(Number(l.split(',')[i])).toBe(0);
    // --blendshapes keys means key poses as new morph targets, for bone rigs only
    const keys = await runCli(['animate', '--model', pip, '--setup', 'bs.xml', '--animation', 'anim.json', '--out', 'k.glb', '--blendshapes', 'keys'], dir);
    expect(keys.code).toBe(1);
    expect(keys.stderr).toMatch(/--blendshapes keys adds key poses as morph targets of a bone rig; this head is posed by its own blendshapes/);
  });

  it('a key with a gaze: the eye shapes ride in the fitted weights channel, and the ARKit CSV carries them', async () => {
    if (!existsSync(join(dir, 'bs.xml'))) await runCli(['setup', 'suggest', pip, '--out', 'bs.xml'], dir);
    const still = { version: 1, canvases: {} };
    const anim = { version: 1, fps: 10, interpolation: 'linear', keys: [{ time: 0, pose: still }, { time: 1, pose: { ...still, gaze: [0.5, -0.4] } }] };
    writeFileSync(join(dir, 'look.json'), JSON.stringify(anim));
    const r = await runCli(['animate', '--model', pip, '--setup', 'bs.xml', '--animation', 'look.json', '--out', 'look.glb', '--json'], dir);
    expect(r.code, r.stderr).toBe(0);
    const bytes = new Uint8Array(readFileSync(join(dir, 'look.glb')));
    expect((await validateBytes(bytes, { maxIssues: 20 })).issues.numErrors).toBe(0);
    const m = await readModelBytes(bytes, 'look.glb');
    const skinNode = findSkinMesh(m, 'skin').node;
    const channels = m.document.getRoot().listAnimations()[0].listChannels();
    expect(channels.filter((c) => c.getTargetNode() === skinNode)).toHaveLength(1); // one weights channel per node
    const values = channels.find((c) => c.getTargetNode() === skinNode)!.getSampler()!.getOutput()!.getArray()!;
    const names = (skinNode.getMesh()!.getExtras() as { targetNames: string[] }).targetNames;
    const T = names.length;
    expect(values[10 * T + names.indexOf('eyeLookOutLeft')]).toBeCloseTo(0.5, 6);
    expect(values[10 * T + names.indexOf('eyeLookDownRight')]).toBeCloseTo(0.4, 6);
    expect(values[5 * T + names.indexOf('eyeLookInRight')]).toBeCloseTo(0.25, 6);
    const csv = await runCli(['blendshapes', '--animation', 'look.json', '--model', pip, '--setup', 'bs.xml', '--out', 'look.csv', '--fps', '10'], dir);
    expect(csv.code, csv.stderr).toBe(0);
    const lines = readFileSync(join(dir, 'look.csv'), 'utf8').trim().split('\n');
    const header = lines[0].split(',');
    expect(Number(lines[11].split(',')[header.indexOf('EyeLookOutLeft')])).toBeCloseTo(0.5, 4);
    expect(Number(lines[1].split(',')[header.indexOf('EyeLookOutLeft')])).toBe(0);
  });

  it('a face capture goes round through the head\'s own blendshapes almost unchanged (mocap, then the fit)', async () => {
    if (!existsSync(join(dir, 'bs.xml'))) await runCli(['setup', 'suggest', pip, '--out', 'bs.xml'], dir);
    const rows = ['time,JawOpen,MouthSmileLeft,MouthSmileRight,EyeBlinkLeft'];
    for (let f = 0; f <= 30; f++) {
      const s = Math.sin((Math.PI * f) / 30) ** 2;
      rows.push(`${(f / 30).toFixed(4)},${(0.6 * s).toFixed(4)},${(0.7 * s).toFixed(4)},${(0.7 * s).toFixed(4)},${s.toFixed(4)}`);
    }
    writeFileSync(join(dir, 'take.csv'), rows.join('\n'));
    const m = await runCli(['mocap', 'take.csv', '--model', pip, '--setup', 'bs.xml', '--out', 'take.json'], dir);
    expect(m.code).toBe(0);
    const anim = JSON.parse(readFileSync(join(dir, 'take.json'), 'utf8')) as { keys: { time: number; pose: unknown }[] };
    const mid = anim.keys.find((k) => Math.abs(k.time - 0.5) < 1e-6)!;
    writeFileSync(join(dir, 'mid.json'), JSON.stringify(mid.pose));
    const r = await runCli(['solve', '--model', pip, '--setup', 'bs.xml', '--pose', 'mid.json', '--json'], dir);
    expect(r.code).toBe(0);
    const w = JSON.parse(r.stdout).blendshapes as Record<string, number>;
    // measured 0.58, 0.65, 0.65
    expect(Math.abs(w.jawOpen - 0.6)).toBeLessThan(0.08);
    expect(Math.abs(w.mouthSmileLeft - 0.7)).toBeLessThan(0.08);
    expect(Math.abs(w.mouthSmileRight - 0.7)).toBeLessThan(0.08);
    expect(w.eyeBlinkLeft).toBeGreaterThan(0.9);
    expect(w.eyeBlinkRight).toBeLessThan(0.1);
  });

  it('a setup of skin points on a mesh with fewer vertices is refused, naming the joint and the vertex', async () => {
    const all = readFileSync(SETUP, 'utf8').replace(/<joint name="([^"]+)"\/>/g, '<joint name="$1" vertex="1"/>');
    writeFileSync(join(dir, 'far.xml'), all.replace('<joint name="jaw" vertex="1"/>', '<joint name="jaw" vertex="999999"/>'));
    const r = await runCli(['solve', '--model', pip, '--setup', 'far.xml', '--strokes', 'none.json'], dir);
    expect(r.code).toBe(1);
    expect(r.stderr).toMatch(/pip-blendshapes\.glb: skin point "jaw" is vertex 999999, but the skin mesh "skin" has \d+ vertices; the setup was made for another mesh/);
  });

  it('a meshopt-compressed, quantized head (gltfpack-style) reads, sets up and smiles like the plain one', async () => {
    const m = await load(pip);
    await MeshoptEncoder.ready;
    await m.document.transform(meshopt({ encoder: MeshoptEncoder, level: 'medium' }));
    const file = join(dir, 'pip-meshopt.glb');
    const bytes = await (await createIO()).writeBinary(m.document);
    writeFileSync(file, bytes);
    expect(m.document.getRoot().listExtensionsUsed().map((e) => e.extensionName)).toContain('EXT_meshopt_compression');
    expect((await validateBytes(bytes)).issues.numErrors).toBe(0);
    const packed = await load(file);
    // meshopt reorders vertices: compare each axis's sorted coordinates
    const axis = (p: Float32Array, k: number) => Float64Array.from({ length: p.length / 3 }, (_, i) => p[3 * i + k]).sort();
    const a = findSkinMesh(pipModel, 'skin').positions;
    const b = findSkinMesh(packed, 'skin').positions;
    expect(b.length).toBe(a.length);
    let worst = 0;
    for (let k = 0; k < 3; k++) {
      const sa = axis(a, k);
      const sb = axis(b, k);
      for (let i = 0; i < sa.length; i++) worst = Math.max(worst, Math.abs(sa[i] - sb[i]));
    }
    expect(worst).toBeLessThan(5e-4); // 14-bit quantization of a head: under half a millimetre
    const sug = await runCli(['setup', 'suggest', file, '--out', 'packed.xml'], dir);
    expect(sug.code).toBe(0);
    const setup = parseSetup(readFileSync(join(dir, 'packed.xml'), 'utf8'));
    writeFileSync(join(dir, 'smile-packed.json'), JSON.stringify(smileStrokes(setup)));
    const r = await runCli(['solve', '--model', file, '--setup', 'packed.xml', '--strokes', 'smile-packed.json', '--json', '--out', 'packed-smile.glb'], dir);
    expect(r.code).toBe(0);
    expect(JSON.parse(r.stdout).blendshapes.mouthSmileLeft).toBeGreaterThan(0.3);
    const out = new Uint8Array(readFileSync(join(dir, 'packed-smile.glb')));
    expect((await validateBytes(out)).issues.numErrors).toBe(0);
  });

  it('--by blendshapes on a skinned character (bones and ARKit shapes) poses it through the shapes, bones at rest', async () => {
    const ava = character('ava');
    const sug = await runCli(['setup', 'suggest', ava, '--by', 'blendshapes', '--out', 'ava-bs.xml'], dir);
    expect(sug.code).toBe(0);
    const setup = parseSetup(readFileSync(join(dir, 'ava-bs.xml'), 'utf8'));
    // the template is Ava herself: every skin point is on (or next to) her own rig joint
    const model = await load(ava);
    const P = findSkinMesh(model, 'skin').positions;
    const mm = Object.entries(setup.skinPoints!).map(([n, v]) => {
      const j = model.joints.get(n)!;
      return Math.hypot(j[0] - P[3 * v], j[1] - P[3 * v + 1], j[2] - P[3 * v + 2]) * 1000;
    });
    expect(mm.reduce((a, b) => a + b, 0) / mm.length).toBeLessThan(2);
    writeFileSync(join(dir, 'smile-ava.json'), JSON.stringify(smileStrokes(setup)));
    const r = await runCli(['solve', '--model', ava, '--setup', 'ava-bs.xml', '--strokes', 'smile-ava.json', '--json', '--out', 'ava-bs.glb'], dir);
    expect(r.code).toBe(0);
    expect(JSON.parse(r.stdout).blendshapes.mouthSmileLeft).toBeGreaterThan(0.3);
    const posed = await load(join(dir, 'ava-bs.glb'));
    for (const [name, p] of model.joints) expect(posed.joints.get(name)).toEqual(p); // no bone moved
  });

  it('--by blendshapes on a model without named ARKit morph targets fails clearly', async () => {
    const rig = join(FIXTURES, 'Male_Adult_08.glb');
    if (!existsSync(rig)) return void console.warn('skipped: ../shared/fixtures/rigs is absent');
    const r = await runCli(['setup', 'suggest', rig, '--by', 'blendshapes']);
    expect(r.code).toBe(1);
    expect(r.stderr).toMatch(/Male_Adult_08\.glb: no mesh has named ARKit blendshapes/);
  });
});
