import { describe, expect, it } from 'vitest';
import fc from 'fast-check';
import {
  createBlendshapeDriver,
  createBlendshapeFit,
  createBruteForceSurface,
  suggestBlendshapeSetup,
  faceBox,
  parseSetup,
  serializeSetup,
  shapeKey,
  type BlendshapeHead,
} from '../src/index.ts';

describe('shapeKey', () => {
  it('matches ARKit names however they are written', () => {
    expect(shapeKey('jawOpen')).toBe('jawopen');
    expect(shapeKey('JawOpen')).toBe('jawopen');
    expect(shapeKey('blendShape1.jawOpen')).toBe('jawopen');
    expect(shapeKey('ARKit:eyeBlink_R')).toBe('eyeblinkright');
    expect(shapeKey('mouthSmile_L')).toBe('mouthsmileleft');
    expect(shapeKey('Mouth_Smile_L')).toBe('mouthsmileleft');
    expect(shapeKey('mouthSmileLeft')).toBe('mouthsmileleft');
    // a name that merely ends in l or r is not a side
    expect(shapeKey('mouthFunnel')).toBe('mouthfunnel');
    expect(shapeKey('mouthShrugUpper')).toBe('mouthshrugupper');
  });
});

describe('setup skin points (vertex="…")', () => {
  const xml = `<sketchExpressSetup version="1">
  <skin mesh="head"/>
  <canvas id="upperLip" width="400" height="200" dx="0.005" dy="0.004" z="tangent">
    <joint name="a" vertex="12"/><joint name="b" vertex="0"/>
  </canvas>
</sketchExpressSetup>`;
  it('reads joints as skin vertices, skips the model joint check, and writes them back', () => {
    const s = parseSetup(xml, { jointNames: ['nothing', 'here'] });
    expect(s.skinPoints).toEqual({ a: 12, b: 0 });
    const again = parseSetup(serializeSetup(s));
    expect(again).toEqual(s);
  });
  it('refuses a bad vertex and a mix of bones and skin points, naming the line', () => {
    expect(() => parseSetup(xml.replace('vertex="12"', 'vertex="-3"'), { fileName: 's.xml' })).toThrow(
      /s\.xml: line 4: joint "a": vertex="-3" must be a skin vertex index/,
    );
    expect(() => parseSetup(xml.replace('vertex="0"', 'vertex="1.5"'))).toThrow(/vertex="1\.5"/);
    expect(() => parseSetup(xml.replace(' vertex="0"', ''))).toThrow(/line 4: joint "b" has no vertex, but other joints are skin points/);
  });
  it('a setup without vertices has no skinPoints', () => {
    expect(parseSetup(xml.replace(/ vertex="\d+"/g, '')).skinPoints).toBeUndefined();
  });
});

/** Four vertices in a row; three shapes with known displacements. */
function lineHead(): BlendshapeHead {
  const positions = new Float32Array([0, 0, 0, 1, 0, 0, 2, 0, 0, 3, 0, 0]);
  const shape = (d: number[]) => Float32Array.from(d);
  return {
    positions,
    index: new Uint32Array([0, 1, 2, 1, 2, 3]),
    shapes: [
      { name: 'jawOpen', deltas: shape([0, -1, 0, 0, -1, 0, 0, 0, 0, 0, 0, 0]) },
      { name: 'mouthSmileLeft', deltas: shape([0, 0, 0, 0, 0, 0, 0.5, 1, 0, 0, 0, 0]) },
      { name: 'browInnerUp', deltas: shape([0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0.5]) },
      { name: 'eyeLookUpLeft', deltas: shape([0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0]) },
    ],
  };
}

