/**
 * Speech-like test sounds built in code (Klatt's cascade synthesiser in miniature, J. Acoust. Soc.
 * Am. 67(3), 1980): a glottal impulse train (−12 dB/octave through a resonator at 0 Hz), three
 * formant resonators, lip radiation (+6 dB/octave, a first difference). Nothing is shipped.
 */

/**
 * Average formants (F1, F2, F3, Hz) of men's vowels, Peterson & Barney, "Control methods used in
 * a study of the vowels", J. Acoust. Soc. Am. 24(2), 1952, table II: hod, heed, head, who'd, hawed.
 */
export const PETERSON_BARNEY = {
  a: [730, 1090, 2440],
  i: [270, 2290, 3010],
  e: [530, 1840, 2480],
  u: [300, 870, 2240],
  o: [570, 840, 2410],
} as const;

export interface VowelOptions {
  f0Hz?: number;
  bandwidthsHz?: readonly number[];
  /** The result's RMS. */
  rms?: number;
}

/** A vowel with these formants, `seconds` long at `sampleRate`, scaled to `rms`. */
export function synthVowel(formantsHz: readonly number[], seconds: number, sampleRate: number, { f0Hz = 120, bandwidthsHz = [90, 110, 170], rms = 0.2 }: VowelOptions = {}): Float32Array {
  const n = Math.round(seconds * sampleRate);
  const x = new Float64Array(n);
  for (let k = 0; ; k++) {
    const i = Math.round((k * sampleRate) / f0Hz);
    if (i >= n) break;
    x[i] = 1;
  }
  resonate(x, 0, 100, sampleRate);
  formantsHz.forEach((f, j) => resonate(x, f, bandwidthsHz[j] ?? 200, sampleRate));
  for (let i = n - 1; i > 0; i--) x[i] -= x[i - 1];
  return scaleTo(x, rms);
}

/** Seeded white noise (mulberry32), uniform, scaled to `rms`: a hiss, /s/ or /f/ without its colour. */
export function synthNoise(seconds: number, sampleRate: number, seed: number, rms = 0.2): Float32Array {
  const n = Math.round(seconds * sampleRate);
  const x = new Float64Array(n);
  let s = seed >>> 0;
  for (let i = 0; i < n; i++) {
    s = (s + 0x6d2b79f5) >>> 0;
    let t = Math.imul(s ^ (s >>> 15), 1 | s);
    t = (t + Math.imul(t ^ (t >>> 7), 61 | t)) ^ t;
    x[i] = ((t ^ (t >>> 14)) >>> 0) / 2 ** 31 - 1;
  }
  return scaleTo(x, rms);
}

/** Segments one after another. */
export function concat(...parts: Float32Array[]): Float32Array {
  const out = new Float32Array(parts.reduce((s, p) => s + p.length, 0));
  let at = 0;
  for (const p of parts) {
    out.set(p, at);
    at += p.length;
  }
  return out;
}

/** Klatt's digital resonator in place: y[i] = A x[i] + B y[i−1] + C y[i−2], unity gain at 0 Hz. */
function resonate(x: Float64Array, fHz: number, bwHz: number, rate: number): void {
  const c = -Math.exp((-2 * Math.PI * bwHz) / rate);
  const b = 2 * Math.exp((-Math.PI * bwHz) / rate) * Math.cos((2 * Math.PI * fHz) / rate);
  const a = 1 - b - c;
  let y1 = 0;
  let y2 = 0;
  for (let i = 0; i < x.length; i++) {
    const y = a * x[i] + b * y1 + c * y2;
    y2 = y1;
    y1 = y;
    x[i] = y;
  }
}

function scaleTo(x: Float64Array, rms: number): Float32Array {
  let s = 0;
  for (const v of x) s += v * v;
  const g = s > 0 ? rms / Math.sqrt(s / x.length) : 0;
  return Float32Array.from(x, (v) => v * g);
}
