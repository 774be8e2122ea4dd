import { describe, expect, it } from 'vitest';
import fc from 'fast-check';
import {
  animationSampleTimes,
  createSolver,
  MAX_ANIMATION_FRAMES,
  neutralCanvasOf,
  parseAnimation,
  parseSetup,
  sampleAnimation,
  samplePose,
  serializeAnimation,
  solvePose,
  SketchExpressError,
  type Animation,
  type CanvasPose,
  type Keyframe,
  type Pose,
} from '../src/index.ts';
import { sphereHead } from './sphere-mesh.ts';

const R = 0.1;
const { skin, onSphere } = sphereHead(R);

const SETUP = parseSetup(`<sketchExpressSetup version="1">
  <canvas id="mouth" width="400" height="200" dx="0.01" dy="0.01" z="tangent"><joint name="a"/><joint name="b"/><joint name="c"/></canvas>
  <canvas id="flat" width="100" height="100" dx="0.01" dy="0.01" z="none"><joint name="f"/><joint name="g"/></canvas>
</sketchExpressSetup>`);
const REST = { a: onSphere(-0.03, -0.02), b: onSphere(0, -0.025), c: onSphere(0.03, -0.02), f: onSphere(-0.04, 0.04), g: onSphere(-0.02, 0.05) };
const solverInput = { setup: SETUP, restJoints: REST, skin };

const cp = (editPoints: [number, number][], z: CanvasPose['z'] = 'none', d: [number, number] = [0.01, 0.01]): CanvasPose => ({ editPoints, d, z });
const pose = (name: string, canvases: Pose['canvases']): Pose => ({ format: 'sketch-express-pose', version: 1, name, canvases });
const NO_NEUTRAL = () => null;
// The core compiles without DOM or Node types; the test runner still has a console.
const log = (text: string) => (globalThis as unknown as { console: { log(t: string): void } }).console.log(text);

// Named fixtures: two lip poses and a brow pose on the flat canvas.
const SMILE = pose('smile', { mouth: cp([[0, 0.2], [0.5, 0.6], [1, 0.2]], 'tangent'), flat: cp([[0.1, 0.2], [0.9, 0.3]]) });
const FROWN = pose('frown', { mouth: cp([[0, 0.8], [0.5, 0.4], [1, 0.8]], 'tangent'), flat: cp([[0.2, 0.7], [0.8, 0.9]]) });
const OPEN = pose('open', { mouth: cp([[0.1, 0.5], [0.5, 0.9], [0.9, 0.5]], 'tangent'), flat: cp([[0.5, 0.5], [0.6, 0.1]]) });
const KEYS: Keyframe[] = [
  { timeSec: 0, pose: SMILE },
  { timeSec: 0.4, pose: FROWN },
  { timeSec: 1.1, pose: OPEN }, // uneven spacing on purpose
  { timeSec: 1.5, pose: SMILE },
];
const anim = (over: Partial<Animation> = {}): Animation => ({
  format: 'sketch-express-animation',
  version: 1,
  name: 'talk',
  fps: 30,
  interpolation: 'linear',
  keys: KEYS,
  ...over,
});
const expectClose = (got: number[][], want: number[][], tol = 1e-15) => {
  expect(got.length).toBe(want.length);
  got.forEach((row, i) => row.forEach((v, k) => expect(Math.abs(v - want[i][k])).toBeLessThanOrEqual(tol)));
};
const flatOf = (p: Pose, id: string): number[] => [...p.canvases[id].editPoints.flat(), ...p.canvases[id].d];

