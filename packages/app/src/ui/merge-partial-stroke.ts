/**
 * The paper's partial modification. `old` is the canvas's current curve, densely sampled (flat
 * x,y, canvas px); `stroke` what the user drew. When both ends of the stroke lie within
 * `tolerance` of the curve, the stroke replaces only the stretch of curve between the two
 * nearest curve samples: the old head and tail are kept around it (the stroke is reversed when
 * drawn against the curve's direction). An end that lands on the curve's own end (within 3% of
 * its samples) keeps nothing there. Otherwise, or without an old curve, the stroke replaces the
 * curve: `partial` is false and `polyline` is the stroke itself — `whole` is true when it does so
 * running from one end of the old curve to the other (a redraw of all of it, which a stroke that
 * began on an end's edit point is too).
 */
export function mergePartialStroke(
  old: Float64Array | null,
  stroke: Float64Array,
  tolerance: number,
): { polyline: Float64Array; partial: boolean; whole: boolean } {
  const n = stroke.length / 2;
  if (!old || old.length < 4 || n < 2) return { polyline: stroke, partial: false, whole: false };
  const [i0, d0] = nearest(old, stroke[0], stroke[1]);
  const [i1, d1] = nearest(old, stroke[2 * n - 2], stroke[2 * n - 1]);
  const m = old.length / 2;
  if (d0 > tolerance || d1 > tolerance || i0 === i1) return { polyline: stroke, partial: false, whole: false };
  const forward = i0 < i1;
  const a = forward ? i0 : i1;
  const b = forward ? i1 : i0;
  const edge = Math.max(1, Math.round(m * 0.03));
  const head = a <= edge ? 0 : a;
  const tail = b >= m - 1 - edge ? 0 : m - b;
  if (head === 0 && tail === 0) return { polyline: forward ? stroke : reversed(stroke), partial: false, whole: true };
  const out = new Float64Array(2 * (head + n + tail));
  out.set(old.subarray(0, 2 * head), 0);
  out.set(forward ? stroke : reversed(stroke), 2 * head);
  out.set(old.subarray(2 * b, 2 * (b + tail)), 2 * (head + n));
  return { polyline: out, partial: true, whole: false };
}

/** Arc length along the sampled curve between the samples nearest to (x0, y0) and (x1, y1). */
export function alongCurve(samples: Float64Array, x0: number, y0: number, x1: number, y1: number): number {
  const [a] = nearest(samples, x0, y0);
  const [b] = nearest(samples, x1, y1);
  let s = 0;
  for (let i = Math.min(a, b); i < Math.max(a, b); i++) s += Math.hypot(samples[2 * i + 2] - samples[2 * i], samples[2 * i + 3] - samples[2 * i + 1]);
  return s;
}

function reversed(p: Float64Array): Float64Array {
  const n = p.length / 2;
  const out = new Float64Array(p.length);
  for (let i = 0; i < n; i++) { out[2 * i] = p[2 * (n - 1 - i)]; out[2 * i + 1] = p[2 * (n - 1 - i) + 1]; }
  return out;
}

function nearest(samples: Float64Array, x: number, y: number): [number, number] {
  let best = 0;
  let bestD = Infinity;
  for (let i = 0; i < samples.length / 2; i++) {
    const d = Math.hypot(samples[2 * i] - x, samples[2 * i + 1] - y);
    if (d < bestD) { bestD = d; best = i; }
  }
  return [best, bestD];
}
