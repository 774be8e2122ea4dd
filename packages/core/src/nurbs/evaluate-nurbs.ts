import { basisFunctions, findSpan } from './interpolate-nurbs.ts';
import type { NurbsCurve } from './nurbs-curve.ts';

const basis = new Float64Array(8);

/** Point of the curve at parameter u ∈ [0, 1] (clamped), written into out[offset], out[offset+1]. */
export function evaluateNurbs(curve: NurbsCurve, u: number, out: Float64Array | number[], offset = 0): void {
  const { degree: p, knots, controlPoints: cp, weights } = curve;
  const uu = u < 0 ? 0 : u > 1 ? 1 : u;
  const span = findSpan(cp.length - 1, p, uu, knots);
  basisFunctions(span, uu, p, knots, basis);
  let x = 0;
  let y = 0;
  let w = 0;
  for (let j = 0; j <= p; j++) {
    const i = span - p + j;
    const b = basis[j] * weights[i];
    x += b * cp[i][0];
    y += b * cp[i][1];
    w += b;
  }
  out[offset] = x / w;
  out[offset + 1] = y / w;
}

/** count ≥ 2 points evenly spaced in parameter, flat x,y: the polyline to draw the curve. */
export function sampleNurbs(curve: NurbsCurve, count = 64): Float64Array {
  const n = Math.max(2, Math.floor(count));
  const out = new Float64Array(2 * n);
  for (let i = 0; i < n; i++) evaluateNurbs(curve, i / (n - 1), out, 2 * i);
  return out;
}
