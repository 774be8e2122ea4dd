import { SketchExpressError } from '@sketch-express/core';
import { processIO, UsageError, type CliIO } from './io.ts';
import { ANIMATE_USAGE, animateCommand } from './commands/animate.ts';
import { CHARACTERS_USAGE, charactersCommand } from './commands/characters.ts';
import { RETARGET_USAGE, retargetCommand } from './commands/retarget.ts';
import { SOLVE_USAGE, solveCommand } from './commands/solve.ts';
import { VALIDATE_USAGE, validateCommand } from './commands/validate.ts';
import { SETUP_USAGE, setupCommand } from './commands/setup.ts';
import { MOCAP_USAGE, mocapCommand } from './commands/mocap.ts';
import { BLENDSHAPES_USAGE, blendshapesCommand } from './commands/blendshapes.ts';
import { MIRROR_USAGE, mirrorCommand } from './commands/mirror.ts';
import { LIPSYNC_USAGE, lipsyncCommand } from './commands/lipsync.ts';
import { SHAPES_USAGE, shapesCommand } from './commands/shapes.ts';

const COMMANDS: Record<string, { run: (argv: string[], io: CliIO) => Promise<number>; usage: string }> = {
  solve: { run: solveCommand, usage: SOLVE_USAGE },
  retarget: { run: retargetCommand, usage: RETARGET_USAGE },
  animate: { run: animateCommand, usage: ANIMATE_USAGE },
  shapes: { run: shapesCommand, usage: SHAPES_USAGE },
  mocap: { run: mocapCommand, usage: MOCAP_USAGE },
  lipsync: { run: lipsyncCommand, usage: LIPSYNC_USAGE },
  blendshapes: { run: blendshapesCommand, usage: BLENDSHAPES_USAGE },
  mirror: { run: mirrorCommand, usage: MIRROR_USAGE },
  validate: { run: validateCommand, usage: VALIDATE_USAGE },
  characters: { run: charactersCommand, usage: CHARACTERS_USAGE },
  setup: { run: setupCommand, usage: SETUP_USAGE },
};

export const USAGE = `Sketch Express: pose and animate rigged faces by drawing strokes.

Usage:
${Object.values(COMMANDS)
  .map((c) => '  ' + c.usage)
  .join('\n')}

Exit codes: 0 ok, 1 bad input (one "error: …" line on stderr), 2 bad usage. --verbose adds stack traces.
`;

/** Runs one command in-process and returns its exit code; tests call this with their own io. */
export async function main(argv: string[], io: CliIO = processIO): Promise<number> {
  const [name, ...rest] = argv;
  const verbose = argv.includes('--verbose');
  if (!name || name === 'help' || name === '--help' || name === '-h') {
    // asked for: the usage is the output; no command at all is bad usage, said on stderr
    if (name) io.stdout(USAGE);
    else io.stderr(USAGE);
    return name ? 0 : 2;
  }
  const command = COMMANDS[name];
  try {
    if (!command) throw new UsageError(`unknown command "${name}"; expected one of ${Object.keys(COMMANDS).join(', ')}`);
    if (rest.includes('--help') || rest.includes('-h')) {
      io.stdout(`Usage: ${command.usage}\n`);
      return 0;
    }
    return await command.run(rest, io);
  } catch (e) {
    const err = e as Error;
    if (e instanceof UsageError) {
      io.stderr(`error: ${err.message}\n${command ? `usage: ${command.usage}\n` : 'run "sketch-express help" for the commands\n'}`);
      return 2;
    }
    // (a library may reject with a string or anything else: it is still named)
    io.stderr(`error: ${e instanceof SketchExpressError ? err.message : `unexpected failure: ${e instanceof Error ? err.message : String(e)}`}\n`);
    if (verbose && err.stack) io.stderr(err.stack + '\n');
    return 1;
  }
}
