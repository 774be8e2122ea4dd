import { describe, expect, it } from 'vitest';
import { castZTangent, driftsAway } from '../src/mapping/cast-z-tangent.ts';
import { createBruteForceSurface } from '../src/index.ts';

describe('castZTangent keeps the new X, Y', () => {
  // A wall x = 0.012 facing +X, and a joint at the origin whose normal tilts 37° towards +X: a
  // ray from 4h along −n would meet the wall at (0.012, 0, 0.016), 12 mm from the joint's X, Y —
  // another part of the face.
  const wall = createBruteForceSurface([0.012, -1, -1, 0.012, 1, -1, 0.012, 1, 1, 0.012, -1, 1], [0, 1, 2, 0, 2, 3]);
  const frame = { normal: [0.6, 0, 0.8] as [number, number, number], offset: 0, height: 0.01, depthZ: -0.001 };

  it('nothing under the new X, Y: the joint stays at j1 (−1), the tilted ray finds nothing to drift to', () => {
    const out = new Float64Array(3);
    expect(castZTangent([0, 0, 0], frame, wall, out)).toBe(-1);
    expect([...out]).toEqual([0, 0, 0]);
  });

  it('skin risen above p_aux (a plane z = 0.02): the retry looks down −Z and keeps X, Y and the rest depth along Z', () => {
    const risen = createBruteForceSurface([-1, -1, 0.02, 1, -1, 0.02, 1, 1, 0.02, -1, 1, 0.02], [0, 1, 2, 0, 2, 3]);
    const out = new Float64Array(3);
    expect(castZTangent([0.003, -0.002, 0], frame, risen, out)).toBe(0);
    expect(out[0]).toBe(0.003);
    expect(out[1]).toBe(-0.002);
    expect(out[2]).toBeCloseTo(0.019, 12);
  });

  it('driftsAway measures X, Y only', () => {
    const h5 = { ...frame, height: 0.005 };
    expect(driftsAway([0.003, 0.004, 9], [0, 0, 0], h5)).toBe(false);
    expect(driftsAway([0.003, 0.0041, 0], [0, 0, 0], h5)).toBe(true);
  });
});
