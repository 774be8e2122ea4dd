import { SketchExpressError } from '../errors.ts';
import { readJsonInput } from '../json-input.ts';
import { parsePose } from '../pose/parse-pose.ts';
import type { Interpolation, Keyframe } from './keyframe.ts';
import {
  ANIMATION_DEFAULTS,
  ANIMATION_FORMAT,
  INTERPOLATIONS,
  MAX_ANIMATION_BYTES,
  MAX_ANIMATION_FPS,
  MAX_ANIMATION_KEYS,
  MAX_ANIMATION_SECONDS,
  type Animation,
} from './animation.ts';

/**
 * Reads an animation from JSON text or an already parsed value. Errors name the file, the JSON
 * path and the bad value, e.g. `walk.json: keys[2].time is 0.5, the same as keys[1].time; …`.
 * Checks what the file alone can tell: versions, fps, times (≥ 0, strictly increasing), every
 * pose, and that a canvas has the same edit-point count in every key. Whether the canvases fit
 * a setup is checked when sampling (sampleAnimation).
 */
export function parseAnimation(input: string | unknown, fileName?: string): Animation {
  const { data, fail } = readJsonInput(input, fileName, MAX_ANIMATION_BYTES, 'animation');
  if (!isObject(data)) return fail('an animation must be a JSON object');
  if (data.format !== undefined && data.format !== ANIMATION_FORMAT) fail(`format is ${show(data.format)}, expected "${ANIMATION_FORMAT}"`);
  if (data.keys === undefined && isObject(data.canvases)) fail(`this is a pose (it has "canvases", no "keys"), not an animation; expected "format": "${ANIMATION_FORMAT}" and "keys"`);
  if (data.version !== 1) fail(`unsupported animation version ${show(data.version)}, expected 1`);
  if (data.name !== undefined && typeof data.name !== 'string') fail(`name is ${show(data.name)}, expected a string`);
  if (data.sound !== undefined && (typeof data.sound !== 'string' || !data.sound || data.sound.length > 1024 || /[\u0000-\u001f]/.test(data.sound))) {
    fail(`sound is ${show(data.sound)}, expected the sound's file name (1 to 1024 characters, no control characters)`);
  }
  if (data.soundStart !== undefined) {
    if (data.sound === undefined) fail(`soundStart is ${show(data.soundStart)}, but there is no sound: give "sound" too`);
    if (typeof data.soundStart !== 'number' || !Number.isFinite(data.soundStart) || data.soundStart < 0 || data.soundStart > MAX_ANIMATION_SECONDS) {
      fail(`soundStart is ${show(data.soundStart)}, expected seconds ≥ 0 and ≤ ${MAX_ANIMATION_SECONDS}`);
    }
  }
  const fps = data.fps ?? ANIMATION_DEFAULTS.fps;
  if (typeof fps !== 'number' || !Number.isFinite(fps) || fps <= 0 || fps > MAX_ANIMATION_FPS) {
    fail(`fps is ${show(data.fps)}, expected a number > 0 and ≤ ${MAX_ANIMATION_FPS}`);
  }
  const interpolation = (data.interpolation ?? ANIMATION_DEFAULTS.interpolation) as Interpolation;
  if (!INTERPOLATIONS.includes(interpolation)) fail(`interpolation is ${show(data.interpolation)}, expected "linear", "smooth" or "step"`);
  if (!Array.isArray(data.keys) || data.keys.length === 0) fail(`keys is ${show(data.keys)}, expected a non-empty array of {time, pose}`);
  const rawKeys = data.keys as unknown[];
  if (rawKeys.length > MAX_ANIMATION_KEYS) fail(`keys has ${rawKeys.length} entries; the limit is ${MAX_ANIMATION_KEYS}`);

  const keys: Keyframe[] = [];
  const counts = new Map<string, [number, number]>(); // canvas id → [edit points, first key]
  rawKeys.forEach((raw, i) => {
    const at = `keys[${i}]`;
    if (!isObject(raw)) fail(`${at} is ${show(raw)}, expected an object {time, pose}`);
    const k = raw as Record<string, unknown>;
    const t = k.time;
    if (typeof t !== 'number' || !Number.isFinite(t) || t < 0 || t > MAX_ANIMATION_SECONDS) {
      fail(`${at}.time is ${show(t)}, expected seconds ≥ 0 and ≤ ${MAX_ANIMATION_SECONDS}`);
    }
    const time = t as number;
    if (i > 0) {
      const prev = keys[i - 1].timeSec;
      if (time === prev) fail(`${at}.time is ${time}, the same as keys[${i - 1}].time; two keys cannot share a time`);
      if (time < prev) fail(`${at}.time is ${time}, before keys[${i - 1}].time ${prev}; keys must be sorted by time`);
    }
    if (k.pose === undefined) fail(`${at}.pose is missing; expected a pose as written by solve --pose-out`);
    let pose;
    try {
      pose = parsePose(k.pose);
    } catch (e) {
      if (!(e instanceof SketchExpressError)) throw e;
      return fail(`${at}.pose: ${e.message}`);
    }
    for (const [id, c] of Object.entries(pose.canvases)) {
      const seen = counts.get(id);
      if (!seen) counts.set(id, [c.editPoints.length, i]);
      else if (seen[0] !== c.editPoints.length) {
        fail(`${at}.pose.canvases.${id} has ${c.editPoints.length} edit points, keys[${seen[1]}] has ${seen[0]}; a canvas needs the same count in every key`);
      }
    }
    keys.push({ timeSec: time, pose });
  });
  return {
    format: ANIMATION_FORMAT,
    version: 1,
    name: typeof data.name === 'string' ? data.name : '',
    fps: fps as number,
    interpolation,
    ...(typeof data.sound === 'string' ? { sound: data.sound } : {}),
    ...(typeof data.soundStart === 'number' ? { soundStart: data.soundStart } : {}),
    keys,
  };
}

/**
 * Animation as JSON (stable key order) that parseAnimation reads back unchanged: the header
 * indented, then one key per line — readable, line-diffable, and a fraction of the size of a
 * fully indented file for long animations (a minute of face capture is 1800 keys).
 */
export function serializeAnimation(animation: Animation): string {
  const header = {
    format: ANIMATION_FORMAT,
    version: 1,
    name: animation.name,
    fps: animation.fps,
    interpolation: animation.interpolation,
    ...(animation.sound ? { sound: animation.sound } : {}),
    ...(animation.sound && animation.soundStart !== undefined ? { soundStart: animation.soundStart } : {}),
  };
  const keys = animation.keys.map((k) =>
    JSON.stringify({ time: k.timeSec, pose: { format: k.pose.format, version: 1, name: k.pose.name, canvases: k.pose.canvases, ...(k.pose.gaze ? { gaze: k.pose.gaze } : {}) } }),
  );
  const top = JSON.stringify(header, null, 2).slice(0, -2); // without the closing "\n}"
  return `${top},\n  "keys": [\n    ${keys.join(',\n    ')}\n  ]\n}\n`;
}

function show(v: unknown): string {
  if (v === undefined) return 'missing';
  const s = JSON.stringify(v);
  return s === undefined ? String(v) : s.length > 80 ? s.slice(0, 77) + '...' : s;
}

function isObject(v: unknown): v is Record<string, unknown> {
  return typeof v === 'object' && v !== null && !Array.isArray(v);
}
