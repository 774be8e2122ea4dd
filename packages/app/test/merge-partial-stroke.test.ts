import { describe, expect, it } from 'vitest';
import { alongCurve, mergePartialStroke } from '../src/ui/merge-partial-stroke.ts';

/** A horizontal curve y = 50 from x = 0 to 100, sampled every 1 px (101 samples). */
const line = () => Float64Array.from({ length: 202 }, (_, k) => (k % 2 === 0 ? k / 2 : 50));
const flat = (pts: [number, number][]) => Float64Array.from(pts.flat());

describe('mergePartialStroke', () => {
  it('replaces only the stretch between the two ends when both lie near the curve', () => {
    const stroke = flat([[40, 52], [50, 30], [60, 51]]);
    const { polyline, partial } = mergePartialStroke(line(), stroke, 5);
    expect(partial).toBe(true);
    // head: samples 0..39 kept, then the stroke, then samples 60..100
    expect(polyline.length / 2).toBe(40 + 3 + 41);
    expect([polyline[0], polyline[1]]).toEqual([0, 50]);
    expect([polyline[78], polyline[79]]).toEqual([39, 50]);
    expect([polyline[80], polyline[81]]).toEqual([40, 52]);
    expect([polyline[84], polyline[85]]).toEqual([60, 51]);
    expect([polyline[86], polyline[87]]).toEqual([60, 50]);
    expect([polyline.at(-2), polyline.at(-1)]).toEqual([100, 50]);
  });

  it('reverses a partial stroke drawn against the curve', () => {
    const { polyline, partial } = mergePartialStroke(line(), flat([[60, 51], [50, 30], [40, 52]]), 5);
    expect(partial).toBe(true);
    expect([polyline[80], polyline[81]]).toEqual([40, 52]);
    expect([polyline[84], polyline[85]]).toEqual([60, 51]);
  });

  it('replaces the whole curve when an end is far from it', () => {
    const stroke = flat([[40, 52], [50, 30], [60, 20]]);
    expect(mergePartialStroke(line(), stroke, 5)).toEqual({ polyline: stroke, partial: false, whole: false });
  });

  it('replaces the whole curve when the stroke runs end to end, and says it redraws all of it (either way)', () => {
    const stroke = flat([[1, 50], [50, 30], [99, 50]]);
    expect(mergePartialStroke(line(), stroke, 5)).toEqual({ polyline: stroke, partial: false, whole: true });
    const back = flat([[99, 50], [50, 30], [1, 50]]);
    expect(mergePartialStroke(line(), back, 5)).toEqual({ polyline: stroke, partial: false, whole: true });
  });

  it('without an old curve, or with a one-point stroke, gives the stroke back', () => {
    const stroke = flat([[10, 10], [20, 20]]);
    expect(mergePartialStroke(null, stroke, 5)).toEqual({ polyline: stroke, partial: false, whole: false });
    const dot = flat([[40, 50]]);
    expect(mergePartialStroke(line(), dot, 5).partial).toBe(false);
  });

  it('both ends on the same curve sample is not a partial modification', () => {
    expect(mergePartialStroke(line(), flat([[50, 51], [55, 30], [50, 49]]), 5).partial).toBe(false);
  });
});

describe('alongCurve', () => {
  it('is the arc length between the samples nearest to the two points, either way round', () => {
    expect(alongCurve(line(), 20.2, 47, 70.4, 53)).toBeCloseTo(50, 10);
    expect(alongCurve(line(), 70.4, 53, 20.2, 47)).toBeCloseTo(50, 10);
    expect(alongCurve(line(), 30, 10, 30, 90)).toBe(0);
  });

  it('follows the curve, not the chord', () => {
    // A right angle: (0,0) → (10,0) → (10,10), sampled every 1 px.
    const pts: number[] = [];
    for (let i = 0; i <= 10; i++) pts.push(i, 0);
    for (let i = 1; i <= 10; i++) pts.push(10, i);
    expect(alongCurve(Float64Array.from(pts), 0, 0, 10, 10)).toBeCloseTo(20, 10);
  });
});
