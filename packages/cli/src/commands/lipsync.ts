import { basename, extname, join } from 'node:path';
import decode from 'audio-decode';
import {
  ANIMATION_FORMAT,
  classifyVisemes,
  isNeutralCanvas,
  lipSyncKeys,
  LIP_SYNC,
  MAX_ANIMATION_FPS,
  MAX_ANIMATION_KEYS,
  MAX_ANIMATION_SECONDS,
  mouthOpenness,
  neutralCanvasOf,
  parseAnimation,
  parsePose,
  POSE_FORMAT,
  samplePose,
  serializeAnimation,
  SketchExpressError,
  transferPose,
  visemeKeys,
  type Animation,
  type Keyframe,
  type MouthShapes,
  type Pose,
  type Viseme,
  VISEMES,
} from '@sketch-express/core';
import { nonNegativeNumber, oneOf, outputFile, parseCommandArgs, positiveNumber } from '../args.ts';
import { readInput, readText, report, UsageError, writeAtomic, type CliIO } from '../io.ts';
import { checkCaptureCharacterFlags } from '../capture-character.ts';
import { defaultCharacter } from './characters.ts';
import { loadModel, loadSetup } from '../load.ts';
import { createModelSolver } from '@sketch-express/three/gltf';
import { REPO_ROOT } from '../repo-root.ts';

export const LIPSYNC_USAGE = `sketch-express lipsync SOUND --out A.json [--animation BASE.json] [--at SECONDS] [--model M.glb --setup S.xml]
    [--fps N] [--shapes visemes|open-close] [--closed POSE.json] [--open POSE.json] [--floor-db DB] [--tolerance T] [--name NAME] [--json]
    --shapes visemes (default): each frame's mouth shape by its sound (M·B·P in silence, F·V on a hiss, A, E, O or U
      by the vowel's formants), opened by its loudness; open-close: M·B·P to A by loudness alone`;

/** How the mouth takes the sound: by vowel and hiss (the starter shapes E, O, U, F·V too), or open and closed by loudness. */
const SHAPE_MODES = ['visemes', 'open-close'] as const;

/** The mouth shapes as the report (and the starter poses' names) spell them. */
const SHAPE_NAMES: Record<Viseme, string> = { MBP: 'M·B·P', A: 'A', E: 'E', O: 'O', U: 'U', FV: 'F·V' };

/** The starter mouth shapes beyond closed and open, by their pose file's id. */
const MORE_SHAPES: [Exclude<Viseme, 'MBP' | 'A'>, string][] = [['E', 'mouthE'], ['O', 'mouthO'], ['U', 'mouthU'], ['FV', 'mouthFV']];

/** The sound's size limit: a dialogue line is a few MB; an hour of WAV is 600. */
const MAX_SOUND_BYTES = 1024 * 1024 * 1024;

export interface LipSyncResult {
  sound: string;
  out: string;
  model: string;
  keys: number;
  replaced: number;
  fps: number;
  durationSec: number;
  /** Where the sound (and the lip sync) starts on the timeline. */
  startSec: number;
  /** --shapes: `visemes` or `open-close`. */
  mode: (typeof SHAPE_MODES)[number];
  /** The mouth shapes the keys use (a starter shape the setup cannot take is played by a stand-in: O ⇄ U, else A). */
  shapes: Viseme[];
  sampleRate: number;
  channels: number;
}

/**
 * Rough lip sync for batch dialogue (the app's sound strip *Lip sync*, on files): a sound becomes
 * keys of the jaw and lips that open with its loudness — from the closed mouth (M·B·P) toward each
 * frame's shape: by default the one its sound calls for (classifyVisemes: A, E, O, U by the
 * vowel's formants, F·V on a hiss; visemeKeys), with `--shapes open-close` always the open one (A,
 * lipSyncKeys); blended in stroke space (assets/poses, or --closed/--open), reduced to the keys a
 * linear blend needs — laid over a base animation's face (its keys in the sound's span are
 * replaced). The result is an animation file: `animate` bakes it onto any character.
 */
