/**
 * A 2D NURBS curve in a form any tool can rebuild (Blender, Maya, verb, OpenNURBS): degree,
 * clamped knot vector (length = controlPoints + degree + 1), control points and weights.
 * Curves interpolating edit points are non-rational, so all weights are 1.
 */
export interface NurbsCurve {
  degree: number;
  knots: number[];
  controlPoints: [number, number][];
  weights: number[];
  /** Parameter of each interpolated edit point, in [0, 1]; the curve passes through edit point i at u = editParams[i]. */
  editParams: number[];
}
