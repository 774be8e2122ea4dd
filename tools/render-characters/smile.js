#!/usr/bin/env node
// Sketches one smile (strokes on upperLip, lowerLip, both cheeks and lower lids) in canvas
// pixels from the default character's rest joints, solves it on every character with the CLI
// (`sketch-express solve --out`), so the posed GLBs can be rendered. Sketch once, use many.
//   node tools/render-characters/smile.js [--out DIR] [--expr smile|blink|glance|surprise|… (tools/starter-poses/poses.js)]
import { execFileSync } from 'node:child_process';
import { mkdirSync, writeFileSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { POSES, readDefault, strokesFor } from '../starter-poses/poses.js';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '../..');
const args = process.argv.slice(2);
const outDir = resolve(args[args.indexOf('--out') + 1] && args.includes('--out') ? args[args.indexOf('--out') + 1] : join(root, '.cache/smile'));
const { index, setupPath, canvases, world } = await readDefault(root);
const exprName = args.includes('--expr') ? args[args.indexOf('--expr') + 1] : 'smile';
const SMILE = POSES[exprName];
if (!SMILE) throw new Error(`smile.js: unknown --expr "${exprName}"; known: ${Object.keys(POSES).join(', ')}`);
const strokes = strokesFor(SMILE, canvases, world);
mkdirSync(outDir, { recursive: true });
const strokesFile = join(outDir, `${exprName}.strokes.json`);
writeFileSync(strokesFile, JSON.stringify({ strokes }, null, 1));
console.log(strokesFile);
for (const c of index) {
  const id = c.model.split('/').pop().replace('.glb', '');
  const out = join(outDir, `${id}-${exprName}.glb`);
  const report = execFileSync('node', [join(root, 'packages/cli/bin/sketch-express.js'), 'solve', '--model', join(root, c.model), '--setup', setupPath,
    '--strokes', strokesFile, ...(SMILE.gaze ? ['--gaze', SMILE.gaze.join(',')] : []), '--out', out, '--json'], { encoding: 'utf8' });
  writeFileSync(join(outDir, `${id}-${exprName}.json`), report);
  console.log(out);
}
