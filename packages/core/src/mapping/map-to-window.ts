import type { DeformationWindow } from '../window/deformation-window.ts';

/**
 * Stage 1 (paper §4.1): j = a·ep + b, the axis-aligned non-uniform scaling of the canvas
 * [0, width] × [0, height] onto the window. Canvas y grows downward and model Y upward, so the
 * canvas's top edge maps to the window's max Y and its left edge to min X (+X is the viewer's
 * right for a character facing +Z). Writes model X, Y of edit point i into out[2i], out[2i+1].
 */
export function mapToWindow(
  editPoints: ArrayLike<number>,
  width: number,
  height: number,
  window: DeformationWindow,
  out: Float64Array,
): Float64Array {
  const ax = (window.max[0] - window.min[0]) / width;
  const ay = (window.max[1] - window.min[1]) / height;
  for (let i = 0; i < editPoints.length; i += 2) {
    out[i] = window.min[0] + ax * editPoints[i];
    out[i + 1] = window.max[1] - ay * editPoints[i + 1];
  }
  return out;
}

/**
 * Inverse of mapToWindow: the canvas point that maps to model (X, Y). A window of zero width
 * (all joints at one X and d = 0) maps every canvas x there; its inverse is the canvas centre.
 */
export function mapFromWindow(
  modelXY: ArrayLike<number>,
  width: number,
  height: number,
  window: DeformationWindow,
  out: Float64Array,
): Float64Array {
  const wx = window.max[0] - window.min[0];
  const wy = window.max[1] - window.min[1];
  for (let i = 0; i < modelXY.length; i += 2) {
    out[i] = wx > 0 ? ((modelXY[i] - window.min[0]) / wx) * width : width / 2;
    out[i + 1] = wy > 0 ? ((window.max[1] - modelXY[i + 1]) / wy) * height : height / 2;
  }
  return out;
}
