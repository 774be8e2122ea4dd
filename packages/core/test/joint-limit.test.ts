import { describe, expect, it } from 'vitest';
import fc from 'fast-check';
import { createBruteForceSurface, createSolver, keepJointSpacing, LIMIT_GROWTH, limitOffset, limitScale, mirrorCanvas, parseSetup, scaleJointLimit, serializeSetup, SketchExpressError } from '../src/index.ts';
import { sphereMesh } from './sphere-mesh.ts';

const R = 0.1;
const head = sphereMesh(R);
const skin = createBruteForceSurface(head.positions, head.index, head.normals);
const onSphere = (x: number, y: number): [number, number, number] => [x, y, Math.sqrt(R * R - x * x - y * y)];

describe('limitOffset', () => {
  it('a hard limit (soft 0) stops the offset at the bound on each side, and leaves it alone inside', () => {
    expect(limitOffset(0.02, -0.01, 0.005, 0)).toBe(0.005);
    expect(limitOffset(-0.02, -0.01, 0.005, 0)).toBe(-0.01);
    expect(limitOffset(0.004, -0.01, 0.005, 0)).toBe(0.004);
    expect(limitOffset(-0.01, -0.01, 0.005, 0)).toBe(-0.01);
    expect(limitOffset(0, -0.01, 0.005, 0)).toBe(0);
    expect(limitOffset(0.003, -0.01, 0, 0)).toBe(0); // a side with a zero bound does not move at all
  });

  it('a soft limit is the identity up to the knee, then eases exponentially toward the bound', () => {
    // bound 10 mm, soft 0.25: the knee is at 7.5 mm, the last 2.5 mm ease in
    expect(limitOffset(0.007, -0.01, 0.01, 0.25)).toBe(0.007);
    expect(limitOffset(0.01, -0.01, 0.01, 0.25)).toBeCloseTo(0.0075 + 0.0025 * (1 - Math.exp(-1)), 15);
    expect(limitOffset(-0.01, -0.01, 0.01, 0.25)).toBeCloseTo(-(0.0075 + 0.0025 * (1 - Math.exp(-1))), 15);
    expect(limitOffset(1, -0.01, 0.01, 0.25)).toBeCloseTo(0.01, 12);
    // soft 1: the knee is at rest, the whole side eases in
    expect(limitOffset(0.01, -0.01, 0.01, 1)).toBeCloseTo(0.01 * (1 - Math.exp(-1)), 15);
  });

  it('never leaves [lo, hi], keeps the sign, never grows the offset, is monotonic and C¹ at the knee (seeded)', () => {
    // lengths in whole nanometres (model units are metres): real offsets, no denormals
    const nm = (min: number, max: number) => fc.integer({ min, max }).map((v) => v * 1e-9);
    fc.assert(
      fc.property(nm(0, 5e7), nm(0, 5e7), fc.double({ min: 0, max: 1, noNaN: true }), nm(-2e8, 2e8), nm(0, 1e7),
        (a, b, soft, o, step) => {
          const lo = -a;
          const l = limitOffset(o, lo, b, soft);
          expect(l).toBeGreaterThanOrEqual(lo);
          expect(l).toBeLessThanOrEqual(b);
          expect(Math.abs(l)).toBeLessThanOrEqual(Math.abs(o) * (1 + 1e-12));
          expect(l * o).toBeGreaterThanOrEqual(0);
          expect(limitOffset(o + step, lo, b, soft)).toBeGreaterThanOrEqual(l);
        }),
      { seed: 20261215, numRuns: 2000 },
    );
    // slope 1 on both sides of the knee (10 mm, soft 0.4: knee at 6 mm)
    const e = 1e-7;
    const slope = (x: number) => (limitOffset(x + e, -0.01, 0.01, 0.4) - limitOffset(x - e, -0.01, 0.01, 0.4)) / (2 * e);
    expect(slope(0.006 - 1e-5)).toBeCloseTo(1, 4);
    expect(slope(0.006 + 1e-5)).toBeCloseTo(1, 2);
  });
});

