import type { Solver } from '../solver/create-solver.ts';
import type { Pose } from './pose.ts';

/** What solveShape needs of a solver. */
export type ShapeSolver = Pick<Solver, 'reset' | 'solve' | 'positions' | 'restPositions'>;

/**
 * The pose with every canvas on its own neutral curve (the pose's `neutral`, at its d and z):
 * what the pose's strokes look like at rest. Canvases without a neutral curve are left out.
 */
export function poseAtNeutral(pose: Pose): Pose {
  const canvases: Pose['canvases'] = {};
  for (const [id, cp] of Object.entries(pose.canvases)) {
    if (cp.neutral?.length === cp.editPoints.length) canvases[id] = { ...cp, editPoints: cp.neutral.map(([u, v]) => [u, v]) };
  }
  return { format: pose.format, version: 1, name: pose.name, canvases };
}

/**
 * A pose as a blendshape (`sketch-express shapes`, the app's library and starter shapes): the
 * joints' world positions, rest + (the pose solved − its neutral curves solved), each solved alone
 * from the solver's reset state and loaded by `load` (default: `loadPose`; pass one that
 * transfers a pose made on another rig). On the rig a pose was made on the neutral curves solve
 * to rest (within 0.1 mm), so this is the pose itself; on another rig with the same joint count a
 * canvas keeps its edit points (the paper's retargeting) and its neutral curve can sit off the
 * rig's rest — the difference keeps a canvas the pose leaves at rest out of the shape there too.
 * Leaves the solver reset. Returns a new array, 3 values per joint.
 */
export function solveShape(solver: ShapeSolver & Pick<Solver, 'loadPose'>, pose: Pose, load: (p: Pose) => void = (p) => { solver.loadPose(p); }): Float64Array {
  const out = new Float64Array(solver.positions.length); // rest − the neutral curves' positions
  const neutral = poseAtNeutral(pose);
  if (Object.keys(neutral.canvases).length) {
    solver.reset();
    load(neutral);
    solver.solve();
    for (let i = 0; i < out.length; i++) out[i] = solver.restPositions[i] - solver.positions[i];
  }
  solver.reset();
  load(pose);
  solver.solve();
  for (let i = 0; i < out.length; i++) out[i] += solver.positions[i];
  solver.reset();
  return out;
}
