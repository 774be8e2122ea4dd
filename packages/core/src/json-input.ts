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
  // A byte-order mark (Notepad, PowerShell) is no part of the JSON.
  const text = input.charCodeAt(0) === 0xfeff ? input.slice(1) : input;
  if (text.trim() === '') fail(`the file is empty; expected a JSON ${what}`);
  const binary = binaryKind(text);
  if (binary) fail(`this is ${binary}, not a JSON ${what}`);
  try {
    return { data: JSON.parse(text), fail };
  } catch (e) {
    return fail(`not valid JSON (${(e as Error).message})`);
  }
}

/** Whether text starts as a setup's XML (after an XML declaration and comments): a setup picked where a pose, an animation or a model goes. */
export function looksLikeSetupXml(text: string): boolean {
  return /^\s*(<\?xml[^>]*>\s*)?(<!--[\s\S]*?-->\s*)*<sketchExpressSetup\b/.test(text.slice(0, 512));
}

/** What a file that is not JSON looks like (a PNG, a GLB, a setup's XML, …), from its first characters; null for what may be JSON. */
function binaryKind(text: string): string | null {
  const head = text.slice(0, 512);
  // UTF-16 (PowerShell 5's `>`, Notepad's "Unicode"): its byte-order mark read as UTF-8 is two
  // replacement characters; without one, every other byte of ASCII text is 0.
  if (head.startsWith('\uFFFD\uFFFD') && /^\uFFFD\uFFFD(\u0000.|.\u0000)/.test(head)) return 'UTF-16 text (save it as UTF-8)';
  if (/^(?:[\x20-\x7E]\u0000){4}|^(?:\u0000[\x20-\x7E]){4}/.test(head)) return 'UTF-16 text (save it as UTF-8)';
  if (head.startsWith('\uFFFDPNG') || head.startsWith('\x89PNG')) return 'a PNG image';
  if (head.startsWith('glTF')) return 'a GLB model';
  if (head.startsWith('RIFF')) return 'a RIFF file (a WAV sound?)';
  if (head.startsWith('%PDF')) return 'a PDF document';
  // (text, but not JSON: a setup picked where a pose or an animation goes)
  if (looksLikeSetupXml(head)) return 'a setup (XML)';
  if (/^\s*<(\?xml|!DOCTYPE|[A-Za-z])/.test(head)) return 'an XML or HTML file';
  if (head.startsWith('PK\u0003\u0004')) return 'a ZIP archive';
  if (head.startsWith('\uFFFD\uFFFD\uFFFD') || head.startsWith('\xFF\xD8\xFF')) return 'a JPEG image or other binary data';
  // eslint-disable-next-line no-control-regex -- control characters are what marks binary data
  return /[\u0000-\u0008\u000E-\u001F]/.test(head) ? 'binary data' : null;
}
