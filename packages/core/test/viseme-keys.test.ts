// Vowel-aware lip sync, the key half: holdVisemes (no flicker) and visemeKeys (the keys), on
// tiny poses whose canvases say which shape they are.
import { describe, expect, it } from 'vitest';
import fc from 'fast-check';
import { holdVisemes, lipSyncKeys, samplePose, VISEMES, visemeKeys, type CanvasPose, type MouthShapes, type Pose, type Viseme } from '../src/index.ts';

const runs = (v: readonly string[]) => v.reduce<[string, number][]>((r, s) => (r.length && r[r.length - 1][0] === s ? (r[r.length - 1][1]++, r) : [...r, [s, 1]]), []);
const L: Record<string, Viseme> = { '.': 'MBP', A: 'A', E: 'E', O: 'O', U: 'U', f: 'FV' };
const seq = (s: string) => Array.from(s, (c) => L[c]);
const letters = (v: readonly Viseme[]) => v.map((s) => Object.keys(L).find((k) => L[k] === s)).join('');

describe('holdVisemes', () => {
  it('worked examples (2 frames, then 3)', () => {
    expect(letters(holdVisemes(seq('AAAOAAA'), 2))).toBe('AAAAAAA'); // a one-frame O joins the As around it
    expect(letters(holdVisemes(seq('AAAOEEEE'), 2))).toBe('AAAEEEEE'); // …the longer neighbour
    expect(letters(holdVisemes(seq('AAOEE'), 2))).toBe('AAAEE'); // a tie: the earlier
    expect(letters(holdVisemes(seq('OAAA'), 2))).toBe('AAAA'); // at the start: the only neighbour
    expect(letters(holdVisemes(seq('AAOUOEE'), 2))).toBe('AAAAAEE'); // the O joins the As, then the U, then the next O
    expect(letters(holdVisemes(seq('AAAOOEEE'), 3))).toBe('AAAAAEEE');
    expect(letters(holdVisemes(seq('AAAOOEEE'), 2))).toBe('AAAOOEEE'); // long enough already
    expect(letters(holdVisemes(seq('AO'), 3))).toBe('OO'); // shorter than the hold: one run (the first frame's only neighbour)
    expect(holdVisemes([], 2)).toEqual([]);
    expect(letters(holdVisemes(seq('AOAO'), 1))).toBe('AOAO');
  });

  it('property (seed 17): same length; every run at least minFrames long; a run that was long enough keeps its shape', () => {
    fc.assert(fc.property(fc.array(fc.constantFrom(...VISEMES), { minLength: 0, maxLength: 200 }), fc.integer({ min: 1, max: 5 }), (v, min) => {
      const out = holdVisemes(v, min);
      expect(out.length).toBe(v.length);
      const r = runs(out);
      if (r.length > 1) for (const [, n] of r) expect(n).toBeGreaterThanOrEqual(min);
      let f = 0;
      for (const [s, n] of runs(v)) {
        if (n >= min) for (let i = f; i < f + n; i++) expect(out[i]).toBe(s);
        f += n;
      }
    }), { seed: 17, numRuns: 400 });
  });
});

