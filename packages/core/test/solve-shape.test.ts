import { describe, expect, it } from 'vitest';
import { poseAtNeutral, solveShape, type Pose } from '../src/index.ts';

/** A stand-in solver: one joint per canvas, at its single edit point (u, v, 0); rest (0.5, 0.5, 0). */
function fakeSolver(ids: string[]) {
  const restPositions = Float64Array.from(ids.flatMap(() => [0.5, 0.5, 0]));
  let loaded: Pose | null = null;
  const s = {
    restPositions,
    positions: Float64Array.from(restPositions),
    resets: 0,
    reset() { loaded = null; s.resets++; },
    loadPose(p: Pose) { loaded = p; return { transferred: [], skipped: [] }; },
    solve() {
      ids.forEach((id, j) => {
        const ep = loaded?.canvases[id]?.editPoints[0] ?? [0.5, 0.5];
        s.positions.set([ep[0], ep[1], 0], 3 * j);
      });
      return ids.length;
    },
  };
  return s;
}

const pose: Pose = {
  format: 'sketch-express-pose', version: 1, name: 'p',
  canvases: {
    a: { editPoints: [[0.7, 0.2]], d: [0.01, 0.01], z: 'none', neutral: [[0.6, 0.5]] }, // 0.1 mm off the rig's rest here
    b: { editPoints: [[0.3, 0.9]], d: [0.01, 0.01], z: 'none' }, // no neutral curve: as solved
    c: { editPoints: [[0.6, 0.5]], d: [0.01, 0.01], z: 'none', neutral: [[0.6, 0.5]] }, // at its neutral: nothing
  },
};

describe('poseAtNeutral / solveShape', () => {
  it('poseAtNeutral puts each canvas on its own neutral curve and leaves out those without one', () => {
    const n = poseAtNeutral(pose);
    expect(Object.keys(n.canvases)).toEqual(['a', 'c']);
    expect(n.canvases.a).toEqual({ ...pose.canvases.a, editPoints: [[0.6, 0.5]] });
    expect(pose.canvases.a.editPoints).toEqual([[0.7, 0.2]]); // the input is not changed
  });

  it('a shape is rest + (the pose solved − its neutral curves solved): a canvas at its neutral adds nothing, wherever that sits', () => {
    const s = fakeSolver(['a', 'b', 'c']);
    const at = solveShape(s as never, pose);
    const r = (v: number) => Math.round(v * 1e12) / 1e12;
    expect(Array.from(at, r)).toEqual([0.6, 0.2, 0, 0.3, 0.9, 0, 0.5, 0.5, 0]);
    expect(s.resets).toBeGreaterThanOrEqual(3); // each solve from reset, and left reset
  });

  it('loads through the given function (a transfer to another rig)', () => {
    const s = fakeSolver(['a']);
    const seen: Pose[] = [];
    solveShape(s as never, pose, (p) => { seen.push(p); s.loadPose(p); });
    expect(seen.map((p) => p.canvases.a.editPoints[0])).toEqual([[0.6, 0.5], [0.7, 0.2]]);
  });
});
