/**
 * The complex roots of the monic polynomial z^p + c[1] z^(p−1) + … + c[p] (c[0] is taken as 1), by
 * the Durand–Kerner (Weierstrass) iteration: every root estimate moves by P(z_k) / Π_{j≠k}(z_k − z_j)
 * until no step exceeds `tolerance` or `maxIterations` pass. Writes the roots to `re` and `im`
 * (p values each) and returns the number of iterations. Meant for LPC polynomials of degree ≤ ~30,
 * whose roots lie inside the unit circle: the estimates start on a circle of radius 0.9 at angles
 * off the real axis (the classic start, which no root of a real polynomial keeps symmetric).
 * Twenty lines, so the pure core needs no linear-algebra dependency (the alternative: the
 * eigenvalues of the companion matrix).
 */
export function findPolynomialRoots(
  c: ArrayLike<number>,
  p: number,
  re: Float64Array,
  im: Float64Array,
  tolerance = 1e-12,
  maxIterations = 500,
): number {
  for (let k = 0; k < p; k++) {
    const angle = (2 * Math.PI * k) / p + 0.4;
    re[k] = 0.9 * Math.cos(angle);
    im[k] = 0.9 * Math.sin(angle);
  }
  let it = 0;
  while (it < maxIterations) {
    it++;
    let worst = 0;
    for (let k = 0; k < p; k++) {
      const zr = re[k];
      const zi = im[k];
      // P(z) by Horner
      let pr = 1;
      let pi = 0;
      for (let j = 1; j <= p; j++) {
        const t = pr * zr - pi * zi + c[j];
        pi = pr * zi + pi * zr;
        pr = t;
      }
      // Π (z − z_j), j ≠ k
      let qr = 1;
      let qi = 0;
      for (let j = 0; j < p; j++) {
        if (j === k) continue;
        const dr = zr - re[j];
        const di = zi - im[j];
        const t = qr * dr - qi * di;
        qi = qr * di + qi * dr;
        qr = t;
      }
      const q2 = qr * qr + qi * qi;
      if (!(q2 > 0)) {
        // two estimates met: nudge one apart and sweep again
        re[k] += 1e-7;
        worst = Infinity;
        continue;
      }
      const sr = (pr * qr + pi * qi) / q2;
      const si = (pi * qr - pr * qi) / q2;
      re[k] = zr - sr;
      im[k] = zi - si;
      worst = Math.max(worst, Math.abs(sr) + Math.abs(si));
    }
    if (worst < tolerance) break;
  }
  return it;
}
