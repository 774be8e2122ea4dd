// LPC formant estimation (estimateFormants and its stages) on vowels synthesised at known
// formants (synth-speech.ts: Peterson & Barney's averages through Klatt-style resonators).
import { describe, expect, it } from 'vitest';
import fc from 'fast-check';
import { computeLpc, downsampleFactor, estimateFormants, findPolynomialRoots } from '../src/index.ts';
import { PETERSON_BARNEY, synthNoise, synthVowel } from './synth-speech.ts';

/** A frame of `seconds` from the middle of a vowel. */
const frameOf = (x: Float32Array, rate: number, seconds: number, at = 0.5) => x.subarray(Math.round(at * x.length), Math.round(at * x.length) + Math.round(seconds * rate));

describe('computeLpc', () => {
  it('worked example: x = [1, ½, ¼], order 2: the normal equations\' solution, error r0 − a·r', () => {
    // r0 = 1.3125, r1 = 0.625, r2 = 0.25; [r0 r1; r1 r0]·[a1 a2] = −[r1 r2]
    const [r0, r1, r2] = [1.3125, 0.625, 0.25];
    const det = r0 * r0 - r1 * r1;
    const a1 = (-r1 * r0 + r2 * r1) / det; // −0.498534
    const a2 = (-r2 * r0 + r1 * r1) / det; // 0.046921
    const a = new Float64Array(3);
    const e = computeLpc([1, 0.5, 0.25], 3, 2, a);
    expect(a[0]).toBe(1);
    expect(a[1]).toBeCloseTo(a1, 9);
    expect(a[2]).toBeCloseTo(a2, 9);
    expect(e).toBeCloseTo(r0 + a1 * r1 + a2 * r2, 8);
  });

  it('recovers a long AR(2) process within 2 % (seed 4)', () => {
    const n = 20000;
    const noise = synthNoise(n / 1000, 1000, 4, 1);
    const x = new Float64Array(n);
    for (let i = 2; i < n; i++) x[i] = 1.2 * x[i - 1] - 0.5 * x[i - 2] + noise[i];
    const a = new Float64Array(3);
    expect(computeLpc(x, n, 2, a)).toBeGreaterThan(0);
    expect(a[1]).toBeCloseTo(-1.2, 1);
    expect(Math.abs(a[1] + 1.2)).toBeLessThan(0.024);
    expect(Math.abs(a[2] - 0.5)).toBeLessThan(0.01);
  });

  it('silence: A(z) = 1 and no error', () => {
    const a = new Float64Array(5).fill(9);
    expect(computeLpc(new Float32Array(100), 100, 4, a)).toBe(0);
    expect([...a]).toEqual([1, 0, 0, 0, 0]);
  });
});

describe('findPolynomialRoots', () => {
  it('worked example: (z − 0.5)(z² − z + 0.5) = z³ − 1.5 z² + z − 0.25 has 0.5 and 0.5 ± 0.5i', () => {
    const re = new Float64Array(3);
    const im = new Float64Array(3);
    findPolynomialRoots([1, -1.5, 1, -0.25], 3, re, im);
    const roots = [0, 1, 2].map((k) => [re[k], im[k]]).sort((p, q) => p[1] - q[1]);
    [[0.5, -0.5], [0.5, 0], [0.5, 0.5]].forEach(([r, i], k) => {
      expect(roots[k][0]).toBeCloseTo(r, 10);
      expect(roots[k][1]).toBeCloseTo(i, 10);
    });
  });

  it('property (seed 8): the roots of a polynomial built from random roots in the unit disc come back', () => {
    fc.assert(fc.property(fc.array(fc.tuple(fc.double({ min: 0.2, max: 0.98, noNaN: true }), fc.double({ min: 0.05, max: 3.1, noNaN: true })), { minLength: 1, maxLength: 8 }), (pairs) => {
      // conjugate pairs r·e^{±iθ}: real coefficients, as an LPC polynomial has
      let c = [1];
      for (const [r, th] of pairs) {
        const q = [1, -2 * r * Math.cos(th), r * r];
        const out = new Array(c.length + 2).fill(0);
        c.forEach((v, i) => q.forEach((w, j) => (out[i + j] += v * w)));
        c = out;
      }
      const p = c.length - 1;
      const re = new Float64Array(p);
      const im = new Float64Array(p);
      findPolynomialRoots(c, p, re, im);
      for (const [r, th] of pairs) {
        const near = Math.min(...Array.from(re, (x, k) => Math.hypot(x - r * Math.cos(th), im[k] - r * Math.sin(th))));
        expect(near).toBeLessThan(1e-4); // (double roots converge only linearly: 1e-4, not 1e-12)
      }
    }), { seed: 8, numRuns: 200 });
  });
});

