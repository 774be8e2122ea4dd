import { SketchExpressError } from '../errors.ts';
import type { Pose } from '../pose/pose.ts';
import type { Viseme } from '../sound/viseme.ts';
import { holdVisemes } from './hold-visemes.ts';
import type { Keyframe } from './keyframe.ts';
import { layOverBase, LIP_SYNC } from './lip-sync.ts';
import { samplePose, type NeutralCanvas } from './sample-pose.ts';

/** The mouth shapes of vowel-aware lip sync: closed and open are needed, the others optional. */
export type MouthShapes = { MBP: Pose; A: Pose } & Partial<Record<'E' | 'O' | 'U' | 'FV', Pose>>;

export interface VisemeKeysOptions {
  /** Where the sound starts on the timeline (s). */
  startSec?: number;
  /** reduceKeys's tolerance (canvas units); 0 keeps a key per frame (a stepped animation). */
  tolerance?: number;
  /** A mouth shape holds at least this long, and at least 2 frames (holdVisemes). */
  minHoldSec?: number;
}

export const VISEME_KEYS_DEFAULTS = { minHoldSec: 0.06 };

/**
 * A shape the caller did not give is played by the next one here that it did: the rounded shapes
 * stand in for each other, and anything else opens as loudness-only lip sync did (A). So with
 * only MBP and A every frame opens toward A, and the keys are lipSyncKeys's.
 */
const STAND_INS: Record<Exclude<Viseme, 'MBP'>, readonly Exclude<Viseme, 'MBP'>[]> = {
  A: ['A'],
  E: ['E', 'A'],
  O: ['O', 'U', 'A'],
  U: ['U', 'O', 'A'],
  FV: ['FV', 'A'],
};

/**
 * Vowel-aware lip sync: keys of the jaw and lips for a sound's per-frame mouth shapes (from
 * classifyVisemes) and openness (from mouthOpenness, same frames). A shape not in `shapes` is
 * played by a stand-in (O ⇄ U, else A); then every run of one shape shorter than `minHoldSec` (and
 * 2 frames) is merged into a neighbour (holdVisemes), and silence (MBP) takes the shape spoken
 * next to it — its first half the one before, the rest the one after — so the mouth closes from
 * and opens toward the sound's own shape while openness (0 there, but for the ramps at its edges)
 * keeps it shut. Each
 * frame is then `shapes.MBP` blended toward its shape by its openness, in stroke space as
 * lipSyncKeys does (which this equals with only MBP and A), reduced and laid over `base(t)`.
 */
export function visemeKeys(
  visemes: ArrayLike<Viseme>,
  open: ArrayLike<number>,
  fps: number,
  shapes: MouthShapes,
  base: (timeSec: number) => Pose,
  neutral: NeutralCanvas,
  { startSec = 0, tolerance = LIP_SYNC.tolerance, minHoldSec = VISEME_KEYS_DEFAULTS.minHoldSec }: VisemeKeysOptions = {},
): Keyframe[] {
  if (visemes.length !== open.length) {
    throw new SketchExpressError(`visemeKeys: ${visemes.length} mouth shapes for ${open.length} frames of openness (classify and measure the same sound at the same fps)`);
  }
  const given = Array.from(visemes, (v): Viseme => (v === 'MBP' ? v : STAND_INS[v].find((s) => shapes[s])!));
  const target = speakThroughSilence(holdVisemes(given, Math.max(2, Math.ceil(minHoldSec * fps - 1e-9))));
  const ends = new Map<Viseme, Keyframe[]>();
  const mouth: Keyframe[] = [];
  for (let f = 0; f < open.length; f++) {
    let e = ends.get(target[f]);
    if (!e) ends.set(target[f], (e = [{ timeSec: 0, pose: shapes.MBP }, { timeSec: 1, pose: shapes[target[f]]! }]));
    const blend = samplePose(e, open[f], 'linear', neutral);
    const canvases: Pose['canvases'] = {};
    for (const id of LIP_SYNC.canvases) if (blend.canvases[id]) canvases[id] = blend.canvases[id];
    mouth.push({ timeSec: Math.round((startSec + f / fps) * 1e6) / 1e6, pose: { ...blend, canvases } });
  }
  return layOverBase(mouth, base, tolerance);
}

/** Each silent run's frames given the spoken shapes beside it: the first half the earlier one, the rest the later; A when nothing is spoken. */
function speakThroughSilence(held: Viseme[]): Exclude<Viseme, 'MBP'>[] {
  const out = held.slice() as Exclude<Viseme, 'MBP'>[];
  for (let s = 0; s < held.length; s++) {
    if (held[s] !== 'MBP') continue;
    let e = s;
    while (e < held.length && held[e] === 'MBP') e++;
    const before = s > 0 ? held[s - 1] : null;
    const after = e < held.length ? held[e] : null;
    const mid = before && after ? s + ((e - s) >> 1) : before ? e : s;
    for (let f = s; f < e; f++) out[f] = (f < mid ? before : after ?? 'A') as Exclude<Viseme, 'MBP'>;
    s = e - 1;
  }
  return out;
}
