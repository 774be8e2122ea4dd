import { describe, expect, it } from 'vitest';
import { createBruteForceSurface, createSolver, parseSetup } from '../src/index.ts';
import { sphereMesh } from './sphere-mesh.ts';

/** A flat skin (z = 0) with a rectangular eye opening |x| < 0.015, |y| < 0.01, as quads. */
function skinWithHole() {
  const positions: number[] = [];
  const index: number[] = [];
  const xs = [-0.05, -0.015, 0.015, 0.05];
  const ys = [-0.05, -0.01, 0.01, 0.05];
  for (const y of ys) for (const x of xs) positions.push(x, y, 0);
  for (let r = 0; r < 3; r++) {
    for (let c = 0; c < 3; c++) {
      if (r === 1 && c === 1) continue; // the opening
      const a = r * 4 + c;
      index.push(a, a + 1, a + 5, a, a + 5, a + 4);
    }
  }
  return createBruteForceSurface(positions, index);
}

describe('Z-tangent over an opening slides over the collider', () => {
  const eyeMesh = sphereMesh(0.012, [0, 0, -0.006], 24, 48); // bulges 6 mm through the opening
  const eye = createBruteForceSurface(eyeMesh.positions, eyeMesh.index, eyeMesh.normals);
  const setup = parseSetup(`<sketchExpressSetup version="1">
    <canvas id="lid" width="100" height="100" dx="0.001" dy="0.03" z="tangent" collisionDistance="0.0008" rayHeight="0.004"><joint name="lid"/><collider mesh="eye"/></canvas>
  </sketchExpressSetup>`);
  const rest = { lid: [0, 0.012, 0] }; // on the skin just above the opening

  it('a lid drawn down glides over the eyeball a collision distance above it, never inside', () => {
    const solver = createSolver({ setup, restJoints: rest, skin: skinWithHole(), colliders: { eye } });
    const depths: number[] = [];
    for (let v = 0; v <= 60; v += 5) {
      solver.setEditPoints('lid', [50, v + 40]); // from rest (v = 40 px is about the rest height) downward
      solver.solve();
      const [x, y, z] = solver.getJointPosition('lid');
      const fromCentre = Math.hypot(x, y, z + 0.006);
      expect(fromCentre).toBeGreaterThan(0.012 * Math.cos(Math.PI / 24) - 1e-9);
      if (Math.abs(y) < 0.009) depths.push(z);
    }
    // Over the opening the lid rides on the sphere: in front of the skin plane, not at rest depth.
    expect(depths.length).toBeGreaterThan(2);
    for (const z of depths) expect(z).toBeGreaterThan(0.002);
    // and it got across: the last position is below the opening's centre line
    expect(solver.getJointPosition('lid')[1]).toBeLessThan(0);
  });
});