describe('estimateFormants', () => {
  const RATES = [8000, 16000, 22050, 44100, 48000];
  for (const [vowel, f] of Object.entries(PETERSON_BARNEY)) {
    it(`/${vowel}/ (${f.join('/')} Hz, 120 Hz voice): F1 and F2 within 15 % at ${RATES.join(', ')} Hz, from 1/30 s frames`, () => {
      for (const rate of RATES) {
        const x = synthVowel(f, 0.4, rate);
        for (const at of [0.3, 0.5, 0.7]) {
          const formants = estimateFormants(frameOf(x, rate, 1 / 30, at), rate);
          expect(formants.length, `${rate} Hz at ${at}`).toBeGreaterThanOrEqual(2);
          expect(Math.abs(formants[0].frequencyHz / f[0] - 1), `F1 at ${rate} Hz: ${formants[0].frequencyHz}`).toBeLessThan(0.15);
          expect(Math.abs(formants[1].frequencyHz / f[1] - 1), `F2 at ${rate} Hz: ${formants[1].frequencyHz}`).toBeLessThan(0.15);
        }
      }
    });
  }

  // (A men's table, so men's voices: from ~170 Hz up, /i/'s F1 of 270 Hz falls between harmonics
  // and LPC, which sees only them, puts it up to ~20 % high — still far from any other class.)
  it('property (seed 21): any of the five vowels, voice 85–155 Hz, 30 dB of noise, rate 16–48 kHz: F1, F2 within 15 %', () => {
    const vowels = Object.values(PETERSON_BARNEY);
    fc.assert(fc.property(fc.integer({ min: 0, max: 4 }), fc.integer({ min: 85, max: 155 }), fc.constantFrom(16000, 22050, 32000, 44100, 48000), fc.integer({ min: 1, max: 1e6 }), (v, f0Hz, rate, seed) => {
      const f = vowels[v];
      const x = synthVowel(f, 0.3, rate, { f0Hz });
      const noise = synthNoise(0.3, rate, seed, 0.2 * 10 ** (-30 / 20));
      const frame = frameOf(x.map((s, i) => s + noise[i]), rate, 1 / 30);
      const formants = estimateFormants(frame, rate);
      expect(formants.length).toBeGreaterThanOrEqual(2);
      expect(Math.abs(formants[0].frequencyHz / f[0] - 1), `F1 ${formants[0].frequencyHz}`).toBeLessThan(0.15);
      expect(Math.abs(formants[1].frequencyHz / f[1] - 1), `F2 ${formants[1].frequencyHz}`).toBeLessThan(0.15);
    }), { seed: 21, numRuns: 60 });
  });

  it('degenerate frames: silence, too short for the order, a pure tone (its resonance first, and sharp)', () => {
    expect(estimateFormants(new Float32Array(1600), 48000)).toEqual([]);
    expect(estimateFormants(synthVowel(PETERSON_BARNEY.a, 0.001, 48000), 48000)).toEqual([]); // 12 samples at 12 kHz
    const tone = Float32Array.from({ length: 1600 }, (_, i) => Math.sin((2 * Math.PI * 440 * i) / 48000));
    const f = estimateFormants(tone, 48000);
    expect(f[0].frequencyHz).toBeCloseTo(440, 0);
    expect(f[0].bandwidthHz).toBeLessThan(10);
  });

  it('analyses at ~10–16 kHz: 48 k → 12 k, 44.1 and 22.05 k → 11.025 k, 16 k as it is', () => {
    expect([8000, 16000, 22050, 32000, 44100, 48000, 96000].map((r) => r / downsampleFactor(r))).toEqual([8000, 16000, 11025, 32000 / 3, 11025, 12000, 96000 / 9]);
  });
});
