import { readFile } from 'node:fs/promises';
import { join, relative } from 'node:path';
import { SketchExpressError } from '@sketch-express/core';
import { parseCommandArgs } from '../args.ts';
import { report, type CliIO } from '../io.ts';
import { REPO_ROOT } from '../repo-root.ts';

export const CHARACTERS_USAGE = 'sketch-express characters [--json]';

export interface CharacterEntry {
  name: string;
  model: string;
  setup: string;
  description?: string;
}

export async function readCharacterIndex(): Promise<CharacterEntry[]> {
  const file = join(REPO_ROOT, 'assets/characters/index.json');
  let text: string;
  try {
    text = await readFile(file, 'utf8');
  } catch {
    throw new SketchExpressError(`assets/characters/index.json: missing; run npm run build:characters`);
  }
  const list = JSON.parse(text) as CharacterEntry[];
  if (!Array.isArray(list)) throw new SketchExpressError('assets/characters/index.json: expected an array');
  return list;
}

/**
 * The default character's model and setup, the first of the bundled cast: paths relative to the
 * run's folder (as reports show them: `assets/characters/ava.glb` from the repository root).
 */
export async function defaultCharacter(io: CliIO): Promise<{ model: string; setup: string }> {
  const [first] = await readCharacterIndex();
  if (!first) throw new SketchExpressError('assets/characters/index.json: no characters; give --model and --setup');
  const from = (p: string) => relative(io.cwd, join(REPO_ROOT, p)) || '.';
  return { model: from(first.model), setup: from(first.setup) };
}

/** Lists the bundled cast; the first is the default. Paths are relative to the repository root. */
export async function charactersCommand(argv: string[], io: CliIO): Promise<number> {
  const { values } = parseCommandArgs('characters', argv, { json: { type: 'boolean' } });
  const list = await readCharacterIndex();
  if (values.json) {
    report(io, JSON.stringify(list.map(({ name, model, setup, description }) => ({ name, model, setup, ...(description ? { description } : {}) }))) + '\n');
  } else {
    for (const [i, c] of list.entries()) report(io, `${c.name}${i === 0 ? ' (default)' : ''}\t${c.model}\t${c.setup}${c.description ? `\t${c.description}` : ''}\n`);
  }
  return 0;
}
