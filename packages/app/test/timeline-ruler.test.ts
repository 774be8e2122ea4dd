import { describe, expect, it } from 'vitest';
import { rulerLabel, rulerStep } from '../src/ui/timeline.ts';

describe('the timeline ruler', () => {
  it('labels ticks at least 56 px apart, on round steps, whatever the length', () => {
    // a 1000-px track: 2 s, 60 s, an hour
    expect(rulerStep(1000 / 2)).toBe(0.5);
    expect(rulerStep(1000 / 60)).toBe(5);
    expect(rulerStep(1000 / 3600)).toBe(300);
    for (const span of [0.1, 1, 7, 45, 100, 600, 1234, 3600]) {
      const pxPerSec = 1000 / span;
      const step = rulerStep(pxPerSec);
      expect(step * pxPerSec, `span ${span} s`).toBeGreaterThanOrEqual(56);
      // the next smaller step would crowd them
      const smaller = [0.5, 1, 2, 5, 10, 15, 30, 60, 120, 300, 600, 900, 1800, 3600].filter((s) => s < step).at(-1);
      if (smaller !== undefined) expect(smaller * pxPerSec).toBeLessThan(56);
    }
  });

  it('writes seconds under a minute, minutes:seconds from a minute on', () => {
    expect(rulerLabel(0)).toBe('0 s');
    expect(rulerLabel(1.5)).toBe('1.5 s');
    expect(rulerLabel(45)).toBe('45 s');
    expect(rulerLabel(60)).toBe('1:00');
    expect(rulerLabel(150)).toBe('2:30');
    expect(rulerLabel(3600)).toBe('60:00');
  });
});
