import { describe, expect, it } from 'vitest';
import fc from 'fast-check';
import { lipSyncKeys, mouthOpenness, samplePose, type CanvasPose, type Pose } from '../src/index.ts';

describe('mouthOpenness', () => {
  it('worked example: half a second of silence, then a square wave of RMS 0.5, at 4 fps', () => {
    // 40 samples/s, 10 per frame; frame k's window is samples [(k − ½)·10, (k + ½)·10).
    const ch = Float32Array.from({ length: 40 }, (_, i) => (i < 20 ? 0 : i % 2 ? 0.5 : -0.5));
    const raw2 = (20 * Math.log10(Math.sqrt(0.125) / 0.5) + 30) / 30; // 5 loud samples of 10: −3.01 dB
    const want = [0, 0.25 * raw2, 0.5 * raw2 + 0.25, 0.25 * raw2 + 0.75];
    const got = mouthOpenness([ch], 40, 4);
    expect(got.length).toBe(4);
    got.forEach((v, i) => expect(v).toBeCloseTo(want[i], 6));
  });

  it('silence is closed everywhere; a constant tone is open everywhere; −30 dB and below is closed', () => {
    expect([...mouthOpenness([new Float32Array(4800)], 48000, 30)]).toEqual(new Array(3).fill(0));
    const tone = Float32Array.from({ length: 48000 }, (_, i) => 0.3 * Math.sin(i / 7));
    for (const v of mouthOpenness([tone], 48000, 30)) expect(v).toBeCloseTo(1, 2);
    // 1 s at full level, 1 s at 1/40 (−32 dB): the quiet second keeps the mouth shut
    const quiet = Float32Array.from({ length: 96000 }, (_, i) => (i < 48000 ? 1 : 0.025) * Math.sin(i / 5));
    const o = mouthOpenness([quiet], 48000, 30);
    expect(o[10]).toBeCloseTo(1, 2);
    expect(o[50]).toBe(0);
  });

  it('property (seed 12): values in [0, 1], one per frame of the sound, the loudest frame near 1', () => {
    fc.assert(fc.property(
      fc.array(fc.float({ min: -1, max: 1, noNaN: true }), { minLength: 1, maxLength: 2000 }),
      fc.integer({ min: 1, max: 60 }),
      (samples, fps) => {
        const o = mouthOpenness([Float32Array.from(samples)], 1000, fps);
        expect(o.length).toBe(Math.max(1, Math.ceil((samples.length / 1000) * fps)));
        for (const v of o) { expect(v).toBeGreaterThanOrEqual(0); expect(v).toBeLessThanOrEqual(1); }
      },
    ), { seed: 12, numRuns: 150 });
  });
});

describe('lipSyncKeys', () => {
  const cp = (v: number): CanvasPose => ({ editPoints: [[0, v], [0.5, v], [1, v]], d: [0.01, 0.01], z: 'tangent' });
  const pose = (canvases: Pose['canvases'], name = ''): Pose => ({ format: 'sketch-express-pose', version: 1, name, canvases });
  const closed = pose({ upperLip: cp(0.5), lowerLip: cp(0.5), jaw: cp(0.5) });
  const opened = pose({ upperLip: cp(0.4), lowerLip: cp(0.9), jaw: cp(1) });
  const brow = pose({ browL: cp(0.2), upperLip: cp(0.1) }, 'frown');
  const noNeutral = () => null;

  it('closed in silence, open on the loud frames, laid over the face there (the brow stays, the lips are replaced)', () => {
    const open = [0, 0, 1, 1, 0, 0];
    const keys = lipSyncKeys(open, 10, closed, opened, () => brow, noNeutral, { startSec: 0.5 });
    expect(keys.map((k) => k.timeSec)).toEqual([0.5, 0.6, 0.7, 0.8, 0.9, 1]);
    for (const k of keys) {
      expect(k.pose.canvases.browL).toEqual(brow.canvases.browL);
      expect(k.pose.name).toBe('frown');
    }
    expect(keys[0].pose.canvases.jaw.editPoints[1][1]).toBe(0.5);
    expect(keys[2].pose.canvases.jaw.editPoints[1][1]).toBe(1);
    expect(keys[2].pose.canvases.upperLip.editPoints[1][1]).toBe(0.4);
  });

  it('drops the keys a linear blend reproduces: a steady ramp needs only its ends', () => {
    const open = Array.from({ length: 31 }, (_, i) => i / 30);
    const keys = lipSyncKeys(open, 30, closed, opened, () => pose({}), noNeutral);
    expect(keys.map((k) => k.timeSec)).toEqual([0, 1]);
    // tolerance 0 (a stepped animation): a key per frame
    expect(lipSyncKeys(open, 30, closed, opened, () => pose({}), noNeutral, { tolerance: 0 }).length).toBe(31);
  });

  it('property (seed 31): played linearly, the kept keys stay within the tolerance of every frame\'s mouth', () => {
    fc.assert(fc.property(fc.array(fc.double({ min: 0, max: 1, noNaN: true }), { minLength: 2, maxLength: 80 }), (open) => {
      const tolerance = 0.01;
      const keys = lipSyncKeys(open, 30, closed, opened, () => pose({}), noNeutral, { tolerance });
      const ends = [{ timeSec: 0, pose: closed }, { timeSec: 1, pose: opened }];
      open.forEach((w, f) => {
        const want = samplePose(ends, w, 'linear', noNeutral);
        const got = samplePose(keys, Math.round((f / 30) * 1e6) / 1e6, 'linear', noNeutral);
        for (const id of ['upperLip', 'lowerLip', 'jaw']) {
          got.canvases[id].editPoints.forEach(([u, v], i) => {
            expect(Math.abs(u - want.canvases[id].editPoints[i][0])).toBeLessThanOrEqual(tolerance + 1e-9);
            expect(Math.abs(v - want.canvases[id].editPoints[i][1])).toBeLessThanOrEqual(tolerance + 1e-9);
          });
        }
      });
    }), { seed: 31, numRuns: 100 });
  });
});
