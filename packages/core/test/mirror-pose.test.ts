import { describe, expect, it } from 'vitest';
import fc from 'fast-check';
import { mirrorPose, parseSetup, SketchExpressError, type CanvasPose, type Pose } from '../src/index.ts';

// Sides as the default setup has them: a pair declared on one side only, a symmetric centre
// canvas, a one-joint centre canvas, and a one-sided canvas with no twin.
const SETUP = parseSetup(`<sketchExpressSetup version="1" name="test">
  <canvas id="lidR" width="100" height="80" dx="0.004" dy="0.006" mirror="lidL">
    <joint name="lid.R.003"/><joint name="lid.R.002"/><joint name="lid.R.001"/>
  </canvas>
  <canvas id="lidL" width="100" height="80" dx="0.004" dy="0.006">
    <joint name="lid.L.001"/><joint name="lid.L.002"/><joint name="lid.L.003"/>
  </canvas>
  <canvas id="upperLip" width="300" height="90" dx="0.01" dy="0.008">
    <joint name="lips.R"/><joint name="lip.T.R"/><joint name="lip.T"/><joint name="lip.T.L"/><joint name="lips.L"/>
  </canvas>
  <canvas id="jaw" width="100" height="100" dx="0.01" dy="0.01" z="none"><joint name="jaw"/></canvas>
  <canvas id="dimple" width="100" height="100" dx="0.01" dy="0.01"><joint name="dimple.L"/><joint name="cheek.L"/></canvas>
</sketchExpressSetup>`, { fileName: 'test.xml' });

const cp = (editPoints: [number, number][], z: CanvasPose['z'] = 'tangent', d: [number, number] = [0.004, 0.006]): CanvasPose => ({ editPoints, d, z });
const pose = (canvases: Pose['canvases']): Pose => ({ format: 'sketch-express-pose', version: 1, name: 'p', canvases });