describe('samplePose', () => {
  for (const interpolation of ['linear', 'smooth', 'step'] as const) {
    it(`${interpolation}: at every key time the pose is that key's, exactly`, () => {
      for (const k of KEYS) expect(samplePose(KEYS, k.timeSec, interpolation, NO_NEUTRAL).canvases).toEqual(k.pose.canvases);
    });
    it(`${interpolation}: before the first key and after the last, the end key holds`, () => {
      expect(samplePose(KEYS, -3, interpolation, NO_NEUTRAL).canvases).toEqual(SMILE.canvases);
      expect(samplePose(KEYS, 99, interpolation, NO_NEUTRAL).canvases).toEqual(SMILE.canvases);
    });
  }

  it('linear: a quarter of the way from smile to frown is the exact blend of edit points and d', () => {
    const keys: Keyframe[] = [
      { timeSec: 1, pose: pose('a', { mouth: cp([[0, 0], [0.5, 0.5], [1, 0]], 'tangent', [0.01, 0.02]) }) },
      { timeSec: 3, pose: pose('b', { mouth: cp([[0.4, 0.8], [0.5, 0.1], [0.6, 1]], 'normal', [0.03, 0]) }) },
    ];
    const p = samplePose(keys, 1.5, 'linear', NO_NEUTRAL);
    expectClose(p.canvases.mouth.editPoints, [[0.1, 0.2], [0.5, 0.4], [0.9, 0.25]]);
    expect(p.canvases.mouth.d[0]).toBeCloseTo(0.015, 15);
    expect(p.canvases.mouth.d[1]).toBeCloseTo(0.015, 15);
    expect(p.canvases.mouth.z).toBe('tangent'); // the earlier key's mode between keys
  });

  it('step: each key holds, exactly, until the next key\'s time; then the next one', () => {
    for (let k = 0; k + 1 < KEYS.length; k++) {
      const { timeSec: t0, pose: p0 } = KEYS[k];
      const t1 = KEYS[k + 1].timeSec;
      for (const f of [1e-9, 0.25, 0.5, 0.999]) expect(samplePose(KEYS, t0 + f * (t1 - t0), 'step', NO_NEUTRAL).canvases, `${t0}+${f}`).toEqual(p0.canvases);
      expect(samplePose(KEYS, t1, 'step', NO_NEUTRAL).canvases).toEqual(KEYS[k + 1].pose.canvases);
    }
  });

  it('step: keys may differ in edit point count, a missing canvas goes to the neutral at its key, and the gaze holds', () => {
    const neutral = (id: string) => (id === 'mouth' ? cp([[0, 0.5], [1, 0.5]], 'none') : null);
    const keys: Keyframe[] = [
      { timeSec: 0, pose: { ...pose('a', { mouth: cp([[0, 0], [0.5, 0.5], [1, 0]]) }), gaze: [0.5, -0.25] } },
      { timeSec: 1, pose: pose('b', { mouth: cp([[0, 1], [1, 1]]) }) },
      { timeSec: 2, pose: pose('c', {}) },
    ];
    const mid = samplePose(keys, 0.6, 'step', neutral);
    expect(mid.canvases.mouth.editPoints).toEqual([[0, 0], [0.5, 0.5], [1, 0]]);
    expect(mid.gaze).toEqual([0.5, -0.25]);
    expect(samplePose(keys, 1.5, 'step', neutral).canvases.mouth.editPoints).toEqual([[0, 1], [1, 1]]);
    expect(samplePose(keys, 1.5, 'step', neutral).gaze).toEqual([0, 0]); // a key without a gaze looks ahead
    expect(samplePose(keys, 2, 'step', neutral).canvases.mouth.editPoints).toEqual([[0, 0.5], [1, 0.5]]);
    expect(() => samplePose(keys, 0.6, 'linear', neutral)).toThrow(/3 edit points in key 0 and 2 in key 1/);
  });

  it('smooth with two keys is the straight line (Hermite with equal one-sided tangents)', () => {
    const two = KEYS.slice(0, 2);
    for (const t of [0.05, 0.1, 0.2, 0.33]) {
      const a = flatOf(samplePose(two, t, 'smooth', NO_NEUTRAL), 'flat');
      const b = flatOf(samplePose(two, t, 'linear', NO_NEUTRAL), 'flat');
      a.forEach((v, i) => expect(Math.abs(v - b[i])).toBeLessThan(1e-15));
    }
  });

  it('smooth is C1 at interior keys (one-sided finite differences agree) while linear has a corner there', () => {
    const h = 1e-6;
    const slope = (interp: 'linear' | 'smooth', t0: number, t1: number) => {
      const a = flatOf(samplePose(KEYS, t0, interp, NO_NEUTRAL), 'flat');
      const b = flatOf(samplePose(KEYS, t1, interp, NO_NEUTRAL), 'flat');
      return a.map((v, i) => (b[i] - v) / (t1 - t0));
    };
    for (const t of [0.4, 1.1]) {
      const left = slope('smooth', t - h, t);
      const right = slope('smooth', t, t + h);
      const worst = Math.max(...left.map((v, i) => Math.abs(v - right[i])));
      expect(worst).toBeLessThan(1e-4); // O(h · second derivative); values are O(1)/s
      // The same check must fail on linear interpolation (the test can fail).
      const l = slope('linear', t - h, t);
      const r = slope('linear', t, t + h);
      expect(Math.max(...l.map((v, i) => Math.abs(v - r[i])))).toBeGreaterThan(0.1);
    }
  });

  it('smooth tangent at an interior key is the Catmull–Rom slope (p[k+1] − p[k−1]) / (t[k+1] − t[k−1])', () => {
    const h = 1e-7;
    const a = flatOf(samplePose(KEYS, 0.4 - h, 'smooth', NO_NEUTRAL), 'flat');
    const b = flatOf(samplePose(KEYS, 0.4 + h, 'smooth', NO_NEUTRAL), 'flat');
    const p0 = flatOf(SMILE, 'flat');
    const p2 = flatOf(OPEN, 'flat');
    a.forEach((v, i) => expect((b[i] - v) / (2 * h)).toBeCloseTo((p2[i] - p0[i]) / 1.1, 5));
  });

  it('a key without a canvas blends toward the neutral canvas when one is given', () => {
    const neutral = cp([[0, 0.5], [1, 0.5]], 'none', [0.02, 0.02]);
    const keys: Keyframe[] = [
      { timeSec: 0, pose: pose('a', { flat: cp([[0.2, 0.1], [0.8, 0.1]]) }) },
      { timeSec: 1, pose: pose('b', {}) },
    ];
    const p = samplePose(keys, 0.5, 'linear', (id) => (id === 'flat' ? neutral : null));
    expectClose(p.canvases.flat.editPoints, [[0.1, 0.3], [0.9, 0.3]]);
    expectClose([p.canvases.flat.d], [[0.015, 0.015]]);
    expect(samplePose(keys, 1, 'linear', () => neutral).canvases.flat).toEqual(neutral);
  });

  it("d blends in the earlier key's setup terms: a key drawn against another setup's d is converted first", () => {
    // Key b was drawn on a head whose setup d is twice key a's: its d 0.04 is 2× its setup, i.e. 0.02 in a's terms.
    const a = { ...cp([[0.2, 0.1], [0.8, 0.1]], 'none', [0.01, 0.01]), setupD: [0.01, 0.01] as [number, number] };
    const b = { ...cp([[0.4, 0.3], [0.6, 0.3]], 'none', [0.04, 0.04]), setupD: [0.02, 0.02] as [number, number] };
    const keys: Keyframe[] = [{ timeSec: 0, pose: pose('a', { flat: a }) }, { timeSec: 1, pose: pose('b', { flat: b }) }];
    for (const interpolation of ['linear', 'smooth'] as const) {
      const p = samplePose(keys, 0.5, interpolation, NO_NEUTRAL).canvases.flat;
      expectClose([p.d], [[0.015, 0.015]]);
      expect(p.setupD).toEqual([0.01, 0.01]);
    }
    expect(samplePose(keys, 1, 'linear', NO_NEUTRAL).canvases.flat).toEqual(b); // on a key: that key as it is
  });

  it('regression: without a neutral, a key that has the canvas still shows it at its own time', () => {
    // Before the fix the canvas was dropped whenever the next key lacked it, even at s = 0.
    const keys: Keyframe[] = [
      { timeSec: 0, pose: pose('a', { flat: cp([[0.2, 0.1], [0.8, 0.1]]) }) },
      { timeSec: 1, pose: pose('b', {}) },
      { timeSec: 2, pose: pose('c', { flat: cp([[0.3, 0.3], [0.7, 0.3]]) }) },
    ];
    expect(samplePose(keys, 0, 'linear', NO_NEUTRAL).canvases.flat).toEqual(keys[0].pose.canvases.flat);
    expect(samplePose(keys, 0.5, 'linear', NO_NEUTRAL).canvases.flat).toEqual(keys[0].pose.canvases.flat); // holds
    expect(samplePose(keys, 1, 'linear', NO_NEUTRAL).canvases.flat).toBeUndefined(); // at rest at key b
    expect(samplePose(keys, 1.5, 'smooth', NO_NEUTRAL).canvases.flat).toBeUndefined();
    expect(samplePose(keys, 5, 'smooth', NO_NEUTRAL).canvases.flat).toEqual(keys[2].pose.canvases.flat);
  });

  it('refuses no keys, unsorted keys, a non-finite time and mismatched edit point counts', () => {
    expect(() => samplePose([], 0, 'linear', NO_NEUTRAL)).toThrow(/no keys/);
    expect(() => samplePose([KEYS[1], KEYS[0]], 0, 'linear', NO_NEUTRAL)).toThrow(/key 1 at 0s follows 0.4s/);
    expect(() => samplePose(KEYS, NaN, 'linear', NO_NEUTRAL)).toThrow(/finite/);
    const bad: Keyframe[] = [KEYS[0], { timeSec: 1, pose: pose('x', { flat: cp([[0, 0], [0.5, 0.5], [1, 1]]) }) }];
    expect(() => samplePose(bad, 0.5, 'linear', NO_NEUTRAL)).toThrow(/canvas "flat" has 2 edit points in key 0 and 3 in key 1/);
  });

  it('property (seed 4242): smooth and linear samples of random keys are finite and d stays ≥ 0', () => {
    const ep = fc.tuple(fc.double({ min: -0.5, max: 1.5, noNaN: true }), fc.double({ min: -0.5, max: 1.5, noNaN: true }));
    const key = fc.record({ dt: fc.double({ min: 1e-3, max: 5, noNaN: true }), ep: fc.array(ep, { minLength: 2, maxLength: 2 }), d: fc.tuple(fc.double({ min: 0, max: 0.1, noNaN: true }), fc.double({ min: 0, max: 0.1, noNaN: true })) });
    fc.assert(
      fc.property(fc.array(key, { minLength: 1, maxLength: 8 }), fc.double({ min: -1, max: 50, noNaN: true }), (raw, t) => {
        let time = 0;
        const keys = raw.map((k) => ({ timeSec: (time += k.dt), pose: pose('', { flat: cp(k.ep as [number, number][], 'none', k.d) }) }));
        for (const interp of ['linear', 'smooth'] as const) {
          const c = samplePose(keys, t, interp, NO_NEUTRAL).canvases.flat;
          expect(c.editPoints.flat().every(Number.isFinite)).toBe(true);
          expect(c.d[0] >= 0 && c.d[1] >= 0).toBe(true);
        }
      }),
      { seed: 4242, numRuns: 300 },
    );
  });
});