const XML = `<sketchExpressSetup version="1">
  <canvas id="browR" label="Right brow" width="200" height="100" dx="0.03" dy="0.03" z="none" mirror="browL">
    <joint name="b.R.1"/><joint name="b.R.2"/>
    <limit x="-0.004 0.006" y="-0.002 0.008" soft="0.25"/>
  </canvas>
  <canvas id="browL" label="Left brow" width="200" height="100" dx="0.03" dy="0.03" z="none" mirror="browR">
    <joint name="b.L.2"/><joint name="b.L.1"/>
  </canvas>
  <canvas id="lip" width="200" height="100" dx="0.03" dy="0.03" z="tangent"><joint name="l1"/><joint name="l2"/><joint name="l3"/>
    <limit y="-0.005 0.005" spacing="0.3"/>
  </canvas>
  <canvas id="nose" width="100" height="100" dx="0.03" dy="0.03" z="normal"><joint name="tip"/><limit y="-0.001 0.003"/></canvas>
</sketchExpressSetup>`;
const REST = {
  'b.R.1': onSphere(-0.04, 0.04), 'b.R.2': onSphere(-0.02, 0.045), 'b.L.2': onSphere(0.02, 0.045), 'b.L.1': onSphere(0.04, 0.04),
  l1: onSphere(-0.02, -0.03), l2: onSphere(0, -0.032), l3: onSphere(0.02, -0.03), tip: onSphere(0, 0.005),
};

describe('<limit> in the setup file', () => {
  it('reads x, y and soft, writes them back, and a mirrored canvas gets the limit flipped in x', () => {
    const s = parseSetup(XML);
    expect(s.canvases[0].limit).toEqual({ x: [-0.004, 0.006], y: [-0.002, 0.008], soft: 0.25, spacing: 0 });
    expect(s.canvases[2].limit).toEqual({ x: null, y: [-0.005, 0.005], soft: 0, spacing: 0.3 });
    expect(s.canvases[1].limit).toBeUndefined();
    expect(parseSetup(serializeSetup(s))).toEqual(s);
    const twin = mirrorCanvas(s.canvases[0], s, Object.keys(REST));
    expect(twin.limit).toEqual({ x: [-0.006, 0.004], y: [-0.002, 0.008], soft: 0.25, spacing: 0 });
  });

  it.each([
    ['<limit x="0.001 0.004"/>', /line 2: canvas "c": <limit x="0.001 0.004"> must be two numbers "min max" with min ≤ 0 ≤ max/],
    ['<limit y="-0.004"/>', /<limit y="-0.004"> must be two numbers/],
    ['<limit x="a b"/>', /<limit x="a b"> must be two numbers/],
    ['<limit soft="0.3"/>', /<limit> limits nothing; give x="min max", y="min max" or spacing/],
    ['<limit spacing="-0.1"/>', /<limit spacing="-0.1"> must be between 0 \(off\) and 1/],
    ['<limit x="-1 1" soft="2"/>', /<limit soft="2"> must be between 0 \(a hard stop\) and 1/],
    ['<limit x="-1 1" z="-1 1"/>', /unknown attribute z on <limit>; expected x, y, soft or spacing/],
    ['<limit x="-1 1"/><limit y="-1 1"/>', /canvas "c" has a second <limit>/],
  ])('%s is refused with the file, line and value', (limit, message) => {
    const xml = `<sketchExpressSetup version="1">\n<canvas id="c" width="10" height="10" dx="0" dy="0"><joint name="j"/>${limit}</canvas></sketchExpressSetup>`;
    expect(() => parseSetup(xml, { fileName: 'face.xml' })).toThrow(SketchExpressError);
    expect(() => parseSetup(xml, { fileName: 'face.xml' })).toThrow(/^face\.xml: /);
    expect(() => parseSetup(xml, { fileName: 'face.xml' })).toThrow(message);
  });
});

