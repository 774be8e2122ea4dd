import { lstat, mkdir, readFile, readlink, realpath, rename, stat, unlink, writeFile } from 'node:fs/promises';
import { dirname, basename, join, relative, resolve } from 'node:path';
import { SketchExpressError } from '@sketch-express/core';

/** Where the CLI reads and writes; tests pass their own to run commands in-process. */
export interface CliIO {
  stdout(text: string): void;
  stderr(text: string): void;
  cwd: string;
}

export const processIO: CliIO = {
  stdout: (t) => void process.stdout.write(t),
  stderr: (t) => void process.stderr.write(t),
  cwd: process.cwd(),
};

/** Bad command-line usage: exit code 2. */
export class UsageError extends Error {
  constructor(message: string) {
    super(message);
    this.name = 'UsageError';
  }
}

/**
 * The regular files a run has read and written, by real path (links resolved): an output that is
 * one of them is refused before anything is written (`--out-dir` over the models read, `--out`
 * over `--model`, `--pose-out` over `--strokes`, two outputs on one path).
 */
const touched = new WeakMap<CliIO, { read: Map<string, string>; written: Map<string, string> }>();
function touchedBy(io: CliIO) {
  let t = touched.get(io);
  if (!t) touched.set(io, (t = { read: new Map(), written: new Map() }));
  return t;
}

/** The real path `file` (from the run's folder) is, or will be, at; null when it is no regular file. */
export function realFilePath(io: CliIO, file: string): Promise<string | null> {
  return regularTarget(resolve(io.cwd, file));
}

/** The real path a file is (or, not there yet, will be) at; null when it is no regular file (a directory, /dev/stdout). */
async function regularTarget(path: string): Promise<string | null> {
  try {
    const st = await stat(path);
    return st.isFile() ? await realpath(path) : null;
  } catch {
    const target = await danglingTarget(path);
    try { return join(await realpath(dirname(target)), basename(target)); } catch { return target; }
  }
}

export async function readInput(io: CliIO, file: string, maxBytes = 200 * 1024 * 1024): Promise<Buffer> {
  const path = resolve(io.cwd, file);
  try {
    const buf = await readFile(path);
    if (buf.byteLength > maxBytes) throw new SketchExpressError(`${file}: ${buf.byteLength} bytes is over the ${maxBytes}-byte limit`, { file });
    const real = await regularTarget(path);
    if (real) touchedBy(io).read.set(real, file);
    return buf;
  } catch (e) {
    if (e instanceof SketchExpressError) throw e;
    const code = (e as NodeJS.ErrnoException).code;
    const why = code === 'ENOENT' ? 'no such file' : code === 'EISDIR' ? 'is a directory' : code === 'EACCES' ? 'permission denied' : (e as Error).message;
    throw new SketchExpressError(`${file}: cannot read (${why})`, { file });
  }
}

export async function readText(io: CliIO, file: string): Promise<string> {
  return (await readInput(io, file)).toString('utf8');
}

/**
 * Writes through a temporary file and a rename, so a failed run never leaves a partial output.
 * A symbolic link is followed (the file it points to is replaced, the link stays); what is not a
 * regular file — /dev/null, a named pipe, a terminal — is written to directly, never replaced.
 */
export async function writeAtomic(io: CliIO, file: string, data: Uint8Array | string): Promise<void> {
  await writeAllAtomic(io, [[file, data]]);
}

/**
 * Several outputs of one run (a GLB and its pose): every one is written to its temporary file
 * first, and only when all of them are there are they renamed into place, so an output that
 * cannot be written (a directory, no permission) leaves none of the others behind.
 */
export async function writeAllAtomic(io: CliIO, outputs: readonly (readonly [string, Uint8Array | string])[]): Promise<void> {
  const { read, written } = touchedBy(io);
  const targets = new Map<string, string>();
  for (const [file] of outputs) {
    if (file === '-') throw new UsageError('an output named "-" would be a file called "-"; to write to standard output, name /dev/stdout');
    const real = await regularTarget(resolve(io.cwd, file));
    if (!real) continue;
    const input = read.get(real);
    if (input !== undefined) throw new UsageError(`${file} is ${input === file ? 'also' : `the same file as ${input},`} an input of this run: writing it would destroy that input; choose another output path`);
    const other = targets.get(real) ?? written.get(real);
    if (other !== undefined) throw new UsageError(`${file} and ${other} are the same file: each output needs its own path`);
    targets.set(real, file);
  }
  const staged: Staged[] = [];
  try {
    for (const [file, data] of outputs) staged.push(await stage(io, file, data));
    for (const s of staged) {
      if (s.tmp) await rename(s.tmp, s.path);
      else await writeFile(s.path, s.data);
    }
    for (const [real, file] of targets) written.set(real, file);
  } catch (e) {
    for (const s of staged) if (s.tmp) await unlink(s.tmp).catch(() => {});
    if (e instanceof SketchExpressError) throw e;
    const file = staged.at(-1)?.file ?? outputs[0]?.[0] ?? '';
    throw new SketchExpressError(`${file}: cannot write (${(e as Error).message})`, { file });
  }
}

interface Staged { file: string; path: string; tmp: string | null; data: Uint8Array | string }

/** Where `file` goes and, for a regular file, its data written to a temporary file next to it. */
async function stage(io: CliIO, file: string, data: Uint8Array | string): Promise<Staged> {
  const fail = (why: string) => new SketchExpressError(`${file}: cannot write (${why})`, { file });
  let path = resolve(io.cwd, file);
  // stat follows links: a directory is refused, what is no regular file (/dev/null, a pipe as
  // /dev/stdout) is written to as it is named; a regular file is replaced where it really is.
  let st: Awaited<ReturnType<typeof stat>> | null = null;
  try {
    st = await stat(path);
  } catch (e) {
    if ((e as NodeJS.ErrnoException).code !== 'ENOENT') throw fail((e as Error).message);
  }
  if (st?.isDirectory()) throw fail('is a directory');
  if (st && !st.isFile()) return { file, path, tmp: null, data };
  // (no such file yet, or a dangling link: its target is created)
  path = st ? await realpath(path) : await danglingTarget(path);
  const tmp = join(dirname(path), `.${basename(path)}.${process.pid}.${Date.now()}.tmp`);
  try {
    const created = await mkdir(dirname(path), { recursive: true });
    // (one missing folder is what --out-dir names; more is worth a word: a typo in the path?)
    if (created && created !== dirname(path)) io.stderr(`note: created the folders from ${relative(io.cwd, created) || created} down for ${file}\n`);
    await writeFile(tmp, data);
  } catch (e) {
    await unlink(tmp).catch(() => {});
    throw fail((e as Error).message);
  }
  return { file, path, tmp, data };
}

/** Where a path that does not exist yet will be written: a dangling symbolic link's target (links followed), else the path itself. */
async function danglingTarget(path: string): Promise<string> {
  for (let hops = 0; hops < 40; hops++) {
    let link: string;
    try {
      if (!(await lstat(path)).isSymbolicLink()) return path;
      link = await readlink(path);
    } catch {
      return path;
    }
    path = resolve(dirname(path), link);
  }
  return path;
}