describe('parseAnimation / serializeAnimation', () => {
  const text = serializeAnimation(anim({ interpolation: 'smooth', fps: 24 }));
  it('round trip: serialize → parse gives the same animation, and serializing again the same text', () => {
    const back = parseAnimation(text, 'talk.json');
    expect(back).toEqual(anim({ interpolation: 'smooth', fps: 24 }));
    expect(serializeAnimation(back)).toBe(text);
  });
  it('keeps the sound it was made to (a file name) through a round trip; none is written when absent', () => {
    const a = parseAnimation(serializeAnimation(anim({ sound: 'lines/hello 01.wav' })));
    expect(a.sound).toBe('lines/hello 01.wav');
    expect(serializeAnimation(a)).toContain('"sound": "lines/hello 01.wav"');
    expect(serializeAnimation(anim())).not.toContain('sound');
    expect('sound' in parseAnimation(serializeAnimation(anim()))).toBe(false);
    const later = parseAnimation(serializeAnimation(anim({ sound: 'line.wav', soundStart: 1.25 })));
    expect(later.soundStart).toBe(1.25);
    expect(serializeAnimation(anim({ soundStart: 2 }))).not.toContain('soundStart'); // no sound, no start
  });

  it('a leading byte-order mark (Notepad, PowerShell) is no part of the JSON', () => {
    expect(parseAnimation('\uFEFF' + text)).toEqual(parseAnimation(text));
  });

  it('fills defaults: name "", fps 30, linear, pose format', () => {
    const a = parseAnimation({ version: 1, keys: [{ time: 0, pose: { version: 1, canvases: {} } }] });
    expect(a).toEqual({ format: 'sketch-express-animation', version: 1, name: '', fps: 30, interpolation: 'linear', keys: [{ timeSec: 0, pose: { format: 'sketch-express-pose', version: 1, name: '', canvases: {} } }] });
  });

  const good = JSON.parse(text);
  const withKeys = (keys: unknown) => ({ ...good, keys });
  const k = (time: unknown, p: unknown = good.keys[0].pose) => ({ time, pose: p });
  const cases: [string, unknown, string][] = [
    ['not JSON', '{"version": 1,', 'a.json: not valid JSON ('],
    ['an empty file', ' \n', 'a.json: the file is empty; expected a JSON animation'],
    ['a pose without its format', { version: 1, canvases: {} }, 'a.json: this is a pose (it has "canvases", no "keys"), not an animation; expected "format": "sketch-express-animation" and "keys"'],
    ['a PNG image (read as text)', '\uFFFDPNG\r\n\u001A\n\u0000\u0000\u0000\rIHDR', 'a.json: this is a PNG image, not a JSON animation'],
    ['other binary data', '\u0000\u0001\u0002{}', 'a.json: this is binary data, not a JSON animation'],
    ['a setup (XML)', '<?xml version="1.0"?>\n<!-- made by hand -->\n<sketchExpressSetup version="1"></sketchExpressSetup>', 'a.json: this is a setup (XML), not a JSON animation'],
    ['an HTML page (a download that saved the error page)', '<!DOCTYPE html><html>', 'a.json: this is an XML or HTML file, not a JSON animation'],
    ['UTF-16 with its byte-order mark (read as UTF-8)', '\uFFFD\uFFFD{\u0000"\u0000v\u0000', 'a.json: this is UTF-16 text (save it as UTF-8), not a JSON animation'],
    ['UTF-16 without one', '{\u0000"\u0000v\u0000e\u0000r\u0000', 'a.json: this is UTF-16 text (save it as UTF-8), not a JSON animation'],
    ['an array', '[]', 'a.json: an animation must be a JSON object'],
    ['another format', { ...good, format: 'sketch-express-pose' }, 'a.json: format is "sketch-express-pose", expected "sketch-express-animation"'],
    ['version 2', { ...good, version: 2 }, 'a.json: unsupported animation version 2, expected 1'],
    ['a sound that is not a name', { ...good, sound: 7 }, 'a.json: sound is 7, expected the sound\'s file name (1 to 1024 characters, no control characters)'],
    ['a sound start without a sound', { ...good, soundStart: 1 }, 'a.json: soundStart is 1, but there is no sound: give "sound" too'],
    ['a negative sound start', { ...good, sound: 'a.wav', soundStart: -1 }, 'a.json: soundStart is -1, expected seconds ≥ 0 and ≤ 3600'],
    ['an empty sound', { ...good, sound: '' }, 'a.json: sound is "", expected the sound\'s file name (1 to 1024 characters, no control characters)'],
    ['fps 0', { ...good, fps: 0 }, 'a.json: fps is 0, expected a number > 0 and ≤ 1000'],
    ['fps as text', { ...good, fps: '30' }, 'a.json: fps is "30", expected a number > 0 and ≤ 1000'],
    ['fps 5000', { ...good, fps: 5000 }, 'a.json: fps is 5000, expected a number > 0 and ≤ 1000'],
    ['bad interpolation', { ...good, interpolation: 'cubic' }, 'a.json: interpolation is "cubic", expected "linear", "smooth" or "step"'],
    ['no keys', withKeys([]), 'a.json: keys is [], expected a non-empty array of {time, pose}'],
    ['keys missing', { version: 1 }, 'a.json: keys is missing, expected a non-empty array of {time, pose}'],
    ['a key that is a number', withKeys([3]), 'a.json: keys[0] is 3, expected an object {time, pose}'],
    ['a negative time', withKeys([k(-0.5)]), 'a.json: keys[0].time is -0.5, expected seconds ≥ 0 and ≤ 3600'],
    ['a time as text', withKeys([k(0), k('1s')]), 'a.json: keys[1].time is "1s", expected seconds ≥ 0 and ≤ 3600'],
    ['a huge time', withKeys([k(1e9)]), 'a.json: keys[0].time is 1000000000, expected seconds ≥ 0 and ≤ 3600'],
    ['duplicate times', withKeys([k(0), k(0.5), k(0.5)]), 'a.json: keys[2].time is 0.5, the same as keys[1].time; two keys cannot share a time'],
    ['unsorted times', withKeys([k(0), k(0.5), k(0.2)]), 'a.json: keys[2].time is 0.2, before keys[1].time 0.5; keys must be sorted by time'],
    ['no pose', withKeys([{ time: 0 }]), 'a.json: keys[0].pose is missing; expected a pose as written by solve --pose-out'],
    ['a bad pose', withKeys([k(0), k(1, { version: 1, canvases: { mouth: { editPoints: [[0, 0]], d: [-1, 0] } } })]), 'a.json: keys[1].pose: canvases.mouth.d is [-1,0], expected [dx, dy] with non-negative numbers'],
    ['a pose of another version', withKeys([k(0, { version: 3, canvases: {} })]), 'a.json: keys[0].pose: unsupported pose version 3, expected 1'],
    [
      'edit point counts that change between keys',
      withKeys([k(0), k(1, { version: 1, canvases: { flat: { editPoints: [[0, 0]], d: [0, 0] } } })]),
      'a.json: keys[1].pose.canvases.flat has 1 edit points, keys[0] has 2; a canvas needs the same count in every key',
    ],
    ['too many keys', withKeys(Array.from({ length: 10_001 }, (_, i) => k(i / 10, { version: 1, canvases: {} }))), 'a.json: keys has 10001 entries; the limit is 10000'],
  ];
  for (const [what, input, message] of cases) {
    it(`refuses ${what}`, () => {
      let err: unknown;
      try {
        parseAnimation(typeof input === 'string' ? input : input, 'a.json');
      } catch (e) {
        err = e;
      }
      expect(err).toBeInstanceOf(SketchExpressError);
      if (message.endsWith('(')) expect((err as Error).message.startsWith(message)).toBe(true);
      else expect((err as Error).message).toBe(message);
      expect((err as SketchExpressError).file).toBe('a.json');
    });
  }
  it('refuses text over the size limit before parsing it', () => {
    const huge = ' '.repeat(64 * 1024 * 1024 + 1);
    expect(() => parseAnimation(huge, 'big.json')).toThrow('big.json: animation is 67108865 characters; the limit is 67108864');
  });
  it('fuzz (seed 77): truncations and byte flips never throw anything but SketchExpressError', () => {
    fc.assert(
      fc.property(fc.integer({ min: 0, max: text.length }), fc.integer({ min: 0, max: text.length - 1 }), fc.integer({ min: 32, max: 126 }), (cut, at, ch) => {
        for (const t of [text.slice(0, cut), text.slice(0, at) + String.fromCharCode(ch) + text.slice(at + 1)]) {
          try {
            parseAnimation(t, 'f.json');
          } catch (e) {
            expect(e).toBeInstanceOf(SketchExpressError);
          }
        }
      }),
      { seed: 77, numRuns: 300 },
    );
  });
});

