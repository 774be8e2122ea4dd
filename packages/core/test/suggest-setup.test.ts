import { describe, expect, it } from 'vitest';
import { parseSetup, serializeSetup, suggestSetup, SketchExpressError, type RigJoint } from '../src/index.ts';

const j = (name: string, x: number, y: number, z = 0.1, parent: string | null = 'head'): RigJoint => ({ name, position: [x, y, z], parent });

describe('suggestSetup', () => {
  it('Rigify face names: brows, lids, nose, cheeks, lips with corners on the upper lip, jaw; left to right', () => {
    const joints = [
      j('head', 0, 0.1, 0, null),
      j('brow.T.R.001', -0.03, 0.2), j('brow.T.R.002', -0.05, 0.2), j('brow.T.L.001', 0.03, 0.2), j('brow.T.L.002', 0.05, 0.2),
      j('lid.T.R', -0.04, 0.17), j('lid.B.R', -0.04, 0.16), j('lid.T.L', 0.04, 0.17), j('lid.B.L', 0.04, 0.16),
      j('nose', 0, 0.13, 0.12), j('cheek.T.R', -0.05, 0.12), j('cheek.T.L', 0.05, 0.12),
      j('lips.R', -0.025, 0.07), j('lip.T.R', -0.01, 0.075), j('lip.T.L', 0.01, 0.075), j('lips.L', 0.025, 0.07),
      j('lip.B.R', -0.01, 0.065), j('lip.B.L', 0.01, 0.065), j('chin', 0, 0.03),
      j('eye.L', 0.04, 0.165, 0.08), j('tongue', 0, 0.06, 0.05),
    ];
    const { setup, skipped } = suggestSetup({ joints, meshes: ['skin', 'eye.L', 'eye.R', 'teeth.upper', 'teeth.lower'] });
    const byId = Object.fromEntries(setup.canvases.map((c) => [c.id, c]));
    expect(byId.browR.jointNames).toEqual(['brow.T.R.002', 'brow.T.R.001']);
    expect(byId.browL.jointNames).toEqual(['brow.T.L.001', 'brow.T.L.002']);
    expect(byId.upperLidR.jointNames).toEqual(['lid.T.R']);
    expect(byId.lowerLidL.jointNames).toEqual(['lid.B.L']);
    expect(byId.upperLip.jointNames).toEqual(['lips.R', 'lip.T.R', 'lip.T.L', 'lips.L']);
    expect(byId.lowerLip.jointNames).toEqual(['lip.B.R', 'lip.B.L']);
    expect(byId.nose.jointNames).toEqual(['nose']);
    expect(byId.jaw.jointNames).toEqual(['chin']);
    expect(byId.upperLidL.colliders).toEqual(['eye.L']);
    expect(byId.upperLidL.slideGap, 'a closing lid rides over the eyeball').toBeGreaterThan(0);
    expect(byId.lowerLidL.slideGap).toBeUndefined();
    expect(byId.upperLip.colliders).toEqual(['teeth.upper', 'teeth.lower']);
    expect(byId.upperLip.selfCollision).toBe(true);
    expect(byId.browR.mirror).toBe('browL');
    expect(skipped.map((s) => s.joint).sort()).toEqual(['eye.L', 'tongue']);
    // no two canvases overlap on the drawing window (a stroke must land on one canvas)
    for (const a of setup.canvases) {
      expect(a.x >= 0 && a.y >= 0 && a.x + a.width <= setup.drawingWindow.width && a.y + a.height <= setup.drawingWindow.height).toBe(true);
      for (const b of setup.canvases) {
        if (a === b) continue;
        const apart = a.x + a.width <= b.x || b.x + b.width <= a.x || a.y + a.height <= b.y || b.y + b.height <= a.y;
        expect(apart, `${a.id} overlaps ${b.id}`).toBe(true);
      }
    }
    // valid for the parser, with the model's joints
    expect(parseSetup(serializeSetup(setup), { jointNames: joints.map((k) => k.name) })).toEqual(setup);
  });

  it('unknown names under the head go by position (bands chin → brow, side by X)', () => {
    const joints = [
      j('Head', 0, 0.1, 0, null),
      j('f_01', -0.04, 0.2, 0.1, 'Head'), j('f_02', 0.04, 0.2, 0.1, 'Head'), // brows
      j('f_03', 0, 0.12, 0.1, 'Head'), // nose
      j('f_04', -0.02, 0.07, 0.1, 'Head'), j('f_05', 0.02, 0.07, 0.1, 'Head'), j('f_06', 0, 0.076, 0.1, 'Head'), // upper lip row
      j('f_07', 0, 0.06, 0.1, 'f_06'), // below the corners: lower lip (a grandchild of the head)
      j('f_08', 0, 0.0, 0.1, 'Head'), // chin
      j('Spine', 0, -0.2, 0, null), // not under the head
    ];
    const { setup, assigned } = suggestSetup({ joints });
    const region = Object.fromEntries(assigned.map((a) => [a.joint, a.region]));
    expect(region).toMatchObject({ f_01: 'browR', f_02: 'browL', f_03: 'nose', f_07: 'lowerLip', f_08: 'jaw' });
    expect(assigned.every((a) => a.by === 'position')).toBe(true);
    expect(region.Spine).toBeUndefined();
    expect(setup.canvases.length).toBeGreaterThanOrEqual(5);
  });

  it('skips coincident joints and joints sharing X on one canvas, saying why', () => {
    const joints = [j('head', 0, 0, 0, null), j('lip.T.L', 0.01, 0.07), j('lipUpper.L', 0.01, 0.07), j('mouth_a', 0, 0.07), j('mouth_b', 0.0001, 0.0705), j('lips.L', 0.03, 0.069)];
    const { skipped } = suggestSetup({ joints });
    expect(skipped.find((s) => s.joint === 'lipUpper.L')?.reason).toMatch(/same position as "lip\.T\.L"/);
    expect(skipped.find((s) => s.joint === 'mouth_b')?.reason).toMatch(/same X as "mouth_a"/);
  });

  it('a body rig without facial joints is refused with a clear message', () => {
    const body = [j('Hips', 0, 1, 0, null), j('Spine', 0, 1.2, 0, 'Hips'), j('Head', 0, 1.6, 0, 'Spine'), j('HeadTop_End', 0, 1.8, 0, 'Head')];
    expect(() => suggestSetup({ joints: body })).toThrow(SketchExpressError);
    expect(() => suggestSetup({ joints: body })).toThrow(/no usable facial joints/);
  });
});
