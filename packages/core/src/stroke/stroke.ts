/**
 * A Stroke is what the user drew on one canvas: ordered points in canvas pixels (y down),
 * stored flat as x0, y0, x1, y1, ... Optional per-point time (seconds) and pressure (0..1)
 * travel alongside for rendering; the method itself only uses positions.
 */
export interface Stroke {
  points: ArrayLike<number>;
  timeSec?: ArrayLike<number>;
  pressure?: ArrayLike<number>;
}

/** Canvas-pixel edit points, flat x0, y0, x1, y1, ... (t points for t joints). */
export type EditPoints = Float64Array;

export type ResampleMode = 'index' | 'arclength';
