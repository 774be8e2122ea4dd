import { describe, expect, it } from 'vitest';
import fc from 'fast-check';
import {
  anchorJoints,
  animationToCapture,
  ARKIT_SHAPES,
  captureToAnimation,
  createBlendshapeFit,
  createCaptureRig,
  createSolver,
  serializeFaceCapture,
  shapePeaks,
  parseAnimation,
  parseFaceCapture,
  parseSetup,
  serializeAnimation,
  SketchExpressError,
  type CaptureRig,
} from '../src/index.ts';
import { sphereHead, sphereMesh } from './sphere-mesh.ts';

const LLF_HEADER = 'Timecode,BlendShapeCount,EyeBlinkLeft,JawOpen,MouthSmileLeft,HeadYaw';

describe('parseFaceCapture', () => {
  it('an animation, a model or binary data picked for a capture is named for what it is', () => {
    expect(() => parseFaceCapture('{"version": 1, "keys": []}', { fileName: 'talk.json' })).toThrow('talk.json: this is JSON (an animation or a pose?), not a face capture (a CSV with a header such as Timecode,…,JawOpen,…)');
    expect(() => parseFaceCapture('glTF\u0002\u0000', { fileName: 'ava.glb' })).toThrow('ava.glb: this is a GLB model, not a face capture');
    expect(() => parseFaceCapture('RIFF\u0000\u0000WAVEfmt ', { fileName: 'line.wav' })).toThrow('line.wav: this is a RIFF file (a WAV sound?), not a face capture');
  });
  it('Live Link Face: timecodes HH:MM:SS:FF.fff, the rate read where the frame number wraps, other columns ignored', () => {
    const rows = [];
    for (let f = 0; f < 90; f++) {
      const s = Math.floor(f / 60);
      rows.push(`12:00:0${s}:${String(f % 60).padStart(2, '0')}.000,61,${(f / 89).toFixed(4)},0.5,0,0.25`);
    }
    const cap = parseFaceCapture([LLF_HEADER, ...rows].join('\r\n') + '\r\n', { fileName: 'take.csv' });
    expect(cap.fps).toBe(60);
    expect(cap.shapes).toEqual(['eyeBlinkLeft', 'jawOpen', 'mouthSmileLeft']);
    expect(cap.ignored).toEqual(['BlendShapeCount', 'HeadYaw']);
    expect(cap.times.length).toBe(90);
    expect(cap.times[0]).toBe(0);
    expect(cap.times[60]).toBeCloseTo(1, 12);
    expect(cap.times[89]).toBeCloseTo(89 / 60, 12);
    expect(cap.weights[89 * 3]).toBeCloseTo(1, 6);
    expect(cap.weights[89 * 3 + 1]).toBeCloseTo(0.5, 6);
    expect(cap.clamped).toBe(0);
  });

  it('a capture shorter than a second takes the smallest common rate above its frames; --fps overrides; fractional frames count', () => {
    const text = `${LLF_HEADER}\n00:00:00:00.000,61,0,0,0,0\n00:00:00:20.500,61,1,0,0,0\n`;
    expect(parseFaceCapture(text).fps).toBe(24);
    expect(parseFaceCapture(text).times[1]).toBeCloseTo(20.5 / 24, 12);
    expect(parseFaceCapture(text, { fps: 30 }).times[1]).toBeCloseTo(20.5 / 30, 12);
  });

  it('passing midnight keeps time going forward', () => {
    const cap = parseFaceCapture(`${LLF_HEADER}\n23:59:59:29,61,0,0,0,0\n00:00:00:00,61,0,0,0,0\n`, { fps: 30 });
    expect(cap.times[1]).toBeCloseTo(1 / 30, 9);
  });

  it('generic CSV: a time column in seconds, semicolons, any case, prefixed names; weights clamped and counted', () => {
    const cap = parseFaceCapture('time;blendShape1.jawOpen;MOUTHPUCKER;tongue:tongueOut\n0;0;0;0\n0.5;1.2;-0.1;0.3\n1;0.4;0.2;0\n');
    expect(cap.shapes).toEqual(['jawOpen', 'mouthPucker', 'tongueOut']);
    expect(Array.from(cap.times)).toEqual([0, 0.5, 1]);
    expect(Array.from(cap.weights.slice(3, 6))).toEqual([1, 0, Math.fround(0.3)]);
    expect(cap.clamped).toBe(2);
    expect(cap.fps).toBe(2);
  });

  it('a frame column counts at the given rate (60 by default)', () => {
    const cap = parseFaceCapture('frame,jawOpen\n10,0\n11,1\n13,0\n');
    expect(Array.from(cap.times)).toEqual([0, 1 / 60, 3 / 60]);
    expect(parseFaceCapture('frame,jawOpen\n0,0\n12,1\n', { fps: 24 }).times[1]).toBe(0.5);
  });

  it('every ARKit name is recognised in Live Link Face spelling', () => {
    const pascal = ARKIT_SHAPES.map((s) => s[0].toUpperCase() + s.slice(1));
    const cap = parseFaceCapture(`time,${pascal.join(',')}\n0,${pascal.map(() => 0).join(',')}\n`);
    expect(cap.shapes).toEqual([...ARKIT_SHAPES]);
    expect(ARKIT_SHAPES.length).toBe(52);
  });

  it('bad input: a message naming the file, the line, the column and the value', () => {
    const bad = (text: string) => {
      try {
        parseFaceCapture(text, { fileName: 'take.csv' });
      } catch (e) {
        expect(e).toBeInstanceOf(SketchExpressError);
        return (e as Error).message;
      }
      throw new Error('expected an error');
    };
    expect(bad('')).toMatch(/^take\.csv: the capture is empty/);
    expect(bad('jawOpen\n0\n')).toMatch(/take\.csv: line 1: no time column.*Timecode/);
    expect(bad('time,HeadYaw\n0,0\n')).toMatch(/line 1: no blendshape columns.*JawOpen.*"time", "HeadYaw"/);
    expect(bad('time,jawOpen\n')).toMatch(/header but no frames/);
    expect(bad('time,jawOpen\n0,0\n0.1,abc\n')).toMatch(/take\.csv: line 3: jawOpen "abc" is not a number/);
    expect(bad('time,jawOpen\n0,0\n0.1,\n')).toMatch(/line 3: jawOpen "" is not a number/);
    expect(bad('time,jawOpen,mouthPucker\n0,0,0\n0.1,0.5\n')).toMatch(/line 3: mouthPucker is missing: the row has 2 of the header's 3 columns/);
    expect(bad('time;jawOpen\n0;0,5\n')).toMatch(/line 2: jawOpen "0,5" is not a number \(a decimal comma\? save the CSV with decimal points: 0\.5, not 0,5\)/);
    expect(bad('Timecode;JawOpen\n00:00:00:00,000;0\n')).toMatch(/Timecode "00:00:00:00,000" is not HH:MM:SS:FF \(a decimal comma\?/);
    expect(bad('time,jawOpen\n0,0,0.5\n')).toMatch(/line 2: the row has 3 columns but the header names 2: a column's name is missing from the header/);
    expect(() => parseFaceCapture('time,jawOpen\n0,0.5,\n0.1,0.25, \n')).not.toThrow(); // a trailing separator
    expect(bad('Timecode,jawOpen\n00:00:01,0\n')).toMatch(/line 2: Timecode "00:00:01" is not HH:MM:SS:FF/);
    expect(bad('time,jawOpen\n0,0\n0.2,0\n0.1,0\n')).toMatch(/line 4: time 0\.100 s does not come after the previous row's 0\.200 s/);
    expect(bad('time,jawOpen\n0,0\n0,0\n')).toMatch(/line 3: time 0\.000 s does not come after/);
  });

  it('fuzz (seed 11): truncated and garbled captures never crash with anything but a SketchExpressError', () => {
    const good = `${LLF_HEADER}\n00:00:00:00.000,61,0,0,0,0\n00:00:00:01.000,61,0.5,0.2,0.1,0\n00:00:00:02.000,61,1,0.3,0.2,0\n`;
    fc.assert(
      fc.property(fc.nat(good.length), fc.string({ maxLength: 8 }), fc.nat(good.length), (cut, junk, at) => {
        const text = good.slice(0, cut) + junk + good.slice(at);
        try {
          const cap = parseFaceCapture(text);
          for (const t of cap.times) expect(Number.isFinite(t)).toBe(true);
          for (const w of cap.weights) expect(w >= 0 && w <= 1).toBe(true);
        } catch (e) {
          expect(e).toBeInstanceOf(SketchExpressError);
        }
      }),
      { seed: 11, numRuns: 400 },
    );
  });
});

// A sphere head with three canvases: tangent (mouth), none (flat) and normal (nose).
const R = 0.1;
const { skin, onSphere } = sphereHead(R);
const SETUP = parseSetup(`<sketchExpressSetup version="1">
  <canvas id="mouth" width="400" height="200" dx="0.01" dy="0.01" z="tangent"><joint name="a"/><joint name="b"/><joint name="c"/></canvas>
  <canvas id="flat" width="100" height="100" dx="0.01" dy="0.01" z="none"><joint name="f"/><joint name="g"/></canvas>
  <canvas id="nose" width="100" height="100" dx="0.01" dy="0.01" z="normal"><joint name="n"/></canvas>
</sketchExpressSetup>`);
const REST = { a: onSphere(-0.03, -0.02), b: onSphere(0, -0.025), c: onSphere(0.03, -0.02), f: onSphere(-0.04, 0.04), g: onSphere(-0.02, 0.05), n: onSphere(0, 0.01) };

describe('captureToAnimation', () => {
  const solver = createSolver({ setup: SETUP, restJoints: REST, skin });
  const J = solver.jointNames.length;
  const j = (name: string) => solver.jointIndex(name);
  // Two shapes: "smile" lifts a and c by 4 mm and pushes the nose 3 mm out along its normal;
  // "shift" moves f 35 mm to the right (beyond its canvas's d: the d is widened).
  const deltas = new Float32Array(2 * 3 * J);
  deltas.set([0, 0.004, 0], 3 * j('a'));
  deltas.set([0, 0.004, 0], 3 * j('c'));
  const nN = solver.restNormals.slice(3 * j('n'), 3 * j('n') + 3);
  deltas.set([0.003 * nN[0], 0.003 * nN[1], 0.003 * nN[2]], 3 * j('n'));
  deltas.set([0.035, 0, 0], 3 * (J + j('f')));
  const rig: CaptureRig = { shapes: ['mouthSmileLeft', 'jawRight'], deltas };
  const capture = parseFaceCapture('time,MouthSmileLeft,JawRight,EyeBlinkLeft\n0,0,0,0\n1,1,0,1\n2,0,1,0\n');

  it('keys at the rate; solving a key puts each joint at the capture target (XY in tangent after refining, exact in none, the normal displacement exact)', () => {
    const conv = captureToAnimation(capture, rig, solver, { fps: 4, name: 'take' });
    expect(conv.used).toEqual(['mouthSmileLeft', 'jawRight']);
    expect(conv.missing).toEqual(['eyeBlinkLeft']);
    expect(conv.canvases).toEqual(['mouth', 'flat', 'nose']);
    const keys = conv.animation.keys;
    expect(keys.map((k) => k.timeSec)).toEqual([0, 0.25, 0.5, 0.75, 1, 1.25, 1.5, 1.75, 2]);
    // The file round-trips through the animation parser.
    expect(parseAnimation(serializeAnimation(conv.animation)).keys.length).toBe(9);
    for (const [k, smile, shift] of [[0, 0, 0], [2, 0.5, 0], [4, 1, 0], [6, 0.5, 0.5], [8, 0, 1]] as const) {
      solver.loadPose(keys[k].pose);
      solver.solve();
      const at = (name: string) => solver.positions.slice(3 * j(name), 3 * j(name) + 3);
      const rest = (name: string) => solver.restPositions.slice(3 * j(name), 3 * j(name) + 3);
      // b never moves; a and c rise by smile · 4 mm (on the sphere: Z from the skin).
      // Within 5 µm: the ray along the tilted normal lands off the stroke's X, Y by ~70 µm here
      // unrefined; two corrections bring it to ~1 µm.
      expect(at('a')[1] - rest('a')[1]).toBeCloseTo(0.004 * smile, 5);
      expect(at('c')[1] - rest('c')[1]).toBeCloseTo(0.004 * smile, 5);
      expect(at('b')[1] - rest('b')[1]).toBeCloseTo(0, 5);
      expect(Math.hypot(...at('a'))).toBeCloseTo(R, 4);
      // f slides right by shift · 35 mm, g stays (z none: rest depth).
      expect(at('f')[0] - rest('f')[0]).toBeCloseTo(0.035 * shift, 6);
      expect(at('g')[0] - rest('g')[0]).toBeCloseTo(0, 6);
      // The nose moves along its normal by smile · 3 mm.
      const dn = [0, 1, 2].map((q) => at('n')[q] - rest('n')[q]);
      expect(dn[0] * nN[0] + dn[1] * nN[1] + dn[2] * nN[2]).toBeCloseTo(0.003 * smile, 6);
    }
    solver.reset();
  });

  it('refine 0 leaves the Z-tangent X, Y error of the tilted rays (what the correction is for)', () => {
    const raw = captureToAnimation(capture, rig, solver, { fps: 1, refine: 0 });
    solver.loadPose(raw.animation.keys[1].pose);
    solver.solve();
    const a = solver.jointIndex('a');
    const err = Math.abs(solver.positions[3 * a + 1] - solver.restPositions[3 * a + 1] - 0.004);
    solver.reset();
    expect(err).toBeGreaterThan(2e-5);
  });

  it('widens a too-small d by the margin, so no edit point leaves its canvas; the neutral curve goes along', () => {
    const conv = captureToAnimation(capture, rig, solver, { fps: 2, margin: 0.1 });
    expect(Object.keys(conv.widened)).toEqual(['flat']);
    // Rest box of f, g spans x ∈ [-0.04, -0.02]; f 35 mm right of -0.04 is at -0.005: 15 mm past it.
    expect(conv.widened.flat[0]).toBeCloseTo(0.0165, 9);
    expect(conv.widened.flat[1]).toBe(0.01);
    for (const k of conv.animation.keys) {
      for (const c of Object.values(k.pose.canvases)) for (const [u, v] of c.editPoints) expect(u >= 0 && u <= 1 && v >= 0 && v <= 1).toBe(true);
      expect(k.pose.canvases.flat.d).toEqual(conv.widened.flat);
      expect(k.pose.canvases.flat.neutral!.length).toBe(2);
    }
  });

  it('key reduction (tolerance): a hold, a linear ramp and a hold keep just their four corners; played linearly it is the same motion', () => {
    const ramp = parseFaceCapture('time,JawRight\n0,0\n1,0\n2,1\n3,1\n');
    const all = captureToAnimation(ramp, rig, solver, { fps: 10 });
    const reduced = captureToAnimation(ramp, rig, solver, { fps: 10, tolerance: 1e-4 });
    expect(all.animation.keys.length).toBe(31);
    expect(reduced.animation.keys.map((k) => k.timeSec)).toEqual([0, 1, 2, 3]);
    const f = (k: { pose: { canvases: Record<string, { editPoints: [number, number][] }> } }) => k.pose.canvases.flat.editPoints[0][0];
    const [a, , b] = reduced.animation.keys.slice(1);
    for (const k of all.animation.keys.filter((k) => k.timeSec > 1 && k.timeSec < 2)) {
      expect(f(k)).toBeCloseTo(f(a) + (k.timeSec - 1) * (f(b) - f(a)), 5);
    }
    expect(() => captureToAnimation(ramp, rig, solver, { tolerance: 1 })).toThrow(/tolerance must be in \[0, 1\)/);
  });

  it('smoothing (a Gaussian over time): a step becomes a monotone ramp centred on it', () => {
    const step = parseFaceCapture('time,JawRight\n0,0\n0.95,0\n1,1\n2,1\n');
    const shift = (a: ReturnType<typeof captureToAnimation>, t: number) => {
      const k = a.animation.keys.find((k) => Math.abs(k.timeSec - t) < 1e-9)!;
      solver.loadPose(k.pose);
      solver.solve();
      const d = solver.positions[3 * j('f')] - solver.restPositions[3 * j('f')];
      solver.reset();
      return d / 0.035;
    };
    const raw = captureToAnimation(step, rig, solver, { fps: 20 });
    const smooth = captureToAnimation(step, rig, solver, { fps: 20, smooth: 0.1 });
    expect(shift(raw, 0.9)).toBeCloseTo(0, 6);
    expect(shift(smooth, 0.9)).toBeGreaterThan(0.1);
    expect(shift(smooth, 1)).toBeGreaterThan(0.35);
    expect(shift(smooth, 1)).toBeLessThan(0.8);
    let prev = -1;
    for (const t of [0, 0.7, 0.8, 0.9, 1, 1.1, 1.2, 1.3, 2]) {
      const v = shift(smooth, t);
      expect(v).toBeGreaterThanOrEqual(prev - 1e-9);
      prev = v;
    }
    expect(shift(smooth, 0)).toBeCloseTo(0, 4);
    expect(shift(smooth, 2)).toBeCloseTo(1, 4);
    expect(() => captureToAnimation(step, rig, solver, { smooth: -1 })).toThrow(/smooth must be 0 … 10 seconds/);
  });

  it('a capture of shapes the character lacks is refused with the names it has', () => {
    const other = parseFaceCapture('time,CheekPuff\n0,0\n1,1\n');
    expect(() => captureToAnimation(other, rig, solver)).toThrow(/none of the capture's 1 blendshapes is a morph target of this character \(it has mouthSmileLeft, jawRight\)/);
    expect(() => captureToAnimation(capture, { shapes: ['jawOpen'], deltas: new Float32Array(3) }, solver)).toThrow(/expected 1 shapes × 6 joints × 3/);
    expect(() => captureToAnimation(capture, rig, solver, { fps: 0 })).toThrow(/fps must be in/);
  });

  it('eye look columns become the keys\' gaze (not curves), played back as those shapes by animationToCapture', () => {
    // A glance to the character's left and up, then down: the lids' share stays with the gaze.
    const look = parseFaceCapture('time,MouthSmileLeft,EyeLookOutLeft,EyeLookInRight,EyeLookUpLeft,EyeLookUpRight,EyeLookDownLeft\n0,0,0,0,0,0,0\n1,0.5,0.8,0.6,0.4,0.2,0\n2,0,0,0,0,0,1\n');
    const conv = captureToAnimation(look, rig, solver, { fps: 1 });
    expect(conv.used).toEqual(['mouthSmileLeft', 'eyeLookOutLeft', 'eyeLookInRight', 'eyeLookUpLeft', 'eyeLookUpRight', 'eyeLookDownLeft']);
    expect(conv.animation.keys.map((k) => k.pose.gaze)).toEqual([[0, 0], [0.7, 0.3], [0, -0.5]]);
    const back = animationToCapture(conv.animation, solver, rig, { fps: 1 });
    const col = (n: string) => back.shapes.indexOf(n);
    const S = back.shapes.length;
    expect(back.weights[S + col('eyeLookOutLeft')]).toBeCloseTo(0.7, 6);
    expect(back.weights[S + col('eyeLookInRight')]).toBeCloseTo(0.7, 6);
    expect(back.weights[S + col('eyeLookUpRight')]).toBeCloseTo(0.3, 6);
    expect(back.weights[2 * S + col('eyeLookDownLeft')]).toBeCloseTo(0.5, 6);
    expect(back.weights[2 * S + col('eyeLookInLeft')]).toBe(0);
    // A capture of the eyes alone still converts: keys with a gaze and no curves.
    const eyes = captureToAnimation(parseFaceCapture('time,EyeLookUpLeft,EyeLookUpRight\n0,0,0\n1,1,1\n'), rig, solver, { fps: 1 });
    expect(eyes.animation.keys.map((k) => [Object.keys(k.pose.canvases).length, k.pose.gaze])).toEqual([[0, [0, 0]], [0, [0, 1]]]);
  });

  it('animationToCapture keeps frames on the grid; a last key between two frames is held on to the next (the take ends on it)', () => {
    const take = parseFaceCapture('time,MouthSmileLeft\n0,0\n1,0.25\n2.45,0.8\n');
    const conv = captureToAnimation(take, rig, solver, { fps: 1 });
    expect(conv.animation.keys.map((k) => k.timeSec)).toEqual([0, 1, 2, 2.45]);
    const back = animationToCapture(conv.animation, solver, rig, { fps: 1 });
    expect([...back.times]).toEqual([0, 1, 2, 3]);
    // the held frame is the last key's own: what a rate with 2.45 s on its grid gives there
    const S = back.shapes.length;
    const fine = animationToCapture(conv.animation, solver, rig, { fps: 20 });
    const at = [...fine.times].findIndex((t) => Math.abs(t - 2.45) < 1e-9);
    expect(at).toBe(fine.times.length - 1);
    expect([...back.weights.subarray(3 * S, 4 * S)]).toEqual([...fine.weights.subarray(at * S, (at + 1) * S)]);
    expect(back.weights[3 * S + back.shapes.indexOf('mouthSmileLeft')]).toBeGreaterThan(back.weights[S + back.shapes.indexOf('mouthSmileLeft')]);
    // on the grid, nothing is added
    expect([...animationToCapture({ ...conv.animation, keys: conv.animation.keys.slice(0, 3) }, solver, rig, { fps: 1 }).times]).toEqual([0, 1, 2]);
  });

  it('too long for an animation at that rate: the message says to lower the fps', () => {
    const long = parseFaceCapture('time,MouthSmileLeft\n0,0\n400,1\n');
    expect(() => captureToAnimation(long, rig, solver, { fps: 30 })).toThrow(/lasts 400\.0 s: 12001 keys at 30 fps, more than the 10000.*lower fps \(24 or less\)/);
    expect(captureToAnimation(long, rig, solver, { fps: 24 }).animation.keys).toHaveLength(9601);
  });

  it('longer than an animation may last: refused before any key is made (1e7 s was 3e8 keys and a crash); a sparse capture\'s rate is not rounded to 0', () => {
    for (const end of ['4000', '1e7', '1e308']) {
      const capture = parseFaceCapture(`time,MouthSmileLeft\n0,0\n${end},1\n`);
      expect(() => captureToAnimation(capture, rig, solver, { fps: 1 })).toThrow(/an animation lasts at most 3600 s: cut the capture/);
    }
    expect(parseFaceCapture('time,MouthSmileLeft\n0,0\n4000,1\n').fps).toBe(0.00025);
  });
});

describe('anchorJoints / createCaptureRig', () => {
  it('anchors each joint to its closest skin point and blends the vertex deltas there (oracle: a linear field is reproduced exactly)', () => {
    const head = sphereMesh(R, [0, 0, 0], 24, 48);
    const joints = [...onSphere(0.01, 0.02), ...onSphere(-0.03, -0.01), ...onSphere(0.02, -0.04)];
    const anchors = anchorJoints(head.positions, head.index, joints);
    for (let i = 0; i < 3; i++) {
      expect(anchors.distance[i]).toBeLessThan(0.001);
      const w = anchors.weights.slice(3 * i, 3 * i + 3);
      expect(w[0] + w[1] + w[2]).toBeCloseTo(1, 12);
    }
    // A delta field linear in position (shape 0: d = 0.1·p; shape 1: constant) blends to its
    // value at the anchor point.
    const rig = createCaptureRig(anchors, ['a', 'b'], (s, v, out) => {
      for (let k = 0; k < 3; k++) out[k] = s === 0 ? 0.1 * head.positions[3 * v + k] : [0.001, 0, -0.002][k];
    });
    for (let i = 0; i < 3; i++) {
      for (let k = 0; k < 3; k++) {
        let p = 0;
        for (let q = 0; q < 3; q++) p += anchors.weights[3 * i + q] * head.positions[3 * anchors.vertices[3 * i + q] + k];
        expect(rig.deltas[3 * i + k]).toBeCloseTo(0.1 * p, 7);
        expect(rig.deltas[(3 + i) * 3 + k]).toBeCloseTo([0.001, 0, -0.002][k], 9);
      }
    }
    expect(() => anchorJoints(head.positions, [], joints)).toThrow(/no triangles/);
  });
});

describe('createBlendshapeFit / serializeFaceCapture', () => {
  it('recovers the weights of separable shapes (within the ridge bias), bounded to [0, 1]', () => {
    // Three joints, three shapes moving different joints in X, Y; a fourth that only moves Z
    // (the fit ignores Z by default, so it stays 0).
    const deltas = new Float32Array(4 * 9);
    deltas.set([0.01, 0, 0], 0); // shape a: joint 0 right
    deltas.set([0, 0.01, 0], 9 + 3); // shape b: joint 1 up
    deltas.set([0.005, 0.005, 0], 18 + 6); // shape c: joint 2 diagonal
    deltas.set([0, 0, 0.01], 27 + 6); // shape d: joint 2 out
    const fit = createBlendshapeFit({ shapes: ['a', 'b', 'c', 'd'], deltas }, { regularization: 1e-6, sparsity: 0 });
    const w = fit.fit([0.006, 0, 0, 0, 0.002, 0, 0.004, 0.004, 0.003]);
    expect(w[0]).toBeCloseTo(0.6, 4);
    expect(w[1]).toBeCloseTo(0.2, 4);
    expect(w[2]).toBeCloseTo(0.8, 4);
    expect(w[3]).toBe(0);
    const big = fit.fit([0.03, 0, 0, 0, -0.01, 0, 0, 0, 0]);
    expect(big[0]).toBe(1); // clamped above
    expect(big[1]).toBe(0); // and below
    expect(() => fit.fit([0, 0])).toThrow(/2 displacement values; expected 9/);
  });

  it('shapePeaks: the highest weight of each shape, above the threshold, strongest first', () => {
    const cap = parseFaceCapture('time,JawOpen,EyeBlinkLeft,MouthPucker\n0,0.2,0,0.01\n1,0.9,0.5,0.04\n2,0.1,0.7,0\n');
    expect(shapePeaks(cap).map(([n, m]) => [n, Number(m.toFixed(3))])).toEqual([['jawOpen', 0.9], ['eyeBlinkLeft', 0.7]]);
    expect(shapePeaks(cap, 0).length).toBe(3);
  });

  it('writes a Live Link Face CSV that parseFaceCapture reads back (times, rate, weights to 1e-6)', () => {
    const capture = {
      times: Float64Array.from({ length: 75 }, (_, i) => i / 30),
      shapes: ['jawOpen', 'eyeBlinkLeft'],
      weights: Float32Array.from({ length: 150 }, (_, i) => (i % 17) / 16),
      fps: 30, ignored: [], clamped: 0,
    };
    const text = serializeFaceCapture(capture);
    expect(text.split('\n')[0]).toBe('Timecode,BlendShapeCount,JawOpen,EyeBlinkLeft,HeadYaw,HeadPitch,HeadRoll,LeftEyeYaw,LeftEyePitch,LeftEyeRoll,RightEyeYaw,RightEyePitch,RightEyeRoll');
    expect(text.split('\n')[32]).toMatch(/^00:00:01:01\.000,11,/);
    const back = parseFaceCapture(text);
    expect(back.fps).toBe(30);
    expect(back.shapes).toEqual(capture.shapes);
    for (let i = 0; i < 75; i++) expect(back.times[i]).toBeCloseTo(capture.times[i], 9);
    for (let i = 0; i < 150; i++) expect(back.weights[i]).toBeCloseTo(capture.weights[i], 6);
  });
});
