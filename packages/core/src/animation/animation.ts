import type { Interpolation, Keyframe } from './keyframe.ts';

/**
 * A facial animation (paper §5, Facial Animation): poses as keys on a timeline, interpolated in
 * stroke space, so like a pose it retargets to every character with the same joint names.
 */
export interface Animation {
  format: 'sketch-express-animation';
  version: 1;
  /** Free text; the CLI names the exported glTF clip after it (or the file stem when empty). */
  name: string;
  /** Frames per second used to sample the animation for export. */
  fps: number;
  interpolation: Interpolation;
  /**
   * The sound the animation was made to (its file name, as `lipsync` or the app's timeline had
   * it): for the user, and for engines pairing the clip with its audio (the GLB's clip extras).
   * The file does not contain the sound.
   */
  sound?: string;
  /** When the sound begins on the timeline, seconds ≥ 0 (absent: at 0 s). Only with `sound`. */
  soundStart?: number;
  /** At least one key, strictly increasing times, all ≥ 0. */
  keys: Keyframe[];
}

export const ANIMATION_FORMAT = 'sketch-express-animation';
export const INTERPOLATIONS: readonly Interpolation[] = ['linear', 'smooth', 'step'];
export const ANIMATION_DEFAULTS = { fps: 30, interpolation: 'linear' as Interpolation };
/** Limits that keep a hostile or mistaken file from exhausting memory when sampled. */
export const MAX_ANIMATION_BYTES = 64 * 1024 * 1024;
export const MAX_ANIMATION_KEYS = 10_000;
export const MAX_ANIMATION_SECONDS = 3600;
export const MAX_ANIMATION_FPS = 1000;
/** Sampled frames per export: 20 minutes at 30 fps. */
export const MAX_ANIMATION_FRAMES = 36_000;
