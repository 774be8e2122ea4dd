import { readJsonInput } from '../json-input.ts';

/** A strokes file entry: one stroke on one canvas, flat x,y canvas pixels (y down). */
export interface CanvasStroke {
  canvas: string;
  points: Float64Array;
}

export const MAX_STROKES_BYTES = 64 * 1024 * 1024;

/**
 * Reads `{"strokes": [{"canvas": "<id>", "points": [[x, y], ...]}]}`. Points may carry extra
 * values (time, pressure) after x, y; they are ignored here. The last stroke on a canvas wins,
 * as when drawing again replaces a canvas's stroke.
 */
export function parseStrokes(input: string | unknown, fileName?: string): CanvasStroke[] {
  const { data, fail } = readJsonInput(input, fileName, MAX_STROKES_BYTES, 'strokes file');
  if (typeof data !== 'object' || data === null || !Array.isArray((data as { strokes?: unknown }).strokes)) {
    fail('expected {"strokes": [{"canvas": "<id>", "points": [[x, y], ...]}]}');
  }
  const out: CanvasStroke[] = [];
  (data as { strokes: unknown[] }).strokes.forEach((s, i) => {
    const at = `strokes[${i}]`;
    if (typeof s !== 'object' || s === null) fail(`${at} must be an object`);
    const { canvas, points } = s as { canvas?: unknown; points?: unknown };
    if (typeof canvas !== 'string' || !canvas) fail(`${at}.canvas must be a canvas id (string)`);
    if (!Array.isArray(points)) fail(`${at}.points must be an array of [x, y]`);
    const flat = new Float64Array(2 * (points as unknown[]).length);
    (points as unknown[]).forEach((p, k) => {
      if (!Array.isArray(p) || p.length < 2 || typeof p[0] !== 'number' || typeof p[1] !== 'number' || !Number.isFinite(p[0]) || !Number.isFinite(p[1])) {
        // (JSON.stringify would show 1e999, read as Infinity, as null)
        const shown = Array.isArray(p) ? `[${p.map((v) => (typeof v === 'number' ? String(v) : JSON.stringify(v))).join(', ')}]` : JSON.stringify(p);
        fail(`${at}.points[${k}] is ${shown}, expected [x, y] with finite numbers`);
      }
      flat[2 * k] = (p as number[])[0];
      flat[2 * k + 1] = (p as number[])[1];
    });
    if (flat.length < 4) fail(`${at} on canvas "${canvas}" has ${flat.length / 2} point(s); a stroke needs at least 2`);
    // (a tap: its edit points would all be one point, and the canvas's joints would bunch there)
    if (flat.every((v, i) => v === flat[i % 2])) fail(`${at} on canvas "${canvas}" has no length: all its points are at [${flat[0]}, ${flat[1]}]`);
    out.push({ canvas: canvas as string, points: flat });
  });
  return out;
}