describe('the solver holds joints within their canvas limit', () => {
  const setup = parseSetup(XML);
  const corners = [[0, 0], [200, 0], [0, 100], [200, 100], [100, 0], [100, 100], [0, 50], [200, 50]];

  it('z none: every joint ends exactly inside its box, and the flag says which were held', () => {
    const solver = createSolver({ setup, restJoints: REST, skin });
    const free = createSolver({ setup: { ...setup, canvases: setup.canvases.map((c) => ({ ...c, limit: null })) }, restJoints: REST, skin });
    let held = 0;
    for (const [u, v] of corners) {
      for (const s of [solver, free]) { s.setEditPoints('browR', [u, v, u, v]); s.solve(); }
      for (const name of ['b.R.1', 'b.R.2']) {
        const i = solver.jointIndex(name);
        const ox = solver.positions[3 * i] - solver.restPositions[3 * i];
        const oy = solver.positions[3 * i + 1] - solver.restPositions[3 * i + 1];
        // (a rest + offset − rest round trip: 1e-15 of float error)
        expect(ox).toBeGreaterThanOrEqual(-0.004 - 1e-15);
        expect(ox).toBeLessThanOrEqual(0.006 + 1e-15);
        expect(oy).toBeGreaterThanOrEqual(-0.002 - 1e-15);
        expect(oy).toBeLessThanOrEqual(0.008 + 1e-15);
        const fx = free.positions[3 * i] - free.restPositions[3 * i];
        const fy = free.positions[3 * i + 1] - free.restPositions[3 * i + 1];
        // the same direction as without the limit, never further
        expect(ox * fx).toBeGreaterThanOrEqual(0);
        expect(Math.abs(ox)).toBeLessThanOrEqual(Math.abs(fx) + 1e-15);
        expect(Math.abs(oy)).toBeLessThanOrEqual(Math.abs(fy) + 1e-15);
        expect(solver.limited[i]).toBe(Math.abs(ox) < Math.abs(fx) - 1e-12 || Math.abs(oy) < Math.abs(fy) - 1e-12 ? 1 : 0);
        held += solver.limited[i];
      }
    }
    expect(held).toBeGreaterThan(8);
  });

  it('the neutral curve is untouched, so drawing it still gives the neutral face', () => {
    const solver = createSolver({ setup, restJoints: REST, skin });
    for (const c of setup.canvases) solver.setEditPoints(c.id, solver.neutralEditPoints(c.id));
    solver.solve();
    for (let i = 0; i < solver.positions.length; i++) expect(Math.abs(solver.positions[i] - solver.restPositions[i])).toBeLessThan(1e-4);
    expect(solver.limited.every((f) => f === 0)).toBe(true);
  });

  it('z tangent: a limited joint stays on the skin; z normal: y bounds the push along the normal', () => {
    const solver = createSolver({ setup, restJoints: REST, skin });
    const up = solver.neutralEditPoints('lip').map((v, k) => (k % 2 ? 0 : v)); // each joint straight up, 3 cm of window above the lip
    solver.setEditPoints('lip', up);
    solver.setEditPoints('nose', [50, 0]);
    solver.solve();
    for (const name of ['l1', 'l2', 'l3']) {
      const p = solver.getJointPosition(name);
      expect(Math.abs(Math.hypot(...p) - R)).toBeLessThan(2e-4);
      expect(p[1] - REST[name as 'l1'][1]).toBeLessThan(0.0055);
      expect(p[1] - REST[name as 'l1'][1]).toBeGreaterThan(0.004);
      expect(solver.limited[solver.jointIndex(name)]).toBe(1);
    }
    const tip = solver.getJointPosition('tip');
    expect(Math.hypot(tip[0] - REST.tip[0], tip[1] - REST.tip[1], tip[2] - REST.tip[2])).toBeCloseTo(0.003, 6);
  });
});

/** Oracle: the least-squares projection by brute force over every split of the chain into pooled blocks. */
function bruteSpacing(x: number[], restX: number[], spacing: number): number[] {
  const n = x.length;
  const off = [0];
  for (let i = 1; i < n; i++) off.push(off[i - 1] + spacing * (restX[i] - restX[i - 1]));
  const y = x.map((v, i) => v - off[i]);
  let best: number[] | null = null;
  let bestCost = Infinity;
  for (let mask = 0; mask < 1 << (n - 1); mask++) {
    const out: number[] = [];
    let start = 0;
    for (let i = 1; i <= n; i++) {
      if (i < n && mask & (1 << (i - 1))) continue; // pooled with the previous joint
      const m = y.slice(start, i).reduce((a, b) => a + b, 0) / (i - start);
      for (let k = start; k < i; k++) out.push(m);
      start = i;
    }
    if (out.some((v, i) => i > 0 && v < out[i - 1] - 1e-12)) continue;
    const cost = out.reduce((a, v, i) => a + (v - y[i]) ** 2, 0);
    if (cost < bestCost - 1e-18) { bestCost = cost; best = out; }
  }
  return best!.map((v, i) => v + off[i]);
}

