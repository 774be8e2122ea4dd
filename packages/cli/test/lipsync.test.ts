// Batch lip sync: `lipsync` turns a dialogue line (a sound file) into keys of the jaw and lips
// that open with its loudness toward each frame's mouth shape (by vowel and hiss), over an optional
// base animation; `animate` bakes it onto any character. Sounds are built sample by sample
// (test/make-wav.ts, core's test/synth-speech.ts); nothing is shipped.
import { describe, expect, it } from 'vitest';
import { existsSync, readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { parseAnimation, parsePose, samplePose, type Pose } from '@sketch-express/core';
import { clipWorldPositions, loadGltfInThree } from '../../three/test/support/play-gltf-clip.ts';
import { makeWav } from '../../app/test/make-wav.ts';
import { concat, PETERSON_BARNEY, synthNoise, synthVowel } from '../../core/test/synth-speech.ts';
import { FIXTURES, runCli, tempDir } from './run-cli.ts';
import { REPO_ROOT } from '../src/repo-root.ts';

const AVA = join(REPO_ROOT, 'assets/characters/ava.glb');
const PIP = join(REPO_ROOT, 'assets/characters/pip.glb');
const SETUP = join(REPO_ROOT, 'assets/setups/makehuman-face.xml');
/** Three "syllables" of a 220 Hz tone in 2 s of silence. */
const SYLLABLES: [number, number][] = [[0.3, 0.5], [0.8, 1.0], [1.4, 1.7]];
const line = () => makeWav(2, (t) => (SYLLABLES.some(([a, b]) => t >= a && t < b) ? 0.7 * Math.sin(2 * Math.PI * 220 * t) : 0));
const angry = () => parsePose(readFileSync(join(REPO_ROOT, 'assets/poses/angry.json'), 'utf8'));
const smile = () => parsePose(readFileSync(join(REPO_ROOT, 'assets/poses/smile.json'), 'utf8'));

describe('sketch-express lipsync', () => {
  it('a line becomes keys of the jaw and lips; animated on two characters, the jaw opens on each syllable and closes between', async () => {
    const dir = tempDir();
    writeFileSync(join(dir, 'line01.wav'), line());
    const r = await runCli(['lipsync', 'line01.wav', '--out', 'line01.json', '--json'], dir);
    expect(r.code, r.stderr).toBe(0);
    const report = JSON.parse(r.stdout);
    expect(report).toMatchObject({ sound: 'line01.wav', out: 'line01.json', fps: 30, replaced: 0, sampleRate: 22050, channels: 1 });
    expect(report.durationSec).toBeCloseTo(2, 6);
    const anim = parseAnimation(readFileSync(join(dir, 'line01.json'), 'utf8'), 'line01.json');
    expect(anim.name).toBe('line01');
    expect(anim.sound, 'the file names its sound').toBe('line01.wav');
    expect(anim.keys.length).toBe(report.keys);
    expect(report.keys).toBeGreaterThanOrEqual(6);
    expect(report.keys, 'reduced: far fewer than the 61 frames').toBeLessThan(40);
    for (const k of anim.keys) expect(Object.keys(k.pose.canvases).sort()).toEqual(['jaw', 'lowerLip', 'upperLip']);
    for (const model of [AVA, PIP]) {
      const out = join(dir, `line01-${model === AVA ? 'ava' : 'pip'}.glb`);
      const a = await runCli(['animate', '--model', model, '--setup', SETUP, '--animation', 'line01.json', '--out', out], dir);
      expect(a.code, a.stderr).toBe(0);
      const gltf = await loadGltfInThree(new Uint8Array(readFileSync(out)));
      const clip = gltf.animations.find((c) => c.name === 'line01')!;
      expect(clip.userData.sound, 'the clip\'s extras name the sound (three.js: userData)').toBe('line01.wav');
      const jawY = (t: number) => clipWorldPositions(gltf, clip, t, ['jaw']).jaw[1];
      const rest = (await runCli(['solve', '--model', model, '--setup', SETUP, '--pose', join(REPO_ROOT, 'assets/poses/mouthMBP.json'), '--json'], dir));
      const closedJaw = JSON.parse(rest.stdout).joints.jaw.posed[1];
      for (const [s, e] of SYLLABLES) expect(jawY((s + e) / 2) - closedJaw, `${model} open at ${(s + e) / 2} s`).toBeLessThan(-0.01);
      for (const t of [0.1, 0.65, 1.2, 1.9]) expect(Math.abs(jawY(t) - closedJaw), `${model} closed at ${t} s`).toBeLessThan(1e-4);
    }
  });

  it('by vowel: a line of /a/, silence, /u/ and a hiss has the mouth at the starter shapes A, closed (M·B·P), U and F·V in turn; --shapes open-close opens all three to A', async () => {
    const dir = tempDir();
    const rate = 22050;
    // 0.5 s each, as loud as each other (so each opens fully at its middle)
    const x = concat(synthVowel(PETERSON_BARNEY.a, 0.5, rate), new Float32Array(rate / 2), synthVowel(PETERSON_BARNEY.u, 0.5, rate), synthNoise(0.5, rate, 11));
    writeFileSync(join(dir, 'vowels.wav'), makeWav(2, (t) => x[Math.min(x.length - 1, Math.round(t * rate))], rate));
    const starter = (id: string) => parsePose(readFileSync(join(REPO_ROOT, 'assets/poses', `${id}.json`), 'utf8'));
    const ids = ['mouthA', 'mouthE', 'mouthO', 'mouthU', 'mouthMBP', 'mouthFV'];
    /** The largest edit-point difference of the lip-sync canvases. */
    const distance = (p: Pose, q: Pose) => Math.max(...['upperLip', 'lowerLip', 'jaw'].flatMap((id) =>
      p.canvases[id].editPoints.flatMap(([u, v], i) => [Math.abs(u - q.canvases[id].editPoints[i][0]), Math.abs(v - q.canvases[id].editPoints[i][1])])));
    const mouthsAt = async (extra: string[], out: string) => {
      const r = await runCli(['lipsync', 'vowels.wav', '--out', out, '--json', ...extra], dir);
      expect(r.code, r.stderr).toBe(0);
      const anim = parseAnimation(readFileSync(join(dir, out), 'utf8'), out);
      return { report: JSON.parse(r.stdout), at: (t: number) => samplePose(anim.keys, t, 'linear', () => null) };
    };
    const nearest = (p: Pose) => ids.map((id) => [id, distance(p, starter(id))] as const).sort((a, b) => a[1] - b[1])[0];

    const byVowel = await mouthsAt([], 'vowels.json');
    expect(byVowel.report).toMatchObject({ mode: 'visemes', shapes: ['MBP', 'A', 'E', 'O', 'U', 'FV'] });
    for (const [t, want] of [[0.25, 'mouthA'], [0.75, 'mouthMBP'], [1.25, 'mouthU'], [1.75, 'mouthFV']] as const) {
      const [id, d] = nearest(byVowel.at(t));
      expect(id, `at ${t} s`).toBe(want);
      expect(d, `at ${t} s: the starter ${want} itself (within the key reduction's 1 %)`).toBeLessThan(0.015);
    }
    const loudness = await mouthsAt(['--shapes', 'open-close'], 'loudness.json');
    expect(loudness.report).toMatchObject({ mode: 'open-close', shapes: ['MBP', 'A'] });
    for (const [t, want] of [[0.25, 'mouthA'], [0.75, 'mouthMBP'], [1.25, 'mouthA'], [1.75, 'mouthA']] as const) {
      const [id, d] = nearest(loudness.at(t));
      expect(id, `open-close at ${t} s`).toBe(want);
      expect(d).toBeLessThan(0.015);
    }
  });

  it.skipIf(!existsSync(join(FIXTURES, 'Male_Adult_08.glb')))('on a third-party rig (Rocketbox, auto-setup): the mouth shapes carry over by their curves and the jaw opens on the syllables', async () => {
    const dir = tempDir();
    const rig = join(FIXTURES, 'Male_Adult_08.glb');
    writeFileSync(join(dir, 'line.wav'), line());
    const suggest = await runCli(['setup', 'suggest', rig], dir);
    expect(suggest.code, suggest.stderr).toBe(0);
    writeFileSync(join(dir, 'rb.xml'), suggest.stdout);
    const r = await runCli(['lipsync', 'line.wav', '--model', rig, '--setup', 'rb.xml', '--out', 'rb.json'], dir);
    expect(r.code, r.stderr).toBe(0);
    const a = await runCli(['animate', '--model', rig, '--setup', 'rb.xml', '--animation', 'rb.json', '--out', 'rb.glb'], dir);
    expect(a.code, a.stderr).toBe(0);
    const gltf = await loadGltfInThree(new Uint8Array(readFileSync(join(dir, 'rb.glb'))));
    const at = (t: number) => clipWorldPositions(gltf, gltf.animations[0], t, ['Bip01 MJaw', 'Bip01 MBottomLip']);
    const shut = at(0.1);
    for (const [s, e] of SYLLABLES) {
      const open = at((s + e) / 2);
      expect(open['Bip01 MJaw'][1] - shut['Bip01 MJaw'][1], `jaw at ${(s + e) / 2} s`).toBeLessThan(-0.002);
      expect(open['Bip01 MBottomLip'][1] - shut['Bip01 MBottomLip'][1], `lower lip at ${(s + e) / 2} s`).toBeLessThan(-0.003);
    }
    for (const t of [0.65, 1.2, 1.9]) expect(Math.abs(at(t)['Bip01 MJaw'][1] - shut['Bip01 MJaw'][1]), `closed at ${t} s`).toBeLessThan(1e-5);
  });

  it('over a base animation: its face stays (brows), its keys in the sound\'s span are replaced, the later ones kept', async () => {
    const dir = tempDir();
    writeFileSync(join(dir, 'line.wav'), line());
    // stepped, so the brow between the keys is exactly the held key's
    const base = { version: 1, name: 'scene', fps: 24, interpolation: 'step', keys: [{ time: 0, pose: angry() }, { time: 1, pose: angry() }, { time: 3, pose: smile() }] };
    writeFileSync(join(dir, 'base.json'), JSON.stringify(base));
    const r = await runCli(['lipsync', 'line.wav', '--animation', 'base.json', '--out', 'scene.json', '--json'], dir);
    expect(r.code, r.stderr).toBe(0);
    expect(JSON.parse(r.stdout)).toMatchObject({ fps: 24, replaced: 2, keys: 48 }); // stepped: a key per frame of the 2 s at 24 fps
    const anim = parseAnimation(readFileSync(join(dir, 'scene.json'), 'utf8'), 'scene.json');
    expect(anim).toMatchObject({ name: 'scene', fps: 24, interpolation: 'step' });
    const last = anim.keys[anim.keys.length - 1];
    expect(last.timeSec).toBe(3);
    expect(last.pose.canvases).toEqual(smile().canvases);
    const within = anim.keys.filter((k) => k.timeSec <= 1);
    expect(within.length).toBeGreaterThan(2);
    for (const k of within) expect(k.pose.canvases.browL?.editPoints, `brow at ${k.timeSec} s`).toEqual(angry().canvases.browL.editPoints);
  });

  it('--at: the line starts later in the scene; the keys before and after it stay; the clip\'s extras say where the sound starts', async () => {
    const dir = tempDir();
    writeFileSync(join(dir, 'line.wav'), line());
    const base = { version: 1, name: 'scene', fps: 30, keys: [{ time: 0, pose: angry() }, { time: 5, pose: smile() }] };
    writeFileSync(join(dir, 'base.json'), JSON.stringify(base));
    const r = await runCli(['lipsync', 'line.wav', '--animation', 'base.json', '--at', '1.5', '--out', 'scene.json', '--json'], dir);
    expect(r.code, r.stderr).toBe(0);
    expect(JSON.parse(r.stdout)).toMatchObject({ startSec: 1.5, replaced: 0 });
    const anim = parseAnimation(readFileSync(join(dir, 'scene.json'), 'utf8'), 'scene.json');
    expect(anim).toMatchObject({ sound: 'line.wav', soundStart: 1.5 });
    const times = anim.keys.map((k) => k.timeSec);
    expect(times[0]).toBe(0);
    expect(times[1]).toBe(1.5);
    expect(times[times.length - 1]).toBe(5);
    expect(times[times.length - 2]).toBeLessThanOrEqual(3.5);
    const a = await runCli(['animate', '--model', AVA, '--setup', SETUP, '--animation', 'scene.json', '--out', 'scene.glb'], dir);
    expect(a.code, a.stderr).toBe(0);
    const gltf = await loadGltfInThree(new Uint8Array(readFileSync(join(dir, 'scene.glb'))));
    expect(gltf.animations[0].userData).toEqual({ sound: 'line.wav', soundStart: 1.5 });
    const jawY = (t: number) => clipWorldPositions(gltf, gltf.animations[0], t, ['jaw']).jaw[1];
    expect(jawY(1.5 + 0.9) - jawY(1.5 + 0.65), 'the second syllable, 1.5 s later than in the file').toBeLessThan(-0.01);
  });

  it('errors: usage (2) and bad input (1), one line each, nothing written', async () => {
    const dir = tempDir();
    writeFileSync(join(dir, 'line.wav'), line());
    writeFileSync(join(dir, 'noise.wav'), 'RIFF this is not a wave file');
    writeFileSync(join(dir, 'silence.wav'), makeWav(0, () => 0));
    const cases: [string[], number, RegExp][] = [
      [['lipsync', '--out', 'x.json'], 2, /^error: lipsync: give one sound file/],
      [['lipsync', 'line.wav'], 2, /^error: lipsync: missing --out/],
      [['lipsync', 'line.wav', '--out', 'x.json', '--floor-db', '6'], 2, /--floor-db must be a number of decibels in \[-120, 0\), got "6"/],
      [['lipsync', 'line.wav', '--out', 'x.json', '--model', AVA], 2, /both --model and --setup, or neither/],
      [['lipsync', 'line.wav', '--out', 'x.json', '--fps', '0'], 2, /--fps must be a number > 0/],
      [['lipsync', 'line.wav', '--out', 'x.json', '--shapes', 'phonemes'], 2, /^error: lipsync: --shapes must be visemes or open-close, got "phonemes"/],
      [['lipsync', 'line.wav', '--out', 'x.json', '--at=-1'], 2, /--at must be a number ≥ 0 and ≤ 3600, got "-1"/],
      // (a negative number after a value flag is its value, not an unknown option)
      [['lipsync', 'line.wav', '--out', 'x.json', '--at', '-1'], 2, /--at must be a number ≥ 0 and ≤ 3600, got "-1"/],
      [['lipsync', 'line.wav', '--out', 'x.json', '--at', '3599'], 1, /^error: line\.wav: 2 s of sound from 3599 s ends after the longest animation \(3600 s\)/],
      [['lipsync', 'noise.wav', '--out', 'x.json'], 1, /^error: noise\.wav: not a sound this tool decodes/],
      [['lipsync', 'silence.wav', '--out', 'x.json'], 1, /^error: silence\.wav: /],
      [['lipsync', 'missing.wav', '--out', 'x.json'], 1, /^error: missing\.wav: cannot read \(no such file\)/],
      [['lipsync', 'line.wav', '--out', 'x.json', '--closed', 'line.wav'], 1, /^error: line\.wav: /],
    ];
    for (const [argv, code, re] of cases) {
      const r = await runCli(argv, dir);
      expect(r.code, `${argv.join(' ')}: ${r.stderr}`).toBe(code);
      expect(r.stderr, argv.join(' ')).toMatch(re);
      if (code === 1) expect(r.stderr.trim().split('\n').length, `${argv.join(' ')}: one line, no stack`).toBe(1);
    }
    expect(existsSync(join(dir, 'x.json'))).toBe(false);
  });
});
