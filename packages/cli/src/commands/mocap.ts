import { basename, extname } from 'node:path';
import {
  captureToAnimation,
  INTERPOLATIONS,
  MAX_ANIMATION_FPS,
  parseFaceCapture,
  serializeAnimation,
  SketchExpressError,
  type Interpolation,
} from '@sketch-express/core';
import { nonNegativeNumber, oneOf, outputFile, parseCommandArgs, positiveNumber } from '../args.ts';
import { readText, report, UsageError, writeAtomic, type CliIO } from '../io.ts';
import { checkCaptureCharacterFlags, loadCaptureCharacter } from '../capture-character.ts';

export const MOCAP_USAGE = `sketch-express mocap CAPTURE.csv --out A.json [--model M.glb --setup S.xml]
    [--fps N] [--capture-fps N] [--smooth SECONDS] [--tolerance T] [--interpolation linear|smooth|step] [--name NAME] [--json]`;

export interface MocapResult {
  capture: string;
  out: string;
  model: string;
  keys: number;
  fps: number;
  smooth: number;
  tolerance: number;
  durationSec: number;
  captureFps: number;
  used: string[];
  missing: string[];
  ignored: string[];
  clamped: number;
  canvases: string[];
  widened: Record<string, [number, number]>;
}

/**
 * Motion capture to curves (the paper's future work): a face capture (ARKit blendshape weights
 * per frame, e.g. a Live Link Face CSV) becomes an animation in stroke space, read on a character
 * that has those blendshapes as morph targets (default: the first bundled character). `animate`
 * then plays it on any character, like a drawn animation.
 */
export async function mocapCommand(argv: string[], io: CliIO): Promise<number> {
  const { values, positionals } = parseCommandArgs(
    'mocap',
    argv,
    {
      model: { type: 'string' },
      setup: { type: 'string' },
      out: { type: 'string' },
      fps: { type: 'string' },
      'capture-fps': { type: 'string' },
      interpolation: { type: 'string' },
      smooth: { type: 'string' },
      tolerance: { type: 'string' },
      name: { type: 'string' },
      json: { type: 'boolean' },
    },
    true,
  );
  if (positionals.length !== 1) throw new UsageError(`mocap: give one capture file (CSV), got ${positionals.length}`);
  if (!values.out) throw new UsageError('mocap: missing --out (the animation JSON to write)');
  outputFile('mocap', 'out', values.out, '.json');
  checkCaptureCharacterFlags('mocap', values);
  const fps = positiveNumber('mocap', 'fps', values.fps, MAX_ANIMATION_FPS) ?? 30;
  const captureFps = positiveNumber('mocap', 'capture-fps', values['capture-fps'], MAX_ANIMATION_FPS);
  const interpolation = oneOf<Interpolation>('mocap', 'interpolation', values.interpolation, INTERPOLATIONS) ?? 'linear';
  const smooth = nonNegativeNumber('mocap', 'smooth', values.smooth, 10) ?? 0;
  const tolerance = values.tolerance === '0' ? 0 : positiveNumber('mocap', 'tolerance', values.tolerance, 0.5) ?? 0;
  if (interpolation === 'step' && tolerance) throw new UsageError('mocap: --tolerance (fewer keys) needs --interpolation linear or smooth; a stepped capture keeps a key per frame');
  const file = positionals[0];

  const capture = parseFaceCapture(await readText(io, file), { fileName: file, fps: captureFps });
  const { modelFile, model, solver, rig } = await loadCaptureCharacter(io, values);
  let conversion;
  try {
    conversion = captureToAnimation(capture, rig, solver, { fps, interpolation, smooth, tolerance, name: values.name ?? basename(file, extname(file)) });
  } catch (e) {
    if (!(e instanceof SketchExpressError)) throw e;
    throw new SketchExpressError(`${file}: ${e.message}`, { file });
  }
  await writeAtomic(io, values.out, serializeAnimation(conversion.animation));
  const keys = conversion.animation.keys;
  const r: MocapResult = {
    capture: file,
    out: values.out,
    model: modelFile,
    keys: keys.length,
    fps,
    smooth,
    tolerance,
    durationSec: keys[keys.length - 1].timeSec,
    captureFps: capture.fps,
    used: conversion.used,
    missing: conversion.missing,
    ignored: capture.ignored,
    clamped: capture.clamped,
    canvases: conversion.canvases,
    widened: conversion.widened,
  };
  if (r.missing.length) io.stderr(`note: ${model.file} has no morph target for ${r.missing.join(', ')}; those columns have no effect\n`);
  if (r.clamped) io.stderr(`note: ${r.clamped} weights outside [0, 1] were clamped\n`);
  // (shapes the take moves at all: a 52-column take where only a blink moves is no 37 notes)
  const S = capture.shapes.length;
  const moving = r.used.filter((shape) => {
    const k = capture.shapes.indexOf(shape);
    for (let f = 0; k >= 0 && f * S + k < capture.weights.length; f++) if (capture.weights[f * S + k] > 0.05) return true;
    return false;
  });
  for (const [shapes, ids] of stillRegions(moving, solver.setup.canvases.map((c) => c.id), r.canvases)) {
    io.stderr(`note: ${shapes.join(', ')} move${shapes.length === 1 ? 's' : ''} no joint of ${ids.map((id) => `"${id}"`).join(', ')}: on ${basename(model.file)} the skin under those joints stays still in ${shapes.length === 1 ? 'that shape' : 'those shapes'}\n`);
  }
  for (const [id, d] of Object.entries(r.widened)) {
    io.stderr(`note: canvas "${id}": d widened to (${mm(d[0])}, ${mm(d[1])}) mm so the capture's motion stays on the canvas\n`);
  }
  report(io, values.json ? JSON.stringify(r) + '\n' : summary(r));
  return 0;
}

