// Transfer across rigs (beyond the paper, its future work): a pose sketched on the default cast,
// solved on the third-party rigs through their auto-setups, whose canvases have other joint
// counts (upper lip 7 → 5 and 3 joints).
import { describe, expect, it } from 'vitest';
import { existsSync, readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { parsePose, type Pose } from '@sketch-express/core';
import { FIXTURES, runCli, tempDir } from './run-cli.ts';
import { REPO_ROOT } from '../src/repo-root.ts';

const RIGS = ['Male_Adult_08.glb', 'makehuman_default_rig.glb'].map((f) => join(FIXTURES, f));
const HAVE = RIGS.every(existsSync);
if (!HAVE) console.warn('skipped transfer tests: ../shared/fixtures/rigs is absent');
const CAST = join(REPO_ROOT, 'assets/characters/ava.glb');
const SETUP = join(REPO_ROOT, 'assets/setups/makehuman-face.xml');

type Report = { joints: Record<string, { rest: number[]; posed: number[] }> };

/** A smile on the default character: both lip canvases, corners up; the pose as solve writes it. */
async function smileOnAva(dir: string): Promise<Pose> {
  const setup = readFileSync(SETUP, 'utf8');
  const size = (id: string) => {
    const m = new RegExp(`id="${id}"[^>]*width="(\\d+)" height="(\\d+)"`).exec(setup)!;
    return [Number(m[1]), Number(m[2])];
  };
  const [uw, uh] = size('upperLip');
  const [lw, lh] = size('lowerLip');
  const curve = (w: number, h: number, lift: number) => Array.from({ length: 41 }, (_, i) => {
    const u = i / 40;
    return [u * w, h * (0.5 - lift * (2 * u - 1) ** 2)];
  });
  writeFileSync(join(dir, 'smile.strokes.json'), JSON.stringify({ strokes: [
    { canvas: 'upperLip', points: curve(uw, uh, 0.35) },
    { canvas: 'lowerLip', points: curve(lw, lh, 0.3) },
  ] }));
  const r = await runCli(['solve', '--model', CAST, '--setup', SETUP, '--strokes', 'smile.strokes.json', '--pose-out', 'smile.pose.json'], dir);
  expect(r.code, r.stderr).toBe(0);
  return parsePose(readFileSync(join(dir, 'smile.pose.json'), 'utf8'));
}

describe.skipIf(!HAVE)('solve --pose --transfer: a pose made on the cast, on other rigs', () => {
  for (const rig of RIGS) {
    const name = rig.split('/').pop()!;
    it(`${name}: the smile transfers (corners rise, the middle stays), noted on stderr; without --transfer a clear error`, async () => {
      const dir = tempDir();
      const pose = await smileOnAva(dir);
      expect(pose.canvases.upperLip.neutral).toHaveLength(pose.canvases.upperLip.editPoints.length);
      const s = await runCli(['setup', 'suggest', rig], dir);
      writeFileSync(join(dir, 'auto.xml'), s.stdout);
      const lipJoints = [...s.stdout.matchAll(/<canvas id="upperLip"[\s\S]*?<\/canvas>/g)][0][0].match(/<joint name="[^"]+"/g)!.map((j) => j.slice(13, -1));
      expect(lipJoints.length).not.toBe(pose.canvases.upperLip.editPoints.length);

      const strict = await runCli(['solve', '--model', rig, '--setup', 'auto.xml', '--pose', 'smile.pose.json'], dir);
      expect(strict.code).toBe(1);
      expect(strict.stderr).toMatch(/^error: smile\.pose\.json: pose canvas "upperLip" has 7 edit points; this setup's canvas has \d joints \(made on another rig\? --transfer carries it over by canvas id\)\n$/);

      const r = await runCli(['solve', '--model', rig, '--setup', 'auto.xml', '--pose', 'smile.pose.json', '--transfer', '--json'], dir);
      expect(r.code, r.stderr).toBe(0);
      const joints = (JSON.parse(r.stdout) as Report).joints;
      const dy = (j: string) => joints[j].posed[1] - joints[j].rest[1];
      const corners = [lipJoints[0], lipJoints.at(-1)!];
      for (const c of corners) expect(dy(c), c).toBeGreaterThan(0.002);
      expect(lipJoints.length % 2, 'an upper lip with a middle joint').toBe(1);
      // The pose is solved at the rig's own setup d (setupD): on Rocketbox's auto-setup (upper lip
      // dy 4.9 mm against Ava's 8) the corners rise 8.2 mm and the middle, which Z-tangent tilts
      // toward the lip slit, sinks 4.3 mm; with Ava's absolute d it was 11.3 and 1.7.
      expect(Math.abs(dy(lipJoints[lipJoints.length >> 1]))).toBeLessThan(0.6 * Math.min(...corners.map(dy)));
      const notes = await runCli(['solve', '--model', rig, '--setup', 'auto.xml', '--pose', 'smile.pose.json', '--transfer'], dir);
      expect(notes.stderr).toMatch(/^note: transferred "upperLip", "lowerLip" to this setup's joint counts\n/);
    });

    it(`${name}: the cast's neutral curves transfer to the rig's rest face within 0.1 mm`, async () => {
      const dir = tempDir();
      const pose = await smileOnAva(dir);
      for (const cp of Object.values(pose.canvases)) cp.editPoints = cp.neutral!.map(([u, v]) => [u, v]);
      writeFileSync(join(dir, 'neutral.pose.json'), JSON.stringify(pose));
      const s = await runCli(['setup', 'suggest', rig], dir);
      writeFileSync(join(dir, 'auto.xml'), s.stdout);
      const r = await runCli(['solve', '--model', rig, '--setup', 'auto.xml', '--pose', 'neutral.pose.json', '--transfer', '--json'], dir);
      expect(r.code, r.stderr).toBe(0);
      let worst = 0;
      for (const j of Object.values((JSON.parse(r.stdout) as Report).joints)) for (let k = 0; k < 3; k++) worst = Math.max(worst, Math.abs(j.posed[k] - j.rest[k]));
      expect(worst).toBeLessThan(1e-4);
    });
  }

  it('retarget --transfer and animate --transfer carry the cast\'s smile to Rocketbox; without the flag each exits 1 with the hint', async () => {
    const dir = tempDir();
    await smileOnAva(dir);
    const s = await runCli(['setup', 'suggest', RIGS[0]], dir);
    writeFileSync(join(dir, 'auto.xml'), s.stdout);
    const strict = await runCli(['retarget', '--pose', 'smile.pose.json', '--setup', 'auto.xml', '--out-dir', 'out', RIGS[0]], dir);
    expect(strict.code).toBe(1);
    expect(strict.stderr).toMatch(/^error: smile\.pose\.json on .*Male_Adult_08\.glb: pose canvas .*--transfer carries it over by canvas id\)\n$/);
    const r = await runCli(['retarget', '--pose', 'smile.pose.json', '--setup', 'auto.xml', '--out-dir', 'out', '--transfer', RIGS[0]], dir);
    expect(r.code, r.stderr).toBe(0);
    expect(r.stderr).toMatch(/^note: .*Male_Adult_08\.glb: transferred "upperLip", "lowerLip" to this setup's joint counts\n/);
    expect(existsSync(join(dir, 'out', 'Male_Adult_08.glb'))).toBe(true);

    const pose = JSON.parse(readFileSync(join(dir, 'smile.pose.json'), 'utf8'));
    writeFileSync(join(dir, 'smile.anim.json'), JSON.stringify({ version: 1, fps: 10, keys: [{ time: 0, pose: { version: 1, canvases: {} } }, { time: 1, pose }] }));
    const a0 = await runCli(['animate', '--model', RIGS[0], '--setup', 'auto.xml', '--animation', 'smile.anim.json', '--out', 'a.glb'], dir);
    expect(a0.code).toBe(1);
    expect(a0.stderr).toMatch(/^error: smile\.anim\.json: keys\[1\]\.pose: pose canvas "upperLip" has 7 edit points; .*--transfer carries it over by canvas id\)\n$/);
    const a1 = await runCli(['animate', '--model', RIGS[0], '--setup', 'auto.xml', '--animation', 'smile.anim.json', '--out', 'a.glb', '--transfer', '--json'], dir);
    expect(a1.code, a1.stderr).toBe(0);
    expect(existsSync(join(dir, 'a.glb'))).toBe(true);
  });

  it('a pose with no canvas of the setup is an error even with --transfer', async () => {
    const dir = tempDir();
    writeFileSync(join(dir, 'brows.pose.json'), JSON.stringify({ version: 1, canvases: { browL: { editPoints: [[0, 0.5], [1, 0.5]], d: [0.01, 0.01], z: 'tangent' } } }));
    const s = await runCli(['setup', 'suggest', RIGS[0]], dir);
    writeFileSync(join(dir, 'auto.xml'), s.stdout);
    const r = await runCli(['solve', '--model', RIGS[0], '--setup', 'auto.xml', '--pose', 'brows.pose.json', '--transfer', '--out', 'x.glb'], dir);
    expect(r.code).toBe(1);
    expect(r.stderr).toMatch(/^error: brows\.pose\.json: none of the pose's canvases \("browL"\) is in setup "[^"]+"\n$/);
    expect(existsSync(join(dir, 'x.glb'))).toBe(false);
  });

  it('a pose without neutral curves cannot transfer a canvas of another joint count: the error names it', async () => {
    const dir = tempDir();
    const pose = await smileOnAva(dir);
    for (const cp of Object.values(pose.canvases)) delete cp.neutral;
    writeFileSync(join(dir, 'old.pose.json'), JSON.stringify(pose));
    const s = await runCli(['setup', 'suggest', RIGS[0]], dir);
    writeFileSync(join(dir, 'auto.xml'), s.stdout);
    const r = await runCli(['solve', '--model', RIGS[0], '--setup', 'auto.xml', '--pose', 'old.pose.json', '--transfer'], dir);
    expect(r.code).toBe(1);
    expect(r.stderr).toMatch(/^error: old\.pose\.json: pose canvas "upperLip" has 7 edit points for 5 joints here and no neutral curve to transfer it by/);
  });
});