describe('visemeKeys', () => {
  // Each shape's canvases hold a value of its own, so a frame's mouth tells which shape it went to.
  const cp = (v: number): CanvasPose => ({ editPoints: [[0, v], [0.5, v], [1, v]], d: [0.01, 0.01], z: 'tangent' });
  const pose = (v: number, name = ''): Pose => ({ format: 'sketch-express-pose', version: 1, name, canvases: { upperLip: cp(v), lowerLip: cp(v + 0.01), jaw: cp(v + 0.02) } });
  const VALUE: Record<Viseme, number> = { MBP: 0.1, A: 0.9, E: 0.5, O: 0.7, U: 0.3, FV: 0.2 };
  const all: MouthShapes = { MBP: pose(0.1), A: pose(0.9), E: pose(0.5), O: pose(0.7), U: pose(0.3), FV: pose(0.2) };
  const noNeutral = () => null;
  const blank = (): Pose => ({ format: 'sketch-express-pose', version: 1, name: '', canvases: {} });
  /** The shape each key's jaw is at, for keys at full openness (or '?'). */
  const shapeOf = (k: { pose: Pose }) => VISEMES.find((v) => Math.abs(k.pose.canvases.jaw.editPoints[1][1] - (VALUE[v] + 0.02)) < 1e-9) ?? '?';

  it('worked example: fully open, tolerance 0 — each frame at its shape, the one-frame E held over, silence given its neighbours\' shapes', () => {
    const v = seq('AAAEAA..OOOfff');
    const open = v.map((s) => (s === 'MBP' ? 0 : 1));
    const keys = visemeKeys(v, open, 30, all, blank, noNeutral, { tolerance: 0 });
    expect(keys.length).toBe(v.length);
    expect(keys.map(shapeOf).map((s) => (s === '?' ? '?' : letters([s as Viseme]))).join('')).toBe('AAAAAA..OOOfff');
    // (the silent frames are shut: openness 0 is the closed shape whatever they blend toward)
    expect(keys[6].pose.canvases.jaw).toEqual(all.MBP.canvases.jaw);
  });

  it('silence opens toward the shape spoken next to it: the first half the one before, the rest the one after', () => {
    const v = seq('OOO....EEE');
    const open = [1, 1, 1, 0.5, 0.5, 0.5, 0.5, 1, 1, 1];
    const keys = visemeKeys(v, open, 30, all, blank, noNeutral, { tolerance: 0 });
    const jaw = keys.map((k) => k.pose.canvases.jaw.editPoints[1][1]);
    const half = (s: Viseme) => (VALUE.MBP + VALUE[s]) / 2 + 0.02;
    [half('O'), half('O'), half('E'), half('E')].forEach((want, i) => expect(jaw[3 + i]).toBeCloseTo(want, 12));
  });

  it('property (seed 23): with only MBP and A it gives exactly lipSyncKeys\'s keys, whatever the sound\'s shapes', () => {
    const closed = pose(0.1);
    const opened = pose(0.9);
    const brow = { ...pose(0.4, 'frown'), canvases: { browL: cp(0.2), upperLip: cp(0.05) } };
    fc.assert(fc.property(
      fc.array(fc.tuple(fc.constantFrom(...VISEMES), fc.double({ min: 0, max: 1, noNaN: true })), { minLength: 1, maxLength: 90 }),
      fc.constantFrom(0, 0.01, 0.05), fc.constantFrom(24, 30, 60), fc.double({ min: 0, max: 5, noNaN: true }),
      (frames, tolerance, fps, startSec) => {
        const v = frames.map(([s]) => s);
        const open = frames.map(([, o]) => o);
        const base = (t: number) => (t < 0.5 ? brow : blank());
        const want = lipSyncKeys(open, fps, closed, opened, base, noNeutral, { startSec, tolerance });
        expect(visemeKeys(v, open, fps, { MBP: closed, A: opened }, base, noNeutral, { startSec, tolerance })).toEqual(want);
      },
    ), { seed: 23, numRuns: 200 });
  });

  it('property (seed 29): no mouth shape holds for a single frame (2 at 30 fps, 4 at 60: 60 ms)', () => {
    fc.assert(fc.property(fc.array(fc.constantFrom(...VISEMES), { minLength: 4, maxLength: 120 }), fc.constantFrom(30, 60), (v, fps) => {
      const keys = visemeKeys(v, v.map(() => 1), fps, all, blank, noNeutral, { tolerance: 0 });
      const shapes = keys.map(shapeOf);
      expect(shapes).not.toContain('?');
      expect(shapes).not.toContain('MBP'); // fully open: every frame at a spoken shape
      const r = runs(shapes);
      if (r.length > 1) for (const [s, n] of r) expect(n, `${s} in ${shapes.join(' ')}`).toBeGreaterThanOrEqual(fps === 30 ? 2 : 4);
    }), { seed: 29, numRuns: 300 });
  });

  it('stand-ins: O and U play each other, E and F·V are played by A', () => {
    const v = seq('OOUUEEff');
    const open = v.map(() => 1);
    const only = (more: Partial<MouthShapes>) => visemeKeys(v, open, 30, { MBP: all.MBP, A: all.A, ...more }, blank, noNeutral, { tolerance: 0 }).map(shapeOf).join(' ');
    expect(only({ U: all.U })).toBe('U U U U A A A A');
    expect(only({ O: all.O })).toBe('O O O O A A A A');
    expect(only({ E: all.E, FV: all.FV })).toBe('A A A A E E FV FV');
  });

  it('reduced like lipSyncKeys: played linearly, within the tolerance of every frame\'s mouth (seed 37)', () => {
    fc.assert(fc.property(fc.array(fc.tuple(fc.constantFrom(...VISEMES), fc.double({ min: 0, max: 1, noNaN: true })), { minLength: 2, maxLength: 80 }), (frames) => {
      const v = frames.map(([s]) => s);
      const open = frames.map(([, o]) => o);
      const every = visemeKeys(v, open, 30, all, blank, noNeutral, { tolerance: 0 });
      const keys = visemeKeys(v, open, 30, all, blank, noNeutral);
      expect(keys.length).toBeLessThanOrEqual(every.length);
      for (const k of every) {
        const got = samplePose(keys, k.timeSec, 'linear', noNeutral);
        for (const id of ['upperLip', 'lowerLip', 'jaw']) {
          got.canvases[id].editPoints.forEach(([, y], i) => expect(Math.abs(y - k.pose.canvases[id].editPoints[i][1])).toBeLessThanOrEqual(0.01 + 1e-9));
        }
      }
    }), { seed: 37, numRuns: 100 });
  });

  it('errors: shapes and openness of different lengths', () => {
    expect(() => visemeKeys(seq('AA'), [1], 30, all, blank, noNeutral)).toThrow('visemeKeys: 2 mouth shapes for 1 frames of openness');
  });
});