/** ARKit shape name prefixes, and the canvases (by id) each is meant to move. */
const REGIONS: [RegExp, RegExp][] = [
  [/^jaw/i, /jaw/i],
  [/^eye(Blink|Squint|Wide)/i, /lid/i],
  [/^brow/i, /brow/i],
  [/^mouth/i, /lip/i],
  [/^cheek/i, /cheek/i],
  [/^nose/i, /nose/i],
];

/**
 * The regions whose canvases all stay at rest though shapes of the take meant to move them do
 * (a rig whose jaw bone reads skin the jawOpen shape does not move): per region, those shapes
 * and its canvases, for one note.
 */
function stillRegions(moving: readonly string[], all: readonly string[], driven: readonly string[]): [string[], string[]][] {
  const out: [string[], string[]][] = [];
  for (const [name, region] of REGIONS) {
    const shapes = moving.filter((s) => name.test(s));
    const ids = all.filter((id) => region.test(id));
    if (shapes.length && ids.length && !ids.some((id) => driven.includes(id))) out.push([shapes, ids]);
  }
  return out;
}

const mm = (v: number) => (v * 1000).toFixed(1);
const plural = (n: number, one: string, many = `${one}s`) => `${n} ${n === 1 ? one : many}`;

function summary(r: MocapResult): string {
  const ignored = r.ignored.length ? `; ${r.ignored.length} other columns ignored (${r.ignored.slice(0, 4).join(', ')}${r.ignored.length > 4 ? ', …' : ''})` : '';
  return (
    `${r.capture} → ${r.out}: ${r.durationSec.toFixed(3)} s captured at ${r.captureFps} fps, ${plural(r.keys, 'key')} at ${r.fps} fps` +
    `${r.smooth ? `, smoothed over ${r.smooth} s` : ''}${r.tolerance ? `, reduced within ${r.tolerance} of a canvas` : ''} on ${basename(r.model)}; ` +
    `${plural(r.used.length, 'blendshape')} ${r.canvases.length ? `${r.used.length === 1 ? 'drives' : 'drive'} ${plural(r.canvases.length, 'canvas', 'canvases')} (${r.canvases.join(', ')})` : `${r.used.length === 1 ? 'moves' : 'move'} no joint: every key is the rest pose`}${ignored}\n`
  );
}
