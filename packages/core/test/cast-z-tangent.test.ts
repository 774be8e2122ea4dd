import { describe, expect, it } from 'vitest';
import { castZTangent, driftsAway, RISEN_SKIN } from '../src/mapping/cast-z-tangent.ts';
import { createBruteForceSurface } from '../src/index.ts';

describe('castZTangent keeps the new X, Y', () => {
  // A wall x = 0.012 facing +X, and a joint at the origin whose normal tilts 37° towards +X: a
  // ray from 4h along −n would meet the wall at (0.012, 0, 0.016), 12 mm from the joint's X, Y —
  // another part of the face.
  const wall = createBruteForceSurface([0.012, -1, -1, 0.012, 1, -1, 0.012, 1, 1, 0.012, -1, 1], [0, 1, 2, 0, 2, 3]);
  const frame = { normal: [0.6, 0, 0.8] as [number, number, number], offset: 0, height: 0.01, depthZ: -0.001, rest: [0, 0, 0] as [number, number, number] };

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

describe('castZTangent with a rising slide gap (Canvas.slideGap): a closed lid stands off the eyeball', () => {
  // Skin: the plane z = 0 with normal +Z; an "eyeball" plane z = -0.0005 just under it, facing +Z.
  const skin = createBruteForceSurface([-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0], [0, 1, 2, 0, 2, 3]);
  const eye = createBruteForceSurface([-1, -1, -0.0005, 1, -1, -0.0005, 1, 1, -0.0005, -1, 1, -0.0005], [0, 1, 2, 0, 2, 3]);
  const frame = { normal: [0, 0, 1] as [number, number, number], offset: 0, height: 0.01, depthZ: 0, rest: [0, 0, 0] as [number, number, number] };
  const slide = { meshes: [eye], gap: 0.0008, maxGap: 0.0025 };

  it('at rest nothing changes (the rise is 0): the joint is on the skin', () => {
    const out = new Float64Array(3);
    expect(castZTangent([0, 0, 0], frame, skin, out, 0, slide)).toBe(0);
    expect([...out]).toEqual([0, 0, 0]);
  });

  it('moved 4 mm: a quarter of it (1 mm) above the eyeball, 0.5 mm out of the skin; moved 20 mm: capped at 2.5 mm', () => {
    const out = new Float64Array(3);
    expect(castZTangent([0, -0.004, 0], frame, skin, out, 0, slide)).toBe(1);
    expect(out[0]).toBe(0);
    expect(out[1]).toBeCloseTo(-0.004, 15);
    expect(out[2]).toBeCloseTo(-0.0005 + 0.001, 12);
    expect(castZTangent([0, -0.02, 0], frame, skin, out, 0, slide)).toBe(1);
    expect(out[2]).toBeCloseTo(-0.0005 + 0.0025, 12);
  });

  it('moved 1 mm: 0.25 mm above the eyeball is still under the skin, so the skin wins', () => {
    const out = new Float64Array(3);
    expect(castZTangent([0.001, 0, 0], frame, skin, out, 0, slide)).toBe(0);
    expect(out[2]).toBeCloseTo(0, 15);
  });

  it('without slideGap (maxGap = gap) the skin point is kept however far the joint moved', () => {
    const out = new Float64Array(3);
    expect(castZTangent([0, -0.02, 0], frame, skin, out, 0, { meshes: [eye], gap: 0.0008, maxGap: 0.0008 })).toBe(0);
    expect(out[2]).toBeCloseTo(0, 15);
  });
});

describe('castZTangent where the skin rose over p_aux: the retry, not the eyeball behind', () => {
  // Skin: flat (z = 0) for y < 0, then a ramp z = 0.8·y (a lid raised toward the brow's bulge);
  // an eyeball plane z = −0.003 under it, a slide mesh of the canvas. The joint rests at the origin.
  const skin = createBruteForceSurface(
    [-1, -1, 0, 1, -1, 0, 1, 0, 0, -1, 0, 0, 1, 0.05, 0.04, -1, 0.05, 0.04],
    [0, 1, 2, 0, 2, 3, 3, 2, 4, 3, 4, 5],
  );
  const eye = createBruteForceSurface([-1, -1, -0.003, 1, -1, -0.003, 1, 1, -0.003, -1, 1, -0.003], [0, 1, 2, 0, 2, 3]);
  const frame = { normal: [0, 0, 1] as [number, number, number], offset: 0, height: 0.005, depthZ: 0, rest: [0, 0, 0] as [number, number, number] };
  const slide = { meshes: [eye], gap: 0.0008, maxGap: 0.0025 };

  it('skin 1 mm over p_aux (at y = 7.5 mm the ramp is at z = 6 mm, p_aux at 5 mm): the joint stays on the skin, X, Y kept', () => {
    expect(RISEN_SKIN * frame.height).toBeGreaterThan(0.001);
    const out = new Float64Array(3);
    expect(castZTangent([0, 0.0075, 0], frame, skin, out, 0, slide)).toBe(0);
    expect(out[0]).toBe(0);
    expect(out[1]).toBe(0.0075);
    expect(out[2]).toBeCloseTo(0.006, 12);
  });

  it('skin far in front of p_aux (at y = 10 mm the ramp is 3 mm over it, beyond RISEN_SKIN · h): the opening rule stands and the eyeball catches the joint', () => {
    const out = new Float64Array(3);
    expect(castZTangent([0, 0.01, 0], frame, skin, out, 0, slide)).toBe(1);
    expect(out[2]).toBeLessThan(0);
  });
});
