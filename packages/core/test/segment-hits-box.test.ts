import { describe, expect, it } from 'vitest';
import fc from 'fast-check';
import { computeBounds, createBruteForceSurface, createHit, createRay, segmentHitsBox, setRay } from '../src/index.ts';
import { sphereMesh } from './sphere-mesh.ts';

const box = { min: [0, 0, 0], max: [1, 1, 1] };
const ray = (o: number[], d: number[], far: number, near = 0) => setRay(createRay(), o, d, near, far);

describe('segmentHitsBox', () => {
  it('worked examples', () => {
    expect(segmentHitsBox(ray([-1, 0.5, 0.5], [1, 0, 0], 2), box, 0)).toBe(true);
    expect(segmentHitsBox(ray([-1, 0.5, 0.5], [1, 0, 0], 0.9), box, 0)).toBe(false); // stops short
    expect(segmentHitsBox(ray([-1, 0.5, 0.5], [1, 0, 0], 0.9), box, 0.2)).toBe(true); // margin reaches
    expect(segmentHitsBox(ray([-1, 2, 0.5], [1, 0, 0], 5), box, 0)).toBe(false); // parallel, outside the slab
    expect(segmentHitsBox(ray([0.5, 0.5, 0.5], [0, 0, 1], 0), box, 0)).toBe(true); // inside
    expect(segmentHitsBox(ray([-1, 0.5, 0.5], [1, 0, 0], 5, 2.1), box, 0)).toBe(false); // near starts past the box
    expect(segmentHitsBox(ray([-1, 0.5, 0.5], [1, 0, 0], 5, 1.9), box, 0)).toBe(true); // near inside it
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
          const r = setRay(createRay(), o, dir, 0, len);
          if (surface.raycast(r, hit)) expect(segmentHitsBox(r, bounds, 0)).toBe(true);
        },
      ),
      { seed: 5, numRuns: 500 },
    );
  });
});
