// The kernels the character tests rely on must themselves be able to fail.
import { describe, expect, it } from 'vitest';
import { closestPointOnTriangle, flippedTriangles, skinTranslate, triangleGradient, triangleGradientVector } from '../lib/geometry.js';

describe('closestPointOnTriangle', () => {
  const a = [0, 0, 0], b = [1, 0, 0], c = [0, 1, 0];
  const near = (p: number[], q: number[]) => p.forEach((v, k) => expect(v).toBeCloseTo(q[k], 12));
  it('projects onto the face, an edge and a vertex', () => {
    near(closestPointOnTriangle([0.2, 0.2, 5], a, b, c), [0.2, 0.2, 0]);
    near(closestPointOnTriangle([0.5, -1, 0], a, b, c), [0.5, 0, 0]);
    near(closestPointOnTriangle([-1, -1, 1], a, b, c), [0, 0, 0]);
  });
});

describe('triangleGradient', () => {
  it('is |Δw| / distance for a right triangle with w = x', () => {
    const pos = Float64Array.from([0, 0, 0, 0.01, 0, 0, 0, 0.01, 0]);
    expect(triangleGradient(pos, Uint32Array.from([0, 1, 2]), 0, 0, 1, 0)).toBeCloseTo(100, 9);
  });
});

describe('triangleGradientVector', () => {
  const pos = Float64Array.from([0, 0, 0, 0.01, 0, 0, 0, 0.01, 0]);
  const idx = Uint32Array.from([0, 1, 2]);
  it('is (0, 100, 0) per metre for w = y on a 1 cm right triangle, and zero on a degenerate one', () => {
    expect(triangleGradientVector(pos, idx, 0, 0, 0, 1).map((v: number) => +v.toFixed(9))).toEqual([0, 100, 0]);
    expect(triangleGradientVector(Float64Array.from([0, 0, 0, 0.01, 0, 0, 0.02, 0, 0]), idx, 0, 0, 0, 1)).toEqual([0, 0, 0]);
  });
  it('predicts the flip exactly: weights w = y moved by D flip the triangle when 1 + ∇w·D ≤ 0', () => {
    const joints = Uint8Array.from([0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0]);
    const weights = Float32Array.from([1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0]);
    const moved = (dy: number) => flippedTriangles(pos, skinTranslate(pos, joints, weights, new Map([[1, [0, dy, 0]]])), idx);
    expect(moved(-0.0099)).toEqual([]); // 1 + 100 · (−0.0099) = 0.01
    expect(moved(-0.0101)).toEqual([0]); // 1 + 100 · (−0.0101) = −0.01
  });
});

describe('skinTranslate + flippedTriangles (fixture: a 1 cm strip of two triangles)', () => {
  const pos = Float64Array.from([0, 0, 0, 0.01, 0, 0, 0.01, 0.01, 0, 0, 0.01, 0]);
  const idx = Uint32Array.from([0, 1, 2, 0, 2, 3]);
  const joints = Uint8Array.from([0, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0]);
  const weights = Float32Array.from([1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0]);
  it('detects the flip when the right edge passes the left one', () => {
    // joint 1 carries the right edge fully; moving it 15 mm to -X folds the strip over
    const posed = skinTranslate(pos, joints, weights, new Map([[1, [-0.015, 0, 0]]]));
    expect(flippedTriangles(pos, posed, idx)).toEqual([0, 1]);
  });
  it('reports none for a move the strip can absorb', () => {
    const posed = skinTranslate(pos, joints, weights, new Map([[1, [-0.005, 0, 0]]]));
    expect(flippedTriangles(pos, posed, idx)).toEqual([]);
  });
});
