import { basename, extname, join } from 'node:path';
import { SketchExpressError } from '@sketch-express/core';
import { realFilePath, report, UsageError, type CliIO } from './io.ts';

/**
 * The `--out-dir` half of a command over many models (sketch once, use many): `one` writes each
 * model to `outDir/<model>.glb`; a model that fails with bad input is reported on stderr and the
 * others are still written. Prints each summary (or, with `json`, one `{"results": [...]}` with
 * failed models as `{"model", "error"}`); returns the exit code, 1 if any failed. Two models
 * that would be written to the same file (one name in two folders; names that differ only in
 * case, which some file systems do not tell apart), or an output over one of the models, are a
 * usage error before anything is written.
 */
export async function overModels<R>(
  io: CliIO,
  files: readonly string[],
  outDir: string,
  json: boolean | undefined,
  one: (file: string, out: string) => Promise<R>,
  summary: (r: R) => string,
): Promise<number> {
  const outName = (file: string) => basename(file, extname(file)) + '.glb';
  const seen = new Map<string, string>();
  for (const file of files) {
    const key = outName(file).toLowerCase();
    const other = seen.get(key);
    if (other !== undefined) {
      throw new UsageError(`${other} and ${file} would both be written to ${join(outDir, outName(file))}: give models of different file names (or run once per folder with its own --out-dir)`);
    }
    seen.set(key, file);
  }
  // An output over one of the models (--out-dir their own folder) is refused before any is written.
  const inputs = new Map<string, string>();
  for (const file of files) {
    const real = await realFilePath(io, file);
    if (real) inputs.set(real, file);
  }
  for (const file of files) {
    const out = join(outDir, outName(file));
    const input = inputs.get((await realFilePath(io, out)) ?? '');
    if (input !== undefined) throw new UsageError(`${out} is ${input === out ? 'also' : `the same file as ${input},`} an input of this run: writing it would destroy that input; choose another --out-dir`);
  }
  const results: (R | { model: string; error: string })[] = [];
  for (const file of files) {
    try {
      const r = await one(file, join(outDir, outName(file)));
      results.push(r);
      if (!json) report(io, summary(r));
    } catch (e) {
      if (!(e instanceof SketchExpressError)) throw e;
      results.push({ model: file, error: e.message });
      io.stderr(`error: ${e.message}\n`);
    }
  }
  if (json) report(io, JSON.stringify({ results }) + '\n');
  return results.some((r) => typeof r === 'object' && r !== null && 'error' in r) ? 1 : 0;
}

/** An error about one model of a run over many, named by it once (a message that starts with it already is kept). */
export function aboutModel(file: string, e: SketchExpressError): SketchExpressError {
  return e.message.startsWith(`${file}: `) ? e : new SketchExpressError(`${file}: ${e.message}`, { file });
}
