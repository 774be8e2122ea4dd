/**
 * Gaze (beyond the paper): where the eyes look, as a direction [x, y] in [-1, 1]²: x toward +X
 * (the viewer's right, the character's left), y up; [0, 0] is straight ahead. A pose may carry
 * one; a character shows it through its ARKit eye blendshapes (eyeLookIn/Out/Up/Down Left/Right,
 * on the eyeballs and, for the lids that follow the eyes, the skin), so ±1 is as far as those
 * shapes turn the eyes. The bundled cast carries them; so do face-capture heads.
 */
export type Gaze = [number, number];

/** The eight ARKit shapes a gaze drives, in a fixed order. */
export const GAZE_SHAPES = [
  'eyeLookInLeft', 'eyeLookOutLeft', 'eyeLookUpLeft', 'eyeLookDownLeft',
  'eyeLookInRight', 'eyeLookOutRight', 'eyeLookUpRight', 'eyeLookDownRight',
] as const;

export type GazeShape = (typeof GAZE_SHAPES)[number];

/**
 * The eye blendshape weights of a gaze, in GAZE_SHAPES order (written into `out` when given).
 * Looking toward the character's left (x > 0) turns the left eye out and the right eye in;
 * up and down turn both. Components are clamped to [-1, 1].
 */
export function gazeWeights(gaze: readonly [number, number], out: Float64Array = new Float64Array(8)): Float64Array {
  const x = clampUnit(gaze[0]);
  const y = clampUnit(gaze[1]);
  const left = Math.max(0, x);
  const right = Math.max(0, -x);
  const up = Math.max(0, y);
  const down = Math.max(0, -y);
  // Left eye: in = toward the nose = toward the character's right (x < 0)
  out[0] = right; out[1] = left; out[2] = up; out[3] = down;
  // Right eye: in = toward the character's left (x > 0)
  out[4] = left; out[5] = right; out[6] = up; out[7] = down;
  return out;
}

/**
 * The gaze that eye blendshape weights express (the inverse of gazeWeights on its image; for a
 * face capture, both eyes averaged): x = (out L + in R − in L − out R) / 2, y = (up − down) averaged.
 * `weight` gives a shape's weight (0 when the capture lacks it).
 */
export function gazeFromWeights(weight: (shape: GazeShape) => number): Gaze {
  const w = (s: GazeShape) => {
    const v = weight(s);
    return Number.isFinite(v) ? v : 0;
  };
  const x = (w('eyeLookOutLeft') + w('eyeLookInRight') - w('eyeLookInLeft') - w('eyeLookOutRight')) / 2;
  const y = (w('eyeLookUpLeft') + w('eyeLookUpRight') - w('eyeLookDownLeft') - w('eyeLookDownRight')) / 2;
  return [clampUnit(x), clampUnit(y)];
}

function clampUnit(v: number): number {
  return Number.isFinite(v) ? Math.min(1, Math.max(-1, v)) : 0;
}

/** How far a gaze of ±1 turns an eye joint (characters without eye shapes): sideways, and up or down. */
export const GAZE_YAW_DEG = 30;
export const GAZE_PITCH_DEG = 25;

/**
 * The world-space turn of an eye joint for a gaze, as a quaternion [x, y, z, w]: a yaw of
 * x · GAZE_YAW_DEG about +Y (toward +X, the character's left), then a pitch of y · GAZE_PITCH_DEG
 * up (the eye's +Z front toward +Y). A rig's eye joint gets this on top of its rest orientation,
 * in world space, so it does not matter how the rig's bones are oriented.
 */
export function gazeEyeRotation(gaze: readonly [number, number], out: [number, number, number, number] = [0, 0, 0, 1]): [number, number, number, number] {
  const yaw = (clampUnit(gaze[0]) * GAZE_YAW_DEG * Math.PI) / 180;
  const pitch = (-clampUnit(gaze[1]) * GAZE_PITCH_DEG * Math.PI) / 180; // +Z toward +Y is a negative turn about +X
  const sy = Math.sin(yaw / 2), cy = Math.cos(yaw / 2);
  const sp = Math.sin(pitch / 2), cp = Math.cos(pitch / 2);
  // q = q_yaw(Y) · q_pitch(X)
  out[0] = cy * sp;
  out[1] = sy * cp;
  out[2] = -sy * sp;
  out[3] = cy * cp;
  return out;
}
