import { describe, expect, it } from 'vitest';
import fc from 'fast-check';
import { evaluateNurbs, interpolateNurbs, sampleNurbs } from '../src/index.ts';

describe('interpolateNurbs', () => {
  it('is cubic with a clamped knot vector for 5 edit points, and passes through each', () => {
    const ep = [0, 0, 10, 5, 20, 0, 30, 5, 40, 0];
    const c = interpolateNurbs(ep);
    expect(c.degree).toBe(3);
    expect(c.knots.length).toBe(c.controlPoints.length + c.degree + 1);
    expect(c.knots.slice(0, 4)).toEqual([0, 0, 0, 0]);
    expect(c.knots.slice(-4)).toEqual([1, 1, 1, 1]);
    const out = [0, 0];
    c.editParams.forEach((u, i) => {
      evaluateNurbs(c, u, out);
      expect(out[0]).toBeCloseTo(ep[2 * i], 9);
      expect(out[1]).toBeCloseTo(ep[2 * i + 1], 9);
    });
  });
  it('lowers the degree for fewer than 4 points: 2 points give the straight segment', () => {
    const c = interpolateNurbs([0, 0, 10, 20]);
    expect(c.degree).toBe(1);
    const out = [0, 0];
    evaluateNurbs(c, 0.25, out);
    expect(out).toEqual([2.5, 5]);
    expect(interpolateNurbs([0, 0, 5, 5, 10, 0]).degree).toBe(2);
  });
  it('one edit point is a point', () => {
    const c = interpolateNurbs([3, 4]);
    expect(Array.from(sampleNurbs(c, 3))).toEqual([3, 4, 3, 4, 3, 4]);
  });
  it('coincident edit points do not break it', () => {
    const c = interpolateNurbs([0, 0, 0, 0, 10, 10, 20, 0]);
    expect(sampleNurbs(c, 20).every(Number.isFinite)).toBe(true);
  });
  it('moving one edit point reshapes the curve and keeps it through all edit points', () => {
    const a = [0, 0, 10, 0, 20, 0, 30, 0, 40, 0];
    const b = a.slice();
    b[5] = 15; // lift the middle point
    const ca = interpolateNurbs(a);
    const cb = interpolateNurbs(b);
    const pa = [0, 0];
    const pb = [0, 0];
    evaluateNurbs(ca, 0.5, pa);
    evaluateNurbs(cb, cb.editParams[2], pb);
    expect(pa[1]).toBeCloseTo(0, 12);
    expect(pb[1]).toBeCloseTo(15, 9);
  });
  it('property (seed 7): interpolates random edit points and stays finite', () => {
    fc.assert(
      fc.property(fc.array(fc.tuple(fc.integer({ min: 0, max: 400 }), fc.integer({ min: 0, max: 200 })), { minLength: 1, maxLength: 12 }), (p) => {
        const ep = p.flat();
        const c = interpolateNurbs(ep);
        const out = [0, 0];
        c.editParams.forEach((u, i) => {
          evaluateNurbs(c, u, out);
          expect(Math.abs(out[0] - ep[2 * i])).toBeLessThan(1e-6);
          expect(Math.abs(out[1] - ep[2 * i + 1])).toBeLessThan(1e-6);
        });
        expect(sampleNurbs(c, 33).every(Number.isFinite)).toBe(true);
      }),
      { seed: 7, numRuns: 200 },
    );
  });
});
