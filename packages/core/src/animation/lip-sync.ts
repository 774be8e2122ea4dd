import type { Pose } from '../pose/pose.ts';
import type { Keyframe } from './keyframe.ts';
import { reduceKeys } from './reduce-keys.ts';
import { samplePose, type NeutralCanvas } from './sample-pose.ts';
import { measureFrameRms } from '../sound/measure-frame-rms.ts';

/**
 * Rough lip sync from a sound (the automatic first pass of game-dialogue tools): the mouth opens
 * with the loudness of each frame and closes in silence. Pure functions: the app's timeline and
 * `sketch-express lipsync` feed them the decoded sound (samples per channel) and the mouth shapes.
 */
export const LIP_SYNC = {
  /** Frames this far below the loudest one (dB) keep the mouth closed; 0 dB opens it fully. */
  floorDb: -30,
  /** Key reduction tolerance (canvas units, as for face captures): 1 % of a canvas. */
  tolerance: 0.01,
  /** The lip-sync canvases: what a mouth shape holds. */
  canvases: ['upperLip', 'lowerLip', 'jaw'] as readonly string[],
};

/**
 * How open the mouth is at each frame k / fps of the sound (0 … 1): the RMS over all channels of
 * the frame's window [k − ½, k + ½) / fps, in dB below the loudest frame, mapped linearly from
 * `floorDb` (closed) to 0 dB (open), then smoothed over three frames (¼, ½, ¼) so a single
 * loud frame does not snap the jaw. Silence everywhere gives all zeros.
 */
export function mouthOpenness(channels: readonly Float32Array[], sampleRate: number, fps: number, floorDb = LIP_SYNC.floorDb): Float32Array {
  const rms = measureFrameRms(channels, sampleRate, fps);
  const frames = rms.length;
  let loudest = 0;
  for (const r of rms) loudest = Math.max(loudest, r);
  const raw = new Float64Array(frames);
  if (loudest > 0) {
    for (let f = 0; f < frames; f++) {
      const db = rms[f] > 0 ? 20 * Math.log10(rms[f] / loudest) : -Infinity;
      raw[f] = Math.min(1, Math.max(0, (db - floorDb) / -floorDb));
    }
  }
  const open = new Float32Array(frames);
  for (let f = 0; f < frames; f++) {
    const prev = raw[Math.max(0, f - 1)];
    const next = raw[Math.min(frames - 1, f + 1)];
    open[f] = 0.25 * prev + 0.5 * raw[f] + 0.25 * next;
  }
  return open;
}

/**
 * Keys for a sound's openness: at each frame the mouth is `closed` blended toward `opened` by the
 * openness (in stroke space, like any key blend), laid over `base(t)` (the face the animation has
 * there: its brows and eyes stay), then keys a linear blend reproduces within `tolerance` are
 * dropped (reduceKeys over the mouth canvases; tolerance 0 keeps a key per frame, as a stepped
 * animation needs). `startSec` shifts the keys (where the sound starts on the timeline).
 */
export function lipSyncKeys(
  open: ArrayLike<number>,
  fps: number,
  closed: Pose,
  opened: Pose,
  base: (timeSec: number) => Pose,
  neutral: NeutralCanvas,
  { startSec = 0, tolerance = LIP_SYNC.tolerance }: { startSec?: number; tolerance?: number } = {},
): Keyframe[] {
  const ends: Keyframe[] = [{ timeSec: 0, pose: closed }, { timeSec: 1, pose: opened }];
  const mouth: Keyframe[] = [];
  for (let f = 0; f < open.length; f++) {
    const blend = samplePose(ends, open[f], 'linear', neutral);
    const canvases: Pose['canvases'] = {};
    for (const id of LIP_SYNC.canvases) if (blend.canvases[id]) canvases[id] = blend.canvases[id];
    mouth.push({ timeSec: Math.round((startSec + f / fps) * 1e6) / 1e6, pose: { ...blend, canvases } });
  }
  return layOverBase(mouth, base, tolerance);
}

/**
 * Lip sync's last stage (lipSyncKeys, visemeKeys): the per-frame mouth keys reduced by reduceKeys
 * (unless tolerance is 0), each laid over `base` at its time, which keeps its other canvases.
 */
export function layOverBase(mouth: Keyframe[], base: (timeSec: number) => Pose, tolerance: number): Keyframe[] {
  return (tolerance > 0 ? reduceKeys(mouth, tolerance) : mouth).map((k) => {
    const b = base(k.timeSec);
    return { timeSec: k.timeSec, pose: { ...b, name: b.name || 'lip sync', canvases: { ...b.canvases, ...k.pose.canvases } } };
  });
}
