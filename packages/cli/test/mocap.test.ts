// Face capture → curves → any character (the paper's future work): `mocap` reads a Live Link
// Face CSV on the default character's ARKit-named morph targets and writes an animation in stroke
// space; `animate` then plays it on the cast and, with --transfer, on the third-party rigs.
import { describe, expect, it } from 'vitest';
import { existsSync, readFileSync, writeFileSync } from 'node:fs';
import { join, relative } from 'node:path';
import { NodeIO } from '@gltf-transform/core';
import { parseAnimation, parseFaceCapture } from '@sketch-express/core';
import { FIXTURES, runCli, tempDir } from './run-cli.ts';
import { REPO_ROOT } from '../src/repo-root.ts';

const AVA = join(REPO_ROOT, 'assets/characters/ava.glb');
const PIP = join(REPO_ROOT, 'assets/characters/pip.glb');
const SETUP = join(REPO_ROOT, 'assets/setups/makehuman-face.xml');
const ROCKETBOX = join(FIXTURES, 'Male_Adult_08.glb');

/** A 2-second Live Link Face take at 60 fps: the jaw opens and closes (0–1 s), then a smile comes and goes (1–2 s). */
function liveLinkTake(): string {
  const rows = ['Timecode,BlendShapeCount,EyeBlinkLeft,JawOpen,MouthSmileLeft,MouthSmileRight,HeadYaw,HeadPitch'];
  for (let f = 0; f <= 120; f++) {
    const t = f / 60;
    const s = 10 + Math.floor(f / 60);
    const jaw = t < 1 ? Math.sin(Math.PI * t) ** 2 : 0; // 0 → 1 (t = 0.5) → 0 (t = 1)
    const smile = t < 1 ? 0 : Math.sin(Math.PI * (t - 1)); // 0 → 1 (t = 1.5) → 0
    rows.push(`14:03:${s}:${String(f % 60).padStart(2, '0')}.000,61,0,${jaw.toFixed(4)},${smile.toFixed(4)},${smile.toFixed(4)},0.05,-0.02`);
  }
  return rows.join('\n') + '\n';
}

