// The README's command-line examples run as written: every `npx sketch-express …` line of its
// Command line section whose inputs ship with the repository (not `my-character.glb`, a capture
// or dialogue of your own) is run in-process from the repository root, its outputs sent to a
// temporary folder (and read from there by the commands after it), and must exit 0.
import { describe, expect, it } from 'vitest';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { REPO_ROOT } from '../src/repo-root.ts';
import { runCli, tempDir } from './run-cli.ts';

const readme = readFileSync(join(REPO_ROOT, 'README.md'), 'utf8');
const section = readme.slice(readme.indexOf('## Command line'));
const block = /```sh\n([\s\S]*?)```/.exec(section)![1];

/** The block's commands: continuation lines joined, comments dropped. */
function commands(text: string): string[][] {
  const out: string[][] = [];
  let line = '';
  for (const raw of text.split('\n')) {
    const code = raw.replace(/(^|\s)#.*$/, '').trimEnd();
    line += (line ? ' ' : '') + code.replace(/\\$/, '').trim();
    if (code.endsWith('\\')) continue;
    if (line.startsWith('npx sketch-express ')) out.push(line.split(/\s+/).slice(2));
    line = '';
  }
  return out;
}

const OWN = /my-character|my-setup|my-smile|take\.(csv|json)|lines\/|\$/;
const OUTPUT_FLAGS = new Set(['--out', '--pose-out', '--out-dir']);

describe('README command-line examples', () => {
  const all = commands(block);
  const runnable = all.filter((argv) => !argv.some((a) => OWN.test(a)));

  it('has examples, most of them runnable with what the repository ships', () => {
    expect(all.length).toBeGreaterThanOrEqual(10);
    expect(runnable.length).toBeGreaterThanOrEqual(8);
  });

  it('each runs as written (outputs to a temporary folder) and exits 0', async () => {
    const dir = tempDir();
    const written = new Map<string, string>();
    for (const argv of runnable) {
      const args = argv.flatMap((a) => (a.includes('*') ? expandGlob(a) : [a]));
      for (let i = 0; i < args.length; i++) {
        if (OUTPUT_FLAGS.has(args[i - 1] ?? '')) {
          const to = join(dir, args[i].replace(/[/\\]+$/, '').replace(/[/\\]/g, '_'));
          written.set(args[i], to);
          args[i] = to;
        } else if (written.has(args[i])) {
          args[i] = written.get(args[i])!;
        }
      }
      const r = await runCli(args, REPO_ROOT);
      expect(r.code, `sketch-express ${argv.join(' ')}\n${r.stderr}`).toBe(0);
    }
  }, 300_000);
});

/** `assets/characters/*.glb`: the bundled cast. */
function expandGlob(pattern: string): string[] {
  if (pattern !== 'assets/characters/*.glb') throw new Error(`README test: unknown glob ${pattern}`);
  return (JSON.parse(readFileSync(join(REPO_ROOT, 'assets/characters/index.json'), 'utf8')) as { model: string }[]).map((c) => c.model);
}
