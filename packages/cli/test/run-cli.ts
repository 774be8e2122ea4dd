import { mkdtempSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { main } from '../src/main.ts';

/** Runs the CLI in-process; returns exit code, stdout and stderr. */
export async function runCli(argv: string[], cwd = process.cwd()) {
  let stdout = '';
  let stderr = '';
  // (bytes, a GLB sent to /dev/stdout, as latin1: one character per byte)
  const text = (t: string | Uint8Array) => (typeof t === 'string' ? t : Buffer.from(t).toString('latin1'));
  const code = await main(argv, { stdout: (t) => (stdout += text(t)), stderr: (t) => (stderr += text(t)), cwd });
  return { code, stdout, stderr };
}

export function tempDir(): string {
  return mkdtempSync(join(tmpdir(), 'sketch-express-cli-'));
}

export { FIXTURES } from './fixtures.ts';