describe('createBlendshapeDriver', () => {
  const names = ['p0', 'p2', 'p3'];
  const points = { p0: 0, p2: 2, p3: 3 };
  const rest = [0, 0, 0, 2, 0, 0, 3, 0, 0];

  it('recovers the weights that made a pose (worked example), never using gaze shapes', () => {
    const head = lineHead();
    const driver = createBlendshapeDriver(head, names, points, { sparsity: 0, regularization: 1e-9 });
    expect(driver.fitted).toEqual(['jawOpen', 'mouthSmileLeft', 'browInnerUp']);
    // 0.5 jawOpen + 0.25 smile + 1 brow at the three points
    const posed = [0, -0.5, 0, 2 + 0.125, 0.25, 0, 3, 1, 0.5];
    const w = driver.update(posed, rest);
    expect(w[0]).toBeCloseTo(0.5, 5);
    expect(w[1]).toBeCloseTo(0.25, 5);
    expect(w[2]).toBeCloseTo(1, 5);
    expect(w[3]).toBe(0);
    const at = driver.achieved(rest, new Float64Array(9));
    for (let i = 0; i < 9; i++) expect(at[i]).toBeCloseTo(i === 8 ? 0.5 : posed[i], 5); // z of p3: browInnerUp's 0.5
  });

  it('clamps weights to [0, 1]: a pose past the shapes gets the nearest reachable face', () => {
    const driver = createBlendshapeDriver(lineHead(), names, points);
    const w = driver.update([0, 3, 0, 2, -4, 0, 3, 9, 0], rest);
    for (const v of w) {
      expect(v).toBeGreaterThanOrEqual(0);
      expect(v).toBeLessThanOrEqual(1);
    }
    expect(w[2]).toBe(1);
  });

  it('warm starts land on the cold optimum (seeded property)', () => {
    const head = lineHead();
    const driver = createBlendshapeDriver(head, names, points);
    fc.assert(
      fc.property(fc.array(fc.double({ min: -2, max: 2, noNaN: true }), { minLength: 9, maxLength: 9 }), fc.array(fc.double({ min: -2, max: 2, noNaN: true }), { minLength: 9, maxLength: 9 }), (a, b) => {
        driver.update(a, rest); // leaves its weights as the warm start
        const warm = Array.from(driver.update(b, rest));
        const cold = Array.from(createBlendshapeDriver(head, names, points).update(b, rest));
        for (let i = 0; i < warm.length; i++) expect(Math.abs(warm[i] - cold[i])).toBeLessThan(1e-4);
      }),
      { seed: 14, numRuns: 200 },
    );
  });

  it('never keeps both of two opposite shapes: jawLeft + jawRight is not a second jaw drop', () => {
    const head: BlendshapeHead = {
      positions: new Float32Array([0, 0, 0, 1, 0, 0]),
      index: new Uint32Array([0, 1, 0]),
      shapes: [
        { name: 'jawLeft', deltas: Float32Array.from([1, -1, 0, 1, -1, 0]) },
        { name: 'jawRight', deltas: Float32Array.from([-1, -1, 0, -1, -1, 0]) },
        { name: 'browInnerUp', deltas: Float32Array.from([0, 0, 0, 0, 0, 0]) },
        { name: 'mouthClose', deltas: Float32Array.from([0, 1, 0, 0, 1, 0]) },
        { name: 'eyeBlinkLeft', deltas: Float32Array.from([0, 0, 0, 0, 0, 0]) },
        { name: 'eyeBlinkRight', deltas: Float32Array.from([0, 0, 0, 0, 0, 0]) },
      ],
    };
    const driver = createBlendshapeDriver(head, ['a', 'b'], { a: 0, b: 1 });
    expect(driver.fitted).toEqual(['jawLeft', 'jawRight']); // mouthClose never; still shapes dropped
    // straight down: the free optimum is 0.5 + 0.5; one of the pair is held at 0 instead
    const w = driver.update([0, -1, 0, 1, -1, 0], [0, 0, 0, 1, 0, 0]);
    expect(Math.min(w[0], w[1])).toBe(0);
    expect(Math.max(w[0], w[1])).toBeGreaterThan(0.4);
    // a sideways jaw keeps its one shape
    const side = driver.update([0.8, -0.8, 0, 1.8, -0.8, 0], [0, 0, 0, 1, 0, 0]);
    expect(side[0]).toBeGreaterThan(0.7);
    expect(side[1]).toBe(0);
  });

  it('says which joint is wrong', () => {
    const head = lineHead();
    expect(() => createBlendshapeDriver(head, ['p0', 'x'], points)).toThrow(/joint "x" is not a skin point/);
    expect(() => createBlendshapeDriver(head, ['p0'], { p0: 7 })).toThrow(/joint "p0" is vertex 7, but the skin has 4 vertices \(0–3\)/);
    expect(() => createBlendshapeDriver(head, ['p1'], { p1: 1 })).not.toThrow();
    const still = { ...head, shapes: head.shapes.map((s) => ({ ...s, deltas: new Float32Array(12) })) };
    expect(() => createBlendshapeDriver(still, names, points)).toThrow(/none of the head's 4 shapes moves the setup's skin points/);
  });

  it('allocates nothing per update', () => {
    const driver = createBlendshapeDriver(lineHead(), names, points);
    const a = driver.update(rest, rest);
    expect(driver.update([0, -1, 0, 2, 0, 0, 3, 0, 0], rest)).toBe(a);
  });
});

