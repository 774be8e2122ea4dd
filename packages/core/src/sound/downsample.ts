/**
 * Speech analysis rate: formants up to ~5 kHz need ~10–11 kHz of sampling, and LPC finds them
 * best with no wider band (its order grows with the rate). The divisor q keeps sampleRate / q at
 * 10 kHz or more: 48 kHz → 12 kHz, 44.1 and 22.05 kHz → 11.025 kHz, 96 kHz → 10.67 kHz; below
 * 20 kHz the sound is analysed as it is (q = 1).
 */
export function downsampleFactor(sampleRate: number): number {
  return Math.max(1, Math.floor(sampleRate / 10000));
}

/**
 * `count` samples of x at 1 / q of its rate, the first at x[from]: each the output of a low-pass
 * FIR (a Hamming-windowed sinc of 16·q + 1 taps, cut off at 0.45 of the new rate: alias-free up
 * to ~4 kHz at 11 kHz, where the formants are) centred on x[from + i·q]; x is 0 outside its
 * bounds. q = 1 copies. Writes `out` and returns it.
 */
export function downsample(x: ArrayLike<number>, from: number, count: number, q: number, out: Float32Array): Float32Array {
  if (q <= 1) {
    for (let i = 0; i < count; i++) {
      const j = from + i;
      out[i] = j >= 0 && j < x.length ? x[j] : 0;
    }
    return out;
  }
  const h = taps(q);
  const half = (h.length - 1) >> 1;
  for (let i = 0; i < count; i++) {
    const c = from + i * q - half;
    let s = 0;
    if (c >= 0 && c + h.length <= x.length) {
      for (let t = 0; t < h.length; t++) s += h[t] * x[c + t];
    } else {
      for (let t = 0; t < h.length; t++) {
        const j = c + t;
        if (j >= 0 && j < x.length) s += h[t] * x[j];
      }
    }
    out[i] = s;
  }
  return out;
}

const cache = new Map<number, Float64Array>();

function taps(q: number): Float64Array {
  let h = cache.get(q);
  if (h) return h;
  const len = 16 * q + 1;
  const half = (len - 1) / 2;
  const fc = 0.45 / q; // cycles per input sample
  h = new Float64Array(len);
  let sum = 0;
  for (let t = 0; t < len; t++) {
    const m = t - half;
    const sinc = m === 0 ? 2 * fc : Math.sin(2 * Math.PI * fc * m) / (Math.PI * m);
    h[t] = sinc * (0.54 - 0.46 * Math.cos((2 * Math.PI * t) / (len - 1)));
    sum += h[t];
  }
  for (let t = 0; t < len; t++) h[t] /= sum; // unity gain at DC
  cache.set(q, h);
  return h;
}
