import { mirrorPose, parseAnimation, serializeAnimation, serializePose, SketchExpressError, type Pose } from '@sketch-express/core';
import { outputFile, parseCommandArgs, requireOption } from '../args.ts';
import { readText, report, UsageError, writeAtomic, type CliIO } from '../io.ts';
import { loadPose, loadSetup } from '../load.ts';

export const MIRROR_USAGE = 'sketch-express mirror (--pose P.json | --animation A.json) --setup S.xml --out OUT.json [--json]';

/**
 * Flips a pose, or every key of an animation, left ↔ right (mirrorPose): strokes move to their
 * mirror canvases flipped across the canvas; centre canvases flip in place. The result solves,
 * retargets and animates like any pose or animation.
 */
export async function mirrorCommand(argv: string[], io: CliIO): Promise<number> {
  const { values, positionals } = parseCommandArgs('mirror', argv, {
    pose: { type: 'string' },
    animation: { type: 'string' },
    setup: { type: 'string' },
    out: { type: 'string' },
    json: { type: 'boolean' },
  }, true);
  if (positionals.length) throw new UsageError(`mirror: unexpected ${positionals.map((p) => `"${p}"`).join(' ')}; give the file with --pose or --animation`);
  if (!values.pose === !values.animation) throw new UsageError('mirror: give exactly one of --pose and --animation');
  const setupFile = requireOption('mirror', values.setup, 'setup');
  const out = requireOption('mirror', values.out, 'out');
  outputFile('mirror', 'out', out, '.json');
  const setup = await loadSetup(io, setupFile);
  const file = (values.pose ?? values.animation)!;
  const flip = (pose: Pose, what: string) => {
    try {
      return mirrorPose(pose, setup);
    } catch (e) {
      if (!(e instanceof SketchExpressError)) throw e;
      throw new SketchExpressError(`${file}: ${what}${e.message}`, { file });
    }
  };
  const moved = new Map<string, string>();
  const unpaired = new Set<string>();
  const note = (r: ReturnType<typeof mirrorPose>) => {
    for (const [from, to] of Object.entries(r.moved)) moved.set(from, to);
    r.unpaired.forEach((id) => unpaired.add(id));
  };
  let keys = 0;
  if (values.pose) {
    const pose = await loadPose(io, file);
    const r = flip(pose, '');
    note(r);
    await writeAtomic(io, out, serializePose(r.pose));
  } else {
    const animation = parseAnimation(await readText(io, file), file);
    const flipped = animation.keys.map((k, i) => {
      const r = flip(k.pose, `key ${i} (${k.timeSec} s): `);
      note(r);
      return { timeSec: k.timeSec, pose: r.pose };
    });
    keys = flipped.length;
    await writeAtomic(io, out, serializeAnimation({ ...animation, keys: flipped }));
  }
  const result = { in: file, out, ...(values.animation ? { keys } : {}), moved: Object.fromEntries(moved), unpaired: [...unpaired] };
  const pairs = [...moved].map(([a, b]) => (a === b ? `${a} (in place)` : `${a} → ${b}`));
  report(io, values.json
    ? JSON.stringify(result) + '\n'
    : `${file} → ${out}: ${values.animation ? `${keys} keys, ` : ''}flipped ${pairs.join(', ') || 'nothing (no strokes)'}${unpaired.size ? `; kept as they were (no mirror twin): ${[...unpaired].join(', ')}` : ''}\n`);
  return 0;
}