describe('sketch-express mocap', () => {
  it('a Live Link Face take becomes keys in stroke space on the default character; at the jaw-open frame the lower lip is down', async () => {
    const dir = tempDir();
    writeFileSync(join(dir, 'take.csv'), liveLinkTake());
    const r = await runCli(['mocap', 'take.csv', '--out', 'take.json', '--json'], dir);
    expect(r.code, r.stderr).toBe(0);
    expect(r.stderr, 'no region is said to stay still: the take moves what it moves').not.toMatch(/no joint of/);
    const report = JSON.parse(r.stdout);
    expect(report).toMatchObject({ keys: 61, fps: 30, captureFps: 60, durationSec: 2 });
    // the default character, named as a path from the run's folder (it was absolute)
    expect(report.model).toBe(relative(dir, join(REPO_ROOT, 'assets/characters/ava.glb')));
    expect(report.used).toEqual(['eyeBlinkLeft', 'jawOpen', 'mouthSmileLeft', 'mouthSmileRight']);
    expect(report.ignored).toEqual(['BlendShapeCount', 'HeadYaw', 'HeadPitch']);
    expect(report.canvases).toEqual(expect.arrayContaining(['upperLip', 'lowerLip', 'jaw']));
    const animation = parseAnimation(readFileSync(join(dir, 'take.json'), 'utf8'));
    expect(animation.name).toBe('take');
    expect(animation.keys.map((k) => k.timeSec)).toEqual(Array.from({ length: 61 }, (_, i) => Math.round((i / 30) * 1e6) / 1e6));
    // Solve the jaw-open key (t = 0.5 s) and the smile key (t = 1.5 s) on Ava.
    for (const [t, what] of [[0.5, 'jaw'], [1.5, 'smile']] as const) {
      const key = animation.keys.find((k) => Math.abs(k.timeSec - t) < 1e-6)!;
      writeFileSync(join(dir, `${what}.pose.json`), JSON.stringify(key.pose));
      const s = await runCli(['solve', '--model', AVA, '--setup', SETUP, '--pose', `${what}.pose.json`, '--json'], dir);
      expect(s.code, s.stderr).toBe(0);
      const joints = JSON.parse(s.stdout).joints as Record<string, { rest: number[]; posed: number[] }>;
      const dy = (n: string) => joints[n].posed[1] - joints[n].rest[1];
      if (what === 'jaw') {
        expect(dy('lip.B')).toBeLessThan(-0.015);
        expect(dy('jaw')).toBeLessThan(-0.01);
        expect(Math.abs(dy('lip.T'))).toBeLessThan(Math.abs(dy('lip.B')) / 3);
      } else {
        // Jaw closed again, mouth corners up and out.
        expect(dy('lips.L')).toBeGreaterThan(0.003);
        expect(dy('lips.R')).toBeGreaterThan(0.003);
        expect(joints['lips.L'].posed[0] - joints['lips.L'].rest[0]).toBeGreaterThan(0.002);
        expect(joints['lips.R'].posed[0] - joints['lips.R'].rest[0]).toBeLessThan(-0.002);
        expect(Math.abs(dy('jaw'))).toBeLessThan(0.001);
        expect(dy('lips.L')).toBeGreaterThan(2 * dy('lip.T'));
      }
    }
  });

  it('--smooth and --tolerance: a smoothed take, with the keys a linear blend reproduces within 0.5 % of a canvas dropped', async () => {
    const dir = tempDir();
    writeFileSync(join(dir, 'take.csv'), liveLinkTake());
    const r = await runCli(['mocap', 'take.csv', '--out', 'take.json', '--smooth', '0.03', '--tolerance', '0.005', '--json'], dir);
    expect(r.code, r.stderr).toBe(0);
    const { keys } = JSON.parse(r.stdout);
    expect(keys).toBeGreaterThan(4);
    expect(keys).toBeLessThan(61);
    const animation = parseAnimation(readFileSync(join(dir, 'take.json'), 'utf8'));
    expect(animation.keys[0].timeSec).toBe(0);
    expect(animation.keys.at(-1)!.timeSec).toBe(2);
  });

  it('the animation plays on another character of the cast and, with --transfer, on a third-party rig', async () => {
    const dir = tempDir();
    writeFileSync(join(dir, 'take.csv'), liveLinkTake());
    expect((await runCli(['mocap', 'take.csv', '--out', 'take.json', '--fps', '15'], dir)).code).toBe(0);
    const pip = await runCli(['animate', '--model', PIP, '--setup', SETUP, '--animation', 'take.json', '--out', 'pip.glb', '--json'], dir);
    expect(pip.code, pip.stderr).toBe(0);
    expect(JSON.parse(pip.stdout)).toMatchObject({ clip: 'take', samples: 31, fps: 15 });
    const doc = await new NodeIO().read(join(dir, 'pip.glb'));
    expect(doc.getRoot().listAnimations().map((a) => a.getName())).toEqual(['take']);
    if (!existsSync(ROCKETBOX)) {
      console.warn('skipped the third-party half: ../shared/fixtures/rigs/Male_Adult_08.glb is absent');
      return;
    }
    const setup = await runCli(['setup', 'suggest', ROCKETBOX], dir);
    writeFileSync(join(dir, 'rb.xml'), setup.stdout);
    const without = await runCli(['animate', '--model', ROCKETBOX, '--setup', 'rb.xml', '--animation', 'take.json', '--out', 'rb.glb'], dir);
    expect(without.code).toBe(1);
    expect(without.stderr).toMatch(/--transfer/);
    const rb = await runCli(['animate', '--model', ROCKETBOX, '--setup', 'rb.xml', '--animation', 'take.json', '--out', 'rb.glb', '--transfer', '--json'], dir);
    expect(rb.code, rb.stderr).toBe(0);
    expect(JSON.parse(rb.stdout).channels).toBeGreaterThan(3);
  });

  it.skipIf(!existsSync(ROCKETBOX))('on a bone rig given ARKit shapes (shapes --arkit), a blink moves the lower lids, read at the skin under their bones (not the eyeball they sit outside); a region the capture leaves still is named', async () => {
    const dir = tempDir();
    writeFileSync(join(dir, 'rb.xml'), (await runCli(['setup', 'suggest', ROCKETBOX])).stdout);
    expect((await runCli(['shapes', '--model', ROCKETBOX, '--setup', 'rb.xml', '--arkit', '--transfer', '--out', 'rb-arkit.glb'], dir)).code).toBe(0);
    writeFileSync(join(dir, 'jb.csv'), 'time,JawOpen,EyeBlinkLeft\n0,0,0\n0.5,1,1\n1,0,0\n');
    const r = await runCli(['mocap', 'jb.csv', '--model', 'rb-arkit.glb', '--setup', 'rb.xml', '--out', 'jb.json', '--json'], dir);
    expect(r.code).toBe(0);
    const canvases = JSON.parse(r.stdout).canvases as string[];
    expect(canvases).toEqual(expect.arrayContaining(['lowerLidL', 'lowerLidR', 'upperLip', 'lowerLip']));
    expect(canvases).not.toContain('jaw');
    expect(r.stderr).toMatch(/note: jawOpen moves no joint of "jaw": on rb-arkit\.glb the skin under those joints stays still in that shape/);
  });

  it('validate checks a capture and says what it holds', async () => {
    const dir = tempDir();
    writeFileSync(join(dir, 'take.csv'), liveLinkTake());
    const r = await runCli(['validate', 'take.csv', '--json'], dir);
    expect(r.code, r.stderr).toBe(0);
    expect(JSON.parse(r.stdout)).toMatchObject({ valid: true, kind: 'face capture', frames: 121, seconds: 2, fps: 60, blendshapes: 4, ignored: ['BlendShapeCount', 'HeadYaw', 'HeadPitch'], clamped: 0 });
    writeFileSync(join(dir, 'empty.csv'), '\n\n');
    const bad = await runCli(['validate', 'empty.csv'], dir);
    expect(bad.code).toBe(1);
    expect(bad.stderr).toMatch(/^error: empty\.csv: the capture is empty/);
  });

  it('blendshapes: the reverse — an animation as ARKit weights (Live Link Face CSV); a capture read in and written out comes back close', async () => {
    const dir = tempDir();
    writeFileSync(join(dir, 'in.csv'), 'time,JawOpen,MouthSmileLeft,MouthSmileRight,EyeBlinkLeft\n0,0,0,0,0\n0.5,0.8,0,0,0\n1,0,0.7,0.7,0\n1.5,0,0,0,1\n');
    expect((await runCli(['mocap', 'in.csv', '--out', 'in.json', '--fps', '10'], dir)).code).toBe(0);
    const r = await runCli(['blendshapes', '--animation', 'in.json', '--out', 'out.csv', '--json'], dir);
    expect(r.code, r.stderr).toBe(0);
    expect(JSON.parse(r.stdout)).toMatchObject({ frames: 16, fps: 10, shapes: 52 });
    const back = parseFaceCapture(readFileSync(join(dir, 'out.csv'), 'utf8'));
    expect(back.fps).toBe(10);
    const at = (t: number, shape: string) => back.weights[Math.round(t * 10) * back.shapes.length + back.shapes.indexOf(shape)];
    expect(Math.abs(at(0.5, 'jawOpen') - 0.8)).toBeLessThan(0.1);
    expect(Math.abs(at(1, 'mouthSmileLeft') - 0.7)).toBeLessThan(0.1);
    expect(Math.abs(at(1, 'mouthSmileRight') - 0.7)).toBeLessThan(0.1);
    expect(at(1.5, 'eyeBlinkLeft')).toBeGreaterThan(0.8);
    expect(at(0, 'jawOpen')).toBeLessThan(0.02);
    expect(at(0.5, 'eyeBlinkLeft')).toBeLessThan(0.05);
    const usage = await runCli(['blendshapes', '--out', 'x.csv'], dir);
    expect(usage.code).toBe(2);
    expect(usage.stderr).toMatch(/blendshapes: missing --animation/);
    writeFileSync(join(dir, 'bad.json'), '{"version": 1, "keys": []}');
    const bad = await runCli(['blendshapes', '--animation', 'bad.json', '--out', 'x.csv'], dir);
    expect(bad.code).toBe(1);
    expect(bad.stderr).toMatch(/^error: bad\.json: keys is \[\], expected a non-empty array/);
    expect(existsSync(join(dir, 'x.csv'))).toBe(false);
  });

  it('errors: usage (2), a bad capture naming the line (1), a model without blendshapes (1); nothing is written', async () => {
    const dir = tempDir();
    writeFileSync(join(dir, 'take.csv'), liveLinkTake());
    writeFileSync(join(dir, 'bad.csv'), 'Timecode,JawOpen\n00:00:00:00,0\n00:00:00:01,zero\n');
    const usage = await runCli(['mocap', 'take.csv'], dir);
    expect(usage.code).toBe(2);
    expect(usage.stderr).toMatch(/^error: mocap: missing --out/);
    expect((await runCli(['mocap', '--out', 'x.json'], dir)).stderr).toMatch(/give one capture file/);
    expect((await runCli(['mocap', 'take.csv', '--out', 'x.json', '--model', AVA], dir)).stderr).toMatch(/both --model and --setup, or neither/);
    expect((await runCli(['mocap', 'take.csv', '--out', 'x.json', '--fps', '0'], dir)).stderr).toMatch(/--fps must be a number > 0/);
    expect((await runCli(['mocap', 'take.csv', '--out', 'x.json', '--smooth', 'soft'], dir)).stderr).toMatch(/--smooth must be a number ≥ 0 and ≤ 10, got "soft"/);
    const stepped = await runCli(['mocap', 'take.csv', '--out', 'x.json', '--interpolation', 'step', '--tolerance', '0.01'], dir);
    expect(stepped.code).toBe(2);
    expect(stepped.stderr).toMatch(/^error: mocap: --tolerance \(fewer keys\) needs --interpolation linear or smooth/);
    const bad = await runCli(['mocap', 'bad.csv', '--out', 'x.json'], dir);
    expect(bad.code).toBe(1);
    expect(bad.stderr).toMatch(/^error: bad\.csv: line 3: JawOpen "zero" is not a number\n$/);
    if (existsSync(ROCKETBOX)) {
      const setup = await runCli(['setup', 'suggest', ROCKETBOX], dir);
      writeFileSync(join(dir, 'rb.xml'), setup.stdout);
      const none = await runCli(['mocap', 'take.csv', '--out', 'x.json', '--model', ROCKETBOX, '--setup', 'rb.xml'], dir);
      expect(none.code).toBe(1);
      expect(none.stderr).toMatch(/Male_Adult_08\.glb: the skin mesh ".*" has no morph targets; a face capture maps blendshapes/);
    }
    expect(existsSync(join(dir, 'x.json'))).toBe(false);
  });
});
