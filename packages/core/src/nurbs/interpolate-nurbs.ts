import { SketchExpressError } from '../errors.ts';
import type { NurbsCurve } from './nurbs-curve.ts';

/**
 * Global curve interpolation (Piegl & Tiller, The NURBS Book, §9.2.1): a clamped B-spline of
 * degree min(3, t−1) passing through the t edit points (flat x,y), with chord-length parameters
 * and averaged knots. Coincident edit points would make the system singular, so when any
 * chord is shorter than 1e-9 of the total the parameters fall back to uniform spacing.
 * Moving one edit point reshapes the curve around it and keeps it through every edit point.
 */
export function interpolateNurbs(editPoints: ArrayLike<number>): NurbsCurve {
  const t = editPoints.length >> 1;
  if (t < 1 || editPoints.length % 2 !== 0) {
    throw new SketchExpressError(`interpolateNurbs: needs at least 1 edit point as flat x,y pairs, got ${editPoints.length} numbers`);
  }
  for (let i = 0; i < editPoints.length; i++) {
    if (!Number.isFinite(editPoints[i])) {
      throw new SketchExpressError(`interpolateNurbs: edit point ${i >> 1} has a non-finite coordinate (${editPoints[i]})`);
    }
  }
  if (t === 1) {
    const p: [number, number] = [editPoints[0], editPoints[1]];
    return { degree: 0, knots: [0, 1], controlPoints: [p], weights: [1], editParams: [0] };
  }
  const p = Math.min(3, t - 1);
  const u = chordParams(editPoints, t);
  const m = t + p + 1;
  const knots = new Array<number>(m).fill(0);
  for (let i = m - p - 1; i < m; i++) knots[i] = 1;
  for (let j = 1; j < t - p; j++) {
    let s = 0;
    for (let i = j; i < j + p; i++) s += u[i];
    knots[j + p] = s / p;
  }
  // Collocation matrix A[k][i] = N_{i,p}(u_k); solve A·P = Q for both coordinates.
  const A: number[][] = [];
  const basis = new Float64Array(p + 1);
  for (let k = 0; k < t; k++) {
    const row = new Array<number>(t).fill(0);
    const span = findSpan(t - 1, p, u[k], knots);
    basisFunctions(span, u[k], p, knots, basis);
    for (let j = 0; j <= p; j++) row[span - p + j] = basis[j];
    A.push(row);
  }
  const bx = new Float64Array(t);
  const by = new Float64Array(t);
  for (let k = 0; k < t; k++) {
    bx[k] = editPoints[2 * k];
    by[k] = editPoints[2 * k + 1];
  }
  solveInPlace(A, bx, by);
  const controlPoints: [number, number][] = [];
  for (let i = 0; i < t; i++) controlPoints.push([bx[i], by[i]]);
  return { degree: p, knots, controlPoints, weights: new Array<number>(t).fill(1), editParams: u };
}

function chordParams(q: ArrayLike<number>, t: number): number[] {
  const d: number[] = [];
  let total = 0;
  for (let k = 1; k < t; k++) {
    const c = Math.hypot(q[2 * k] - q[2 * k - 2], q[2 * k + 1] - q[2 * k - 1]);
    d.push(c);
    total += c;
  }
  const u = new Array<number>(t);
  u[0] = 0;
  u[t - 1] = 1;
  const degenerate = total === 0 || d.some((c) => c < 1e-9 * total);
  let acc = 0;
  for (let k = 1; k < t - 1; k++) {
    acc += d[k - 1];
    u[k] = degenerate ? k / (t - 1) : acc / total;
  }
  return u;
}

/** Knot span index for parameter u (The NURBS Book, A2.1); n = number of control points − 1. */
export function findSpan(n: number, p: number, u: number, knots: ArrayLike<number>): number {
  if (u >= knots[n + 1]) return n;
  if (u <= knots[p]) return p;
  let lo = p;
  let hi = n + 1;
  let mid = (lo + hi) >> 1;
  while (u < knots[mid] || u >= knots[mid + 1]) {
    if (u < knots[mid]) hi = mid;
    else lo = mid;
    mid = (lo + hi) >> 1;
  }
  return mid;
}

const left = new Float64Array(8);
const right = new Float64Array(8);

/** Non-vanishing basis functions N_{span−p..span, p}(u) into out (The NURBS Book, A2.2). */
export function basisFunctions(span: number, u: number, p: number, knots: ArrayLike<number>, out: Float64Array): void {
  out[0] = 1;
  for (let j = 1; j <= p; j++) {
    left[j] = u - knots[span + 1 - j];
    right[j] = knots[span + j] - u;
    let saved = 0;
    for (let r = 0; r < j; r++) {
      const denom = right[r + 1] + left[j - r];
      const temp = denom === 0 ? 0 : out[r] / denom;
      out[r] = saved + right[r + 1] * temp;
      saved = left[j - r] * temp;
    }
    out[j] = saved;
  }
}

/** Gaussian elimination with partial pivoting on a small dense system, two right-hand sides. */
function solveInPlace(A: number[][], bx: Float64Array, by: Float64Array): void {
  const n = A.length;
  for (let c = 0; c < n; c++) {
    let piv = c;
    for (let r = c + 1; r < n; r++) if (Math.abs(A[r][c]) > Math.abs(A[piv][c])) piv = r;
    if (Math.abs(A[piv][c]) < 1e-14) throw new SketchExpressError('interpolateNurbs: singular interpolation system');
    if (piv !== c) {
      [A[piv], A[c]] = [A[c], A[piv]];
      [bx[piv], bx[c]] = [bx[c], bx[piv]];
      [by[piv], by[c]] = [by[c], by[piv]];
    }
    for (let r = c + 1; r < n; r++) {
      const f = A[r][c] / A[c][c];
      if (f === 0) continue;
      for (let k = c; k < n; k++) A[r][k] -= f * A[c][k];
      bx[r] -= f * bx[c];
      by[r] -= f * by[c];
    }
  }
  for (let r = n - 1; r >= 0; r--) {
    let sx = bx[r];
    let sy = by[r];
    for (let k = r + 1; k < n; k++) {
      sx -= A[r][k] * bx[k];
      sy -= A[r][k] * by[k];
    }
    bx[r] = sx / A[r][r];
    by[r] = sy / A[r][r];
  }
}
