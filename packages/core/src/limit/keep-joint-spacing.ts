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

/** Pool-adjacent-violators on joints [from, to): blocks of (mean y, size) on a stack. */
function projectSegment(xy: Float64Array, rest: Float64Array, from: number, to: number, spacing: number, scratch: Float64Array): boolean {
  const n = to - from;
  const offset = scratch; // G_i, at [0, n)
  const mean = scratch.subarray(n, 2 * n);
  const size = scratch.subarray(2 * n, 3 * n);
  offset[0] = 0;
  let violated = false;
  for (let k = 1; k < n; k++) {
    const i = from + k;
    offset[k] = offset[k - 1] + spacing * (rest[3 * i] - rest[3 * (i - 1)]);
    if (xy[2 * i] - xy[2 * (i - 1)] < offset[k] - offset[k - 1]) violated = true;
  }
  if (!violated) return false;
  let top = -1;
  for (let k = 0; k < n; k++) {
    top++;
    mean[top] = xy[2 * (from + k)] - offset[k];
    size[top] = 1;
    while (top > 0 && mean[top - 1] > mean[top]) {
      const s = size[top - 1] + size[top];
      mean[top - 1] = (mean[top - 1] * size[top - 1] + mean[top] * size[top]) / s;
      size[top - 1] = s;
      top--;
    }
  }
  for (let b = 0, k = 0; b <= top; b++) {
    for (let m = 0; m < size[b]; m++, k++) xy[2 * (from + k)] = mean[b] + offset[k];
  }
  return true;
}
