import type { ZMode } from '../setup/setup.ts';
import type { Gaze } from '../gaze/gaze.ts';

/**
 * A Pose is the strokes, not the joints (paper §5, Expression Retargeting): per canvas the edit
 * points, normalised to the canvas (u = x / width, v = y / height, v down), the window expansion
 * d and the depth mode. Solving it on any character with the same joint names gives that
 * character's version of the expression.
 */
export interface CanvasPose {
  editPoints: [number, number][];
  d: [number, number];
  /**
   * The setup's d for this canvas on the character the pose was made on (model units): on another
   * setup the pose is solved at d in the same proportion to that setup's d (poseD), so it keeps
   * its size on heads of another scale. Optional; without it d applies as it is.
   */
  setupD?: [number, number];
  z: ZMode;
  /**
   * The neutral curve of the character the pose was made on (normalised like the edit points, at
   * this d): what lets `loadPose(pose, { transfer: true })` carry the canvas to a rig with another
   * joint count (transferEditPoints). Optional; same-rig retargeting does not need it.
   */
  neutral?: [number, number][];
  /**
   * The joints the edit points drove, in order, on the rig the pose was made on. Optional; with it
   * a transfer knows another rig even at the same joint count (its joints sit elsewhere in the
   * window) and carries the canvas by its neutral curve; without it a same-count canvas keeps its
   * edit points.
   */
  joints?: string[];
}

export interface Pose {
  format: 'sketch-express-pose';
  version: 1;
  name: string;
  canvases: Record<string, CanvasPose>;
  /** Where the eyes look (beyond the paper, see Gaze); absent = straight ahead. */
  gaze?: Gaze;
}

export const POSE_FORMAT = 'sketch-express-pose';
