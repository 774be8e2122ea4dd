// `mirror`: a pose or an animation flipped left ↔ right, solved on the default character.
import { describe, expect, it } from 'vitest';
import { existsSync, readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { mirrorJointName, parseAnimation, parsePose, parseSetup } from '@sketch-express/core';
import { FIXTURES, runCli, tempDir } from './run-cli.ts';
import { REPO_ROOT } from '../src/repo-root.ts';

const CAST = join(REPO_ROOT, 'assets/characters/ava.glb');
const SETUP_FILE = join(REPO_ROOT, 'assets/setups/makehuman-face.xml');
const SETUP = parseSetup(readFileSync(SETUP_FILE, 'utf8'));
type Report = { joints: Record<string, { rest: number[]; posed: number[] }> };

/** A wink (left upper lid down), a lopsided smile (left corner up) and a raised right brow. */
function winkStrokes(): string {
  const size = (id: string) => SETUP.canvases.find((c) => c.id === id)!;
  const lid = size('upperLidL');
  const lip = size('upperLip');
  const brow = size('browR');
  const line = (n: number, f: (u: number) => [number, number]) => Array.from({ length: n + 1 }, (_, i) => f(i / n));
  return JSON.stringify({ strokes: [
    { canvas: 'upperLidL', points: line(20, (u) => [u * lid.width, lid.height * (0.85 + 0.05 * Math.sin(Math.PI * u))]) },
    { canvas: 'upperLip', points: line(20, (u) => [u * lip.width, lip.height * (0.5 - 0.4 * u ** 3)]) },
    { canvas: 'browR', points: [[0, 0.25 * brow.height], [0.5 * brow.width, 0.05 * brow.height], [brow.width, 0.3 * brow.height]] },
  ] });
}

describe('mirror', () => {
  it('the flipped wink solves to the mirror image of the wink on Ava (every joint within 0.05 mm)', async () => {
    const dir = tempDir();
    writeFileSync(join(dir, 'wink.strokes.json'), winkStrokes());
    const a = await runCli(['solve', '--model', CAST, '--setup', SETUP_FILE, '--strokes', 'wink.strokes.json', '--pose-out', 'wink.pose.json', '--json'], dir);
    expect(a.code, a.stderr).toBe(0);
    const m = await runCli(['mirror', '--pose', 'wink.pose.json', '--setup', SETUP_FILE, '--out', 'wink-flipped.json'], dir);
    expect(m.code, m.stderr).toBe(0);
    expect(m.stdout).toBe('wink.pose.json → wink-flipped.json: flipped browR → browL, upperLidL → upperLidR, upperLip (in place)\n');
    const flipped = parsePose(readFileSync(join(dir, 'wink-flipped.json'), 'utf8'));
    expect(Object.keys(flipped.canvases).sort()).toEqual(['browL', 'upperLidR', 'upperLip']);
    const b = await runCli(['solve', '--model', CAST, '--setup', SETUP_FILE, '--pose', 'wink-flipped.json', '--json'], dir);
    expect(b.code, b.stderr).toBe(0);
    const ja = (JSON.parse(a.stdout) as Report).joints;
    const jb = (JSON.parse(b.stdout) as Report).joints;
    let largest = 0;
    for (const [name, j] of Object.entries(ja)) {
      const twin = jb[mirrorJointName(name) ?? name];
      const da = j.posed.map((v, k) => v - j.rest[k]);
      const db = twin.posed.map((v, k) => v - twin.rest[k]);
      largest = Math.max(largest, Math.hypot(...da));
      // the mirror image across x = 0: x displacement negated, y and z the same
      expect(Math.hypot(da[0] + db[0], da[1] - db[1], da[2] - db[2]), name).toBeLessThan(5e-5);
    }
    expect(largest).toBeGreaterThan(0.005); // the wink and the smile really moved joints
  });

  it('every canvas of the default setup has a twin or is symmetric (nothing kept as it was); an animation flips key by key', async () => {
    const dir = tempDir();
    const canvases = Object.fromEntries(SETUP.canvases.map((c) => [c.id, {
      editPoints: c.jointNames.map((_, i, all) => [all.length > 1 ? i / (all.length - 1) : 0.25, 0.3] as [number, number]),
      d: [c.dx, c.dy], z: c.z,
    }]));
    const pose = { version: 1, canvases };
    writeFileSync(join(dir, 'all.pose.json'), JSON.stringify(pose));
    const r = await runCli(['mirror', '--pose', 'all.pose.json', '--setup', SETUP_FILE, '--out', 'all-flipped.json', '--json'], dir);
    expect(r.code, r.stderr).toBe(0);
    const report = JSON.parse(r.stdout) as { moved: Record<string, string>; unpaired: string[] };
    expect(report.unpaired).toEqual([]);
    expect(Object.keys(report.moved)).toHaveLength(SETUP.canvases.length);
    expect(report.moved).toMatchObject({ browR: 'browL', browL: 'browR', cheekL: 'cheekR', lowerLidR: 'lowerLidL', nose: 'nose', jaw: 'jaw' });

    const animation = { version: 1, fps: 24, interpolation: 'smooth', keys: [{ time: 0, pose: { version: 1, canvases: {} } }, { time: 0.5, pose }] };
    writeFileSync(join(dir, 'anim.json'), JSON.stringify(animation));
    const ra = await runCli(['mirror', '--animation', 'anim.json', '--setup', SETUP_FILE, '--out', 'anim-flipped.json'], dir);
    expect(ra.code, ra.stderr).toBe(0);
    expect(ra.stdout).toMatch(/^anim\.json → anim-flipped\.json: 2 keys, flipped /);
    const flipped = parseAnimation(readFileSync(join(dir, 'anim-flipped.json'), 'utf8'));
    expect(flipped.fps).toBe(24);
    expect(flipped.interpolation).toBe('smooth');
    expect(flipped.keys.map((k) => k.timeSec)).toEqual([0, 0.5]);
    expect(flipped.keys[0].pose.canvases).toEqual({});
    expect(flipped.keys[1].pose.canvases.browL.editPoints[0][0]).toBeCloseTo(1 - canvases.browR.editPoints.at(-1)![0], 12);
  });

  it.skipIf(!existsSync(join(FIXTURES, 'Male_Adult_08.glb')))('a pose of the cast mirrored with another rig\'s setup (Rocketbox: one bone per lid) flips by canvas id; solved with --transfer the other eye closes', async () => {
    const dir = tempDir();
    const rig = join(FIXTURES, 'Male_Adult_08.glb');
    writeFileSync(join(dir, 'rb.xml'), (await runCli(['setup', 'suggest', rig])).stdout);
    const wink = join(REPO_ROOT, 'assets/poses/wink.json');
    const m = await runCli(['mirror', '--pose', wink, '--setup', 'rb.xml', '--out', 'w.json'], dir);
    expect(m.code).toBe(0);
    expect(m.stdout).not.toMatch(/no mirror twin/);
    const flipped = parsePose(readFileSync(join(dir, 'w.json'), 'utf8'));
    const source = parsePose(readFileSync(wink, 'utf8'));
    expect(Object.keys(flipped.canvases).sort()).toEqual(Object.keys(source.canvases).map((id) => SETUP.canvases.find((c) => c.id === id)!.mirror ?? id).sort());
    const lid = async (pose: string) => {
      const r = await runCli(['solve', '--model', rig, '--setup', 'rb.xml', '--pose', pose, '--transfer', '--json'], dir);
      expect(r.code).toBe(0);
      const j = (JSON.parse(r.stdout) as Report).joints;
      return ['R', 'L'].map((side) => j[`Bip01 ${side}EyeBlinkTop`].posed[1] - j[`Bip01 ${side}EyeBlinkTop`].rest[1]);
    };
    const [r0, l0] = await lid(wink);
    const [r1, l1] = await lid('w.json');
    expect(l0).toBeLessThan(-0.005); // the wink closes the left eye
    expect(Math.abs(r0)).toBeLessThan(0.001);
    expect(r1).toBeLessThan(-0.005); // the mirrored one the right
    expect(Math.abs(l1)).toBeLessThan(0.001);
    expect(r1).toBeCloseTo(l0, 3);
  });

  it('bad usage exits 2; a pose with a canvas the setup lacks exits 1 naming the file and the canvas, writing nothing', async () => {
    const dir = tempDir();
    writeFileSync(join(dir, 'p.json'), JSON.stringify({ version: 1, canvases: { dimple: { editPoints: [[0, 0]], d: [0, 0], z: 'none' } } }));
    const both = await runCli(['mirror', '--pose', 'p.json', '--animation', 'p.json', '--setup', SETUP_FILE, '--out', 'o.json'], dir);
    expect(both.code).toBe(2);
    expect(both.stderr).toMatch(/^error: mirror: give exactly one of --pose and --animation\n/);
    expect((await runCli(['mirror', '--pose', 'p.json', '--setup', SETUP_FILE], dir)).stderr).toMatch(/^error: mirror: missing --out\n/);
    const bad = await runCli(['mirror', '--pose', 'p.json', '--setup', SETUP_FILE, '--out', 'o.json'], dir);
    expect(bad.code).toBe(1);
    expect(bad.stderr).toBe('error: p.json: the pose has canvases setup "MakeHuman face" lacks: "dimple"\n');
    expect(() => readFileSync(join(dir, 'o.json'))).toThrow();
  });
});
