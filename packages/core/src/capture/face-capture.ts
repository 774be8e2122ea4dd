/**
 * A face capture: per frame, the weights of ARKit-style blendshapes (the 52 coefficients an
 * iPhone's face tracking gives, as Epic's Live Link Face app records them to CSV, or MediaPipe's
 * face landmarker). The paper's first item of future work is to map motion capture to the
 * curves; captureToAnimation does that, so a capture becomes strokes and retargets like any pose.
 */
export interface FaceCapture {
  /** Seconds from the first frame, strictly increasing. */
  times: Float64Array;
  /** Canonical ARKit names of the captured shapes (ARKIT_SHAPES spelling), one per column kept. */
  shapes: string[];
  /** frames × shapes, row-major, each in [0, 1]. */
  weights: Float32Array;
  /** The capture's frame rate: given, read from its timecodes, or measured from its times. */
  fps: number;
  /** Columns that are not blendshapes (head and eye rotations, counters), left out. */
  ignored: string[];
  /** How many values lay outside [0, 1] and were clamped. */
  clamped: number;
}

/** The 52 ARKit blendshape names (ARFaceAnchor.BlendShapeLocation), as Face Units spell them. */
export const ARKIT_SHAPES: readonly string[] = [
  'browDownLeft', 'browDownRight', 'browInnerUp', 'browOuterUpLeft', 'browOuterUpRight',
  'cheekPuff', 'cheekSquintLeft', 'cheekSquintRight',
  'eyeBlinkLeft', 'eyeBlinkRight', 'eyeLookDownLeft', 'eyeLookDownRight', 'eyeLookInLeft', 'eyeLookInRight',
  'eyeLookOutLeft', 'eyeLookOutRight', 'eyeLookUpLeft', 'eyeLookUpRight', 'eyeSquintLeft', 'eyeSquintRight',
  'eyeWideLeft', 'eyeWideRight',
  'jawForward', 'jawLeft', 'jawOpen', 'jawRight',
  'mouthClose', 'mouthDimpleLeft', 'mouthDimpleRight', 'mouthFrownLeft', 'mouthFrownRight', 'mouthFunnel',
  'mouthLeft', 'mouthLowerDownLeft', 'mouthLowerDownRight', 'mouthPressLeft', 'mouthPressRight', 'mouthPucker',
  'mouthRight', 'mouthRollLower', 'mouthRollUpper', 'mouthShrugLower', 'mouthShrugUpper', 'mouthSmileLeft',
  'mouthSmileRight', 'mouthStretchLeft', 'mouthStretchRight', 'mouthUpperUpLeft', 'mouthUpperUpRight',
  'noseSneerLeft', 'noseSneerRight', 'tongueOut',
];

/** A capture file is refused beyond this many characters (before it is split into lines). */
export const MAX_CAPTURE_CHARS = 64 * 1024 * 1024;
export const MAX_CAPTURE_FRAMES = 1_000_000;
