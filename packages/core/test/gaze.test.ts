import { describe, expect, it } from 'vitest';
import fc from 'fast-check';
import { GAZE_SHAPES, gazeEyeRotation, gazeFromWeights, gazeWeights, mirrorPose, parseAnimation, parsePose, parseSetup, samplePose, serializeAnimation, serializePose, serializeSetup, type Keyframe, type Pose } from '../src/index.ts';

const named = (w: Float64Array) => Object.fromEntries(GAZE_SHAPES.map((s, i) => [s, w[i]]));
const pose = (gaze?: [number, number]): Pose => ({ format: 'sketch-express-pose', version: 1, name: '', canvases: {}, ...(gaze ? { gaze } : {}) });

describe('gazeWeights', () => {
  it('looking to the character\'s left turns the left eye out and the right eye in; up turns both up', () => {
    expect(named(gazeWeights([0.6, 0.25]))).toEqual({
      eyeLookInLeft: 0, eyeLookOutLeft: 0.6, eyeLookUpLeft: 0.25, eyeLookDownLeft: 0,
      eyeLookInRight: 0.6, eyeLookOutRight: 0, eyeLookUpRight: 0.25, eyeLookDownRight: 0,
    });
    expect(named(gazeWeights([-1, -0.5]))).toMatchObject({ eyeLookInLeft: 1, eyeLookOutRight: 1, eyeLookDownLeft: 0.5, eyeLookDownRight: 0.5, eyeLookOutLeft: 0 });
    expect(Array.from(gazeWeights([0, 0]))).toEqual([0, 0, 0, 0, 0, 0, 0, 0]);
    expect(Array.from(gazeWeights([7, Number.NaN]))).toEqual([0, 1, 0, 0, 1, 0, 0, 0]); // clamped; NaN is ahead
  });

  it('property (seed 7): gazeFromWeights inverts gazeWeights', () => {
    const unit = fc.double({ min: -1, max: 1, noNaN: true });
    fc.assert(fc.property(unit, unit, (x, y) => {
      const w = named(gazeWeights([x, y]));
      const [gx, gy] = gazeFromWeights((s) => w[s]);
      expect(gx).toBeCloseTo(x, 12);
      expect(gy).toBeCloseTo(y, 12);
    }), { seed: 7, numRuns: 300 });
  });

  it('a capture with one eye looking: both eyes averaged; missing shapes count 0', () => {
    expect(gazeFromWeights((s) => ({ eyeLookOutLeft: 0.8, eyeLookUpLeft: 0.4 } as Record<string, number>)[s] ?? Number.NaN)).toEqual([0.4, 0.2]);
  });
});

describe('gaze in poses and animations', () => {
  it('round trips through the pose and animation files; a bad gaze names the field', () => {
    const p = parsePose(serializePose({ ...pose([0.3, -0.2]), name: 'look' }), 'look.json');
    expect(p.gaze).toEqual([0.3, -0.2]);
    expect(parsePose(serializePose(pose())).gaze).toBeUndefined();
    expect(() => parsePose('{"version": 1, "canvases": {}, "gaze": [2, 0]}', 'bad.json')).toThrow(/bad\.json.*gaze is \[2,0\], expected \[x, y\] with numbers in \[-1, 1\]/);
    expect(() => parsePose('{"version": 1, "canvases": {}, "gaze": "left"}', 'bad.json')).toThrow(/gaze is "left"/);
    const anim = parseAnimation(serializeAnimation({ format: 'sketch-express-animation', version: 1, name: '', fps: 30, interpolation: 'linear', keys: [{ timeSec: 0, pose: pose([0.5, 0]) }] }));
    expect(anim.keys[0].pose.gaze).toEqual([0.5, 0]);
  });

  it('samplePose blends the gaze: exact at keys, linear midpoint, a key without one looks ahead, smooth stays in range', () => {
    const keys: Keyframe[] = [
      { timeSec: 0, pose: pose([-1, 0]) },
      { timeSec: 1, pose: pose([1, 0.5]) },
      { timeSec: 2, pose: pose() },
      { timeSec: 3, pose: pose([1, 1]) },
    ];
    const none = () => null;
    expect(samplePose(keys, 1, 'linear', none).gaze).toEqual([1, 0.5]);
    expect(samplePose(keys, 0.5, 'linear', none).gaze).toEqual([0, 0.25]);
    expect(samplePose(keys, 2.5, 'linear', none).gaze).toEqual([0.5, 0.5]);
    expect(samplePose(keys, 9, 'smooth', none).gaze).toEqual([1, 1]);
    for (let t = 0; t <= 3; t += 0.05) {
      const g = samplePose(keys, t, 'smooth', none).gaze!;
      for (const v of g) expect(Math.abs(v)).toBeLessThanOrEqual(1);
    }
    expect(samplePose([{ timeSec: 0, pose: pose() }], 0, 'linear', none).gaze).toBeUndefined();
  });

  it('mirrorPose turns a look to one side into a look to the other', () => {
    const setup = parseSetup('<sketchExpressSetup version="1"><canvas id="c" width="1" height="1" dx="0" dy="0"><joint name="j"/></canvas></sketchExpressSetup>');
    expect(mirrorPose(pose([0.7, -0.3]), setup).pose.gaze).toEqual([-0.7, -0.3]);
    expect(mirrorPose(pose(), setup).pose.gaze).toBeUndefined();
  });
});

