/**
 * node packages/cli/bin/run-ts.js packages/cli/bench/lip-sync.bench.ts [--json]: vowel-aware lip
 * sync's cost on 60 s of mono 48 kHz sound (generated: 150 segments of 0.4 s — the five Peterson &
 * Barney vowels at voices of 100–190 Hz, a hiss and silence in turn), the median of 7 runs after
 * one to warm up: mouthOpenness, classifyVisemes, and visemeKeys over the six starter mouth shapes.
 */
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { classifyVisemes, mouthOpenness, parsePose, visemeKeys, type MouthShapes, type Pose } from '@sketch-express/core';
import { concat, PETERSON_BARNEY as PB, synthNoise, synthVowel } from '../../core/test/synth-speech.ts';
import { REPO_ROOT } from '../src/repo-root.ts';

const rate = 48000;
const fps = 30;
const vowels = [PB.a, PB.i, PB.u, PB.e, PB.o];
const parts: Float32Array[] = [];
for (let k = 0; k < 150; k++) {
  parts.push(k % 6 === 5 ? synthNoise(0.4, rate, k) : k % 6 === 2 ? new Float32Array(0.4 * rate) : synthVowel(vowels[k % 5], 0.4, rate, { f0Hz: 100 + (k % 7) * 15 }));
}
const sound = [concat(...parts)];
const pose = (id: string) => parsePose(readFileSync(join(REPO_ROOT, 'assets/poses', `${id}.json`), 'utf8'));
const shapes: MouthShapes = { MBP: pose('mouthMBP'), A: pose('mouthA'), E: pose('mouthE'), O: pose('mouthO'), U: pose('mouthU'), FV: pose('mouthFV') };
const empty = (): Pose => ({ format: 'sketch-express-pose', version: 1, name: '', canvases: {} });

function median(fn: () => void): number {
  fn();
  const t: number[] = [];
  for (let i = 0; i < 7; i++) {
    const t0 = performance.now();
    fn();
    t.push(performance.now() - t0);
  }
  return t.sort((a, b) => a - b)[3];
}

const open = mouthOpenness(sound, rate, fps);
const visemes = classifyVisemes(sound, rate, fps);
const result = {
  seconds: sound[0].length / rate,
  sampleRate: rate,
  frames: open.length,
  mouthOpennessMs: median(() => mouthOpenness(sound, rate, fps)),
  classifyVisemesMs: median(() => classifyVisemes(sound, rate, fps)),
  visemeKeysMs: median(() => visemeKeys(visemes, open, fps, shapes, empty, () => null)),
};
if (process.argv.includes('--json')) console.log(JSON.stringify(result));
else {
  console.log(`${result.seconds} s of mono ${rate / 1000} kHz sound, ${result.frames} frames at ${fps} fps (median of 7):`);
  console.log(`  mouthOpenness    ${result.mouthOpennessMs.toFixed(1)} ms`);
  console.log(`  classifyVisemes  ${result.classifyVisemesMs.toFixed(1)} ms`);
  console.log(`  visemeKeys       ${result.visemeKeysMs.toFixed(1)} ms`);
}
