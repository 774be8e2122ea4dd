import type { Pose } from '../pose/pose.ts';

/** A key of a facial animation: a whole pose (strokes) at a time (paper §5, Facial Animation). */
export interface Keyframe {
  timeSec: number;
  pose: Pose;
}

export type Interpolation = 'linear' | 'smooth';
