import { describe, expect, it } from 'vitest';
import { castZTangent, driftsAway } from '../src/mapping/cast-z-tangent.ts';
import { createBruteForceSurface } from '../src/index.ts';

describe('castZTangent keeps the new X, Y', () => {
  // A wall x = 0.012 facing +X, and a joint at the origin whose normal tilts 37° towards +X:
  // the first ray (from h = 10 mm) leaves the wall behind; the retry from 4h along −n meets the
  // wall at (0.012, 0, 0.016), 12 mm from the joint's X, Y — another part of the face.
  const wall = createBruteForceSurface([0.012, -1, -1, 0.012, 1, -1, 0.012, 1, 1, 0.012, -1, 1], [0, 1, 2, 0, 2, 3]);
  const frame = { normal: [0.6, 0, 0.8] as [number, number, number], offset: 0, height: 0.01 };

  it('a hit more than h from the new X, Y is a miss: the joint stays at j1 (−1)', () => {
    const out = new Float64Array(3);
    expect(castZTangent([0, 0, 0], frame, wall, out)).toBe(-1);
    expect([...out]).toEqual([0, 0, 0]);
  });

  it('with a larger h the same hit is within reach and taken (0)', () => {
    const out = new Float64Array(3);
    expect(castZTangent([0, 0, 0], { ...frame, height: 0.013 }, wall, out)).toBe(0);
    expect(out[0]).toBeCloseTo(0.012, 12);
  });

  it('driftsAway measures X, Y only', () => {
    expect(driftsAway([0.003, 0.004, 9], [0, 0, 0], 0.005)).toBe(false);
    expect(driftsAway([0.003, 0.0041, 0], [0, 0, 0], 0.005)).toBe(true);
  });
});
