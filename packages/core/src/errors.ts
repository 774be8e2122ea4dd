/**
 * The one error type of Sketch Express. Input problems throw it with a message that names the
 * culprit: the file, the line where known, the bad value and what was expected.
 */
export class SketchExpressError extends Error {
  readonly file: string | null;
  readonly line: number | null;
  constructor(message: string, where: { file?: string | null; line?: number | null } = {}) {
    super(message);
    this.name = 'SketchExpressError';
    this.file = where.file ?? null;
    this.line = where.line ?? null;
  }
}

/** `"file": ` prefix for messages, or nothing when the input has no file name. */
export function fileLabel(file: string | null | undefined): string {
  return file ? `${file}: ` : '';
}
