import { SketchExpressError, fileLabel } from './errors.ts';

/** Throws SketchExpressError with the file name in front of the message. */
export type Fail = (msg: string) => never;

/**
 * The start every JSON reader shares: a `fail` that names the file, and the value, parsed from
 * text (refused beyond maxChars, before parsing) or taken as given when already parsed.
 */
export function readJsonInput(input: string | unknown, fileName: string | undefined, maxChars: number, what: string): { data: unknown; fail: Fail } {
  const where = fileLabel(fileName);
  const fail: Fail = (msg) => {
    throw new SketchExpressError(`${where}${msg}`, { file: fileName });
  };
  if (typeof input !== 'string') return { data: input, fail };
  if (input.length > maxChars) fail(`${what} is ${input.length} characters; the limit is ${maxChars}`);
  try {
    return { data: JSON.parse(input), fail };
  } catch (e) {
    return fail(`not valid JSON (${(e as Error).message})`);
  }
}
