import { describe, expect, it } from 'vitest';
import { castZTangent } from '../src/mapping/cast-z-tangent.ts';
import { computeJointFrame, LAYER_REACH, type JointFrame } from '../src/mapping/joint-frame.ts';
import { createBruteForceSurface } from '../src/index.ts';
import { sphereMesh } from './sphere-mesh.ts';

// An eyeball modelled in the skin (radius 12 mm at the origin) and the lid over it: a sheet
// z = 0.0185 − y (facing up and out), 5.5 mm over the eyeball's front. The lid joint sits 1 mm
// outside the eyeball, under the sheet, as Rocketbox's lower-lid bones do.
const R = 0.012;
const joint: [number, number, number] = [0, 0, R + 0.001];
const rayHeight = 0.005;

function skinWith(sheetFacing: 1 | -1) {
  const eye = sphereMesh(R);
  const base = eye.positions.length / 3;
  const sheet = [-0.03, -0.03, 0.0485, 0.03, -0.03, 0.0485, 0.03, 0.03, -0.0115, -0.03, 0.03, -0.0115];
  const normal = [0, Math.SQRT1_2 * sheetFacing, Math.SQRT1_2 * sheetFacing];
  const quad = sheetFacing === 1 ? [0, 1, 2, 0, 2, 3] : [0, 2, 1, 0, 3, 2];
  return createBruteForceSurface(
    [...eye.positions, ...sheet],
    [...eye.index, ...quad.map((k) => base + k)],
    [...eye.normals, ...normal, ...normal, ...normal, ...normal],
  );
}
const frameOf = (skin: ReturnType<typeof skinWith>): JointFrame =>
  computeJointFrame(joint, skin, rayHeight, { normal: [0, 0, 1], offset: 0, height: 0, depthZ: 0, rest: [0, 0, 0] });

describe('computeJointFrame: a joint outside its closest skin but under another layer of it', () => {
  it('p_aux starts above the layer: h = rayHeight + the depth under it, the offset measured to it', () => {
    const frame = frameOf(skinWith(1));
    expect(frame.normal[2]).toBeCloseTo(1, 6); // the closest skin is still the eyeball's front
    expect(frame.height).toBeCloseTo(rayHeight + 0.0055, 9);
    expect(frame.offset).toBeCloseTo(-0.0055, 9);
  });

  it('drawing the neutral curve gives the rest position; raised 1 mm the joint follows the lid (1 mm back), it does not jump 5.5 mm onto it', () => {
    const skin = skinWith(1);
    const frame = frameOf(skin);
    const out = new Float64Array(3);
    expect(castZTangent(joint, frame, skin, out)).toBe(0);
    expect(out[2]).toBeCloseTo(joint[2], 9);
    expect(castZTangent([0, 0.001, joint[2]], frame, skin, out)).toBe(0);
    expect(out[2]).toBeCloseTo(joint[2] - 0.001, 9);
  });

  it('without the layer (or with skin the ray enters, facing the joint) nothing changes: h = rayHeight, offset +1 mm', () => {
    const lone = sphereMesh(R);
    for (const skin of [createBruteForceSurface(lone.positions, lone.index, lone.normals), skinWith(-1)]) {
      const frame = frameOf(skin);
      expect(frame.height).toBe(rayHeight);
      expect(frame.offset).toBeCloseTo(0.001, 9);
    }
  });

  it('a layer beyond LAYER_REACH ray heights is not looked for', () => {
    expect(LAYER_REACH * rayHeight).toBeGreaterThan(0.0055);
    const frame = computeJointFrame(joint, skinWith(1), 0.0055 / LAYER_REACH - 1e-4, { normal: [0, 0, 1], offset: 0, height: 0, depthZ: 0, rest: [0, 0, 0] });
    expect(frame.offset).toBeCloseTo(0.001, 9);
  });
});
