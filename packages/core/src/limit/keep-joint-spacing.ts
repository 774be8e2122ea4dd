/**
 * Keeps a canvas's joints in their left-to-right order, each pair of neighbours at least
 * `spacing` × its rest X gap apart, moving the X values as little as possible (the least-squares
 * projection). A stroke that bunches every edit point at one end of the canvas would otherwise
 * pile the joints onto each other and fold the skin between them.
 *
 * With G_i the sum of the minimum gaps before joint i, the constraint x_{i+1} − x_i ≥ g_i reads
 * y_{i+1} ≥ y_i for y_i = x_i − G_i, so the projection is isotonic regression of y, solved exactly
 * by pool-adjacent-violators. Neighbours that are not left to right at rest (gap ≤ 0: joints one
 * above the other) are not constrained: the chain splits there.
 *
 * `xy` holds x,y per joint (only x is changed), `rest` x,y,z per joint. `scratch` needs 3·n
 * numbers. Returns whether any x moved. Allocates nothing.
 */
export function keepJointSpacing(xy: Float64Array, rest: Float64Array, n: number, spacing: number, scratch: Float64Array): boolean {
  if (!(spacing > 0) || n < 2) return false;
  let changed = false;
  let start = 0;
  for (let i = 1; i <= n; i++) {
    if (i < n && rest[3 * i] - rest[3 * (i - 1)] > 0) continue;
    if (i - start > 1 && projectSegment(xy, rest, start, i, spacing, scratch)) changed = true;
    start = i;
  }
  return changed;
}

/** Pool-adjacent-violators on joints [from, to): blocks of (mean y, size) on a stack in `s`. */
function projectSegment(xy: Float64Array, rest: Float64Array, from: number, to: number, spacing: number, s: Float64Array): boolean {
  const n = to - from;
  // s[k] = G_k (the minimum gaps summed), s[n + b] = mean y of block b, s[2n + b] = its size
  const M = n;
  const S = 2 * n;
  s[0] = 0;
  let violated = false;
  for (let k = 1; k < n; k++) {
    const i = from + k;
    s[k] = s[k - 1] + spacing * (rest[3 * i] - rest[3 * (i - 1)]);
    if (xy[2 * i] - xy[2 * (i - 1)] < s[k] - s[k - 1]) violated = true;
  }
  if (!violated) return false;
  let top = -1;
  for (let k = 0; k < n; k++) {
    top++;
    s[M + top] = xy[2 * (from + k)] - s[k];
    s[S + top] = 1;
    while (top > 0 && s[M + top - 1] > s[M + top]) {
      const size = s[S + top - 1] + s[S + top];
      s[M + top - 1] = (s[M + top - 1] * s[S + top - 1] + s[M + top] * s[S + top]) / size;
      s[S + top - 1] = size;
      top--;
    }
  }
  for (let b = 0, k = 0; b <= top; b++) {
    for (let m = 0; m < s[S + b]; m++, k++) xy[2 * (from + k)] = s[M + b] + s[k];
  }
  return true;
}
