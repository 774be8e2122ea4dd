/**
 * Linear prediction (the autocorrelation method): the coefficients a[0] = 1, a[1 … order] of
 * A(z) = 1 + Σ a[k] z^−k that whiten x[0 … n), by the autocorrelation r[0 … order] and the
 * Levinson–Durbin recursion (Makhoul, "Linear prediction: a tutorial review", Proc. IEEE 63(4),
 * 1975). The autocorrelation method keeps 1/A(z) stable: every root of A lies inside the unit
 * circle. Writes `out` (order + 1 values) and returns the prediction error energy; a silent
 * frame (r[0] = 0) gives A(z) = 1 and 0.
 */
export function computeLpc(x: ArrayLike<number>, n: number, order: number, out: Float64Array = new Float64Array(order + 1)): number {
  const r = rScratch.length > order ? rScratch : (rScratch = new Float64Array(order + 1));
  for (let k = 0; k <= order; k++) {
    let s = 0;
    for (let i = k; i < n; i++) s += x[i] * x[i - k];
    r[k] = s;
  }
  out.fill(0, 0, order + 1);
  out[0] = 1;
  if (!(r[0] > 0)) return 0;
  // A −100 dB floor on r[0] (white-noise correction) keeps the recursion well conditioned on pure tones.
  let e = r[0] * (1 + 1e-10);
  for (let i = 1; i <= order; i++) {
    let acc = r[i];
    for (let j = 1; j < i; j++) acc += out[j] * r[i - j];
    const k = -acc / e;
    for (let j = 1, l = i - 1; j <= l; j++, l--) {
      const aj = out[j];
      const al = out[l];
      out[j] = aj + k * al;
      out[l] = al + k * aj;
    }
    out[i] = k;
    e *= 1 - k * k;
    if (!(e > 0)) return 0;
  }
  return e;
}

let rScratch = new Float64Array(32);