export async function lipsyncCommand(argv: string[], io: CliIO): Promise<number> {
  const { values, positionals } = parseCommandArgs(
    'lipsync',
    argv,
    {
      out: { type: 'string' },
      animation: { type: 'string' },
      at: { type: 'string' },
      model: { type: 'string' },
      setup: { type: 'string' },
      fps: { type: 'string' },
      shapes: { type: 'string' },
      closed: { type: 'string' },
      open: { type: 'string' },
      'floor-db': { type: 'string' },
      tolerance: { type: 'string' },
      name: { type: 'string' },
      json: { type: 'boolean' },
    },
    true,
  );
  if (positionals.length !== 1) throw new UsageError(`lipsync: give one sound file (WAV, MP3, Ogg, FLAC, …), got ${positionals.length}`);
  if (!values.out) throw new UsageError('lipsync: missing --out (the animation JSON to write)');
  outputFile('lipsync', 'out', values.out, '.json');
  checkCaptureCharacterFlags('lipsync', values);
  const fpsFlag = positiveNumber('lipsync', 'fps', values.fps, MAX_ANIMATION_FPS);
  const tolerance = values.tolerance === '0' ? 0 : positiveNumber('lipsync', 'tolerance', values.tolerance, 0.5) ?? LIP_SYNC.tolerance;
  const floorDb = values['floor-db'] === undefined ? LIP_SYNC.floorDb : Number(values['floor-db']);
  if (!(Number.isFinite(floorDb) && floorDb < 0 && floorDb >= -120)) throw new UsageError(`lipsync: --floor-db must be a number of decibels in [-120, 0), got "${values['floor-db']}"`);
  const at = nonNegativeNumber('lipsync', 'at', values.at, MAX_ANIMATION_SECONDS) ?? 0;
  const mode = oneOf('lipsync', 'shapes', values.shapes, SHAPE_MODES) ?? 'visemes';
  const file = positionals[0];

  const base = values.animation ? parseAnimation(await readText(io, values.animation), values.animation) : null;
  const readShape = async (flag: string | undefined, id: string): Promise<Pose> => {
    const f = flag ?? join(REPO_ROOT, 'assets/poses', `${id}.json`);
    return parsePose(await readText(io, f), flag ?? `assets/poses/${id}.json`);
  };
  const closedIn = await readShape(values.closed, 'mouthMBP');
  const openedIn = await readShape(values.open, 'mouthA');

  const bytes = await readInput(io, file, MAX_SOUND_BYTES);
  let sound: { channelData: Float32Array[]; sampleRate: number };
  try {
    sound = await decode(new Uint8Array(bytes.buffer, bytes.byteOffset, bytes.byteLength));
  } catch (e) {
    throw new SketchExpressError(`${file}: not a sound this tool decodes (WAV, MP3, Ogg, Opus, FLAC, AAC, AIFF…): ${(e as Error).message}`, { file });
  }
  const samples = sound.channelData[0]?.length ?? 0;
  const durationSec = samples / sound.sampleRate;
  if (!(durationSec > 0)) throw new SketchExpressError(`${file}: the sound is empty (0 s)`, { file });
  if (at + durationSec > MAX_ANIMATION_SECONDS) throw new SketchExpressError(`${file}: ${Math.round(durationSec)} s of sound${at ? ` from ${at} s` : ''} ends after the longest animation (${MAX_ANIMATION_SECONDS} s)`, { file });

  // The character gives the neutral canvases (what a key without a canvas means) and the setup the shapes are fitted to.
  const files = values.model && values.setup ? { model: values.model, setup: values.setup } : await defaultCharacter(io);
  const model = await loadModel(io, files.model);
  const solver = createModelSolver(model, await loadSetup(io, files.setup, model));
  const fit = (p: Pose, what: string) => {
    try { return transferPose(p, solver).pose; } catch (e) { throw new SketchExpressError(`${what}: ${(e as Error).message}`, { file: what }); }
  };
  const closed = fit(closedIn, values.closed ?? 'assets/poses/mouthMBP.json');
  const opened = fit(openedIn, values.open ?? 'assets/poses/mouthA.json');
  const lips = LIP_SYNC.canvases.filter((id) => closed.canvases[id] && opened.canvases[id]);
  if (!lips.length) {
    throw new SketchExpressError(`${files.setup}: none of the lip-sync canvases (${LIP_SYNC.canvases.join(', ')}) is in both mouth shapes for this setup`, { file: files.setup });
  }
  // The other starter shapes, each where this setup takes it with the lip canvases closed and open
  // have (so every key has the same canvases); a shape it cannot take is played by a stand-in.
  const shapes: MouthShapes = { MBP: closed, A: opened };
  if (mode === 'visemes') {
    for (const [v, id] of MORE_SHAPES) {
      try {
        const p = transferPose(parsePose(await readText(io, join(REPO_ROOT, 'assets/poses', `${id}.json`)), `assets/poses/${id}.json`), solver).pose;
        if (lips.every((c) => p.canvases[c])) shapes[v] = p;
      } catch {
        // not on this setup (or not installed): its stand-in plays it
      }
    }
  }
  const baseKeys: Keyframe[] = base ? base.keys.map((k, i) => ({ ...k, pose: fit(k.pose, `${values.animation}: keys[${i}].pose`) })) : [];
  const neutral = neutralCanvasOf(solver);
  const empty: Pose = { format: POSE_FORMAT, version: 1, name: '', canvases: {} };
  const fps = fpsFlag ?? base?.fps ?? 30;
  const open = mouthOpenness(sound.channelData, sound.sampleRate, fps, floorDb);
  // The base face at a time: its sample, without the canvases at rest (each character keeps its own rest there).
  const baseAt = (t: number): Pose => {
    if (!baseKeys.length) return empty;
    const p = samplePose(baseKeys, t, base!.interpolation, neutral);
    for (const [id, c] of Object.entries(p.canvases)) if (isNeutralCanvas(c, neutral(id))) delete p.canvases[id];
    return p;
  };
  // A stepped animation holds each key: every frame keeps its own (the reduction assumes a blend).
  const options = { startSec: at, tolerance: base?.interpolation === 'step' ? 0 : tolerance };
  const keys = mode === 'visemes'
    ? visemeKeys(classifyVisemes(sound.channelData, sound.sampleRate, fps, { floorDb }), open, fps, shapes, baseAt, neutral, options)
    : lipSyncKeys(open, fps, closed, opened, baseAt, neutral, options);

  // The base's keys within the sound's span are replaced; those before and after it stay.
  const outside = baseKeys.filter((k) => k.timeSec < keys[0].timeSec - 1e-6 || k.timeSec > keys[keys.length - 1].timeSec + 1e-6);
  if (keys.length + outside.length > MAX_ANIMATION_KEYS) {
    throw new SketchExpressError(`${file}: lip sync makes ${keys.length + outside.length} keys; an animation holds at most ${MAX_ANIMATION_KEYS} (raise --tolerance or use a shorter sound)`, { file });
  }
  const animation: Animation = {
    format: ANIMATION_FORMAT,
    version: 1,
    name: values.name ?? base?.name ?? basename(file, extname(file)),
    fps,
    interpolation: base?.interpolation ?? 'linear',
    sound: basename(file),
    ...(at ? { soundStart: at } : {}),
    keys: [...outside, ...keys].sort((a, b) => a.timeSec - b.timeSec),
  };
  await writeAtomic(io, values.out, serializeAnimation(animation));
  const r: LipSyncResult = {
    sound: file, out: values.out, model: files.model, keys: keys.length, replaced: baseKeys.length - outside.length, fps, startSec: at,
    mode, shapes: (Object.keys(shapes) as Viseme[]).sort((p, q) => VISEMES.indexOf(p) - VISEMES.indexOf(q)),
    durationSec, sampleRate: sound.sampleRate, channels: sound.channelData.length,
  };
  report(io, values.json ? JSON.stringify(r) + '\n'
    : `${r.sound} → ${r.out}: ${r.durationSec.toFixed(3)} s of sound (${r.channels} channel${r.channels === 1 ? '' : 's'}, ${r.sampleRate} Hz), ${r.keys} keys of the jaw and lips at ${r.fps} fps` +
      ` (${mode === 'visemes' ? `mouth shapes ${r.shapes.map((v) => SHAPE_NAMES[v]).join(', ')}` : 'M·B·P to A by loudness'})` +
      `${at ? ` from ${at} s` : ''}${base ? ` over ${values.animation} (${r.replaced} of its keys replaced, ${outside.length} outside the sound kept)` : ''}\n`);
  return 0;
}
