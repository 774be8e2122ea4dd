import { describe, expect, it } from 'vitest';
import fc from 'fast-check';
import { keepSide } from '../src/ui/keep-side.ts';

describe('keepSide (dragging one of two edit points)', () => {
  it('leaves a point on its own side alone', () => {
    const p = Float64Array.from([30, 50, 100, 50]);
    keepSide(p, 0, [10, 50, 100, 50], 8);
    expect([...p]).toEqual([30, 50, 100, 50]);
  });

  it('stops the first point a margin before the second, along the line as pressed (a worked example)', () => {
    // pressed (10,50)–(100,50); dragged to (120, 70): 20 px past the other point, held at x = 92
    const p = Float64Array.from([120, 70, 100, 50]);
    keepSide(p, 0, [10, 50, 100, 50], 8);
    expect(p[0]).toBeCloseTo(92, 12);
    expect(p[1]).toBeCloseTo(70, 12); // across the line it moves freely
    expect([p[2], p[3]]).toEqual([100, 50]);
  });

  it('stops the second point a margin after the first on a slanted pair', () => {
    // pressed (0,0)–(30,40) (length 50); the second dragged onto the first
    const p = Float64Array.from([0, 0, 0, 0]);
    keepSide(p, 1, [0, 0, 30, 40], 5);
    expect(p[2]).toBeCloseTo(3, 12);
    expect(p[3]).toBeCloseTo(4, 12);
  });

  it('never lets the dragged point end behind the other one (seeded)', () => {
    const xy = fc.double({ min: -500, max: 500, noNaN: true });
    fc.assert(fc.property(xy, xy, xy, xy, xy, xy, fc.constantFrom(0 as const, 1 as const), fc.double({ min: 0, max: 20, noNaN: true }),
      (ax, ay, bx, by, px, py, index, margin) => {
        fc.pre(Math.hypot(bx - ax, by - ay) > 1e-3);
        const pressed = [ax, ay, bx, by];
        const p = Float64Array.from(pressed);
        p[2 * index] = px;
        p[2 * index + 1] = py;
        keepSide(p, index, pressed, margin);
        const len = Math.hypot(bx - ax, by - ay);
        const along = ((p[2] - p[0]) * (bx - ax) + (p[3] - p[1]) * (by - ay)) / len;
        expect(along).toBeGreaterThanOrEqual(margin - 1e-6);
      }), { seed: 20261223, numRuns: 500 });
  });
});
