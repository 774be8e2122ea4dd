import { describe, expect, it } from 'vitest';
import fc from 'fast-check';
import { FOCUS_MARGIN, MAX_ZOOM, focusView, fullView, panView, viewAt, viewZoom, zoomViewAt, type DrawingView } from '../src/ui/drawing-view.ts';

const win = { width: 400, height: 520 };

function inside(v: DrawingView): void {
  expect(v.x).toBeGreaterThanOrEqual(-1e-9);
  expect(v.y).toBeGreaterThanOrEqual(-1e-9);
  expect(v.x + v.width).toBeLessThanOrEqual(win.width + 1e-9);
  expect(v.y + v.height).toBeLessThanOrEqual(win.height + 1e-9);
  // Always the window's aspect ratio: the frame on screen never changes shape.
  expect(v.width / v.height).toBeCloseTo(win.width / win.height, 12);
}

const zoom = fc.double({ min: 0.1, max: 20, noNaN: true });
const point = fc.record({ x: fc.double({ min: -100, max: 500, noNaN: true }), y: fc.double({ min: -100, max: 620, noNaN: true }) });

describe('drawing view', () => {
  it('worked example: a 60 × 30 lid at (240, 150) fills 1/1.6 of the window width', () => {
    const v = focusView({ x: 240, y: 150, width: 60, height: 30 }, win);
    // zoom = min(400 / (60·1.6), 520 / (30·1.6)) = 400 / 96
    expect(viewZoom(v, win)).toBeCloseTo(400 / 96, 12);
    expect(v.width).toBeCloseTo(96, 12);
    expect(v.height).toBeCloseTo(96 * 520 / 400, 12);
    expect(v.x + v.width / 2).toBeCloseTo(270, 12);
    expect(v.y + v.height / 2).toBeCloseTo(165, 12);
  });

  it('zoom is clamped to [1, MAX_ZOOM], and zoom 1 is the whole window', () => {
    expect(viewAt(win, 0.3, 10, 10)).toEqual(fullView(win));
    expect(viewZoom(viewAt(win, 100, 200, 260), win)).toBe(MAX_ZOOM);
    expect(viewAt(win, Number.NaN, 200, 260)).toEqual(fullView(win));
  });

  it('a view never shows past the window (seeded)', () => {
    fc.assert(fc.property(zoom, point, (z, p) => { inside(viewAt(win, z, p.x, p.y)); }), { seed: 7 });
  });

  it('a focused canvas is shown whole with its margin, centred unless an edge stops it (seeded)', () => {
    const box = fc.record({ x: fc.double({ min: 0, max: 380, noNaN: true }), y: fc.double({ min: 0, max: 500, noNaN: true }), w: fc.double({ min: 5, max: 200, noNaN: true }), h: fc.double({ min: 5, max: 200, noNaN: true }) })
      .map(({ x, y, w, h }) => ({ x, y, width: Math.min(w, win.width - x), height: Math.min(h, win.height - y) }));
    fc.assert(fc.property(box, (b) => {
      const v = focusView(b, win);
      inside(v);
      expect(b.x).toBeGreaterThanOrEqual(v.x - 1e-9);
      expect(b.y).toBeGreaterThanOrEqual(v.y - 1e-9);
      expect(b.x + b.width).toBeLessThanOrEqual(v.x + v.width + 1e-9);
      expect(b.y + b.height).toBeLessThanOrEqual(v.y + v.height + 1e-9);
      // As large as fits: the margin is exact on the tighter axis unless a limit stopped it.
      const z = viewZoom(v, win);
      if (z > 1 + 1e-9 && z < MAX_ZOOM - 1e-9) {
        const k = 1 + 2 * FOCUS_MARGIN;
        expect(Math.max(b.width * k / v.width, b.height * k / v.height)).toBeCloseTo(1, 9);
      }
    }), { seed: 11 });
  });

  it('the wheel keeps the point under the cursor where it is, unless an edge or a limit stops it (seeded)', () => {
    fc.assert(fc.property(zoom, point, fc.double({ min: 0.2, max: 5, noNaN: true }), fc.double({ min: 0, max: 1, noNaN: true }), fc.double({ min: 0, max: 1, noNaN: true }),
      (z, c, factor, fx, fy) => {
        const v = viewAt(win, z, c.x, c.y);
        const px = v.x + fx * v.width;
        const py = v.y + fy * v.height;
        const w = zoomViewAt(v, win, factor, px, py);
        inside(w);
        const target = Math.min(MAX_ZOOM, Math.max(1, viewZoom(v, win) * factor));
        expect(viewZoom(w, win)).toBeCloseTo(target, 9);
        // Unclamped (the view it would be lies inside the window): the point stays at the same fraction.
        const wx = px - fx * w.width;
        const wy = py - fy * w.height;
        if (wx >= 0 && wy >= 0 && wx + w.width <= win.width && wy + w.height <= win.height) {
          expect((px - w.x) / w.width).toBeCloseTo(fx, 9);
          expect((py - w.y) / w.height).toBeCloseTo(fy, 9);
        }
      }), { seed: 3 });
  });

  it('panning keeps the zoom, and there and back is the identity away from the edges', () => {
    const v = viewAt(win, 4, 200, 260);
    const p = panView(v, win, 12, -7);
    expect(viewZoom(p, win)).toBeCloseTo(4, 12);
    expect(p.x - v.x).toBeCloseTo(12, 12);
    expect(p.y - v.y).toBeCloseTo(-7, 12);
    const back = panView(p, win, -12, 7);
    expect(back.x).toBeCloseTo(v.x, 12);
    expect(back.y).toBeCloseTo(v.y, 12);
    // At the edge it stops.
    expect(panView(v, win, -1000, 0).x).toBe(0);
  });
});
