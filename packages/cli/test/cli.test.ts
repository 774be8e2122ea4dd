import { describe, expect, it, beforeAll } from 'vitest';
import { copyFileSync, existsSync, mkdirSync, readFileSync, readdirSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { validateBytes } from 'gltf-validator';
import { readModelBytes } from '../src/model/read-model.ts';
import { REPO_ROOT } from '../src/repo-root.ts';
import { FIXTURES, runCli, tempDir } from './run-cli.ts';

const MH = join(FIXTURES, 'makehuman_default_rig.glb');
const ROCKETBOX = join(FIXTURES, 'Male_Adult_08.glb');
const HAVE_FIXTURES = existsSync(MH) && existsSync(ROCKETBOX);
if (!HAVE_FIXTURES) console.warn('skipped model CLI tests: ../shared/fixtures/rigs is absent');

let dir = '';
const SETUP = `<sketchExpressSetup version="1">
  <canvas id="upperLip" width="400" height="200" dx="0.01" dy="0.01" z="tangent">
    <joint name="oris03.R"/><joint name="oris05"/><joint name="oris03.L"/>
  </canvas>
  <canvas id="lowerLip" width="400" height="200" dx="0.01" dy="0.01" z="tangent">
    <joint name="oris07.R"/><joint name="oris02"/><joint name="oris07.L"/>
  </canvas>
</sketchExpressSetup>`;
const SMILE = { strokes: [{ canvas: 'upperLip', points: [[0, 40], [200, 100], [400, 40]] }] };

beforeAll(() => {
  dir = tempDir();
  writeFileSync(join(dir, 'setup.xml'), SETUP);
  writeFileSync(join(dir, 'smile.json'), JSON.stringify(SMILE));
  writeFileSync(join(dir, 'none.json'), JSON.stringify({ version: 1, canvases: {} }));
  writeFileSync(join(dir, 'dot.json'), JSON.stringify({ strokes: [{ canvas: 'upperLip', points: [[10, 10]] }] }));
  writeFileSync(join(dir, 'tap.json'), JSON.stringify({ strokes: [{ canvas: 'upperLip', points: [[10, 10], [10, 10], [10, 10]] }] }));
  writeFileSync(join(dir, 'elsewhere.json'), JSON.stringify({ strokes: [{ canvas: 'nose', points: [[10, 10], [20, 20]] }] }));
  writeFileSync(join(dir, 'bad-joint.xml'), SETUP.replace('oris05', 'oris99'));
  writeFileSync(join(dir, 'broken.xml'), SETUP.slice(0, 120));
  writeFileSync(join(dir, 'corrupt.glb'), Buffer.from('glTF\x02\x00\x00\x00garbage'));
});

describe('usage errors exit 2', () => {
  const cases: [string[], RegExp][] = [
    [[], /Usage:/],
    [['frobnicate'], /error: unknown command "frobnicate"/],
    [['solve', '--setup', 's.xml', '--strokes', 't.json'], /error: solve: missing --model/],
    [['solve', '--model', 'm.glb', '--setup', 's.xml'], /exactly one of --strokes or --pose/],
    [['solve', '--model', 'm.glb', '--setup', 's.xml', '--strokes', 'a', '--pose', 'b'], /exactly one of --strokes or --pose/],
    [['solve', '--model', 'm.glb', '--setup', 's.xml', '--strokes', 'a', '--resample', 'fast'], /--resample must be index or arclength, got "fast"/],
    [['solve', '--model', 'm.glb', '--setup', 's.xml', '--strokes', 'a', '--z', 'up'], /--z must be tangent or normal or none/],
    [['solve', '--model', 'm.glb', '--setup', 's.xml', '--strokes', 'a', '--limits', 'maybe'], /--limits must be on or off, got "maybe"/],
    [['solve', '--bogus'], /error: solve: Unknown option '--bogus'/],
    [['retarget', '--pose', 'p', '--setup', 's', '--out-dir', 'd'], /at least one model/],
    [['validate'], /exactly one FILE/],
  ];
  for (const [argv, re] of cases) {
    it(`${argv.join(' ') || '(no arguments)'}`, async () => {
      const r = await runCli(argv);
      expect(r.code).toBe(2);
      expect(r.stdout + r.stderr).toMatch(re);
    });
  }
  it('help exits 0 with the usage on stdout; no command at all is bad usage (2), the usage on stderr', async () => {
    const help = await runCli(['help']);
    expect([help.code, help.stderr]).toEqual([0, '']);
    expect(help.stdout).toMatch(/^Sketch Express: .*\n\nUsage:/);
    const none = await runCli([]);
    expect([none.code, none.stdout]).toEqual([2, '']);
    expect(none.stderr).toBe(help.stdout);
    expect((await runCli(['solve', '--help'])).stdout).toMatch(/sketch-express solve --model/);
  });
});

describe.skipIf(!HAVE_FIXTURES)('solve on the MakeHuman rig', () => {
  it('--json prints exactly one JSON object with rest and posed joints and canvases', async () => {
    const r = await runCli(['solve', '--model', MH, '--setup', 'setup.xml', '--strokes', 'smile.json', '--json'], dir);
    expect(r.code).toBe(0);
    expect(r.stderr).toBe('');
    const written = await runCli(['solve', '--model', join(REPO_ROOT, 'assets/characters/ava.glb'), '--setup', join(REPO_ROOT, 'assets/setups/makehuman-face.xml'), '--pose', 'none.json', '--out', 'ava.glb'], dir);
    expect(written.stderr).toBe(''); // no glTF-Transform notices on stderr
    const out = JSON.parse(r.stdout);
    expect(Object.keys(out)).toEqual(['joints', 'canvases']);
    expect(Object.keys(out.joints)).toHaveLength(6);
    // corners up: the stroke ends are high on the canvas
    expect(out.joints['oris03.L'].posed[1]).toBeGreaterThan(out.joints['oris03.L'].rest[1]);
    expect(out.joints['oris03.R'].posed[1]).toBeGreaterThan(out.joints['oris03.R'].rest[1]);
    // lower lip had no stroke: at rest
    expect(out.joints['oris02'].posed).toEqual(out.joints['oris02'].rest);
    expect(out.canvases.upperLip.editPoints).toEqual([[0, 40], [200, 100], [400, 40]]);
    const w = out.canvases.upperLip.window;
    expect(w.min[0]).toBeCloseTo(-0.0129 - 0.01, 4);
    expect(w.max[0]).toBeCloseTo(0.0129 + 0.01, 4);
  });

  it('--out writes a valid GLB whose joints sit where they were solved; --pose-out re-solves the same', async () => {
    const r = await runCli(['solve', '--model', MH, '--setup', 'setup.xml', '--strokes', 'smile.json', '--json', '--out', 'posed.glb', '--pose-out', 'pose.json'], dir);
    expect(r.code).toBe(0);
    const solved = JSON.parse(r.stdout).joints;
    const bytes = new Uint8Array(readFileSync(join(dir, 'posed.glb')));
    const report = await validateBytes(bytes);
    expect(report.issues.numErrors).toBe(0);
    const posed = await readModelBytes(bytes, 'posed.glb');
    for (const [name, j] of Object.entries(solved) as [string, { posed: number[] }][]) {
      const p = posed.joints.get(name)!;
      for (let k = 0; k < 3; k++) expect(Math.abs(p[k] - j.posed[k])).toBeLessThan(1e-6);
    }
    const again = await runCli(['solve', '--model', MH, '--setup', 'setup.xml', '--pose', 'pose.json', '--json'], dir);
    expect(again.code).toBe(0);
    expect(JSON.parse(again.stdout).joints).toEqual(solved);
  });

  const inputErrors: [string, string[], RegExp][] = [
    ['a missing file', ['--strokes', 'nope.json'], /^error: nope\.json: cannot read \(no such file\)\n$/],
    ['a one-point stroke', ['--strokes', 'dot.json'], /^error: dot\.json: strokes\[0\] on canvas "upperLip" has 1 point\(s\); a stroke needs at least 2\n$/],
    ['a stroke of no length (a tap)', ['--strokes', 'tap.json'], /^error: tap\.json: strokes\[0\] on canvas "upperLip" has no length: all its points are at \[10, 10\]\n$/],
    ['a stroke on an unknown canvas', ['--strokes', 'elsewhere.json'], /^error: elsewhere\.json: stroke on unknown canvas "nose"; setup\.xml has "upperLip", "lowerLip"\n$/],
    ['an unknown joint', ['--strokes', 'smile.json', '--setup', 'bad-joint.xml'], /^error: bad-joint\.xml: line 3: canvas "upperLip" lists unknown joint "oris99"\n$/],
    ['malformed XML', ['--strokes', 'smile.json', '--setup', 'broken.xml'], /^error: broken\.xml: line \d+: malformed XML/],
    ['a corrupt model', ['--strokes', 'smile.json', '--model', 'corrupt.glb'], /^error: corrupt\.glb: not a readable GLB/],
  ];
  for (const [what, extra, re] of inputErrors) {
    it(`exit 1 for ${what}, one error line, no partial output`, async () => {
      const args = ['solve', '--model', MH, '--setup', 'setup.xml', '--out', `fail-${what.length}.glb`];
      for (let i = 0; i < extra.length; i += 2) {
        const at = args.indexOf(extra[i]);
        if (at >= 0) args[at + 1] = extra[i + 1];
        else args.push(extra[i], extra[i + 1]);
      }
      const r = await runCli(args, dir);
      expect(r.code).toBe(1);
      expect(r.stderr).toMatch(re);
      expect(r.stderr).not.toMatch(/\n\s+at /); // no stack without --verbose
      expect(existsSync(join(dir, `fail-${what.length}.glb`))).toBe(false);
      expect(readdirSync(dir).some((f) => f.endsWith('.tmp'))).toBe(false);
    });
  }

  it('--verbose adds the stack', async () => {
    const r = await runCli(['solve', '--model', 'corrupt.glb', '--setup', 'setup.xml', '--strokes', 'smile.json', '--verbose'], dir);
    expect(r.code).toBe(1);
    expect(r.stderr).toMatch(/\n\s+at /);
  });
});

describe.skipIf(!HAVE_FIXTURES)('retarget and validate', () => {
  it('retarget writes each model that has the joints and lists what another lacks (exit 1)', async () => {
    await runCli(['solve', '--model', MH, '--setup', 'setup.xml', '--strokes', 'smile.json', '--pose-out', 'smile-pose.json'], dir);
    const r = await runCli(['retarget', '--pose', 'smile-pose.json', '--setup', 'setup.xml', '--out-dir', 'out', MH, ROCKETBOX], dir);
    expect(r.code).toBe(1);
    expect(r.stdout).toMatch(/makehuman_default_rig\.glb → out\/makehuman_default_rig\.glb/);
    expect(r.stderr).toMatch(/error: .*Male_Adult_08\.glb: the character lacks 6 joints the setup needs: "oris03\.R", "oris05"/);
    expect(existsSync(join(dir, 'out/makehuman_default_rig.glb'))).toBe(true);
    expect(existsSync(join(dir, 'out/Male_Adult_08.glb'))).toBe(false);
  });

  it('on Rocketbox (one bone per lid) the cast\'s blink closes the upper lids onto the lower ones, not through them (stopAt on a one-joint curve)', async () => {
    const setup = await runCli(['setup', 'suggest', ROCKETBOX], dir);
    expect(setup.code).toBe(0);
    writeFileSync(join(dir, 'rb.xml'), setup.stdout);
    const r = await runCli(['solve', '--model', ROCKETBOX, '--setup', 'rb.xml', '--pose', join(REPO_ROOT, 'assets/poses/blink.json'), '--transfer', '--json'], dir);
    expect(r.code, r.stderr).toBe(0);
    const joints = JSON.parse(r.stdout).joints as Record<string, { rest: number[]; posed: number[] }>;
    for (const side of ['R', 'L']) {
      const top = joints[`Bip01 ${side}EyeBlinkTop`], bottom = joints[`Bip01 ${side}EyeBlinkBottom`];
      expect(top.posed[1] - top.rest[1], `${side} upper lid closes`).toBeLessThan(-0.008);
      expect(top.posed[1] - bottom.posed[1], `${side} upper lid stays above the lower`).toBeGreaterThan(0);
    }
  });

  it('--out-dir refuses, before writing anything, two models that would be written to one file', async () => {
    mkdirSync(join(dir, 'dupA'), { recursive: true });
    mkdirSync(join(dir, 'dupB'), { recursive: true });
    copyFileSync(MH, join(dir, 'dupA/hero.glb'));
    copyFileSync(MH, join(dir, 'dupB/Hero.glb'));
    await runCli(['solve', '--model', MH, '--setup', 'setup.xml', '--strokes', 'smile.json', '--pose-out', 'smile-pose.json'], dir);
    const r = await runCli(['retarget', '--pose', 'smile-pose.json', '--setup', 'setup.xml', '--out-dir', 'dupout', 'dupA/hero.glb', 'dupB/Hero.glb'], dir);
    expect(r.code).toBe(2);
    expect(r.stderr).toMatch(/dupA\/hero\.glb and dupB\/Hero\.glb would both be written to dupout\/Hero\.glb/);
    expect(existsSync(join(dir, 'dupout'))).toBe(false);
  });

  it('validate: what is no glTF at all is named (an empty file, text); --json still prints one object; warnings are listed', async () => {
    writeFileSync(join(dir, 'empty.glb'), '');
    writeFileSync(join(dir, 'text.glb'), 'hello\n');
    const empty = await runCli(['validate', 'empty.glb'], dir);
    expect(empty.code).toBe(1);
    expect(empty.stderr).toBe('error: empty.glb: not a glTF binary (GLB) the Khronos validator can read (the file is empty)\n');
    const text = await runCli(['validate', 'text.glb', '--json'], dir);
    expect(text.code).toBe(1);
    expect(JSON.parse(text.stdout)).toEqual({ file: 'text.glb', valid: false, error: 'text.glb: not a glTF binary (GLB) the Khronos validator can read (Invalid data: could not detect glTF format.)' });
    const rb = await runCli(['validate', ROCKETBOX], dir);
    expect(rb.code).toBe(0);
    expect(rb.stdout).toMatch(/warnings: 2\)\n  warning: NODE_SKINNED_MESH_NON_ROOT .*\n  warning: NODE_SKINNED_MESH_LOCAL_TRANSFORMS /);
    // one mesh, its three materials' parts (what colliders may name) listed under it
    expect(rb.stdout).toMatch(/\(joints: 80, meshes: 1, warnings: 2\)/);
    const meshes = JSON.parse((await runCli(['validate', ROCKETBOX, '--json'], dir)).stdout).meshes;
    expect(meshes.map((m: { name: string; parts: { name: string }[] }) => [m.name, m.parts.map((p) => p.name)])).toEqual([
      ['m014_hipoly_81_bones_opacity', ['m014_hipoly_81_bones_opacity/m014_body', 'm014_hipoly_81_bones_opacity/m014_head', 'm014_hipoly_81_bones_opacity/m014_opacity']],
    ]);
  });

  it('validate tells setups, poses, strokes and models apart', async () => {
    expect((await runCli(['validate', 'setup.xml'], dir)).stdout).toMatch(/setup\.xml: valid setup \(canvases: 2, joints: 6\)/);
    expect((await runCli(['validate', 'smile.json'], dir)).stdout).toMatch(/valid strokes/);
    expect((await runCli(['validate', 'smile-pose.json'], dir)).stdout).toMatch(/valid pose \(canvases: 1\)/);
    const pose = JSON.parse(readFileSync(join(dir, 'smile-pose.json'), 'utf8'));
    writeFileSync(join(dir, 'anim.json'), JSON.stringify({ version: 1, fps: 24, interpolation: 'smooth', keys: [{ time: 0, pose }, { time: 1, pose }] }));
    expect((await runCli(['validate', 'anim.json'], dir)).stdout).toMatch(/anim\.json: valid animation \(keys: 2, fps: 24, interpolation: smooth\)/);
    writeFileSync(join(dir, 'anim-bad.json'), JSON.stringify({ version: 1, keys: [{ time: 1, pose }, { time: 0, pose }] }));
    const badAnim = await runCli(['validate', 'anim-bad.json'], dir);
    expect(badAnim.code).toBe(1);
    expect(badAnim.stderr).toMatch(/^error: anim-bad\.json: keys\[1\]\.time/);
    const m = await runCli(['validate', MH, '--json'], dir);
    expect(JSON.parse(m.stdout)).toMatchObject({ valid: true, kind: 'model', joints: 163 });
    const bad = await runCli(['validate', 'corrupt.glb'], dir);
    expect(bad.code).toBe(1);
    expect(bad.stderr).toMatch(/^error: corrupt\.glb: \d+ glTF validation error/);
    const broken = await runCli(['validate', 'broken.xml'], dir);
    expect(broken.code).toBe(1);
    expect(broken.stderr).toMatch(/broken\.xml: line/);
  });
});

