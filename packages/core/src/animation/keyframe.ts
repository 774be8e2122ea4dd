import type { Pose } from '../pose/pose.ts';

/** A key of a facial animation: a whole pose (strokes) at a time (paper §5, Facial Animation). */
export interface Keyframe {
  timeSec: number;
  pose: Pose;
}

/**
 * How poses blend between keys: `linear`, `smooth` (Catmull–Rom) or `step` (each key holds until
 * the next: the animator's blocking pass; exported as glTF STEP samplers).
 */
export type Interpolation = 'linear' | 'smooth' | 'step';