/** v rotated by the unit quaternion q = [x, y, z, w]. */
function rotate([x, y, z, w]: number[], v: number[]): number[] {
  const [vx, vy, vz] = v;
  const tx = 2 * (y * vz - z * vy), ty = 2 * (z * vx - x * vz), tz = 2 * (x * vy - y * vx);
  return [vx + w * tx + y * tz - z * ty, vy + w * ty + z * tx - x * tz, vz + w * tz + x * ty - y * tx];
}

describe('eye joints (characters without eye shapes)', () => {
  const deg = (d: number) => (d * Math.PI) / 180;
  it('gazeEyeRotation turns the eye front (+Z) 30° toward +X at x = 1 and 25° up at y = 1, both at once at the corner', () => {
    const close = (a: number[], b: number[]) => a.forEach((v, i) => expect(v).toBeCloseTo(b[i], 12));
    close(rotate(gazeEyeRotation([0, 0]), [0, 0, 1]), [0, 0, 1]);
    close(rotate(gazeEyeRotation([1, 0]), [0, 0, 1]), [Math.sin(deg(30)), 0, Math.cos(deg(30))]);
    close(rotate(gazeEyeRotation([0, 1]), [0, 0, 1]), [0, Math.sin(deg(25)), Math.cos(deg(25))]);
    close(rotate(gazeEyeRotation([-0.5, -1]), [0, 0, 1]), [-Math.sin(deg(15)) * Math.cos(deg(25)), -Math.sin(deg(25)), Math.cos(deg(15)) * Math.cos(deg(25))]);
    const q = gazeEyeRotation([0.7, -0.3]);
    expect(Math.hypot(...q)).toBeCloseTo(1, 14);
  });

  it('<eyes left right/> reads, writes back, and is checked against the model\'s joints', () => {
    const xml = `<sketchExpressSetup version="1"><eyes left="Bip01 LEye" right="Bip01 REye"/>
      <canvas id="c" width="1" height="1" dx="0" dy="0"><joint name="jaw"/></canvas></sketchExpressSetup>`;
    const setup = parseSetup(xml, { fileName: 's.xml' });
    expect(setup.eyes).toEqual({ left: 'Bip01 LEye', right: 'Bip01 REye' });
    expect(parseSetup(serializeSetup(setup)).eyes).toEqual(setup.eyes);
    expect(() => parseSetup(xml, { fileName: 's.xml', jointNames: ['jaw', 'Bip01 LEye'] })).toThrow(/s\.xml.*line 1.*<eyes> names unknown right eye joint "Bip01 REye"/);
    expect(() => parseSetup(xml.replace('Bip01 REye', 'Bip01 LEye'), { fileName: 's.xml' })).toThrow(/names "Bip01 LEye" for both eyes/);
    expect(() => parseSetup(xml.replace('<eyes', '<eyes right="a" left="b"/><eyes'), { fileName: 's.xml' })).toThrow(/a second <eyes>/);
    expect(() => parseSetup(xml.replace(' right="Bip01 REye"', ''), { fileName: 's.xml' })).toThrow(/right/);
  });
});
