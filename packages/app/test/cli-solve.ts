import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { main } from '../../cli/src/main.ts';

type Joints = Record<string, [number, number, number]>;

async function cli(argv: string[], cwd: string): Promise<string> {
  let out = '';
  let err = '';
  const code = await main(argv, { stdout: (t) => (out += t), stderr: (t) => (err += t), cwd });
  if (code !== 0) throw new Error(`sketch-express ${argv.join(' ')} exited ${code}: ${err}`);
  return out;
}

/**
 * What `sketch-express solve --json` makes of a setup and a pose taken from the app, on the same
 * model file: the posed joint positions by name. The oracle for "the app shows what the CLI writes".
 */
export async function cliSolve(model: string, setupXml: string, pose: unknown): Promise<Joints> {
  const dir = mkdtempSync(join(tmpdir(), 'sketch-express-cli-'));
  try {
    writeFileSync(join(dir, 'setup.xml'), setupXml);
    writeFileSync(join(dir, 'pose.json'), JSON.stringify(pose));
    const report = JSON.parse(await cli(['solve', '--model', resolve(model), '--setup', 'setup.xml', '--pose', 'pose.json', '--json'], dir)) as { joints: Record<string, { posed: [number, number, number] }> };
    return Object.fromEntries(Object.entries(report.joints).map(([n, j]) => [n, j.posed]));
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
}

/** `sketch-express setup suggest MODEL` as XML text. */
export async function cliSuggest(model: string): Promise<string> {
  const dir = mkdtempSync(join(tmpdir(), 'sketch-express-cli-'));
  try {
    await cli(['setup', 'suggest', resolve(model), '--out', 'setup.xml'], dir);
    return readFileSync(join(dir, 'setup.xml'), 'utf8');
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
}

/** The largest distance between the same joints of two solves (model units); throws when a joint is missing. */
export function largestGap(a: Joints, b: Joints): number {
  let worst = 0;
  for (const [n, p] of Object.entries(b)) {
    const q = a[n];
    if (!q) throw new Error(`joint ${n} is missing from the app's positions`);
    worst = Math.max(worst, Math.hypot(p[0] - q[0], p[1] - q[1], p[2] - q[2]));
  }
  return worst;
}
