import { describe, expect, it } from 'vitest';
import fc from 'fast-check';
import { computeBounds, createBruteForceSurface, createHit, segmentHitsBox } from '../src/index.ts';
import { sphereMesh } from './sphere-mesh.ts';

const box = { min: [0, 0, 0], max: [1, 1, 1] };

describe('segmentHitsBox', () => {
  it('worked examples', () => {
    expect(segmentHitsBox([-1, 0.5, 0.5], [1, 0, 0], 2, box, 0)).toBe(true);
    expect(segmentHitsBox([-1, 0.5, 0.5], [1, 0, 0], 0.9, box, 0)).toBe(false); // stops short
    expect(segmentHitsBox([-1, 0.5, 0.5], [1, 0, 0], 0.9, box, 0.2)).toBe(true); // margin reaches
    expect(segmentHitsBox([-1, 2, 0.5], [1, 0, 0], 5, box, 0)).toBe(false); // parallel, outside the slab
    expect(segmentHitsBox([0.5, 0.5, 0.5], [0, 0, 1], 0, box, 0)).toBe(true); // inside
  });
  it('oracle (seed 5): never says no when a brute-force ray does hit the sphere', () => {
    const s = sphereMesh(0.5, [0.5, 0.5, 0.5], 12, 24);
    const surface = createBruteForceSurface(s.positions, s.index);
    const bounds = computeBounds(s.positions);
    const hit = createHit();
    fc.assert(
      fc.property(
        fc.tuple(fc.double({ min: -2, max: 3, noNaN: true }), fc.double({ min: -2, max: 3, noNaN: true }), fc.double({ min: -2, max: 3, noNaN: true })),
        fc.tuple(fc.double({ min: -1, max: 1, noNaN: true }), fc.double({ min: -1, max: 1, noNaN: true }), fc.double({ min: -1, max: 1, noNaN: true })),
        fc.double({ min: 0, max: 4, noNaN: true }),
        (o, d, len) => {
          const l = Math.hypot(...d);
          fc.pre(l > 1e-3);
          const dir = d.map((v) => v / l);
          if (surface.raycast(o, dir, 0, len, hit)) expect(segmentHitsBox(o, dir, len, bounds, 0)).toBe(true);
        },
      ),
      { seed: 5, numRuns: 500 },
    );
  });
});
