import { describe, expect, it } from 'vitest';
import { layoutCast, MAX_VIDEO_SIDE_PX, fitVideoSize } from '../src/media/export-video.ts';

describe('fitVideoSize', () => {
  it('is 720 px high with the view’s shape, even sides', () => {
    expect(fitVideoSize(471, 398)).toEqual({ width: 852, height: 720 });
    expect(fitVideoSize(1000, 1000)).toEqual({ width: 720, height: 720 });
    expect(fitVideoSize(300, 600)).toEqual({ width: 360, height: 720 });
  });
  it('keeps the longest side within MAX_VIDEO_SIDE_PX and never goes below 2 px', () => {
    const wide = fitVideoSize(4000, 500);
    expect(wide.width).toBe(MAX_VIDEO_SIDE_PX);
    expect(wide.height).toBe(240);
    expect(fitVideoSize(100000, 1)).toEqual({ width: MAX_VIDEO_SIDE_PX, height: 2 });
    expect(fitVideoSize(0, 0)).toEqual({ width: 1280, height: 720 }); // no view yet: 16:9
  });
});

describe('layoutCast', () => {
  it('puts up to three 4:5 views in a row 720 px high, more in rows of at most four 1080 px high, the last row centred', () => {
    expect(layoutCast(1)).toEqual({ width: 576, height: 720, tiles: [{ x: 0, y: 0, width: 576, height: 720 }] });
    expect(layoutCast(3).width).toBe(3 * 576);
    const five = layoutCast(5);
    expect([five.width, five.height]).toEqual([1296, 1080]);
    expect(five.tiles.map((t) => [t.x, t.y])).toEqual([[0, 0], [432, 0], [864, 0], [216, 540], [648, 540]]);
    const nine = layoutCast(9);
    expect([nine.width, nine.height, nine.tiles[8].x, nine.tiles[8].y]).toEqual([4 * 288, 3 * 360, 432, 720]);
  });
  it('tiles lie inside the frame and never overlap, for any cast size', () => {
    for (let n = 1; n <= 12; n++) {
      const { width, height, tiles } = layoutCast(n);
      expect(tiles.length).toBe(n);
      expect(width % 2 + height % 2).toBe(0);
      expect(Math.max(width, height), `n=${n}`).toBeLessThanOrEqual(MAX_VIDEO_SIDE_PX);
      for (const [i, a] of tiles.entries()) {
        expect(a.x >= 0 && a.y >= 0 && a.x + a.width <= width && a.y + a.height <= height, `n=${n} tile ${i}`).toBe(true);
        for (const b of tiles.slice(i + 1)) expect(a.x + a.width <= b.x || b.x + b.width <= a.x || a.y + a.height <= b.y || b.y + b.height <= a.y).toBe(true);
      }
    }
    expect(() => layoutCast(0)).toThrow(/at least one character/);
  });
});