describe('suggestBlendshapeSetup refuses what it cannot place', () => {
  const setup = parseSetup('<sketchExpressSetup version="1"><canvas id="c" width="100" height="50" dx="0.01" dy="0.01"><joint name="a"/></canvas></sketchExpressSetup>');
  const shapes = ['jawOpen', 'mouthSmileLeft', 'mouthSmileRight', 'eyeBlinkLeft', 'eyeBlinkRight', 'browInnerUp'];
  const head = (names: string[], moves = true): BlendshapeHead => ({
    positions: new Float32Array([0, 0, 0, 1, 0, 0, 0, 1, 0]),
    index: new Uint32Array([0, 1, 2]),
    shapes: names.map((name, i) => ({ name, deltas: Float32Array.from({ length: 9 }, (_, k) => (moves && k === i % 9 ? 0.01 : 0)) })),
  });
  const template = { setup, rest: new Map([['a', [0, 0, 0] as [number, number, number]]]), head: head(shapes) };
  const surface = createBruteForceSurface(new Float32Array([0, 0, 0, 1, 0, 0, 0, 1, 0]), [0, 1, 2]);
  it('too few shared ARKit names: says how many and which', () => {
    expect(() => suggestBlendshapeSetup({ template, head: head(['jawOpen', 'viseme_aa', 'Smile_L2']), surface, skinMesh: null }))
      .toThrow(/the head's 3 blendshapes share only 1 name \(jawOpen\) with the template's ARKit shapes; an auto-setup by blendshapes needs at least 6/);
  });
  it('shapes that move nothing', () => {
    expect(() => suggestBlendshapeSetup({ template, head: head(shapes, false), surface, skinMesh: null })).toThrow(/the head's blendshapes move no vertex/);
  });
  it('a template joint without a rest position', () => {
    expect(() => suggestBlendshapeSetup({ template: { ...template, rest: new Map() }, head: head(shapes), surface, skinMesh: null })).toThrow(/template: no rest position for joint "a" of canvas "c"/);
  });
  it('places every template joint on the head (a worked triangle)', () => {
    const s = suggestBlendshapeSetup({ template, head: head(shapes.map((n) => n.replace(/Left$/, '_L'))), surface, skinMesh: 'head' });
    expect(s.setup.skinPoints).toEqual({ a: expect.any(Number) });
    expect(s.setup.skinMesh).toBe('head');
    expect(s.sharedShapes).toHaveLength(6);
  });
});

describe('faceBox', () => {
  it('boxes what the shapes move, not the whole mesh', () => {
    const head = lineHead();
    head.shapes = head.shapes.slice(1, 2); // only vertex 2 moves
    expect(faceBox(head)).toEqual({ min: [2, 0, 0], max: [2, 0, 0], size: 0 });
  });
});

describe('createBlendshapeFit warm start', () => {
  it('keeps the old behaviour without warm: out is reset', () => {
    const rig = { shapes: ['a'], deltas: new Float32Array([0, 1, 0]) };
    const fit = createBlendshapeFit(rig, { sparsity: 0, regularization: 0 });
    const out = new Float32Array([0.9]);
    expect(fit.fit([0, 0.25, 0], out)[0]).toBeCloseTo(0.25, 6);
  });
});

describe('createBoxQp (exact bounded least squares)', () => {
  /** Brute force: every pattern of variables at 0, at 1 or free; the best feasible stationary point. */
  function bruteForce(H: number[], b: number[], S: number): { w: number[]; f: number } {
    let best = { w: [] as number[], f: Infinity };
    const f = (w: number[]) => {
      let v = 0;
      for (let i = 0; i < S; i++) {
        v -= b[i] * w[i];
        for (let j = 0; j < S; j++) v += 0.5 * w[i] * H[i * S + j] * w[j];
      }
      return v;
    };
    for (let code = 0; code < 3 ** S; code++) {
      const kind = Array.from({ length: S }, (_, i) => Math.floor(code / 3 ** i) % 3); // 0: at 0, 1: at 1, 2: free
      const w: number[] = kind.map((k) => (k === 1 ? 1 : 0));
      const F = kind.map((k, i) => (k === 2 ? i : -1)).filter((i) => i >= 0);
      // Gauss–Jordan on the free block
      const A = F.map((i) => [...F.map((j) => H[i * S + j]), b[i] - w.reduce((s: number, wj, j) => s + (kind[j] !== 2 ? H[i * S + j] * wj : 0), 0)]);
      for (let c = 0; c < F.length; c++) {
        const p = A[c][c];
        for (let k = c; k <= F.length; k++) A[c][k] /= p;
        for (let r = 0; r < F.length; r++) if (r !== c) { const m = A[r][c]; for (let k = c; k <= F.length; k++) A[r][k] -= m * A[c][k]; }
      }
      F.forEach((i, c) => (w[i] = A[c][F.length]));
      if (w.some((v) => v < -1e-12 || v > 1 + 1e-12)) continue;
      const v = f(w);
      if (v < best.f) best = { w, f: v };
    }
    return best;
  }

  it('matches brute force on random convex problems, cold and warm (seeded property)', async () => {
    const { createBoxQp } = await import('../src/capture/solve-box-qp.ts');
    const S = 4;
    const qp = createBoxQp(S);
    fc.assert(
      fc.property(
        fc.array(fc.double({ min: -1, max: 1, noNaN: true }), { minLength: S * S, maxLength: S * S }),
        fc.array(fc.double({ min: -3, max: 3, noNaN: true }), { minLength: S, maxLength: S }),
        fc.array(fc.double({ min: -0.5, max: 1.5, noNaN: true }), { minLength: S, maxLength: S }),
        (m, b, start) => {
          // H = MᵀM + 0.05 I: positive definite, often ill-conditioned
          const H = Array.from({ length: S * S }, (_, k) => {
            const i = Math.floor(k / S), j = k % S;
            let s = i === j ? 0.05 : 0;
            for (let r = 0; r < S; r++) s += m[r * S + i] * m[r * S + j];
            return s;
          });
          const want = bruteForce(H, b, S);
          for (const w0 of [new Float64Array(S), Float64Array.from(start)]) {
            qp.solve(H, b, w0);
            for (let i = 0; i < S; i++) expect(Math.abs(w0[i] - want.w[i])).toBeLessThan(1e-6);
          }
        },
      ),
      { seed: 1214, numRuns: 300 },
    );
  });

  it('keeps locked variables at 0', async () => {
    const { createBoxQp } = await import('../src/capture/solve-box-qp.ts');
    const w = new Float64Array(2);
    createBoxQp(2).solve([1, 0, 0, 1], [0.5, 0.5], w, [0, 1]);
    expect(Array.from(w)).toEqual([0.5, 0]);
  });
});
