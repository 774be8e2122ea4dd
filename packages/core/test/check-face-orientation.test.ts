import { describe, expect, it } from 'vitest';
import { checkFaceOrientation, jointSide, type Vec3 } from '../src/index.ts';

// A face looking along +Z, +Y up, its left on +X (glTF's convention), metres.
const FACE: { name: string; position: Vec3 }[] = [
  { name: 'brow.T.L', position: [0.04, 0.2, 0.1] }, { name: 'brow.T.R', position: [-0.04, 0.2, 0.1] },
  { name: 'lid.T.L', position: [0.035, 0.17, 0.1] }, { name: 'lid.T.R', position: [-0.035, 0.17, 0.1] },
  { name: 'lips.L', position: [0.025, 0.07, 0.1] }, { name: 'lips.R', position: [-0.025, 0.07, 0.1] },
  { name: 'lip.T', position: [0, 0.075, 0.11] }, { name: 'chin', position: [0, 0.03, 0.1] },
];
const turned = (f: (p: Vec3) => Vec3) => FACE.map((j) => ({ ...j, position: f(j.position) }));

describe('checkFaceOrientation', () => {
  it('a face looking along +Z with +Y up is fine, wherever it stands', () => {
    expect(checkFaceOrientation(FACE)).toBeNull();
    expect(checkFaceOrientation(turned(([x, y, z]) => [x + 10, y + 1.6, z - 3]))).toBeNull();
  });
  it('turned away (looking along −Z): said, with what to do', () => {
    expect(checkFaceOrientation(turned(([x, y, z]) => [-x, y, -z]))).toMatch(/^the face looks along −Z, has \+Y up, its left on −X .*expect it to look along \+Z with \+Y up.*rotate the model/);
  });
  it('Z-up (rotated −90° about X, as exported without +Y up) and a quarter turn about Y', () => {
    expect(checkFaceOrientation(turned(([x, y, z]) => [x, z, -y]))).toMatch(/^the face looks along \+Y, has −Z up, its left on \+X/);
    expect(checkFaceOrientation(turned(([x, y, z]) => [z, y, -x]))).toMatch(/^the face looks along \+X, has \+Y up, its left on −Z/);
  });
  it('joints that do not tell (no pairs, no brows over a mouth) are not judged', () => {
    expect(checkFaceOrientation([{ name: 'nose', position: [0, 0, 0] }, { name: 'bone_01', position: [0, -1, 0] }])).toBeNull();
  });
});

describe('jointSide', () => {
  it('reads the side markers rigs use', () => {
    expect(['brow.L', 'lip_R', 'LeftEye', 'eye_right', 'Bip01 L Eye', 'Bip01 LMouthCorner', 'oris03.L', 'nose'].map(jointSide))
      .toEqual(['L', 'R', 'L', 'R', 'L', 'L', 'L', null]);
  });
});
