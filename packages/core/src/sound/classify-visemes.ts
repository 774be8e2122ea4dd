import { LIP_SYNC } from '../animation/lip-sync.ts';
import { classifyVowel } from './classify-vowel.ts';
import { downsample, downsampleFactor } from './downsample.ts';
import { estimateFormants } from './estimate-formants.ts';
import { measureFrameRms } from './measure-frame-rms.ts';
import type { Viseme } from './viseme.ts';

export interface ClassifyVisemesOptions {
  /** Frames this far below the loudest (dB) are silence, MBP: mouthOpenness's floor, where it closes the mouth. */
  floorDb?: number;
  /** Frames shorter than this (above 40 fps) are analysed over this much sound around their time. */
  minWindowSec?: number;
  /** A hiss has its energy up here: S ~4–8 kHz, SH ~2.5–6 kHz, F and V spread flat to 8 kHz and beyond. */
  fricativeHz?: number;
  /**
   * …as this much power per Hz from `fricativeHz` to 8 kHz (or the Nyquist) as below it, or more
   * (a ratio of densities, so the same at any rate; the band edges are 24 dB/octave filters):
   * white noise (a flat F) gives 0.4–0.9, and 0.2–0.3 when a 16 or 22 kHz sound is resampled to
   * 48 kHz by linear interpolation (which dulls its top); S and SH, whose power is mostly up there,
   * more; a vowel, whose power falls with frequency, well under 0.05 (the synthetic ones under 0.005).
   */
  fricativeDensity?: number;
  /**
   * A sound too low in rate for that band (fricativeHz over 0.45 of its rate: 6.7 kHz and below
   * at 3 kHz) is judged by its zero-crossing rate instead: a hiss crosses zero at least this often
   * (per second), a vowel, dominated by its F1, ~0.5–2 k. (At the usual rates the density
   * decides: crossings count the noise between a voice's glottal pulses too.)
   */
  fricativeCrossingsHz?: number;
  /**
   * …and its normalised autocorrelation at the pitch lags (70–400 Hz) stays under this: voiced
   * sounds (0.7–1; the synthetic vowels of the tests 0.99) are vowels even with a bright
   * spectrum; white noise in 1/30 s frames gives 0.09–0.21.
   */
  voicingMax?: number;
}

export const CLASSIFY_VISEMES_DEFAULTS: Required<ClassifyVisemesOptions> = {
  floorDb: LIP_SYNC.floorDb,
  minWindowSec: 0.025,
  fricativeHz: 3000,
  fricativeDensity: 0.1,
  fricativeCrossingsHz: 3000,
  voicingMax: 0.45,
};

/**
 * The mouth shape of each animation frame k / fps of a sound (the frames of mouthOpenness: its
 * window [k − ½, k + ½) / fps, widened to `minWindowSec` around k / fps when shorter; channels
 * mixed to mono): silence (at or below `floorDb` under the loudest frame, where mouthOpenness
 * closes the mouth) is MBP; a hiss (per Hz, at least `fricativeDensity` times as much power above
 * `fricativeHz` as below, or on a low-rate sound a high zero-crossing rate; and unvoiced) is FV;
 * any other frame is a vowel, A, E, O or U by its first two formants (estimateFormants on the
 * frame downsampled to ~11 kHz, then classifyVowel) — A when fewer than two are found. One per
 * frame, unsmoothed (holdVisemes removes the flicker).
 */
export function classifyVisemes(channels: readonly Float32Array[], sampleRate: number, fps: number, options: ClassifyVisemesOptions = {}): Viseme[] {
  const o = { ...CLASSIFY_VISEMES_DEFAULTS, ...options };
  const rms = measureFrameRms(channels, sampleRate, fps);
  let loudest = 0;
  for (const r of rms) loudest = Math.max(loudest, r);
  const n = channels.length ? channels[0].length : 0;
  const q = downsampleFactor(sampleRate);
  const rate = sampleRate / q;
  const halfSec = Math.max(0.5 / fps, o.minWindowSec / 2);
  // margin read around the window: the downsampling filter's half length, and the high-pass's settling
  const margin = 8 * q + Math.ceil(0.002 * sampleRate);
  const hp = o.fricativeHz < 0.45 * sampleRate ? highPass(o.fricativeHz, sampleRate) : null;
  // The band's top: a sound decoded at a higher rate than it was made at (a browser decodes at its
  // own, 48 kHz) has nothing above its old Nyquist, which a band up to the new one would count as
  // quiet (a 22 kHz hiss at 48 kHz measured 0.2, under the threshold, and took the shape A).
  const lp = hp && FRICATIVE_TOP_HZ < 0.45 * sampleRate ? lowPass(FRICATIVE_TOP_HZ, sampleRate) : null;
  const topHz = lp ? FRICATIVE_TOP_HZ : sampleRate / 2;
  const out: Viseme[] = new Array(rms.length);
  for (let f = 0; f < rms.length; f++) {
    if (!(rms[f] > 0) || 20 * Math.log10(rms[f] / loudest) <= o.floorDb) {
      out[f] = 'MBP';
      continue;
    }
    const a = Math.max(0, Math.round((f / fps - halfSec) * sampleRate));
    const b = Math.min(n, Math.round((f / fps + halfSec) * sampleRate));
    const len = b - a;
    const m = mix(channels, a - margin, len + 2 * margin);
    const hiss = hp ? measureHighDensity(m, margin, len, hp, lp, o.fricativeHz, topHz) >= o.fricativeDensity : measureCrossingsHz(m, margin, len, sampleRate) >= o.fricativeCrossingsHz;
    const count = Math.floor(len / q);
    const d = downsample(m, margin, count, q, grow(count));
    if (hiss && measureVoicing(d, count, rate) < o.voicingMax) {
      out[f] = 'FV';
      continue;
    }
    const formants = estimateFormants(d.subarray(0, count), rate);
    out[f] = formants.length >= 2 ? classifyVowel(formants[0].frequencyHz, formants[1].frequencyHz) : 'A';
  }
  return out;
}

