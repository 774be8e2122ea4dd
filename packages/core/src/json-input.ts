import { SketchExpressError, fileLabel } from './errors.ts';
import { fileKind, JSON_KIND } from './file-kind.ts';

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
  // A byte-order mark (Notepad, PowerShell) is no part of the JSON.
  const text = input.charCodeAt(0) === 0xfeff ? input.slice(1) : input;
  if (text.trim() === '') fail(`the file is empty; expected a JSON ${what}`);
  const kind = fileKind(text);
  if (kind && kind !== JSON_KIND) fail(`this is ${kind}, not a JSON ${what}`);
  try {
    return { data: JSON.parse(text), fail };
  } catch (e) {
    return fail(`not valid JSON (${(e as Error).message})`);
  }
}
