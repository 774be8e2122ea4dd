import { describe, expect, it } from 'vitest';
import fc from 'fast-check';
import { clampJointToCurveSide, clampToCurveSide, createBruteForceSurface, createSolver, curveHeightAt, parseSetup, serializeSetup } from '../src/index.ts';
import { sphereMesh } from './sphere-mesh.ts';

describe('curveHeightAt / clampToCurveSide', () => {
  const pos = [0, 0, 0, 1, 1, 0, 2, 0, 0];
  it('interpolates the polyline, holds its end heights for a quarter of its width, and is NaN beyond', () => {
    expect(curveHeightAt(pos, [0, 1, 2], 0.5)).toBe(0.5);
    expect(curveHeightAt(pos, [0, 1, 2], 1.5)).toBe(0.5);
    expect(curveHeightAt([0, 2, 0, 1, 1, 0, 2, 3, 0], [0, 1, 2], 2.4)).toBe(3); // within 0.5 of the right end
    expect(curveHeightAt([0, 2, 0, 1, 1, 0, 2, 3, 0], [0, 1, 2], -0.5)).toBe(2);
    expect(curveHeightAt(pos, [0, 1, 2], 2.6)).toBeNaN();
    expect(curveHeightAt(pos, [0, 1, 2], 3)).toBeNaN();
  });
  it('a curve of one joint (a lid with one bone) holds its height `reach` to either side; without reach only at its x', () => {
    const one = [0.3, 1, 0];
    expect(curveHeightAt(one, [0], 0.3)).toBe(1);
    expect(curveHeightAt(one, [0], 0.31)).toBeNaN();
    expect(curveHeightAt(one, [0], 0.31, 0.05)).toBe(1);
    expect(curveHeightAt(one, [0], 0.25, 0.05)).toBe(1);
    expect(curveHeightAt(one, [0], 0.36, 0.05)).toBeNaN();
    // a wide curve keeps its quarter-width margin when reach is less
    expect(curveHeightAt(pos, [0, 1, 2], 2.4, 0.1)).toBe(0);
    expect(curveHeightAt(pos, [0, 1, 2], 2.7, 0.8)).toBe(0);
  });
  it('clamps only joints on the wrong side', () => {
    expect(clampToCurveSide(pos, [0, 1, 2], 1, 2, -1, 0.1)).toBe(0.9); // below the curve: at most 1 − gap
    expect(clampToCurveSide(pos, [0, 1, 2], 1, 0.5, -1, 0.1)).toBe(0.5);
    expect(clampToCurveSide(pos, [0, 1, 2], 1, 0.5, 1, 0.1)).toBe(1.1);
    expect(clampToCurveSide(pos, [0, 1, 2], 5, 9, -1, 0.1)).toBe(9); // far outside: free
  });
  it('clampJointToCurveSide (the in-place per-event form) gives clampToCurveSide for a joint, seed 31', () => {
    fc.assert(
      fc.property(
        fc.array(fc.double({ min: -1, max: 1, noNaN: true }), { minLength: 12, maxLength: 12 }),
        fc.double({ min: -1.5, max: 1.5, noNaN: true }),
        fc.double({ min: -1.5, max: 1.5, noNaN: true }),
        fc.constantFrom(-1, 0, 1),
        fc.double({ min: 0, max: 0.2, noNaN: true }),
        (curve, x, y, side, gap) => {
          // Joints 0..3 are the other canvas's curve (x, y from the draw; z = 0); joint 4 is clamped.
          const positions = new Float64Array(15);
          for (let i = 0; i < 4; i++) {
            positions[3 * i] = curve[3 * i];
            positions[3 * i + 1] = curve[3 * i + 1];
          }
          positions[12] = x;
          positions[13] = y;
          positions[14] = 0.25;
          const order = [0, 1, 2, 3].sort((a, b) => positions[3 * a] - positions[3 * b]);
          const expected = clampToCurveSide(positions, order, x, y, side, gap);
          const moved = clampJointToCurveSide(positions, order, 4, side, { distance: gap });
          expect(positions[13]).toBe(expected);
          expect(moved).toBe(expected !== y);
          expect([positions[12], positions[14]]).toEqual([x, 0.25]);
        },
      ),
      { seed: 31, numRuns: 400 },
    );
  });
});

