import { lstat, mkdir, readFile, readlink, realpath, rename, stat, unlink, writeFile } from 'node:fs/promises';
import { dirname, basename, join, relative, resolve } from 'node:path';
import { SketchExpressError } from '@sketch-express/core';

/** Where the CLI reads and writes; tests pass their own to run commands in-process. */
export interface CliIO {
  /** Standard output: reports, and the data of an output named /dev/stdout (bytes for a GLB). */
  stdout(data: string | Uint8Array): void;
  stderr(data: string | Uint8Array): void;
  cwd: string;
}

export const processIO: CliIO = {
  stdout: (t) => void process.stdout.write(t),
  stderr: (t) => void process.stderr.write(t),
  cwd: process.cwd(),
};

/**
 * The standard stream an output path names (/dev/stdout, /dev/stderr, /dev/fd/1, /proc/self/fd/2,
 * …), whatever it is redirected to: such an output is written through the process's own stream,
 * so `> out.glb`, `>> log.json` and pipes all get the data whole, in place. Null for any other path.
 */
export function standardStream(file: string): 'stdout' | 'stderr' | null {
  const m = /^\/(?:dev\/(std(?:out|err))|(?:dev\/fd|proc\/self\/fd)\/([12]))$/.exec(file);
  if (!m) return null;
  return m[1] === 'stdout' || m[2] === '1' ? 'stdout' : 'stderr';
}

/**
 * A run's report (what was solved and written): on standard output, unless an output of the run
 * went there as data (`--out /dev/stdout`): then on standard error, so the data stays whole.
 */
export function report(io: CliIO, text: string): void {
  if (touchedBy(io).stdoutTaken) io.stderr(text);
  else io.stdout(text);
}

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
const touched = new WeakMap<CliIO, { read: Map<string, string>; written: Map<string, string>; stdoutTaken: boolean }>();
function touchedBy(io: CliIO) {
  let t = touched.get(io);
  if (!t) touched.set(io, (t = { read: new Map(), written: new Map(), stdoutTaken: false }));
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
  const touchedNow = touchedBy(io);
  const { read, written } = touchedNow;
  const targets = new Map<string, string>();
  const streams = outputs.filter(([file]) => standardStream(file));
  for (const [i, [file]] of streams.entries()) {
    const twin = streams.find(([f], j) => j < i && standardStream(f) === standardStream(file));
    if (twin) throw new UsageError(`${twin[0]} and ${file} are both standard ${standardStream(file) === 'stdout' ? 'output' : 'error'}: only one output can go there`);
  }
  for (const [file] of outputs) {
    if (file === '-') throw new UsageError('an output named "-" would be a file called "-"; to write to standard output, name /dev/stdout');
    // (a standard stream redirected to a file is that file: `--out /dev/stdout --pose-out p.json > p.json`
    // would lose one; the process's own streams only, not a test's)
    if (standardStream(file) && io !== processIO) continue;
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
    for (const [file, data] of outputs) if (!standardStream(file)) staged.push(await stage(io, file, data));
    for (const s of staged) {
      if (s.tmp) await rename(s.tmp, s.path);
      else await writeFile(s.path, s.data);
    }
    for (const [real, file] of targets) written.set(real, file);
    // (last: the files are in place; the stream cannot be taken back)
    for (const [file, data] of streams) {
      if (standardStream(file) === 'stdout') { io.stdout(data); touchedNow.stdoutTaken = true; }
      else io.stderr(data);
    }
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
    const created = await makeFolders(dirname(path));
    // (one missing folder is what --out-dir names; more is worth a word: a typo in the path?)
    if (created && created !== dirname(path)) io.stderr(`note: created the folders from ${relative(io.cwd, created) || created} down for ${file}\n`);
    await writeFile(tmp, data);
  } catch (e) {
    await unlink(tmp).catch(() => {});
    throw fail((e as Error).message);
  }
  return { file, path, tmp, data };
}

/**
 * mkdir -p, one level at a time: Node's recursive mkdir retries for ever where a folder cannot be
 * made though its parent is there (/proc/nope/o.glb: ENOENT again and again), and a batch run
 * hung. Returns the first folder made, or undefined when all were there (as mkdir does).
 */
async function makeFolders(dir: string): Promise<string | undefined> {
  const missing: string[] = [];
  for (let d = dir; ; d = dirname(d)) {
    try {
      if (!(await stat(d)).isDirectory()) throw Object.assign(new Error(`ENOTDIR: ${d} is not a folder`), { code: 'ENOTDIR' });
      break;
    } catch (e) {
      if ((e as NodeJS.ErrnoException).code !== 'ENOENT' || dirname(d) === d) throw e;
      missing.push(d);
    }
  }
  for (const d of missing.reverse()) {
    try { await mkdir(d); } catch (e) { if ((e as NodeJS.ErrnoException).code !== 'EEXIST') throw e; }
  }
  return missing[0];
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
