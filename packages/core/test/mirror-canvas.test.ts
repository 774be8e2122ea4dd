import { describe, expect, it } from 'vitest';
import { findMissingJoints, mirrorCanvas, mirrorJointName, parseSetup } from '../src/index.ts';

describe('mirrorJointName', () => {
  const cases: [string, string | null][] = [
    ['lip.T.L', 'lip.T.R'],
    ['lip.T.L.001', 'lip.T.R.001'],
    ['brow.T.R.003', 'brow.T.L.003'],
    ['oris03.L', 'oris03.R'],
    ['eye_l', 'eye_r'],
    ['Cheek_R', 'Cheek_L'],
    ['mixamorig:LeftEye', 'mixamorig:RightEye'],
    ['rightEyeBlink', 'leftEyeBlink'],
    ['Bip01 L Eye', 'Bip01 R Eye'],
    ['Bip01 LEyeBlinkTop', 'Bip01 REyeBlinkTop'],
    ['L brow', 'R brow'],
    ['lBrowInner', 'rBrowInner'],
    ['rEyelidUpperOuter', 'lEyelidUpperOuter'],
    ['FACIAL_L_LipCorner', 'FACIAL_R_LipCorner'],
    ['CC_Base_R_Eye', 'CC_Base_L_Eye'],
    ['J_Adj_L_FaceEye', 'J_Adj_R_FaceEye'],
    ['lowerJaw', null],
    ['LipUpperMiddle', null],
    ['root', null],
    ['nose', null],
    ['lip.T', null],
    ['Bip01 MUpperLip', null],
    ['Lower', null],
  ];
  for (const [a, b] of cases) it(`${a} → ${b}`, () => expect(mirrorJointName(a)).toBe(b));
  it('is an involution where defined', () => {
    for (const [a, b] of cases) if (b) expect(mirrorJointName(b)).toBe(a);
  });
});

describe('mirrorCanvas', () => {
  const setup = parseSetup(`<sketchExpressSetup version="1"><drawingWindow width="600" height="760"/>
    <canvas id="browR" label="Right brow" x="40" y="90" width="230" height="100" dx="0.01" dy="0.01"><joint name="brow.T.R.003"/><joint name="brow.T.R.002"/><joint name="brow.T.R.001"/><collider mesh="eye.R"/></canvas>
  </sketchExpressSetup>`);
  const rig = ['brow.T.R.003', 'brow.T.R.002', 'brow.T.R.001', 'brow.T.L.003', 'brow.T.L.002', 'brow.T.L.001'];
  it('mirrors joints (reversed, still left to right), placement, label, id and colliders', () => {
    const m = mirrorCanvas(setup.canvases[0], setup, rig);
    expect(m).toMatchObject({ id: 'browL', label: 'Left brow', x: 330, y: 90, jointNames: ['brow.T.L.001', 'brow.T.L.002', 'brow.T.L.003'], colliders: ['eye.L'], mirror: 'browR' });
  });
  it('swaps the side in a label: a word, a letter of its own or at a name\'s end; else "(mirror)"', () => {
    const named = (label: string) => mirrorCanvas({ ...setup.canvases[0], label }, setup, rig).label;
    expect(['Right brow', 'brow right', 'browLeft', 'R brow test', 'brow R', 'lid.R', 'browR', 'L/R lids', 'Brow', 'Brightness'].map(named))
      .toEqual(['Left brow', 'brow left', 'browRight', 'L brow test', 'brow L', 'lid.L', 'browL', 'R/L lids', 'Brow (mirror)', 'Brightness (mirror)']);
  });
  it('the twin stops at the twin of what the canvas stops at; a centre canvas stays', () => {
    const lids = parseSetup(`<sketchExpressSetup version="1"><drawingWindow width="600" height="760"/>
      <canvas id="upperLidL" label="Left upper lid" x="330" y="200" width="120" height="60" dx="0.01" dy="0.01" stopAt="lowerLidL"><joint name="lid.T.L"/></canvas>
      <canvas id="lowerLidL" label="Left lower lid" x="330" y="270" width="120" height="60" dx="0.01" dy="0.01"><joint name="lid.B.L"/></canvas>
      <canvas id="lipLowerL" label="Lower lip, left" x="300" y="600" width="120" height="60" dx="0.01" dy="0.01" stopAt="upperLip"><joint name="lip.B.L"/></canvas>
      <canvas id="upperLip" label="Upper lip" x="200" y="540" width="200" height="60" dx="0.01" dy="0.01"><joint name="lip.T"/></canvas>
    </sketchExpressSetup>`);
    const joints = ['lid.T.L', 'lid.T.R', 'lid.B.L', 'lid.B.R', 'lip.B.L', 'lip.B.R', 'lip.T'];
    expect(mirrorCanvas(lids.canvases[0], lids, joints)).toMatchObject({ id: 'upperLidR', stopAt: 'lowerLidR' });
    expect(mirrorCanvas(lids.canvases[2], lids, joints)).toMatchObject({ id: 'lipLowerR', stopAt: 'upperLip' });
    expect(mirrorCanvas(lids.canvases[1], lids, joints).stopAt).toBeUndefined();
  });
  it('names the joints the rig lacks', () => {
    expect(() => mirrorCanvas(setup.canvases[0], setup, rig.slice(0, 4))).toThrow(/cannot mirror canvas "browR": the rig has no "brow\.T\.R\.002" → "brow\.T\.L\.002", "brow\.T\.R\.001" → "brow\.T\.L\.001"/);
  });
  it('findMissingJoints lists what another character lacks, per canvas', () => {
    expect(findMissingJoints(setup, ['brow.T.R.003'])).toEqual([{ canvas: 'browR', joints: ['brow.T.R.002', 'brow.T.R.001'] }]);
    expect(findMissingJoints(setup, rig)).toEqual([]);
  });
});
