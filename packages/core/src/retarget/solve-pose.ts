import { createSolver, type SolverInput, type SolverOptions } from '../solver/create-solver.ts';
import type { Pose } from '../pose/pose.ts';
import type { Vec3 } from '../math.ts';

/**
 * Retargeting (paper §5): a pose is strokes, so solving it on another character, whose
 * deformation windows come from its own rest joints, gives that character's expression.
 * Returns posed world positions by joint name. Missing joints throw a message listing them.
 */
export function solvePose(input: SolverInput, pose: Pose, options: Partial<SolverOptions> = {}): Record<string, Vec3> {
  const solver = createSolver(input, options);
  solver.loadPose(pose);
  solver.solve();
  const out: Record<string, Vec3> = {};
  solver.jointNames.forEach((n, i) => {
    out[n] = [solver.positions[3 * i], solver.positions[3 * i + 1], solver.positions[3 * i + 2]];
  });
  return out;
}
