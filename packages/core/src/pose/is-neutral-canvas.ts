import type { CanvasPose } from './pose.ts';

/**
 * True when a canvas is (to 1e-9) the neutral one `n`: same edit points and d. A sampled pose
 * drops such canvases, so each character shows its own rest there instead of another's neutral
 * edit points (the app's timeline, `sketch-express lipsync`).
 */
export function isNeutralCanvas(c: CanvasPose, n: CanvasPose | null): boolean {
  if (!n || c.editPoints.length !== n.editPoints.length) return false;
  const eps = 1e-9;
  if (Math.abs(c.d[0] - n.d[0]) > eps || Math.abs(c.d[1] - n.d[1]) > eps) return false;
  return c.editPoints.every(([u, v], i) => Math.abs(u - n.editPoints[i][0]) <= eps && Math.abs(v - n.editPoints[i][1]) <= eps);
}
