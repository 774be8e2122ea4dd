import { describe, expect, it } from 'vitest';
import { checkFaceOrientation, faceOrientation, jointSide, type Vec3 } from '../src/index.ts';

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

/** The 24 rotations of the cube (signed permutation matrices of determinant +1), row-major. */
function cubeRotations(): number[][] {
  const out: number[][] = [];
  for (const perm of [[0, 1, 2], [0, 2, 1], [1, 0, 2], [1, 2, 0], [2, 0, 1], [2, 1, 0]]) {
    for (let signs = 0; signs < 8; signs++) {
      const m = new Array(9).fill(0);
      perm.forEach((c, r) => { m[3 * r + c] = signs & (1 << r) ? -1 : 1; });
      const det = m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) + m[2] * (m[3] * m[7] - m[4] * m[6]);
      if (det === 1) out.push(m);
    }
  }
  return out;
}
const apply = (m: number[], [x, y, z]: Vec3): Vec3 => [m[0] * x + m[1] * y + m[2] * z, m[3] * x + m[4] * y + m[5] * z, m[6] * x + m[7] * y + m[8] * z];

describe('faceOrientation', () => {
  it('gives the quarter turn back to the front for each of the 24 ways a model can lie', () => {
    const rotations = cubeRotations();
    expect(rotations).toHaveLength(24);
    for (const r of rotations) {
      // (a little off the axes too, as a model exported from a tilted scene is)
      const tilt = (p: Vec3): Vec3 => [p[0], p[1] * Math.cos(0.2) - p[2] * Math.sin(0.2), p[1] * Math.sin(0.2) + p[2] * Math.cos(0.2)];
      const lying = FACE.map((j) => ({ ...j, position: apply(r, tilt(j.position)) }));
      const o = faceOrientation(lying);
      if (r.join() === '1,0,0,0,1,0,0,0,1') { expect(o).toBeNull(); continue; }
      expect(o?.turn, `rotation ${r.join(' ')}`).not.toBeNull();
      for (const [k, j] of lying.entries()) {
        const back = apply(o!.turn!, j.position);
        const want = tilt(FACE[k].position);
        for (let a = 0; a < 3; a++) expect(back[a]).toBeCloseTo(want[a], 12);
      }
    }
  });
  it('says where the face looks', () => {
    const o = faceOrientation(turned(([x, y, z]) => [x, z, -y]));
    expect(o?.said).toBe('looks along +Y, has −Z up, its left on +X');
    expect(o?.turn).toEqual([1, 0, 0, 0, 0, -1, 0, 1, 0]);
  });
  it('does not turn what it cannot tell: only an up (no left/right pairs), or a face 45° off every axis', () => {
    const noPairs = turned(([x, y, z]) => [-x, -y, z]).map((j) => ({ ...j, name: j.name.replace(/\.[LR]$/, (s) => (s === '.L' ? '_a' : '_b')) }));
    const o = faceOrientation(noPairs);
    expect(o?.up?.[1]).toBeLessThan(-0.99);
    expect(o?.left).toBeNull();
    expect(o?.turn).toBeNull();
    const c = Math.SQRT1_2;
    const diagonal = faceOrientation(turned(([x, y, z]) => [c * x + c * z, y, -c * x + c * z + 1e-9 * x]));
    expect(diagonal?.turn ?? null).toBeNull();
    expect(checkFaceOrientation(noPairs)).toMatch(/has −Y up.*rotate the model/);
  });
});

describe('jointSide', () => {
  it('reads the side markers rigs use', () => {
    expect(['brow.L', 'lip_R', 'LeftEye', 'eye_right', 'Bip01 L Eye', 'Bip01 LMouthCorner', 'oris03.L', 'nose', 'lLipCorner', 'rEye', 'FACIAL_R_Eye', 'lowerJaw'].map(jointSide))
      .toEqual(['L', 'R', 'L', 'R', 'L', 'L', 'L', null, 'L', 'R', 'R', null]);
  });
});
