import { computeLpc } from './compute-lpc.ts';
import { downsample, downsampleFactor } from './downsample.ts';
import { findPolynomialRoots } from './find-polynomial-roots.ts';

/** A resonance of the vocal tract: a pole pair of the LPC model. */
export interface Formant {
  frequencyHz: number;
  /** −3 dB bandwidth: −ln|z| · rate / π for the pole z. */
  bandwidthHz: number;
}

export interface EstimateFormantsOptions {
  /** LPC order; by default 2 + the analysis rate in kHz (a pole pair per kHz, two for the source). */
  order?: number;
  /** Pre-emphasis x[i] − c·x[i − 1]: +6 dB/octave, undoing the glottal source's tilt. */
  preEmphasis?: number;
  /** Poles below this are the source or DC, not formants. */
  minHz?: number;
  /**
   * Poles wider than this are the spectrum's slope, not resonances. 500 Hz rather than the often
   * quoted 400: LPC sees a high voice's envelope only at its harmonics and widens its F2.
   */
  maxBandwidthHz?: number;
}

export const ESTIMATE_FORMANTS_DEFAULTS = { preEmphasis: 0.97, minHz: 90, maxBandwidthHz: 500 };

/**
 * The formants of one frame of speech, lowest first: the frame (any rate; above 20 kHz it is first
 * low-passed and downsampled to ~10–12 kHz, see downsampleFactor) is pre-emphasised,
 * Hamming-windowed and modelled by LPC (computeLpc); the roots of A(z) above the real axis are
 * the resonances, at angle · rate / 2π, those narrower than `maxBandwidthHz` and above `minHz`
 * kept (formants from the roots of the LPC polynomial: Markel & Gray, "Linear Prediction of
 * Speech", 1976). F1 and F2 are the first two. A frame too short for the
 * order (fewer than 2·order + 2 samples after downsampling) or silent gives none.
 */
export function estimateFormants(samples: ArrayLike<number>, sampleRate: number, options: EstimateFormantsOptions = {}): Formant[] {
  const o = { ...ESTIMATE_FORMANTS_DEFAULTS, ...options };
  const q = downsampleFactor(sampleRate);
  const rate = sampleRate / q;
  const n = Math.floor(samples.length / q);
  const order = options.order ?? 2 + Math.round(rate / 1000);
  if (n < 2 * order + 2) return [];
  const x = q > 1 ? downsample(samples, 0, n, q, grow32(n)) : samples;
  const w = grow64(n);
  for (let i = 0; i < n; i++) {
    const pre = x[i] - (i > 0 ? o.preEmphasis * x[i - 1] : 0);
    w[i] = pre * (0.54 - 0.46 * Math.cos((2 * Math.PI * i) / (n - 1)));
  }
  if (a.length <= order) {
    a = new Float64Array(order + 1);
    re = new Float64Array(order);
    im = new Float64Array(order);
  }
  if (!(computeLpc(w, n, order, a) > 0)) return [];
  findPolynomialRoots(a, order, re, im);
  const out: Formant[] = [];
  for (let k = 0; k < order; k++) {
    if (!(im[k] > 0)) continue;
    const frequencyHz = (Math.atan2(im[k], re[k]) * rate) / (2 * Math.PI);
    const bandwidthHz = (-Math.log(Math.hypot(re[k], im[k])) * rate) / Math.PI;
    if (frequencyHz > o.minHz && frequencyHz < rate / 2 - o.minHz && bandwidthHz < o.maxBandwidthHz) out.push({ frequencyHz, bandwidthHz });
  }
  return out.sort((p, r) => p.frequencyHz - r.frequencyHz);
}

// Scratch, grown on demand: a frame allocates only its result.
let a = new Float64Array(0);
let re = new Float64Array(0);
let im = new Float64Array(0);
let s32 = new Float32Array(1024);
let s64 = new Float64Array(1024);
const grow32 = (n: number) => (s32.length >= n ? s32 : (s32 = new Float32Array(n)));
const grow64 = (n: number) => (s64.length >= n ? s64 : (s64 = new Float64Array(n)));