describe('setup stopAt: lips never cross', () => {
  const R = 0.1;
  const head = sphereMesh(R);
  const skin = createBruteForceSurface(head.positions, head.index, head.normals);
  const on = (x: number, y: number): [number, number, number] => [x, y, Math.sqrt(R * R - x * x - y * y)];
  const xml = `<sketchExpressSetup version="1">
    <canvas id="upperLip" width="300" height="100" dx="0.01" dy="0.01" z="none"><joint name="u0"/><joint name="u1"/><joint name="u2"/></canvas>
    <canvas id="lowerLip" width="300" height="100" dx="0.01" dy="0.02" z="none" collisionDistance="0.001" stopAt="upperLip"><joint name="l0"/><joint name="l1"/></canvas>
  </sketchExpressSetup>`;
  const setup = parseSetup(xml);
  const rest = { u0: on(-0.03, 0), u1: on(0, 0.004), u2: on(0.03, 0), l0: on(-0.015, -0.006), l1: on(0.015, -0.006) };

  it('round-trips through the XML and refuses a bad reference', () => {
    expect(parseSetup(serializeSetup(setup))).toEqual(setup);
    expect(() => parseSetup(xml.replace('stopAt="upperLip"', 'stopAt="nose"'))).toThrow(/stopAt="nose" must name another canvas/);
  });

  it('the lower lip drawn far up stops a collision distance under the posed upper lip, and is free again when drawn back', () => {
    const solver = createSolver({ setup, restJoints: rest, skin });
    solver.setStroke('lowerLip', [0, 0, 300, 0]); // top of the window: 2 cm up
    solver.solve();
    const upperAt = (x: number) => curveHeightAt(solver.positions, [0, 1, 2], x);
    for (const name of ['l0', 'l1']) {
      const [x, y] = solver.getJointPosition(name);
      expect(y).toBeCloseTo(upperAt(x) - 0.001, 9);
      expect(solver.collided[solver.jointIndex(name)]).toBe(1);
    }
    solver.setStroke('lowerLip', [0, 100, 300, 100]); // bottom: away from the upper lip
    solver.solve();
    expect(solver.collided[solver.jointIndex('l0')]).toBe(0);
    expect(solver.getJointPosition('l0')[1]).toBeLessThan(rest.l0[1]);
  });

  it('drawing the upper lip down pushes the resting lower lip, and collisions off lets them cross', () => {
    const solver = createSolver({ setup, restJoints: rest, skin });
    solver.setStroke('upperLip', [0, 100, 300, 100]);
    solver.solve();
    const l1 = solver.getJointPosition('l1');
    expect(l1[1]).toBeLessThan(rest.l1[1]);
    solver.setCanvasOptions('lowerLip', { collisions: false });
    solver.solve();
    expect(solver.getJointPosition('l1')[1]).toBe(rest.l1[1]);
  });

  it('property (seed 61): whatever both strokes, lower-lip joints stay under the upper lip', () => {
    const solver = createSolver({ setup, restJoints: rest, skin });
    const stroke = fc.array(fc.tuple(fc.integer({ min: 0, max: 300 }), fc.integer({ min: 0, max: 100 })), { minLength: 2, maxLength: 8 });
    fc.assert(
      fc.property(stroke, stroke, (a, b) => {
        solver.setStroke('upperLip', a.flat());
        solver.setStroke('lowerLip', b.flat());
        solver.solve();
        for (const name of ['l0', 'l1']) {
          const [x, y] = solver.getJointPosition(name);
          const c = curveHeightAt(solver.positions, [0, 1, 2], x);
          if (!Number.isNaN(c)) expect(y).toBeLessThanOrEqual(c - 0.001 + 1e-12);
        }
      }),
      { seed: 61, numRuns: 300 },
    );
  });

  it('oracle (seed 62): moving only the upper lip re-applies the stop to the lower lip without re-solving it, with the same result as a fresh solve', () => {
    const tangent = parseSetup(xml.replaceAll('z="none"', 'z="tangent"'));
    const solver = createSolver({ setup: tangent, restJoints: rest, skin });
    const stroke = fc.array(fc.tuple(fc.integer({ min: 0, max: 300 }), fc.integer({ min: 0, max: 100 })), { minLength: 2, maxLength: 8 });
    const edit = fc.tuple(fc.constantFrom('upperLip', 'lowerLip'), stroke);
    fc.assert(
      fc.property(fc.array(edit, { minLength: 1, maxLength: 6 }), (edits) => {
        solver.reset();
        solver.solve(); // both canvases at rest, nothing dirty
        const last: Record<string, number[]> = {};
        for (const [id, pts] of edits) {
          solver.setStroke(id, pts.flat());
          last[id] = pts.flat();
          const solved = solver.solve();
          expect(solved).toBe(1); // only the canvas drawn on
          const fresh = createSolver({ setup: tangent, restJoints: rest, skin });
          for (const [k, v] of Object.entries(last)) fresh.setStroke(k, v);
          fresh.solve();
          expect(Array.from(solver.positions)).toEqual(Array.from(fresh.positions));
          expect(Array.from(solver.collided)).toEqual(Array.from(fresh.collided));
        }
      }),
      { seed: 62, numRuns: 60 },
    );
  });
});