describe('mirrorPose', () => {
  it('a wink on the right lid becomes a wink on the left one: u → 1 − u, order reversed, d and mode along', () => {
    const wink = pose({ lidR: { ...cp([[0, 0.9], [0.4, 0.8], [1, 0.7]], 'normal', [0.005, 0.007]), setupD: [0.004, 0.006], neutral: [[0, 0.5], [0.5, 0.4], [1, 0.5]] } });
    const { pose: m, unpaired } = mirrorPose(wink, SETUP);
    expect(unpaired).toEqual([]);
    expect(Object.keys(m.canvases)).toEqual(['lidL']);
    expect(m.canvases.lidL).toEqual({ editPoints: [[0, 0.7], [0.6, 0.8], [1, 0.9]], d: [0.005, 0.007], setupD: [0.004, 0.006], z: 'normal', neutral: [[0, 0.5], [0.5, 0.4], [1, 0.5]] });
    // the pair is declared on lidR only; it is found from lidL too
    expect(Object.keys(mirrorPose(m, SETUP).pose.canvases)).toEqual(['lidR']);
  });

  it('the joints a canvas names: this rig\'s become the twin\'s; another rig\'s stay that rig\'s, mirrored, in the flipped order', () => {
    const here = mirrorPose(pose({ lidR: { ...cp([[0, 0.9], [0.4, 0.8], [1, 0.7]]), joints: ['lid.R.003', 'lid.R.002', 'lid.R.001'] } }), SETUP).pose;
    expect(here.canvases.lidL.joints).toEqual(['lid.L.001', 'lid.L.002', 'lid.L.003']);
    const other = mirrorPose(pose({ lidR: { ...cp([[0, 0.9], [0.4, 0.8], [1, 0.7]]), joints: ['Bip01 ROuterLid', 'Bip01 RMidLid', 'Bip01 RInnerLid'] } }), SETUP).pose;
    expect(other.canvases.lidL.joints).toEqual(['Bip01 LInnerLid', 'Bip01 LMidLid', 'Bip01 LOuterLid']);
    expect(mirrorPose(pose({ lidR: cp([[0, 0.9], [0.4, 0.8], [1, 0.7]]) }), SETUP).pose.canvases.lidL.joints).toBeUndefined();
  });

  it('both lids swap; a symmetric centre canvas and a one-joint centre canvas flip in place', () => {
    const p = pose({
      lidR: cp([[0, 0.1], [0.5, 0.2], [1, 0.3]]),
      lidL: cp([[0, 0.6], [0.5, 0.6], [1, 0.6]]),
      upperLip: cp([[0, 0.2], [0.2, 0.5], [0.5, 0.5], [0.8, 0.5], [1, 0.5]], 'tangent', [0.01, 0.008]),
      jaw: cp([[0.3, 0.9]], 'none', [0.01, 0.01]),
    });
    const m = mirrorPose(p, SETUP).pose.canvases;
    expect(m.lidL.editPoints).toEqual([[0, 0.3], [0.5, 0.2], [1, 0.1]]);
    expect(m.lidR.editPoints).toEqual([[0, 0.6], [0.5, 0.6], [1, 0.6]]);
    // the raised right corner is now the left one
    m.upperLip.editPoints.forEach(([u, v], i) => {
      const [eu, ev] = [[0, 0.5], [0.2, 0.5], [0.5, 0.5], [0.8, 0.5], [1, 0.2]][i];
      expect(u).toBeCloseTo(eu, 15);
      expect(v).toBe(ev);
    });
    expect(m.jaw.editPoints).toEqual([[0.7, 0.9]]);
  });

  it('a one-sided canvas without a twin stays as it is and is reported; canvases the setup lacks throw', () => {
    const p = pose({ dimple: cp([[0.2, 0.3], [0.8, 0.4]]) });
    const r = mirrorPose(p, SETUP);
    expect(r.unpaired).toEqual(['dimple']);
    expect(r.pose.canvases.dimple).toEqual(p.canvases.dimple);
    expect(() => mirrorPose(pose({ browL: cp([[0, 0]]) }), SETUP)).toThrow(SketchExpressError);
    expect(() => mirrorPose(pose({ browL: cp([[0, 0]]) }), SETUP)).toThrow(/setup "test" lacks: "browL"/);
  });

  it('a centre canvas whose joints are not symmetric by name is not flipped (a custom mirrorName can say they are)', () => {
    const setup = parseSetup(`<sketchExpressSetup version="1"><canvas id="mouth" width="10" height="10" dx="0" dy="0">
      <joint name="cornerA"/><joint name="middle"/><joint name="cornerB"/></canvas></sketchExpressSetup>`);
    const p = pose({ mouth: cp([[0, 0.1], [0.5, 0.5], [1, 0.9]]) });
    expect(mirrorPose(p, setup).unpaired).toEqual(['mouth']);
    const twins: Record<string, string> = { cornerA: 'cornerB', cornerB: 'cornerA' };
    const r = mirrorPose(p, setup, (j) => twins[j] ?? null);
    expect(r.unpaired).toEqual([]);
    expect(r.pose.canvases.mouth.editPoints).toEqual([[0, 0.9], [0.5, 0.5], [1, 0.1]]);
  });

  it('property (seed 2026): mirroring twice gives the pose back', () => {
    const uv = fc.tuple(fc.double({ min: 0, max: 1, noNaN: true }), fc.double({ min: 0, max: 1, noNaN: true }));
    const canvas = (k: number) => fc.option(fc.array(uv, { minLength: k, maxLength: k }), { nil: undefined });
    fc.assert(fc.property(canvas(3), canvas(3), canvas(5), canvas(1), canvas(2), (a, b, lip, jaw, dimple) => {
      const canvases: Pose['canvases'] = {};
      if (a) canvases.lidR = cp(a as [number, number][]);
      if (b) canvases.lidL = cp(b as [number, number][]);
      if (lip) canvases.upperLip = cp(lip as [number, number][]);
      if (jaw) canvases.jaw = cp(jaw as [number, number][]);
      if (dimple) canvases.dimple = cp(dimple as [number, number][]);
      const twice = mirrorPose(mirrorPose(pose(canvases), SETUP).pose, SETUP).pose.canvases;
      expect(Object.keys(twice).sort()).toEqual(Object.keys(canvases).sort());
      for (const [id, c] of Object.entries(canvases)) {
        twice[id].editPoints.forEach(([u, v], i) => {
          expect(u).toBeCloseTo(c.editPoints[i][0], 12);
          expect(v).toBe(c.editPoints[i][1]);
        });
      }
    }), { seed: 2026, numRuns: 200 });
  });
});
