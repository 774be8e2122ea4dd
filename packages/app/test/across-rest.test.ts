import { describe, expect, it } from 'vitest';
import { acrossRest } from '../src/ui/drawing-window.ts';

const flat = (pts: [number, number][]) => Float64Array.from(pts.flat());
// a lip's rest curve: left to right, a little bowed (canvas px, y down)
const lip = [10, 50, 50, 56, 90, 50];

describe('acrossRest: a stroke that runs across the rest curve', () => {
  it('a vertical line on a horizontal curve is across, either way up', () => {
    expect(acrossRest(flat([[50, 5], [51, 50], [50, 95]]), lip)).toBe(true);
    expect(acrossRest(flat([[50, 95], [50, 5]]), lip)).toBe(true);
  });

  it('strokes along it are not, drawn left to right or right to left, smiling or frowning, or 60° off; 75° is', () => {
    expect(acrossRest(flat([[5, 20], [50, 70], [95, 20]]), lip)).toBe(false);
    expect(acrossRest(flat([[95, 60], [50, 40], [5, 60]]), lip)).toBe(false);
    const a = (60 * Math.PI) / 180;
    expect(acrossRest(flat([[50, 50], [50 + 40 * Math.cos(a), 50 + 40 * Math.sin(a)]]), lip)).toBe(false);
    const b = (75 * Math.PI) / 180;
    expect(acrossRest(flat([[50, 50], [50 + 40 * Math.cos(b), 50 + 40 * Math.sin(b)]]), lip)).toBe(true);
  });

  it('follows the rest curve’s own direction: a diagonal cheek', () => {
    const cheek = [10, 90, 90, 10];
    expect(acrossRest(flat([[5, 95], [95, 5]]), cheek)).toBe(false);
    expect(acrossRest(flat([[5, 5], [95, 95]]), cheek)).toBe(true);
  });

  it('a loop has no direction, and a canvas of one joint none either', () => {
    expect(acrossRest(flat([[50, 10], [90, 50], [50, 90], [10, 50], [50, 14]]), lip)).toBe(false);
    expect(acrossRest(flat([[50, 5], [50, 95]]), [50, 50])).toBe(false);
  });
});
