import type { JointLimit } from '../setup/setup.ts';

/**
 * One axis of a joint limit: the offset `o` from rest held within [lo, hi] (lo ≤ 0 ≤ hi). With
 * `soft` s > 0 the last fraction s of each side eases in instead of stopping dead: up to the knee
 * k = bound·(1 − s) the offset is unchanged, past it it approaches the bound exponentially,
 * k + (bound − k)·(1 − e^(−(o − k)/(bound − k))), with the same slope at the knee (C¹), so a
 * stroke pulled past the limit slows down instead of flattening into a corner. Never crosses the
 * bound; monotonic in o.
 */
export function limitOffset(o: number, lo: number, hi: number, soft: number): number {
  if (o > 0) return ease(o, hi, soft);
  if (o < 0) return -ease(-o, -lo, soft);
  return o;
}

function ease(o: number, bound: number, soft: number): number {
  const knee = bound * (1 - soft);
  if (o <= knee) return o;
  const span = bound - knee;
  if (!(span > 0)) return bound;
  return knee + span * (1 - Math.exp(-(o - knee) / span));
}

/**
 * The stage between the paper's Stage 1 and Stage 2 (beyond the paper, which leaves limits to the
 * rig's own constraints): the joint's new X, Y, written at `xy[at]`, `xy[at + 1]`, limited to the
 * box of offsets from its rest X, Y that the canvas's limit allows, scaled by (sx, sy): the
 * solver passes the canvas's current d over the setup's, so a window widened for more range
 * (the d sliders, a pose's or a capture's own d) widens its limit with it. Returns whether the
 * limit changed it (past the knee). Allocates nothing.
 */
export function applyJointLimit(xy: Float64Array, at: number, restX: number, restY: number, limit: JointLimit, sx = 1, sy = 1): boolean {
  let changed = false;
  if (limit.x) {
    const o = xy[at] - restX;
    const l = limitOffset(o, sx * limit.x[0], sx * limit.x[1], limit.soft);
    if (l !== o) { xy[at] = restX + l; changed = true; }
  }
  if (limit.y) {
    const o = xy[at + 1] - restY;
    const l = limitOffset(o, sy * limit.y[0], sy * limit.y[1], limit.soft);
    if (l !== o) { xy[at + 1] = restY + l; changed = true; }
  }
  return changed;
}

/** The most a canvas's limit grows with its d: LIMIT_GROWTH times the setup's bounds. */
export const LIMIT_GROWTH = 1.5;

/**
 * How much a canvas's limit grows along one axis: its d now over the setup's d (1 when the
 * setup's d is 0), at most LIMIT_GROWTH — past that a wider window no longer widens the limit
 * (the app's d at 40 mm times 3 on the upper lip took the mouth corners 100 mm up to the eyes,
 * tearing the skin, with Limits on). The solver scales the bounds by it; the app draws them the
 * same way.
 */
export function limitScale(setupD: number, d: number): number {
  return setupD > 0 ? Math.min(LIMIT_GROWTH, d / setupD) : 1;
}

/** The same limit for a head (sx, sy) times the size: bounds scaled, soft and spacing kept. */
export function scaleJointLimit(limit: JointLimit, sx: number, sy: number): JointLimit {
  const r = (v: number) => Number(v.toPrecision(4));
  return { ...limit, x: limit.x && [r(limit.x[0] * sx), r(limit.x[1] * sx)], y: limit.y && [r(limit.y[0] * sy), r(limit.y[1] * sy)] };
}
