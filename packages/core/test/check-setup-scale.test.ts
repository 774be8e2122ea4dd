import { describe, expect, it } from 'vitest';
import { checkSetupScale, createSolver, parseSetup, type Setup } from '../src/index.ts';
import { sphereHead } from './sphere-mesh.ts';

const canvas = (id: string, d: number) => ({ id, d });

function setupOf(list: { id: string; d: number }[]): Setup {
  const xml = `<sketchExpressSetup version="1">${list.map((c) => `<canvas id="${c.id}" width="100" height="100" dx="${c.d}" dy="${c.d / 2}" z="none"><joint name="${c.id}.a"/><joint name="${c.id}.b"/></canvas>`).join('')}</sketchExpressSetup>`;
  return parseSetup(xml);
}

describe('checkSetupScale', () => {
  const metres = setupOf([canvas('browL', 0.008), canvas('nose', 0.004), canvas('upperLip', 0.01), canvas('jaw', 0.02)]);
  it('a setup in metres fits a face of 0.15 m: no warning', () => {
    expect(checkSetupScale(metres, 0.15)).toBeNull();
  });
  it('the same setup on a face in centimetres (15): its d are 1/750 of the face at most — a warning naming the largest d and the face size', () => {
    expect(checkSetupScale(metres, 15)).toBe(
      'the setup\'s largest d (canvas "jaw": 0.02) is 1/750 of the face\'s size on this model (15 model units), too small for strokes to move the joints visibly: was it made for a model in other units? Scale its d (and collision distances) by the ratio of the units, or make one for this model with the auto-setup',
    );
  });
  it('a setup in centimetres (d 0.4–2) on a face in metres: the median d is several times the face', () => {
    const cm = setupOf([canvas('browL', 0.8), canvas('nose', 0.4), canvas('upperLip', 1), canvas('jaw', 2)]);
    expect(checkSetupScale(cm, 0.15)).toMatch(/^the setup's d \(canvas "upperLip": 1\) is 6\.67 times the face's size on this model \(0\.15 model units\): was it made for a model in other units\?/);
  });
  it('one canvas with a big window among normal ones is no units mistake, and a setup of two canvases is not judged', () => {
    expect(checkSetupScale(setupOf([canvas('a', 0.01), canvas('b', 0.01), canvas('c', 0.5)]), 0.15)).toBeNull();
    expect(checkSetupScale(setupOf([canvas('a', 5), canvas('b', 5)]), 0.15)).toBeNull();
  });
  it("reaches the solver's warnings", () => {
    // a head of radius 10 (centimetres): the joints span about 14 units
    const { skin, onSphere } = sphereHead(10);
    const restJoints: Record<string, [number, number, number]> = {};
    metres.canvases.forEach((c, i) => c.jointNames.forEach((n, k) => (restJoints[n] = onSphere(-5 + 10 * k, -5 + 3 * i))));
    expect(createSolver({ setup: metres, skin, restJoints }).warnings).toEqual([expect.stringMatching(/^the setup's largest d \(canvas "jaw": 0\.02\) is 1\/\d+ of the face's size .*too small for strokes to move the joints visibly/)]);
    // the same joints in metres: none
    const { skin: m, onSphere: onM } = sphereHead(0.1);
    const inMetres: Record<string, [number, number, number]> = {};
    metres.canvases.forEach((c, i) => c.jointNames.forEach((n, k) => (inMetres[n] = onM(-0.05 + 0.1 * k, -0.05 + 0.03 * i))));
    expect(createSolver({ setup: metres, skin: m, restJoints: inMetres }).warnings).toEqual([]);
  });
});
