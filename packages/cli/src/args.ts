import { statSync } from 'node:fs';
import { extname } from 'node:path';
import { parseArgs, type ParseArgsConfig } from 'node:util';
import { standardStream, UsageError } from './io.ts';

type Options = NonNullable<ParseArgsConfig['options']>;

/**
 * node:util parseArgs with usage errors that say which command and which flag. A value flag may
 * take a negative number as its next word (`--gaze -0.5,0.2`, `--at -1`), which parseArgs alone
 * reads as an option.
 */
export function parseCommandArgs<T extends Options>(command: string, argv: string[], options: T, allowPositionals = false) {
  const args: string[] = [];
  for (let i = 0; i < argv.length; i++) {
    const name = /^--([^=]+)$/.exec(argv[i])?.[1];
    if (name && options[name]?.type === 'string' && i + 1 < argv.length && /^-\.?\d/.test(argv[i + 1])) {
      args.push(`--${name}=${argv[++i]}`);
    } else {
      args.push(argv[i]);
    }
  }
  try {
    return parseArgs({ args, options: { ...options, verbose: { type: 'boolean' } }, allowPositionals, strict: true });
  } catch (e) {
    throw new UsageError(`${command}: ${(e as Error).message.replace(/\. To specify a positional argument.*$/s, '')}`);
  }
}

export function requireOption(command: string, value: string | undefined, flag: string): string {
  if (value === undefined || value === '') throw new UsageError(`${command}: missing --${flag}`);
  return value;
}

export function oneOf<T extends string>(command: string, flag: string, value: string | undefined, allowed: readonly T[]): T | undefined {
  if (value === undefined) return undefined;
  if (!allowed.includes(value as T)) throw new UsageError(`${command}: --${flag} must be ${allowed.join(' or ')}, got "${value}"`);
  return value as T;
}

/** A number flag in (0, max], or undefined when absent. */
export function positiveNumber(command: string, flag: string, value: string | undefined, max: number): number | undefined {
  if (value === undefined) return undefined;
  const n = Number(value);
  if (value.trim() === '' || !Number.isFinite(n) || n <= 0 || n > max) throw new UsageError(`${command}: --${flag} must be a number > 0 and ≤ ${max}, got "${value}"`);
  return n;
}

/** A number flag in [0, max], or undefined when absent. */
export function nonNegativeNumber(command: string, flag: string, value: string | undefined, max: number): number | undefined {
  if (value === undefined) return undefined;
  const n = Number(value);
  if (value.trim() === '' || !Number.isFinite(n) || n < 0 || n > max) throw new UsageError(`${command}: --${flag} must be a number ≥ 0 and ≤ ${max}, got "${value}"`);
  return n;
}

const WRITES: Record<string, string> = { '.glb': 'a binary glTF', '.json': 'a JSON', '.csv': 'a CSV', '.xml': 'an XML' };

/**
 * An output flag's file, which must end in `ext` (case aside): `--out a.gltf` wrote binary glTF
 * into a file every tool reads as JSON glTF. A standard stream (/dev/stdout, whatever it is
 * redirected to) and what exists and is no regular file or folder (/dev/null, a pipe) take any name.
 * Undefined passes through.
 */
export function outputFile(command: string, flag: string, value: string | undefined, ext: keyof typeof WRITES | string): string | undefined {
  if (value === undefined || standardStream(value) || isDevice(value)) return value;
  const got = extname(value).toLowerCase();
  if (got !== ext) {
    const fixed = `${got ? value.slice(0, -got.length) : value}${ext}`;
    throw new UsageError(`${command}: --${flag} ${value}: this writes ${WRITES[ext] ?? ext} file, so its name must end in ${ext} (${fixed}?)`);
  }
  return value;
}

/** Whether `path` names something there that is neither a regular file nor a folder (a device, a pipe). */
function isDevice(path: string): boolean {
  try {
    const st = statSync(path);
    return !st.isFile() && !st.isDirectory();
  } catch {
    return false;
  }
}