describe('keepJointSpacing', () => {
  const run = (x: number[], restX: number[], spacing: number) => {
    const xy = new Float64Array(x.flatMap((v) => [v, 7]));
    const rest = new Float64Array(restX.flatMap((v) => [v, 0, 0]));
    const changed = keepJointSpacing(xy, rest, x.length, spacing, new Float64Array(3 * x.length));
    return { x: Array.from(xy.filter((_, k) => k % 2 === 0)), y: Array.from(xy.filter((_, k) => k % 2 === 1)), changed };
  };

  it('a worked example: three joints 10 apart at rest, bunched at one end, spread to half their gaps', () => {
    // rest 0, 10, 20; spacing 0.5 → gaps ≥ 5; drawn at 0, 1, 2: y = x − G = 0, −4, −8 pools to −4
    const r = run([0, 1, 2], [0, 10, 20], 0.5);
    expect(r.x.map((v) => +v.toFixed(12))).toEqual([-4, 1, 6]);
    expect(r.y).toEqual([7, 7, 7]); // y untouched
    expect(r.changed).toBe(true);
    expect(run([0, 6, 30], [0, 10, 20], 0.5)).toEqual({ x: [0, 6, 30], y: [7, 7, 7], changed: false });
  });

  it('splits the chain where neighbours are not left to right at rest (one joint above the other)', () => {
    // rest 0, 0 (stacked), 10: only the second pair is constrained
    const r = run([5, -3, -2], [0, 0, 10], 0.4);
    expect(r.x[0]).toBe(5);
    expect(r.x[2] - r.x[1]).toBeCloseTo(4, 12);
  });

  it('is the least-squares projection onto ordered, spaced joints (oracle: brute force over every pooling; seeded)', () => {
    fc.assert(
      fc.property(
        fc.array(fc.integer({ min: -200, max: 200 }), { minLength: 2, maxLength: 7 }),
        fc.array(fc.integer({ min: 1, max: 40 }), { minLength: 7, maxLength: 7 }),
        fc.integer({ min: 1, max: 100 }),
        (xs, gaps, pct) => {
          const restX = xs.map((_, i) => gaps.slice(0, i).reduce((a, b) => a + b, 0) - 50);
          const spacing = pct / 100;
          const got = run(xs, restX, spacing).x;
          const want = bruteSpacing(xs, restX, spacing);
          got.forEach((v, i) => expect(v).toBeCloseTo(want[i], 9));
          for (let i = 1; i < got.length; i++) expect(got[i] - got[i - 1]).toBeGreaterThanOrEqual(spacing * (restX[i] - restX[i - 1]) - 1e-9);
        },
      ),
      { seed: 1215, numRuns: 500 },
    );
  });

  it('in the solver, a stroke bunched at one end keeps the joints apart, and the box limit after it keeps the gaps', () => {
    const setup = parseSetup(`<sketchExpressSetup version="1"><canvas id="lip" width="200" height="100" dx="0.03" dy="0.01" z="none">
      <joint name="l1"/><joint name="l2"/><joint name="l3"/><limit x="-0.012 0.012" spacing="0.5" soft="0.3"/></canvas></sketchExpressSetup>`);
    const solver = createSolver({ setup, restJoints: REST, skin });
    solver.setStroke('lip', [0, 50, 3, 50]); // all three edit points within 3 px of the left edge
    solver.solve();
    const x = ['l1', 'l2', 'l3'].map((n) => solver.getJointPosition(n)[0]);
    expect(x[1] - x[0]).toBeGreaterThanOrEqual(0.5 * 0.02 - 1e-12);
    expect(x[2] - x[1]).toBeGreaterThanOrEqual(0.5 * 0.02 - 1e-12);
    x.forEach((v, i) => expect(Math.abs(v - [REST.l1, REST.l2, REST.l3][i][0])).toBeLessThanOrEqual(0.012));
    expect(Array.from(solver.limited)).toEqual([1, 1, 1]);
    // --limits off (SolverOptions.limits false): the window alone, joints bunched within 3 px = 1.5 mm
    const free = createSolver({ setup, restJoints: REST, skin }, { limits: false });
    free.setStroke('lip', [0, 50, 3, 50]);
    free.solve();
    const fx = ['l1', 'l2', 'l3'].map((n) => free.getJointPosition(n)[0]);
    expect(fx[2] - fx[0]).toBeCloseTo(0.0015, 12);
    expect(Array.from(free.limited)).toEqual([0, 0, 0]);
  });
});