describe('a setup made for other units', () => {
  it('the bundled setup with its d in centimetres (×100): solve and retarget warn, naming the d and the face size; in metres, no warning on any character', async () => {
    const d = tempDir();
    const xml = readFileSync(join(REPO_ROOT, 'assets/setups/makehuman-face.xml'), 'utf8');
    writeFileSync(join(d, 'cm.xml'), xml.replace(/ (dx|dy)="([\d.]+)"/g, (_, k, v) => ` ${k}="${Number(v) * 100}"`));
    writeFileSync(join(d, 'none.json'), JSON.stringify({ version: 1, canvases: {} }));
    const ava = join(REPO_ROOT, 'assets/characters/ava.glb');
    const solve = await runCli(['solve', '--model', ava, '--setup', 'cm.xml', '--pose', 'none.json', '--json'], d);
    expect(solve.code, solve.stderr).toBe(0);
    expect(solve.stderr).toMatch(/^warning: the setup's d \(canvas "[^"]+": [\d.]+\) is [\d.]+ times the face's size on this model \([\d.]+ model units\): was it made for a model in other units\?/);
    const cast = ['ava', 'bruno', 'milo', 'pip', 'walter'].map((n) => join(REPO_ROOT, `assets/characters/${n}.glb`));
    const many = await runCli(['retarget', '--pose', 'none.json', '--setup', 'cm.xml', '--out-dir', 'out', ...cast], d);
    expect(many.code, many.stderr).toBe(0);
    expect(many.stderr.match(/^warning: .*\.glb: the setup's d .* times the face's size/gm)).toHaveLength(cast.length);
    const fits = await runCli(['retarget', '--pose', 'none.json', '--setup', join(REPO_ROOT, 'assets/setups/makehuman-face.xml'), '--out-dir', 'out2', ...cast], d);
    expect(fits.code, fits.stderr).toBe(0);
    expect(fits.stderr).not.toMatch(/warning/);
  });
});
