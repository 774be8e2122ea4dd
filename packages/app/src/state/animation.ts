import {
  ANIMATION_DEFAULTS,
  ANIMATION_FORMAT,
  MAX_ANIMATION_SECONDS,
  parseAnimation,
  poseD,
  SketchExpressError,
  type Animation,
  type CanvasPose,
  type Interpolation,
  type Keyframe,
  type NeutralCanvas,
  type Pose,
  type Setup,
} from '@sketch-express/core';
import type { Doc } from './doc.ts';

/**
 * The timeline's undoable part, kept in the doc (so undo/redo covers key edits): the animation
 * exactly as the file holds it, except that it may have no keys yet.
 */
export type TimelineAnimation = Omit<Animation, 'keys'> & { keys: Keyframe[] };

/** Two keys closer than this (seconds) are at the same time. */
export const SAME_TIME_SEC = 1e-6;

export function emptyAnimation(): TimelineAnimation {
  return { format: ANIMATION_FORMAT, version: 1, name: '', fps: ANIMATION_DEFAULTS.fps, interpolation: ANIMATION_DEFAULTS.interpolation, keys: [] };
}

/** Seconds on the frame grid of `fps` nearest to timeSec, clamped to [0, MAX_ANIMATION_SECONDS]. */
export function snapToFrame(timeSec: number, fps: number): number {
  const t = Math.min(MAX_ANIMATION_SECONDS, Math.max(0, timeSec));
  // Rounded to µs so 1/30 s steps print and compare cleanly.
  return Math.round(Math.round(t * fps) / fps * 1e6) / 1e6;
}

/**
 * Puts every key on the frame grid of `fps` (a new frame rate): the keys keep their order and
 * nothing is lost. When two keys would land on one frame, none moves; returns their times
 * (seconds) so the caller can say so, else null.
 */
export function snapKeysToFrames(anim: TimelineAnimation, fps: number): [number, number] | null {
  const snapped = anim.keys.map((k) => snapToFrame(k.timeSec, fps));
  for (let i = 1; i < snapped.length; i++) {
    if (Math.abs(snapped[i] - snapped[i - 1]) <= SAME_TIME_SEC) return [anim.keys[i - 1].timeSec, anim.keys[i].timeSec];
  }
  // new key objects: undo steps share the old ones (cloneDoc), which must keep their times
  anim.keys = anim.keys.map((k, i) => (k.timeSec === snapped[i] ? k : { timeSec: snapped[i], pose: atTime(k.pose, snapped[i]) }));
  return null;
}

/** The name + Key gives a drawn pose keyed at timeSec ("key 1.50"): such a name follows its key's time (moved, pasted, snapped). */
export function keyNameAt(timeSec: number): string {
  return `key ${timeSec.toFixed(timeSec < 10 ? 2 : 1)}`;
}
const TIMED_NAME = /^key \d+\.\d+$/;

/** The pose a key at timeSec holds: a name made from another time is made from this one. */
function atTime(pose: Pose, timeSec: number): Pose {
  return pose.name && TIMED_NAME.test(pose.name) ? { ...pose, name: keyNameAt(timeSec) } : pose;
}

export function keyIndexAt(anim: TimelineAnimation, timeSec: number): number {
  return anim.keys.findIndex((k) => Math.abs(k.timeSec - timeSec) <= SAME_TIME_SEC);
}

/** Puts `pose` at timeSec, replacing a key already there; keeps the keys sorted. Returns its index. */
export function setKey(anim: TimelineAnimation, timeSec: number, pose: Pose): number {
  if (!(Number.isFinite(timeSec) && timeSec >= 0 && timeSec <= MAX_ANIMATION_SECONDS)) {
    throw new SketchExpressError(`a key's time must be 0 … ${MAX_ANIMATION_SECONDS} s, got ${timeSec}`);
  }
  const at = keyIndexAt(anim, timeSec);
  if (at >= 0) {
    // Same time to within a µs: keep the existing key's time, so times never drift.
    const t = anim.keys[at].timeSec;
    anim.keys[at] = { timeSec: t, pose: atTime(structuredClone(pose), t) };
    return at;
  }
  const key: Keyframe = { timeSec, pose: atTime(structuredClone(pose), timeSec) };
  let i = 0;
  while (i < anim.keys.length && anim.keys[i].timeSec < timeSec) i++;
  anim.keys.splice(i, 0, key);
  return i;
}

/**
 * Moves key `index` to timeSec (a key already there is replaced: the moved one wins). Returns the
 * key's new index and whether another key was overwritten.
 */
export function moveKey(anim: TimelineAnimation, index: number, timeSec: number): { index: number; replaced: boolean } {
  const key = anim.keys[index];
  if (!key) throw new SketchExpressError(`there is no key ${index}`);
  if (Math.abs(key.timeSec - timeSec) <= SAME_TIME_SEC) return { index, replaced: false };
  anim.keys.splice(index, 1);
  const replaced = keyIndexAt(anim, timeSec) >= 0;
  return { index: setKey(anim, timeSec, key.pose), replaced };
}

