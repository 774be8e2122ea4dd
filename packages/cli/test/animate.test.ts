import { beforeAll, describe, expect, it } from 'vitest';
import { existsSync, readdirSync, readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { NodeIO, type Document, type Node } from '@gltf-transform/core';
import { validateBytes } from 'gltf-validator';
import { Vector3, type SkinnedMesh } from 'three';
import { clipWorldPositions, loadGltfInThree, type LoadedGltf } from '../../three/test/support/play-gltf-clip.ts';
import { parseSetup } from '@sketch-express/core';
import { readModelBytes } from '../src/model/read-model.ts';
import { REPO_ROOT } from '../src/repo-root.ts';
import { FIXTURES, runCli, tempDir } from './run-cli.ts';

const MH = join(FIXTURES, 'makehuman_default_rig.glb');
const ROCKETBOX = join(FIXTURES, 'Male_Adult_08.glb');
const HAVE_MH = existsSync(MH);
if (!HAVE_MH) console.warn('skipped animate tests on the MakeHuman rig: ../shared/fixtures/rigs/makehuman_default_rig.glb is absent');
const CAST_INDEX = join(REPO_ROOT, 'assets/characters/index.json');
const CAST_SETUP = join(REPO_ROOT, 'assets/setups/makehuman-face.xml');
const HAVE_CAST = existsSync(CAST_INDEX) && existsSync(CAST_SETUP);
if (!HAVE_CAST) console.warn('skipped animate tests on the bundled cast: assets/characters/index.json or assets/setups/makehuman-face.xml is absent');

// upperLip slides on the skin; lowerLip keeps rest depth (z="none", so joints are affine in the
// edit points); chin's oris01 is a child of lowerLip's oris02, to exercise parents-first channels.
const SETUP = `<sketchExpressSetup version="1">
  <canvas id="upperLip" width="400" height="200" dx="0.01" dy="0.01" z="tangent">
    <joint name="oris03.R"/><joint name="oris05"/><joint name="oris03.L"/>
  </canvas>
  <canvas id="lowerLip" width="400" height="200" dx="0.01" dy="0.01" z="none">
    <joint name="oris07.R"/><joint name="oris02"/><joint name="oris07.L"/>
  </canvas>
  <canvas id="chin" width="100" height="100" dx="0.005" dy="0.005" z="none">
    <joint name="oris01"/>
  </canvas>
</sketchExpressSetup>`;
type Canvases = Record<string, { editPoints: number[][]; d: number[]; z: string }>;
const pose = (name: string, canvases: Canvases) => ({ format: 'sketch-express-pose', version: 1, name, canvases });
const upper = (v: number[]) => ({ editPoints: [[0, v[0]], [0.5, v[1]], [1, v[2]]], d: [0.01, 0.01], z: 'tangent' });
const lower = (v: number[], d = 0.01) => ({ editPoints: [[0.05, v[0]], [0.5, v[1]], [0.95, v[2]]], d: [d, d], z: 'none' });
const KEYS = [
  { time: 0, pose: pose('smile', { upperLip: upper([0.15, 0.5, 0.15]), lowerLip: lower([0.3, 0.6, 0.3]) }) },
  { time: 0.5, pose: pose('open', { lowerLip: lower([0.5, 0.95, 0.5]) }) },
  { time: 0.71, pose: pose('pout', { upperLip: upper([0.6, 0.3, 0.6]), lowerLip: lower([0.4, 0.2, 0.4]) }) }, // off the 30 fps grid
  { time: 1.25, pose: pose('frown', { upperLip: upper([0.85, 0.35, 0.85]), lowerLip: lower([0.7, 0.45, 0.7]) }) },
];
const animation = (over: Record<string, unknown> = {}) => ({ format: 'sketch-express-animation', version: 1, name: 'talk', fps: 30, interpolation: 'smooth', keys: KEYS, ...over });
const MID = animation({
  name: '',
  interpolation: 'linear',
  keys: [
    { time: 0, pose: pose('a', { lowerLip: lower([0.2, 0.3, 0.2]) }) },
    { time: 1, pose: pose('b', { lowerLip: lower([0.8, 0.9, 0.6]) }) },
  ],
});

let dir = '';
/** World positions solved by `solve --pose` for each key pose (the independent oracle). */
const solvedKeys: Record<string, Record<string, number[]>> = {};

async function solvedPose(name: string, p: unknown, model = MH, setup = 'setup.xml'): Promise<Record<string, number[]>> {
  writeFileSync(join(dir, `${name}.pose.json`), JSON.stringify(p));
  const r = await runCli(['solve', '--model', model, '--setup', setup, '--pose', `${name}.pose.json`, '--json'], dir);
  expect(r.code).toBe(0);
  const out: Record<string, number[]> = {};
  for (const [j, v] of Object.entries(JSON.parse(r.stdout).joints as Record<string, { posed: number[] }>)) out[j] = v.posed;
  return out;
}

beforeAll(async () => {
  dir = tempDir();
  writeFileSync(join(dir, 'setup.xml'), SETUP);
  writeFileSync(join(dir, 'talk.json'), JSON.stringify(animation()));
  writeFileSync(join(dir, 'talk-linear.json'), JSON.stringify(animation({ interpolation: 'linear', name: 'talk-linear' })));
  writeFileSync(join(dir, 'mid.json'), JSON.stringify(MID));
  writeFileSync(join(dir, 'talk-step.json'), JSON.stringify(animation({ interpolation: 'step', name: 'talk-step' })));
  writeFileSync(join(dir, 'unsorted.json'), JSON.stringify(animation({ keys: [KEYS[0], KEYS[2], KEYS[1]] })));
  writeFileSync(join(dir, 'nose.json'), JSON.stringify(animation({ keys: [KEYS[0], { time: 1, pose: pose('nose', { nose: lower([0.5, 0.5, 0.5]) }) }] })));
  writeFileSync(join(dir, 'broken.json'), '{"version": 1, "keys": [');
  if (HAVE_MH) for (const k of [...KEYS, ...MID.keys]) solvedKeys[k.pose.name] = await solvedPose(k.pose.name, k.pose);
});

/** Linear interpolation of a glTF sampler, as the spec defines LINEAR. */
function sampleTrack(times: ArrayLike<number>, values: ArrayLike<number>, t: number): number[] {
  let i = 0;
  while (i < times.length - 2 && t >= times[i + 1]) i++;
  const s = times.length === 1 ? 0 : Math.min(1, Math.max(0, (t - times[i]) / (times[i + 1] - times[i])));
  const j = Math.min(i + 1, times.length - 1);
  return [0, 1, 2].map((k) => values[3 * i + k] + (values[3 * j + k] - values[3 * i + k]) * s);
}

/** Reads an exported GLB back with gltf-transform, plays the named clip at t by hand, returns joint world positions. */
async function importedWorld(bytes: Uint8Array, clipName: string, t: number, joints: string[]): Promise<Record<string, number[]>> {
  const doc: Document = await new NodeIO().readBinary(bytes);
  const clip = doc.getRoot().listAnimations().find((a) => a.getName() === clipName);
  expect(clip, `clip "${clipName}"`).toBeTruthy();
  for (const ch of clip!.listChannels()) {
    expect(ch.getTargetPath()).toBe('translation');
    const s = ch.getSampler()!;
    expect(s.getInterpolation()).toBe('LINEAR');
    ch.getTargetNode()!.setTranslation(sampleTrack(s.getInput()!.getArray()!, s.getOutput()!.getArray()!, t) as [number, number, number]);
  }
  const byName = new Map<string, Node>(doc.getRoot().listNodes().map((n) => [n.getName(), n]));
  return Object.fromEntries(joints.map((j) => [j, byName.get(j)!.getWorldTranslation()]));
}

function maxError(a: Record<string, number[]>, b: Record<string, number[]>): number {
  let worst = 0;
  for (const j of Object.keys(b)) for (let k = 0; k < 3; k++) worst = Math.max(worst, Math.abs(a[j][k] - b[j][k]));
  return worst;
}

/** three.js: plays the named clip with an AnimationMixer at time t, returns joint world positions. */
function threeWorld(gltf: LoadedGltf, clipName: string, t: number, joints: string[]): Record<string, number[]> {
  const clip = gltf.animations.find((a) => a.name === clipName)!;
  expect(clip, `three.js clip "${clipName}"`).toBeTruthy();
  return clipWorldPositions(gltf, clip, t, joints);
}

describe('animate: usage errors exit 2', () => {
  const cases: [string[], RegExp][] = [
    [['animate', '--model', 'm.glb', '--setup', 's.xml', '--out', 'o.glb'], /error: animate: missing --animation/],
    [['animate', '--model', 'm.glb', '--animation', 'a.json', '--out', 'o.glb'], /error: animate: missing --setup/],
    [['animate', '--model', 'm.glb', '--setup', 's.xml', '--animation', 'a.json'], /exactly one of --out \(one model\) or --out-dir/],
    [['animate', '--model', 'm.glb', '--setup', 's.xml', '--animation', 'a.json', '--out', 'o.glb', '--out-dir', 'd'], /exactly one of --out/],
    [['animate', '--setup', 's.xml', '--animation', 'a.json', '--out', 'o.glb'], /animate: missing --model/],
    [['animate', '--model', 'm.glb', '--setup', 's.xml', '--animation', 'a.json', '--out', 'o.glb', 'b.glb'], /--out writes one model; use --out-dir for 2 models/],
    [['animate', '--setup', 's.xml', '--animation', 'a.json', '--out-dir', 'd'], /at least one model/],
    [['animate', '--model', 'm.glb', '--setup', 's.xml', '--animation', 'a.json', '--out', 'o.glb', '--fps', '0'], /--fps must be a number > 0 and ≤ 1000, got "0"/],
    [['animate', '--model', 'm.glb', '--setup', 's.xml', '--animation', 'a.json', '--out', 'o.glb', '--fps', 'fast'], /--fps must be a number > 0/],
    [['animate', '--model', 'm.glb', '--setup', 's.xml', '--animation', 'a.json', '--out', 'o.glb', '--blendshapes', 'all'], /--blendshapes must be keys or none, got "all"/],
    [['animate', '--bogus'], /error: animate: Unknown option '--bogus'/],
  ];
  for (const [argv, re] of cases) {
    it(argv.slice(1).join(' '), async () => {
      const r = await runCli(argv);
      expect(r.code).toBe(2);
      expect(r.stderr).toMatch(re);
      expect(r.stderr).toMatch(/usage: sketch-express animate --model/);
    });
  }
  it('is listed in the help', async () => {
    expect((await runCli(['help'])).stdout).toMatch(/sketch-express animate --model M\.glb --setup S\.xml --animation A\.json --out anim\.glb/);
  });
});

describe.skipIf(!HAVE_MH)('animate on the MakeHuman rig', () => {
  const JOINTS = ['oris03.R', 'oris05', 'oris03.L', 'oris07.R', 'oris02', 'oris07.L', 'oris01'];
  let talk: Uint8Array;
  let report: Record<string, unknown>;

  beforeAll(async () => {
    const r = await runCli(['animate', '--model', MH, '--setup', 'setup.xml', '--animation', 'talk.json', '--out', 'talk.glb', '--blendshapes', 'keys', '--json'], dir);
    expect(r.stderr).toBe('');
    expect(r.code).toBe(0);
    report = JSON.parse(r.stdout);
    talk = new Uint8Array(readFileSync(join(dir, 'talk.glb')));
  });

  it('reports the clip: name, samples (every 1/30 s to 1.25 s plus the off-grid key 0.71 s), channels, morph targets', () => {
    console.log(`talk.glb: ${talk.byteLength} bytes (input ${readFileSync(MH).byteLength})`);
    // 0 … 37/30 s is 38 frames, + 0.71 and 1.25 (1.25 · 30 = 37.5) = 40 samples
    expect(report).toMatchObject({ clip: 'talk', fps: 30, samples: 40, durationSec: 1.25, morphTargets: ['smile', 'open', 'pout', 'frown'], bytes: talk.byteLength });
    // 6 lip joints move; oris01 (chin, in no key) gets a channel only because its parent oris02 moves
    expect(report.channels).toBe(7);
  });

  it('a still animation (keys at rest) reports the one flat channel it writes, as the file holds it', async () => {
    writeFileSync(join(dir, 'still.json'), JSON.stringify({ version: 1, fps: 30, keys: [{ time: 0, pose: pose('rest', {}) }, { time: 1, pose: pose('rest', {}) }] }));
    const r = await runCli(['animate', '--model', MH, '--setup', 'setup.xml', '--animation', 'still.json', '--out', 'still.glb', '--json'], dir);
    expect(r.code).toBe(0);
    const doc = await new NodeIO().readBinary(new Uint8Array(readFileSync(join(dir, 'still.glb'))));
    const inFile = doc.getRoot().listAnimations().find((a) => a.getName() === 'still')!.listChannels().length;
    expect(inFile).toBe(1);
    expect(JSON.parse(r.stdout).channels).toBe(inFile);
  });

  it('passes the Khronos glTF validator with 0 errors and 0 warnings', async () => {
    const v = await validateBytes(talk, { maxIssues: 50 });
    console.log(`validator on talk.glb: ${v.issues.numErrors} errors, ${v.issues.numWarnings} warnings, ${v.issues.numInfos} infos, ${v.issues.numHints} hints`);
    expect(v.issues.messages.filter((m) => m.severity <= 1)).toEqual([]);
    expect(v.issues.numErrors).toBe(0);
  });

  it('round trip: read back with gltf-transform, sampled at each key time, the joints are the key poses (solve --pose)', async () => {
    let worst = 0;
    for (const k of KEYS) {
      const world = await importedWorld(talk, 'talk', k.time, JOINTS);
      worst = Math.max(worst, maxError(world, solvedKeys[k.pose.name]));
    }
    console.log(`round trip, max |error| at key times: ${worst.toExponential(2)} model units (m)`);
    expect(worst).toBeLessThan(2e-6); // float32 storage of translations near 1 m
  });

  it('the static pose of the output is still the rest pose (the animation lives only in the clip)', async () => {
    const a = await new NodeIO().readBinary(new Uint8Array(readFileSync(MH)));
    const b = await new NodeIO().readBinary(talk);
    const bNodes = new Map(b.getRoot().listNodes().map((n) => [n.getName(), n]));
    for (const n of a.getRoot().listNodes()) {
      expect(bNodes.get(n.getName())!.getTranslation(), n.getName()).toEqual(n.getTranslation());
      // world positions agree to rounding: gltf-transform writes 1e-16 rotations as identity
      const wa = n.getWorldTranslation();
      const wb = bNodes.get(n.getName())!.getWorldTranslation();
      for (let k = 0; k < 3; k++) expect(Math.abs(wa[k] - wb[k])).toBeLessThan(1e-12);
    }
  });

  it('three.js GLTFLoader + AnimationMixer: at each key time the joints are at the key pose', async () => {
    const gltf = await loadGltfInThree(talk);
    expect(gltf.animations.map((a) => a.name)).toEqual(['talk']);
    expect(gltf.animations[0].duration).toBeCloseTo(1.25, 6);
    let worst = 0;
    for (const k of KEYS) worst = Math.max(worst, maxError(threeWorld(gltf, 'talk', k.time, JOINTS), solvedKeys[k.pose.name]));
    console.log(`three.js AnimationMixer, max |error| at key times: ${worst.toExponential(2)} m`);
    expect(worst).toBeLessThan(2e-6);
    // and it does move: between keys the lip is elsewhere than at either key
    const between = threeWorld(gltf, 'talk', 0.25, ['oris02']).oris02;
    expect(Math.abs(between[1] - solvedKeys.smile.oris02[1])).toBeGreaterThan(1e-4);
  });

  it('linear, z = "none": halfway between two keys the joints are the midpoint of the key positions (GLB and three.js)', async () => {
    const r = await runCli(['animate', '--model', MH, '--setup', 'setup.xml', '--animation', 'mid.json', '--out', 'mid.glb', '--fps', '3'], dir);
    expect(r.code).toBe(0);
    expect(r.stdout).toMatch(/clip "mid"/); // no name in the file: the file stem
    const bytes = new Uint8Array(readFileSync(join(dir, 'mid.glb')));
    const a = solvedKeys.a;
    const b = solvedKeys.b;
    const mid = Object.fromEntries(['oris07.R', 'oris02', 'oris07.L', 'oris01'].map((j) => [j, a[j].map((v, k) => (v + b[j][k]) / 2)]));
    // 0.5 s is not a sample at 3 fps (0, 1/3, 2/3, 1): the LINEAR sampler interpolates there
    const viaImport = maxError(await importedWorld(bytes, 'mid', 0.5, Object.keys(mid)), mid);
    const viaThree = maxError(threeWorld(await loadGltfInThree(bytes), 'mid', 0.5, Object.keys(mid)), mid);
    console.log(`linear midpoint, max |error|: import ${viaImport.toExponential(2)} m, three.js ${viaThree.toExponential(2)} m`);
    expect(viaImport).toBeLessThan(2e-6);
    expect(viaThree).toBeLessThan(2e-6);
    expect(Math.abs(a.oris02[1] - b.oris02[1])).toBeGreaterThan(1e-3); // the keys differ, so the test can fail
  });

  it('smooth passes through the keys with no corner; linear has one at the interior key', async () => {
    const r = await runCli(['animate', '--model', MH, '--setup', 'setup.xml', '--animation', 'talk-linear.json', '--out', 'talk-linear.glb', '--fps', '120'], dir);
    expect(r.code).toBe(0);
    const r2 = await runCli(['animate', '--model', MH, '--setup', 'setup.xml', '--animation', 'talk.json', '--out', 'talk-120.glb', '--fps', '120'], dir);
    expect(r2.code).toBe(0);
    const kink = async (file: string, clip: string) => {
      const bytes = new Uint8Array(readFileSync(join(dir, file)));
      // Second-order one-sided differences at sample times (error O(h²), not O(h) as a plain
      // difference, which would hide a corner of the size of h · acceleration).
      const h = 1 / 120;
      const y = (await Promise.all([-2, -1, 0, 1, 2].map((i) => importedWorld(bytes, clip, 0.5 + i * h, ['oris02'])))).map((p) => p.oris02[1]);
      const left = (3 * y[2] - 4 * y[1] + y[0]) / (2 * h);
      const right = (-3 * y[2] + 4 * y[3] - y[4]) / (2 * h);
      return { left, right, jump: Math.abs(right - left) };
    };
    const smooth = await kink('talk-120.glb', 'talk');
    const linear = await kink('talk-linear.glb', 'talk-linear');
    console.log(`vertical speed of oris02 either side of the key at 0.5 s (m/s): smooth ${smooth.left.toFixed(4)} | ${smooth.right.toFixed(4)}, linear ${linear.left.toFixed(4)} | ${linear.right.toFixed(4)}`);
    expect(linear.jump).toBeGreaterThan(0.02);
    expect(smooth.jump).toBeLessThan(0.05 * linear.jump);
  });

  it('step: STEP samplers, and three.js holds each key pose until the next key (blocking)', async () => {
    const r = await runCli(['animate', '--model', MH, '--setup', 'setup.xml', '--animation', 'talk-step.json', '--out', 'talk-step.glb'], dir);
    expect(r.code, r.stderr).toBe(0);
    const bytes = new Uint8Array(readFileSync(join(dir, 'talk-step.glb')));
    const doc = await new NodeIO().readBinary(bytes);
    const samplers = doc.getRoot().listAnimations().find((a) => a.getName() === 'talk-step')!.listSamplers();
    expect(samplers.length).toBeGreaterThan(0);
    expect(new Set(samplers.map((s) => s.getInterpolation()))).toEqual(new Set(['STEP']));
    expect((await validateBytes(bytes)).issues.numErrors).toBe(0);
    const gltf = await loadGltfInThree(bytes);
    let worst = 0;
    for (let k = 0; k < KEYS.length; k++) {
      const held = solvedKeys[KEYS[k].pose.name];
      const next = KEYS[k + 1]?.time ?? KEYS[k].time + 0.2;
      // at the key, a little after it, and just before the next one (three.js's discrete interpolant)
      for (const t of [KEYS[k].time, KEYS[k].time + 0.01, KEYS[k].time + 0.5 * (next - KEYS[k].time), next - 0.002]) {
        worst = Math.max(worst, maxError(threeWorld(gltf, 'talk-step', t, JOINTS), held));
      }
    }
    console.log(`stepped clip in three.js, max |error| to the held key: ${worst.toExponential(2)} m`);
    expect(worst).toBeLessThan(2e-6);
    expect(maxError(solvedKeys.smile, solvedKeys.open)).toBeGreaterThan(1e-3); // the keys differ, so holding is visible
  });

  it('--blendshapes keys: each key pose is a morph target that reproduces solve --out\'s posed skin (three.js, skeleton at rest)', async () => {
    const gltf = await loadGltfInThree(talk);
    const meshes: SkinnedMesh[] = [];
    gltf.scene.traverse((o) => {
      if ((o as SkinnedMesh).isSkinnedMesh) meshes.push(o as SkinnedMesh);
    });
    const mesh = meshes[0];
    expect(Object.keys(mesh.morphTargetDictionary!)).toEqual(['smile', 'open', 'pout', 'frown']);
    expect(Array.from(mesh.morphTargetInfluences!)).toEqual([0, 0, 0, 0]);
    gltf.scene.updateMatrixWorld(true);
    let worst = 0;
    let movedMax = 0;
    for (const k of KEYS) {
      const s = await runCli(['solve', '--model', MH, '--setup', 'setup.xml', '--pose', `${k.pose.name}.pose.json`, '--out', `${k.pose.name}.posed.glb`], dir);
      expect(s.code).toBe(0);
      const posed = await readModelBytes(new Uint8Array(readFileSync(join(dir, `${k.pose.name}.posed.glb`))), 'posed');
      const rest = await readModelBytes(new Uint8Array(readFileSync(MH)), 'rest');
      mesh.morphTargetInfluences!.fill(0);
      mesh.morphTargetInfluences![mesh.morphTargetDictionary![k.pose.name]] = 1;
      const v = new Vector3();
      const n = mesh.geometry.getAttribute('position').count;
      for (let i = 0; i < n; i++) {
        mesh.getVertexPosition(i, v);
        for (let a = 0; a < 3; a++) {
          worst = Math.max(worst, Math.abs(v.getComponent(a) - posed.meshes[0].positions[3 * i + a]));
          movedMax = Math.max(movedMax, Math.abs(posed.meshes[0].positions[3 * i + a] - rest.meshes[0].positions[3 * i + a]));
        }
      }
    }
    console.log(`blendshapes: max |three.js morphed skin − solve --out skin| ${worst.toExponential(2)} m; largest vertex move ${movedMax.toFixed(4)} m`);
    expect(movedMax).toBeGreaterThan(1e-3);
    expect(worst).toBeLessThan(5e-6);
  });

  it('--fps overrides the file; the default writes no morph targets', async () => {
    const r = await runCli(['animate', '--model', MH, '--setup', 'setup.xml', '--animation', 'talk.json', '--out', 'talk10.glb', '--fps', '10', '--json'], dir);
    expect(r.code).toBe(0);
    // 0 … 1.2 s in tenths (13) + 0.71 + 1.25 = 15
    expect(JSON.parse(r.stdout)).toMatchObject({ fps: 10, samples: 15, morphTargets: [] });
    const doc = await new NodeIO().readBinary(new Uint8Array(readFileSync(join(dir, 'talk10.glb'))));
    expect(doc.getRoot().listMeshes().every((m) => m.listPrimitives().every((p) => p.listTargets().length === 0))).toBe(true);
    const input = doc.getRoot().listAnimations()[0].listSamplers()[0].getInput()!.getArray()!;
    expect(Array.from(input)).toEqual([0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.71, 0.8, 0.9, 1, 1.1, 1.2, 1.25].map(Math.fround));
  });

  it('--blendshapes: a pose used by several keys is one target; another pose under a used name gets ".2"', async () => {
    const keys = [KEYS[0], { ...KEYS[1] }, { time: 0.9, pose: KEYS[0].pose }, { time: 1.2, pose: { ...KEYS[3].pose, name: 'open' } }, { time: 1.5, pose: { ...KEYS[1].pose, name: '' } }];
    writeFileSync(join(dir, 'repeat.json'), JSON.stringify(animation({ keys })));
    const r = await runCli(['animate', '--model', MH, '--setup', 'setup.xml', '--animation', 'repeat.json', '--out', 'repeat.glb', '--blendshapes', 'keys', '--json'], dir);
    expect(r.code).toBe(0);
    expect(JSON.parse(r.stdout).morphTargets).toEqual(['smile', 'open', 'open.2', 'key4']);
    expect((await validateBytes(new Uint8Array(readFileSync(join(dir, 'repeat.glb'))))).issues.numErrors).toBe(0);
  });

  it('animating an animated output replaces the clip of the same name', async () => {
    const r = await runCli(['animate', '--model', 'talk10.glb', '--setup', 'setup.xml', '--animation', 'talk.json', '--out', 'again.glb', '--fps', '10'], dir);
    expect(r.code).toBe(0);
    const doc = await new NodeIO().readBinary(new Uint8Array(readFileSync(join(dir, 'again.glb'))));
    expect(doc.getRoot().listAnimations().map((a) => a.getName())).toEqual(['talk']);
    expect((await validateBytes(new Uint8Array(readFileSync(join(dir, 'again.glb'))))).issues.numErrors).toBe(0);
  });

  const inputErrors: [string, string, RegExp][] = [
    ['a missing animation', 'nope.json', /^error: nope\.json: cannot read \(no such file\)\n$/],
    ['malformed JSON', 'broken.json', /^error: broken\.json: not valid JSON \(/],
    ['unsorted key times', 'unsorted.json', /^error: unsorted\.json: keys\[2\]\.time is 0\.5, before keys\[1\]\.time 0\.71; keys must be sorted by time\n$/],
    ['a key on a canvas the setup lacks', 'nose.json', /^error: nose\.json: keys\[1\]\.pose: the pose has canvases this setup lacks: "nose" \(made on another rig\? --transfer carries it over by canvas id\)\n$/],
  ];
  for (const [what, file, re] of inputErrors) {
    it(`exit 1 for ${what}: one error line, no output file`, async () => {
      const out = `fail-${file}.glb`;
      const r = await runCli(['animate', '--model', MH, '--setup', 'setup.xml', '--animation', file, '--out', out], dir);
      expect(r.code).toBe(1);
      expect(r.stderr).toMatch(re);
      expect(r.stderr.trim().split('\n')).toHaveLength(1);
      expect(existsSync(join(dir, out))).toBe(false);
      expect(readdirSync(dir).some((f) => f.endsWith('.tmp'))).toBe(false);
    });
  }

  it.skipIf(!existsSync(ROCKETBOX))('--out-dir: writes each model that has the joints, names what another lacks, exits 1', async () => {
    const r = await runCli(['animate', '--setup', 'setup.xml', '--animation', 'talk.json', '--out-dir', 'anims', MH, ROCKETBOX], dir);
    expect(r.code).toBe(1);
    expect(r.stdout).toMatch(/makehuman_default_rig\.glb → anims\/makehuman_default_rig\.glb: clip "talk"/);
    expect(r.stderr).toMatch(/^error: .*Male_Adult_08\.glb: the character lacks 7 joints the setup needs: "oris03\.R"/);
    expect(existsSync(join(dir, 'anims/makehuman_default_rig.glb'))).toBe(true);
    expect(existsSync(join(dir, 'anims/Male_Adult_08.glb'))).toBe(false);
  });
});

describe.skipIf(!HAVE_CAST)('animate the bundled cast with the shared face setup', () => {
  it('default character: every canvas keyed; valid GLB; three.js plays the key poses; --out-dir over the whole cast', async () => {
    const cast = JSON.parse(readFileSync(CAST_INDEX, 'utf8')) as { name: string; model: string }[];
    const setupText = readFileSync(CAST_SETUP, 'utf8');
    const setup = parseSetup(setupText);
    writeFileSync(join(dir, 'face.xml'), setupText);
    const canvasPose = (name: string, lift: number) =>
      pose(
        name,
        Object.fromEntries(
          setup.canvases.map((c) => {
            const n = c.jointNames.length;
            const u = (i: number) => (n === 1 ? 0.5 : i / (n - 1));
            return [c.id, { editPoints: Array.from({ length: n }, (_, i) => [u(i), 0.5 - lift * Math.sin(Math.PI * u(i))]), d: [c.dx, c.dy], z: c.z }];
          }),
        ),
      );
    const keys = [
      { time: 0, pose: canvasPose('up', 0.15) },
      { time: 0.4, pose: canvasPose('down', -0.15) },
      { time: 1, pose: pose('neutral', {}) },
    ];
    writeFileSync(join(dir, 'face.json'), JSON.stringify(animation({ name: 'face', keys })));
    const model = join(REPO_ROOT, cast[0].model);
    const r = await runCli(['animate', '--model', model, '--setup', 'face.xml', '--animation', 'face.json', '--out', 'face.glb', '--blendshapes', 'keys', '--json'], dir);
    expect(r.stderr).toBe('');
    expect(r.code).toBe(0);
    const rep = JSON.parse(r.stdout);
    const bytes = new Uint8Array(readFileSync(join(dir, 'face.glb')));
    const v = await validateBytes(bytes, { maxIssues: 50 });
    console.log(`${cast[0].name}: face.glb ${bytes.byteLength} bytes, ${rep.channels} channels, ${rep.samples} samples; validator ${v.issues.numErrors} errors, ${v.issues.numWarnings} warnings`);
    expect(v.issues.numErrors).toBe(0);
    const joints = setup.canvases.flatMap((c) => c.jointNames);
    expect(rep.channels).toBeGreaterThan(joints.length / 2);
    const gltf = await loadGltfInThree(bytes);
    let worst = 0;
    for (const k of keys) {
      const solved = await solvedPose(`cast-${k.pose.name}`, k.pose, model, 'face.xml');
      worst = Math.max(worst, maxError(threeWorld(gltf, 'face', k.time, joints), solved));
    }
    console.log(`${cast[0].name}: three.js max |error| at key times over ${joints.length} joints: ${worst.toExponential(2)} m`);
    expect(worst).toBeLessThan(2e-6);

    const all = await runCli(['animate', '--setup', 'face.xml', '--animation', 'face.json', '--out-dir', 'cast', ...cast.map((c) => join(REPO_ROOT, c.model))], dir);
    expect(all.stderr).toBe('');
    expect(all.code).toBe(0);
    for (const c of cast) expect(existsSync(join(dir, 'cast', c.model.split('/').pop()!))).toBe(true);
  });
});