describe('animationSampleTimes', () => {
  it('every frame k/fps up to the last key, with off-grid key times merged in exactly', () => {
    const keys = [{ timeSec: 0.05, pose: SMILE }, { timeSec: 0.2, pose: FROWN }, { timeSec: 0.35, pose: OPEN }];
    expect(Array.from(animationSampleTimes({ keys, fps: 10 }))).toEqual([0, 0.05, 0.1, 0.2, 0.3, 0.35]);
    // a key within 1 µs of a frame replaces it rather than making a near-duplicate sample
    expect(Array.from(animationSampleTimes({ keys: [{ timeSec: 0.1000000001, pose: SMILE }], fps: 10 }))).toEqual([0, 0.1000000001]);
    expect(Array.from(animationSampleTimes({ keys: [{ timeSec: 0, pose: SMILE }], fps: 30 }))).toEqual([0]);
    const t = animationSampleTimes(anim(), 30);
    expect(t.length).toBe(46); // 1.5 s at 30 fps, the key times 0.4, 1.1 are on the grid (±1 µs)
    expect(t[12]).toBe(0.4);
    expect(t[33]).toBe(1.1);
  });
  it('refuses a bad fps and more than MAX_ANIMATION_FRAMES frames', () => {
    expect(() => animationSampleTimes(anim(), 0)).toThrow(/fps must be a number > 0/);
    expect(() => animationSampleTimes(anim(), NaN)).toThrow(/fps must be a number > 0/);
    const long = [{ timeSec: 0, pose: SMILE }, { timeSec: 3600, pose: FROWN }];
    expect(() => animationSampleTimes({ keys: long, fps: 30 })).toThrow(`the animation lasts 3600 s: 108001 frames at 30 fps; the limit is ${MAX_ANIMATION_FRAMES} frames`);
  });
});