describe('limits follow the window', () => {
  it('doubling a canvas d doubles its limit (a window widened for range keeps it); scaleJointLimit scales a head', () => {
    const setup = parseSetup(XML);
    const solver = createSolver({ setup, restJoints: REST, skin });
    const reach = () => {
      solver.setEditPoints('browR', [200, 0, 200, 0]); // right and up, as far as the window goes
      solver.solve();
      const i = solver.jointIndex('b.R.1');
      return [solver.positions[3 * i] - solver.restPositions[3 * i], solver.positions[3 * i + 1] - solver.restPositions[3 * i + 1]];
    };
    const [x1, y1] = reach();
    solver.setCanvasOptions('browR', { dx: 0.06, dy: 0.06 });
    const [x2, y2] = reach();
    // soft 0.25: past the knee the offset approaches the bound; with the window 2× wider the joint
    // is pulled further past a knee 2× further out: above the first bound, below the second
    expect(x1).toBeLessThan(0.006);
    expect(x2).toBeGreaterThan(0.006);
    expect(x2).toBeLessThan(0.012);
    expect(y1).toBeLessThan(0.008);
    expect(y2).toBeGreaterThan(0.008);
    expect(y2).toBeLessThan(0.016);
    expect(scaleJointLimit({ x: [-0.004, 0.006], y: null, soft: 0.25, spacing: 0.1 }, 0.5, 2)).toEqual({ x: [-0.002, 0.003], y: null, soft: 0.25, spacing: 0.1 });
  });

  it(`the limit grows with d up to LIMIT_GROWTH (${LIMIT_GROWTH}×) the setup's bounds, no further: a d 10× the setup's holds the joint within ${LIMIT_GROWTH}× the bound`, () => {
    expect(limitScale(0.03, 0.036)).toBeCloseTo(1.2, 12);
    expect(limitScale(0.03, 0.3)).toBe(LIMIT_GROWTH);
    expect(limitScale(0, 0.3)).toBe(1);
    const solver = createSolver({ setup: parseSetup(XML), restJoints: REST, skin });
    solver.setCanvasOptions('browR', { dx: 0.3, dy: 0.3 });
    solver.setEditPoints('browR', [200, 0, 200, 0]);
    solver.solve();
    const i = solver.jointIndex('b.R.1');
    expect(solver.positions[3 * i] - solver.restPositions[3 * i]).toBeLessThanOrEqual(LIMIT_GROWTH * 0.006 + 1e-12);
    expect(solver.positions[3 * i + 1] - solver.restPositions[3 * i + 1]).toBeLessThanOrEqual(LIMIT_GROWTH * 0.008 + 1e-12);
    expect(solver.positions[3 * i + 1] - solver.restPositions[3 * i + 1]).toBeGreaterThan(0.0085); // past 1×: it did grow
  });
});

describe('<limit> fuzz (seed 77)', () => {
  it('any attribute values give a setup or a SketchExpressError naming the file and line, never a crash', () => {
    const value = fc.oneof(fc.string({ maxLength: 12 }), fc.constantFrom('-0.01 0.01', '0 0', '-1e308 1e308', 'NaN 1', '-0.01,0.02', ' -0.003   0.004 ', '1 -1', '0.5', '2'));
    fc.assert(
      fc.property(fc.option(value), fc.option(value), fc.option(value), fc.option(value), (x, y, soft, spacing) => {
        const attr = (k: string, v: string | null) => (v === null ? '' : ` ${k}="${v.replace(/[<&"\n\r]/g, '')}"`);
        const xml = `<sketchExpressSetup version="1">\n<canvas id="c" width="10" height="10" dx="0" dy="0"><joint name="j"/><limit${attr('x', x)}${attr('y', y)}${attr('soft', soft)}${attr('spacing', spacing)}/></canvas></sketchExpressSetup>`;
        try {
          const l = parseSetup(xml, { fileName: 'f.xml' }).canvases[0].limit!;
          expect(l.x || l.y || l.spacing).toBeTruthy();
          for (const r of [l.x, l.y]) if (r) expect(r[0] <= 0 && r[1] >= 0 && r.every(Number.isFinite)).toBe(true);
          expect(l.soft >= 0 && l.soft <= 1 && l.spacing >= 0 && l.spacing <= 1).toBe(true);
        } catch (e) {
          expect(e).toBeInstanceOf(SketchExpressError);
          expect((e as Error).message).toMatch(/^f\.xml: line 2: /);
        }
      }),
      { seed: 77, numRuns: 1000 },
    );
  });
});
