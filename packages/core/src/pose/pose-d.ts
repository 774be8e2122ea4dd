import type { CanvasPose } from './pose.ts';

/**
 * The d at which a pose's canvas is solved on a setup's canvas. A pose records its d in model
 * units together with the setup's d it was drawn against (`setupD`); on another setup the d keeps
 * that proportion, d × canvas.d / setupD, so a pose made on one head keeps its size on a head of
 * another scale or another setup (an imported head in decimetres, a wizard's wider windows).
 * With the same setup the ratio is 1. A pose without `setupD` (files of earlier versions), or an
 * axis whose `setupD` is 0, keeps its d as it is.
 */
export function poseD(cp: CanvasPose, canvas: { readonly dx: number; readonly dy: number }): [number, number] {
  const s = cp.setupD;
  return [
    s && s[0] > 0 ? (cp.d[0] * canvas.dx) / s[0] : cp.d[0],
    s && s[1] > 0 ? (cp.d[1] * canvas.dy) / s[1] : cp.d[1],
  ];
}