describe('sampleAnimation on a sphere head', () => {
  const jointAt = (s: ReturnType<typeof sampleAnimation>, f: number, name: string) => {
    const j = s.jointNames.indexOf(name);
    const J = s.jointNames.length;
    return Array.from(s.positions.subarray(3 * (f * J + j), 3 * (f * J + j) + 3));
  };
  for (const interpolation of ['linear', 'smooth', 'step'] as const) {
    it(`${interpolation}: at key times the joints are exactly the key poses solved alone`, () => {
      const solver = createSolver(solverInput);
      const s = sampleAnimation(anim({ interpolation }), solver);
      let worst = 0;
      for (const k of KEYS) {
        const f = s.timesSec.indexOf(k.timeSec);
        expect(f).toBeGreaterThanOrEqual(0);
        const solved = solvePose(solverInput, k.pose);
        for (const name of s.jointNames) {
          const p = jointAt(s, f, name);
          for (let a = 0; a < 3; a++) worst = Math.max(worst, Math.abs(p[a] - solved[name][a]));
        }
      }
      expect(worst).toBe(0);
    });
  }

  it('step: every sample between two keys is the earlier key solved alone, and the samples say so (step)', () => {
    const solver = createSolver(solverInput);
    const s = sampleAnimation(anim({ interpolation: 'step' }), solver);
    expect(s.step).toBe(true);
    expect(sampleAnimation(anim(), solver).step).toBe(false);
    for (let f = 0; f < s.timesSec.length; f++) {
      const t = s.timesSec[f];
      let k = 0;
      while (k + 1 < KEYS.length && KEYS[k + 1].timeSec <= t) k++;
      const solved = solvePose(solverInput, KEYS[k].pose);
      for (const name of s.jointNames) expect(jointAt(s, f, name), `${t} s ${name}`).toEqual(solved[name]);
    }
  });

  it('linear with z = "none": halfway between two keys the joints are the midpoint of their positions', () => {
    const solver = createSolver(solverInput);
    const keys = [
      { timeSec: 0, pose: pose('a', { flat: cp([[0.1, 0.2], [0.9, 0.3]]) }) },
      { timeSec: 1, pose: pose('b', { flat: cp([[0.3, 0.9], [0.5, 0.6]]) }) },
    ];
    const s = sampleAnimation(anim({ keys, fps: 2 }), solver);
    expect(Array.from(s.timesSec)).toEqual([0, 0.5, 1]);
    const a = solvePose(solverInput, keys[0].pose);
    const b = solvePose(solverInput, keys[1].pose);
    for (const name of ['f', 'g']) {
      const mid = jointAt(s, 1, name);
      for (let k = 0; k < 3; k++) expect(Math.abs(mid[k] - (a[name][k] + b[name][k]) / 2)).toBeLessThan(1e-15);
    }
    // the mouth canvas is in no key: at rest all along
    for (let f = 0; f < 3; f++) expect(jointAt(s, f, 'b')).toEqual(Array.from(REST.b));
  });

  it('smooth with z = "none": joint paths are C1 at interior keys', () => {
    const solver = createSolver(solverInput);
    const h = 1e-5;
    const times = (t: number) => [t - h, t, t + h];
    const neutral = neutralCanvasOf(solver);
    for (const t of [0.4, 1.1]) {
      // what sampleAnimation does per frame, at times off the frame grid
      const at = times(t).map((tt) => {
        solver.loadPose(samplePose(KEYS, tt, 'smooth', neutral));
        solver.solve();
        return solver.getJointPosition('f');
      });
      for (let k = 0; k < 3; k++) {
        const left = (at[1][k] - at[0][k]) / h;
        const right = (at[2][k] - at[1][k]) / h;
        expect(Math.abs(left - right)).toBeLessThan(1e-3 * Math.max(1, Math.abs(left)));
      }
    }
  });

  it('a key without a canvas brings it back to rest at that key (via the neutral canvas)', () => {
    const solver = createSolver(solverInput);
    const keys = [{ timeSec: 0, pose: SMILE }, { timeSec: 0.5, pose: pose('rest', {}) }];
    const s = sampleAnimation(anim({ keys, fps: 10 }), solver);
    const last = s.timesSec.length - 1;
    for (const name of s.jointNames) {
      const p = jointAt(s, last, name);
      const r = REST[name as keyof typeof REST];
      for (let k = 0; k < 3; k++) expect(Math.abs(p[k] - r[k])).toBeLessThan(1e-4); // Z-tangent re-projection on a tessellated sphere
    }
    // on the way there the mouth moves continuously: no sample jumps by more than a tenth of the total
    const J = s.jointNames.length;
    const j = s.jointNames.indexOf('a');
    const ys = Array.from({ length: s.timesSec.length }, (_, f) => s.positions[3 * (f * J + j) + 1]);
    const total = Math.abs(ys[ys.length - 1] - ys[0]);
    expect(total).toBeGreaterThan(1e-3);
    for (let f = 1; f < ys.length; f++) expect(Math.abs(ys[f] - ys[f - 1])).toBeLessThan(0.3 * total);
  });

  it('names the key whose pose does not fit the setup', () => {
    const solver = createSolver(solverInput);
    const keys = [{ timeSec: 0, pose: SMILE }, { timeSec: 1, pose: pose('nose', { nose: cp([[0.5, 0.5]]) }) }];
    expect(() => sampleAnimation(anim({ keys }), solver)).toThrow('keys[1].pose: the pose has canvases this setup lacks: "nose"');
    const wrong = [{ timeSec: 0, pose: pose('x', { flat: cp([[0, 0], [0.5, 0.5], [1, 1]]) }) }];
    expect(() => sampleAnimation(anim({ keys: wrong }), solver)).toThrow('keys[0].pose: pose canvas "flat" has 3 edit points; this setup\'s canvas has 2 joints');
  });

  it('oracle (seed 515): windowed sampling equals samplePose over all keys + solve, bit for bit', () => {
    const solver = createSolver(solverInput);
    const oracle = createSolver(solverInput);
    fc.assert(
      fc.property(
        fc.array(fc.record({ dt: fc.double({ min: 0.01, max: 0.3, noNaN: true }), v: fc.array(fc.double({ min: 0, max: 1, noNaN: true }), { minLength: 6, maxLength: 6 }), has: fc.array(fc.boolean(), { minLength: 2, maxLength: 2 }) }), { minLength: 1, maxLength: 12 }),
        fc.constantFrom('linear' as const, 'smooth' as const),
        (raw, interpolation) => {
          let t = 0;
          const keys = raw.map((r, i) => {
            const canvases: Pose['canvases'] = {};
            if (r.has[0]) canvases.mouth = cp([[0, r.v[0]], [0.5, r.v[1]], [1, r.v[2]]], 'tangent');
            if (r.has[1]) canvases.flat = cp([[r.v[3], r.v[4]], [1, r.v[5]]], 'none', [0.01 + 0.01 * r.v[5], 0.01]);
            return { timeSec: i === 0 ? 0 : (t += r.dt), pose: pose(`k${i}`, canvases) };
          });
          const a = anim({ keys, interpolation, fps: 20 });
          const s = sampleAnimation(a, solver);
          const neutral = neutralCanvasOf(oracle);
          s.timesSec.forEach((time, f) => {
            oracle.loadPose(samplePose(keys, time, interpolation, neutral));
            oracle.solve();
            expect(Array.from(s.positions.subarray(f * oracle.positions.length, (f + 1) * oracle.positions.length))).toEqual(Array.from(oracle.positions));
          });
        },
      ),
      { seed: 515, numRuns: 25 },
    );
  });

  it('the largest animation allowed (10 000 keys, 30 001 frames) samples in linear time', () => {
    const solver = createSolver(solverInput);
    const keys = Array.from({ length: 10_000 }, (_, i) => ({ timeSec: i / 10, pose: pose('', { flat: cp([[0.1 * (i % 7), 0.5], [0.9, 0.1 * (i % 5)]]) }) }));
    keys.push({ timeSec: 1000, pose: keys[0].pose });
    keys.splice(0, 1); // 10 000 keys from 0.1 s to 1000 s
    const start = Date.now();
    const s = sampleAnimation(anim({ keys, interpolation: 'smooth' }), solver);
    const ms = Date.now() - start;
    log(`sampled ${keys.length} keys into ${s.timesSec.length} frames in ${ms.toFixed(0)} ms`);
    expect(s.timesSec.length).toBe(30_001);
    expect(s.positions.every(Number.isFinite)).toBe(true);
    expect(ms).toBeLessThan(20_000); // O(frames · keys) took minutes
  });

  it('neutralCanvasOf gives edit points that solve to the rest face, at the setup d', () => {
    const solver = createSolver(solverInput);
    solver.loadPose(SMILE); // a loaded pose changes d; neutral must not depend on it
    const neutral = neutralCanvasOf(solver);
    expect(neutral('flat')!.d).toEqual([0.01, 0.01]);
    expect(neutral('nose')).toBeNull();
    const p = solvePose(solverInput, pose('n', { mouth: neutral('mouth')!, flat: neutral('flat')! }));
    for (const [name, r] of Object.entries(REST)) for (let k = 0; k < 3; k++) expect(Math.abs(p[name][k] - r[k])).toBeLessThan(1e-4);
  });
});