export function deleteKey(anim: TimelineAnimation, index: number): void {
  if (index >= 0 && index < anim.keys.length) anim.keys.splice(index, 1);
}

/** The keys before and after timeSec (a key exactly at timeSec is neither): for onion skins. */
export function neighbourKeys(anim: TimelineAnimation, timeSec: number): { prev: Keyframe | null; next: Keyframe | null } {
  let prev: Keyframe | null = null;
  let next: Keyframe | null = null;
  for (const k of anim.keys) {
    if (k.timeSec < timeSec - SAME_TIME_SEC) prev = k;
    else if (k.timeSec > timeSec + SAME_TIME_SEC) { next = k; break; }
  }
  return { prev, next };
}

/** The file form of the animation (docs/formats.md "Animation"); null when it has no keys. */
export function animationFile(anim: TimelineAnimation): Animation | null {
  return anim.keys.length ? { ...anim, keys: anim.keys } : null;
}

/**
 * Checks an animation against a setup: every key's canvases exist and have one edit point per
 * joint. Errors name the key, like the CLI's (`keys[1].pose: canvas "upperLip" has 3 edit points, …`).
 */
export function checkAnimationFits(anim: Pick<Animation, 'keys'>, setup: Setup): void {
  anim.keys.forEach((k, i) => {
    const unknown: string[] = [];
    for (const [id, cp] of Object.entries(k.pose.canvases)) {
      const c = setup.canvases.find((s) => s.id === id);
      if (!c) { unknown.push(id); continue; }
      if (cp.editPoints.length !== c.jointNames.length) {
        throw new SketchExpressError(`keys[${i}].pose: canvas "${id}" has ${cp.editPoints.length} edit points, setup "${setup.name}" has ${c.jointNames.length} joints`);
      }
    }
    if (unknown.length) throw new SketchExpressError(`keys[${i}].pose: the pose has canvases setup "${setup.name}" lacks: ${unknown.map((u) => `"${u}"`).join(', ')}`);
  });
}

/**
 * Reads the animation a saved session holds (the doc's `animation`, as the app stored it).
 * Throws a readable message when it is damaged; an animation without keys is valid here.
 */
export function readStoredAnimation(value: unknown): TimelineAnimation {
  if (!value || typeof value !== 'object') throw new SketchExpressError('the saved animation is not an object');
  const v = value as Partial<TimelineAnimation>;
  if (!Array.isArray(v.keys)) throw new SketchExpressError('the saved animation has no list of keys');
  if (v.keys.length === 0) {
    // parseAnimation wants ≥ 1 key: check the other fields with a stand-in key, then keep none.
    const stand = { format: v.format, version: v.version, name: v.name, fps: v.fps, interpolation: v.interpolation, keys: [{ time: 0, pose: { version: 1, canvases: {} } }] };
    return { ...parseAnimation(stand, 'saved animation'), keys: [] };
  }
  const file = { ...v, keys: v.keys.map((k) => (k && typeof k === 'object' ? { time: (k as Keyframe).timeSec, pose: (k as Keyframe).pose } : k)) };
  return parseAnimation(file, 'saved animation');
}

/** The stored neutral canvas of a character at its setup's d, in pose terms: what a key without the canvas means. */
export type NeutralTable = Map<string, CanvasPose>;

export function neutralOf(table: NeutralTable): NeutralCanvas {
  return (id) => table.get(id) ?? null;
}


export const INTERPOLATION_LABELS: Record<Interpolation, string> = { linear: 'Linear', smooth: 'Smooth', step: 'Stepped' };

/**
 * Writes a pose into the doc's canvases for `setup` (no undo step): its edit points, d (as the
 * canvas's own d, so the all-canvases multiplier still applies once) and z; canvases the pose
 * lacks are at rest. What loadPose does inside its undoable edit.
 */
export function applyPoseToDoc(doc: Doc, setup: Setup, pose: Pose): void {
  doc.gaze = pose.gaze ? [pose.gaze[0], pose.gaze[1]] : null;
  for (const c of setup.canvases) {
    const s = doc.canvases[c.id];
    if (!s) continue;
    const cp = pose.canvases[c.id];
    if (!cp || cp.editPoints.length !== c.jointNames.length) { s.editPoints = null; continue; }
    s.editPoints = cp.editPoints.flat();
    const [dx, dy] = poseD(cp, c);
    s.dx = doc.dScale.x > 0 ? dx / doc.dScale.x : dx;
    s.dy = doc.dScale.y > 0 ? dy / doc.dScale.y : dy;
    s.z = cp.z;
  }
}
