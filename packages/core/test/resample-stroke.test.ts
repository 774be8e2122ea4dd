import { describe, expect, it } from 'vitest';
import fc from 'fast-check';
import { repairStroke, resampleStroke, SketchExpressError } from '../src/index.ts';

const pts = (...p: number[][]) => p.flat();

describe('resampleStroke, index mode (paper Eq. 1)', () => {
  it('picks samples by index: n = 5, t = 3 → S(0), S(2), S(4)', () => {
    const s = pts([0, 0], [1, 10], [2, 20], [3, 30], [4, 40]);
    expect(Array.from(resampleStroke(s, 3, 'index'))).toEqual([0, 0, 2, 20, 4, 40]);
  });
  it('interpolates a fractional index linearly: n = 4, t = 3 → S(1.5) between S(1) and S(2)', () => {
    const s = pts([0, 0], [10, 0], [20, 100], [30, 100]);
    expect(Array.from(resampleStroke(s, 3, 'index'))).toEqual([0, 0, 15, 50, 30, 100]);
  });
  it('n = 2, t = 5 works (Eq. 1 without n > t): evenly along the one segment', () => {
    expect(Array.from(resampleStroke(pts([0, 0], [8, 4]), 5))).toEqual([0, 0, 2, 1, 4, 2, 6, 3, 8, 4]);
  });
  it('t = 1 takes S((n−1)/2)', () => {
    expect(Array.from(resampleStroke(pts([0, 0], [10, 0], [20, 6]), 1, 'index'))).toEqual([10, 0]);
    expect(Array.from(resampleStroke(pts([0, 0], [10, 0], [20, 6], [30, 6]), 1, 'index'))).toEqual([15, 3]);
  });
  it('follows drawing speed: crowded samples pull edit points toward them', () => {
    // Slow start (many samples near x = 0), fast end.
    const s = pts([0, 0], [1, 0], [2, 0], [3, 0], [100, 0]);
    expect(resampleStroke(s, 3, 'index')[2]).toBe(2);
    expect(resampleStroke(s, 3, 'arclength')[2]).toBeCloseTo(50, 12);
  });
});

describe('resampleStroke, arclength mode', () => {
  it('spaces edit points evenly along the length', () => {
    const s = pts([0, 0], [30, 0], [30, 10]); // length 40
    expect(Array.from(resampleStroke(s, 5, 'arclength'))).toEqual([0, 0, 10, 0, 20, 0, 30, 0, 30, 10]);
  });
  it('t = 1 takes the point at half the length', () => {
    expect(Array.from(resampleStroke(pts([0, 0], [30, 0], [30, 10]), 1, 'arclength'))).toEqual([20, 0]);
  });
  it('a zero-length stroke gives its point everywhere', () => {
    expect(Array.from(resampleStroke(pts([5, 5], [5, 5], [5, 5]), 3, 'arclength'))).toEqual([5, 5, 5, 5, 5, 5]);
  });
});

describe('resampleStroke, errors', () => {
  it('one point is an error that says so', () => {
    expect(() => resampleStroke([1, 2], 3)).toThrow(/at least 2 points, got 1/);
    expect(() => resampleStroke([], 3)).toThrow(SketchExpressError);
  });
  it('t must be a positive integer', () => {
    expect(() => resampleStroke([0, 0, 1, 1], 0)).toThrow(/positive integer, got 0/);
    expect(() => resampleStroke([0, 0, 1, 1], 2.5)).toThrow(/positive integer/);
  });
  it('unknown mode is named', () => {
    expect(() => resampleStroke([0, 0, 1, 1], 2, 'speed' as never)).toThrow(/unknown mode "speed"/);
  });
});

const strokeArb = fc
  .array(fc.tuple(fc.double({ min: -1e3, max: 1e3, noNaN: true }), fc.double({ min: -1e3, max: 1e3, noNaN: true })), { minLength: 2, maxLength: 60 })
  .map((a) => a.flat());

describe('resampleStroke properties (seed 20261214)', () => {
  for (const mode of ['index', 'arclength'] as const) {
    it(`${mode}: t edit points, ends on the stroke's ends, all finite`, () => {
      fc.assert(
        fc.property(strokeArb, fc.integer({ min: 2, max: 40 }), (s, t) => {
          const ep = resampleStroke(s, t, mode);
          const n = s.length / 2;
          expect(ep.length).toBe(2 * t);
          expect(ep.every(Number.isFinite)).toBe(true);
          expect(ep[0]).toBe(s[0]);
          expect(ep[1]).toBe(s[1]);
          expect(ep[2 * t - 2]).toBeCloseTo(s[2 * n - 2], 9);
          expect(ep[2 * t - 1]).toBeCloseTo(s[2 * n - 1], 9);
        }),
        { seed: 20261214, numRuns: 300 },
      );
    });
  }
});

describe('repairStroke', () => {
  it('reverses a stroke drawn right to left', () => {
    const r = repairStroke(pts([90, 10], [50, 20], [10, 30]), 100, 100);
    expect(r.reversed).toBe(true);
    expect(Array.from(r.points)).toEqual([10, 30, 50, 20, 90, 10]);
  });
  it('keeps a vertical stroke as drawn', () => {
    const r = repairStroke(pts([50, 90], [50.5, 10]), 100, 100);
    expect(r.reversed).toBe(false);
  });
  it('clamps points outside the canvas onto its border', () => {
    const r = repairStroke(pts([-20, 50], [50, 150], [130, -5]), 100, 100);
    expect(r.clamped).toBe(3);
    expect(Array.from(r.points)).toEqual([0, 50, 50, 100, 100, 0]);
  });
  it('drops non-finite points and refuses fewer than 2 usable ones', () => {
    const r = repairStroke([0, 0, NaN, 5, 10, 10], 100, 100);
    expect(r.dropped).toBe(1);
    expect(r.count).toBe(2);
    expect(() => repairStroke([5, 5, Infinity, 1], 100, 100, 'stroke on "nose"')).toThrow(/stroke on "nose": needs at least 2 points.*1 dropped/);
  });
});
