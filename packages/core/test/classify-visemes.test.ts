// Vowel-aware lip sync, the sound half: each frame's mouth shape (classifyVowel, classifyVisemes)
// on sounds built in code — Peterson & Barney's vowels, white noise for a hiss, zeros for silence.
import { describe, expect, it } from 'vitest';
import fc from 'fast-check';
import { classifyVisemes, classifyVowel, mouthOpenness, VOWEL_FORMANTS, type Viseme } from '../src/index.ts';
import { concat, PETERSON_BARNEY as PB, synthNoise, synthVowel } from './synth-speech.ts';

/** Per-frame shapes as one letter each: . MBP, f FV. */
const letters = (v: readonly Viseme[]) => v.map((s) => ({ MBP: '.', A: 'A', E: 'E', O: 'O', U: 'U', FV: 'f' })[s]).join('');

describe('classifyVowel', () => {
  it('Peterson & Barney\'s averages, men\'s and women\'s, land in their shapes', () => {
    const cases: [number, number, Viseme][] = [
      [730, 1090, 'A'], [660, 1720, 'A'], [850, 1220, 'A'], // hod, had; women's hod
      [270, 2290, 'E'], [390, 1990, 'E'], [530, 1840, 'E'], [310, 2790, 'E'], [610, 2330, 'E'], // heed, hid, head; women's heed, head
      [570, 840, 'O'], [590, 920, 'O'], // hawed, men's and women's
      [300, 870, 'U'], [440, 1020, 'U'], [370, 950, 'U'], // who'd, hood; women's who'd
      [640, 1190, 'A'], [490, 1350, 'A'], // hud, heard: central, the open shape
    ];
    for (const [f1, f2, want] of cases) expect(classifyVowel(f1, f2), `${f1}/${f2}`).toBe(want);
  });

  it('the boundaries, exactly', () => {
    const t = VOWEL_FORMANTS;
    expect(classifyVowel(t.openF1Hz, 800)).toBe('O'); // not above
    expect(classifyVowel(t.openF1Hz + 1, 800)).toBe('A');
    expect(classifyVowel(t.closeF1Hz - 1, t.backF2Hz - 1)).toBe('U');
    expect(classifyVowel(t.closeF1Hz, t.backF2Hz - 1)).toBe('O');
    expect(classifyVowel(400, t.backF2Hz)).toBe('A');
    expect(classifyVowel(400, t.frontF2Hz)).toBe('A');
    expect(classifyVowel(400, t.frontF2Hz + 1)).toBe('E');
  });
});

describe('classifyVisemes', () => {
  it('worked example at 48 kHz, 30 fps: a, silence, u, a hiss, i, e, o (0.4 s each) — one shape per segment, the frames at a change aside', () => {
    const rate = 48000;
    const seg = 0.4;
    const x = concat(synthVowel(PB.a, seg, rate), new Float32Array(seg * rate), synthVowel(PB.u, seg, rate), synthNoise(seg, rate, 7),
      synthVowel(PB.i, seg, rate), synthVowel(PB.e, seg, rate), synthVowel(PB.o, seg, rate));
    const v = classifyVisemes([x], rate, 30);
    expect(v.length).toBe(mouthOpenness([x], rate, 30).length);
    const want: Viseme[] = ['A', 'MBP', 'U', 'FV', 'E', 'E', 'O'];
    // every frame whose window lies inside one segment is that segment's shape
    want.forEach((shape, s) => {
      for (let f = Math.ceil(s * seg * 30 + 0.5); f + 0.5 <= (s + 1) * seg * 30; f++) expect(v[f], `frame ${f}: ${letters(v)}`).toBe(shape);
    });
    expect(letters(v)).toBe('AAAAAAAAAAAAA...........UUUUUUUUUUUUAfffffffffffAEEEEEEEEEEEEEEEEEEEEEEEOOOOOOOOOOOO');
  });

  it('property (seed 5): any vowel at voice 90–250 Hz, rate 16–48 kHz, 24–60 fps, 30 dB of noise: at least 90 % of its frames in its shape', () => {
    const vowels: [readonly number[], Viseme][] = [[PB.a, 'A'], [PB.i, 'E'], [PB.e, 'E'], [PB.u, 'U'], [PB.o, 'O']];
    fc.assert(fc.property(fc.integer({ min: 0, max: 4 }), fc.integer({ min: 90, max: 250 }), fc.constantFrom(16000, 22050, 44100, 48000), fc.constantFrom(24, 25, 30, 60), fc.integer({ min: 1, max: 1e6 }),
      (k, f0Hz, rate, fps, seed) => {
        const [f, want] = vowels[k];
        const noise = synthNoise(0.5, rate, seed, 0.2 * 10 ** (-30 / 20));
        const x = synthVowel(f, 0.5, rate, { f0Hz }).map((s, i) => s + noise[i]);
        const v = classifyVisemes([x], rate, fps);
        expect(v.filter((s) => s === want).length / v.length, letters(v)).toBeGreaterThanOrEqual(0.9);
      }), { seed: 5, numRuns: 60 });
  });

  it('a hiss at any rate (8–48 kHz) is FV, a vowel as loud beside it is not', () => {
    for (const rate of [8000, 11025, 16000, 22050, 44100, 48000]) {
      const v = classifyVisemes([concat(synthNoise(0.5, rate, rate), synthVowel(PB.o, 0.5, rate))], rate, 30);
      expect(letters(v.slice(1, 14)), `${rate} Hz`).toBe('f'.repeat(13));
      expect(letters(v.slice(17, 30)), `${rate} Hz`).toBe('O'.repeat(13));
    }
  });

  it('a hiss recorded at 16 or 22 kHz and decoded at 48 kHz (as a browser does; here by linear interpolation, which dulls its top) is still FV', () => {
    // (the band measured ended at the new Nyquist: nothing above the old one read as quiet, and the hiss took the shape A)
    for (const rate of [16000, 22050]) {
      const x = concat(synthNoise(0.5, rate, 3), synthVowel(PB.u, 0.5, rate));
      const up = new Float32Array(Math.round((x.length * 48000) / rate));
      for (let i = 0; i < up.length; i++) {
        const t = (i * rate) / 48000, k = Math.floor(t);
        up[i] = (x[k] ?? 0) * (1 - (t - k)) + (x[k + 1] ?? 0) * (t - k);
      }
      const v = classifyVisemes([up], 48000, 30);
      expect(letters(v.slice(1, 14)), `${rate} Hz → 48 kHz`).toBe('f'.repeat(13));
      expect(letters(v.slice(17, 30)), `${rate} Hz → 48 kHz`).toBe('U'.repeat(13));
    }
  });

  it('channels are mixed; a quiet frame (−30 dB and below) is silence even when it hisses', () => {
    const rate = 22050;
    const a = synthVowel(PB.a, 0.5, rate);
    expect(letters(classifyVisemes([a, a], rate, 30))).toBe(letters(classifyVisemes([a], rate, 30)));
    const v = classifyVisemes([concat(a, synthNoise(0.5, rate, 3, 0.2 / 40))], rate, 30);
    expect(letters(v.slice(17))).toBe('.'.repeat(v.length - 17));
  });

  it('degenerate sounds: silence, one sample, no channels: one MBP per frame', () => {
    expect(classifyVisemes([new Float32Array(4800)], 48000, 30)).toEqual(['MBP', 'MBP', 'MBP']);
    expect(classifyVisemes([Float32Array.of(0.5)], 48000, 30)).toEqual(['A']);
    expect(classifyVisemes([], 48000, 30)).toEqual(['MBP']);
  });
});