/**
 * The power per Hz between the high-pass's cut-off and `topHz` (the low-pass's, when given) over
 * that below the cut-off, in x[from, from + len) (the filters run from x[0] to settle): the low
 * band's power is the total less what the high-pass passes.
 */
function measureHighDensity(x: Float32Array, from: number, len: number, hp: Float64Array, lp: Float64Array | null, cutHz: number, topHz: number): number {
  let all = 0;
  let above = 0;
  let band = 0;
  const high = createCascade(hp);
  const low = lp && createCascade(lp);
  for (let i = 0; i < from + len; i++) {
    const v = x[i];
    const z = high(v);
    const w = low ? low(z) : z;
    if (i >= from) {
      all += v * v;
      above += z * z;
      band += w * w;
    }
  }
  if (!(band > 0)) return 0;
  return band / (topHz - cutHz) / (Math.max(0, all - above) / cutHz);
}

/** Two biquad sections of one design in cascade (24 dB/octave), as a function of the next sample. */
function createCascade(c: Float64Array): (v: number) => number {
  let x1 = 0, x2 = 0, y1 = 0, y2 = 0, z1 = 0, z2 = 0;
  return (v) => {
    const y = c[0] * v + c[1] * x1 + c[2] * x2 - c[3] * y1 - c[4] * y2;
    const z = c[0] * y + c[1] * y1 + c[2] * y2 - c[3] * z1 - c[4] * z2;
    x2 = x1;
    x1 = v;
    y2 = y1;
    y1 = y;
    z2 = z1;
    z1 = z;
    return z;
  };
}

/** Zero crossings per second in x[from, from + len). */
function measureCrossingsHz(x: Float32Array, from: number, len: number, rate: number): number {
  let crossings = 0;
  for (let i = from + 1; i < from + len; i++) if ((x[i] >= 0) !== (x[i - 1] >= 0)) crossings++;
  return (crossings * rate) / len;
}

/** The highest normalised autocorrelation at lags of a 70–400 Hz pitch (0 … 1; 0 for too short a frame). */
function measureVoicing(x: Float32Array, n: number, rate: number): number {
  let mean = 0;
  for (let i = 0; i < n; i++) mean += x[i];
  mean /= n;
  const lo = Math.max(1, Math.floor(rate / 400));
  const hi = Math.min(Math.ceil(rate / 70), Math.floor((2 * n) / 3)); // a third of the frame overlaps at the longest lag
  let best = 0;
  for (let k = lo; k <= hi; k++) {
    let xy = 0, xx = 0, yy = 0;
    for (let i = 0; i + k < n; i++) {
      const u = x[i] - mean;
      const v = x[i + k] - mean;
      xy += u * v;
      xx += u * u;
      yy += v * v;
    }
    if (xx > 0 && yy > 0) best = Math.max(best, xy / Math.sqrt(xx * yy));
  }
  return best;
}

/** RBJ cookbook low-pass, Q = 1/√2: [b0, b1, b2, a1, a2] over a0. */
function lowPass(fHz: number, rate: number): Float64Array {
  const w = (2 * Math.PI * fHz) / rate;
  const alpha = Math.sin(w) / Math.SQRT2;
  const cos = Math.cos(w);
  const a0 = 1 + alpha;
  return Float64Array.of((1 - cos) / 2 / a0, (1 - cos) / a0, (1 - cos) / 2 / a0, (-2 * cos) / a0, (1 - alpha) / a0);
}

/** Where the band a hiss is measured in ends (Hz): S ~4–8 kHz, F flat to 8 kHz and beyond. */
const FRICATIVE_TOP_HZ = 8000;

/** RBJ cookbook high-pass, Q = 1/√2: [b0, b1, b2, a1, a2] over a0. */
function highPass(fHz: number, rate: number): Float64Array {
  const w = (2 * Math.PI * fHz) / rate;
  const alpha = Math.sin(w) / Math.SQRT2;
  const cos = Math.cos(w);
  const a0 = 1 + alpha;
  return Float64Array.of((1 + cos) / 2 / a0, -(1 + cos) / a0, (1 + cos) / 2 / a0, (-2 * cos) / a0, (1 - alpha) / a0);
}

// Scratch, grown on demand: a frame allocates only its formants.
let monoScratch = new Float32Array(4096);
let lowScratch = new Float32Array(1024);
const grow = (n: number) => (lowScratch.length >= n ? lowScratch : (lowScratch = new Float32Array(n)));

/** The channels' mean over [from, from + count), 0 outside the sound. */
function mix(channels: readonly Float32Array[], from: number, count: number): Float32Array {
  if (monoScratch.length < count) monoScratch = new Float32Array(count);
  const m = monoScratch;
  const n = channels[0].length;
  const g = 1 / channels.length;
  for (let i = 0; i < count; i++) {
    const j = from + i;
    let s = 0;
    if (j >= 0 && j < n) for (const ch of channels) s += ch[j];
    m[i] = s * g;
  }
  return m;
}
