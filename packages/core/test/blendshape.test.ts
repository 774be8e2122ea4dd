import { describe, expect, it } from 'vitest';
import fc from 'fast-check';
import {
  createBlendshapeDriver,
  createBlendshapeFit,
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
