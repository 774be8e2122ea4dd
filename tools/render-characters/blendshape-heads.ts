// docs/blendshape-heads.png: heads posed by blendshapes only. Each bundled character is stripped
// of its bones (an ARKit head like a face tool's), set up with `sketch-express setup suggest`
// (the bundled setup carried over by shared blendshapes), and the expressions sketched once for
// the cast (smile.js) are solved on it with `sketch-express solve --out`: the face follows the
// strokes through its morph weights. Bone-rig renders of the same strokes are docs/expressions.png.
//   node packages/cli/bin/run-ts.js tools/render-characters/blendshape-heads.ts [--out docs/blendshape-heads.png]
import { execFileSync } from 'node:child_process';
import { mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { main } from '../../packages/cli/src/main.ts';
import { createIO, readModelBytes } from '../../packages/cli/src/model/read-model.ts';
import { stripToBlendshapeHead } from '../../packages/cli/test/blendshape-head.ts';
// @ts-expect-error -- plain JS helper
import { composeSheet } from './render.js';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '../..');
const args = process.argv.slice(2);
const out = resolve(args.includes('--out') ? args[args.indexOf('--out') + 1] : join(root, 'docs/blendshape-heads.png'));
const index = JSON.parse(readFileSync(join(root, 'assets/characters/index.json'), 'utf8')) as { name: string; model: string }[];
const EXPRESSIONS = ['smile', 'blink', 'surprise'];
const dir = join(root, '.cache/blendshape-heads');
mkdirSync(dir, { recursive: true });
const cli = async (argv: string[]) => {
  let stderr = '';
  const code = await main(argv, { stdout: () => {}, stderr: (t) => (stderr += t), cwd: dir });
  if (code !== 0) throw new Error(`sketch-express ${argv.join(' ')}: ${stderr}`);
};

for (const e of EXPRESSIONS) execFileSync('node', [join(root, 'tools/render-characters/smile.js'), '--expr', e, '--out', dir], { stdio: 'ignore' });
const items: string[] = [];
for (const c of index) {
  const id = c.model.split('/').pop()!.replace('.glb', '');
  const m = await readModelBytes(new Uint8Array(readFileSync(join(root, c.model))), c.model);
  const head = join(dir, `${id}-arkit.glb`);
  writeFileSync(head, await (await createIO()).writeBinary(stripToBlendshapeHead(m.document)));
  await cli(['setup', 'suggest', head, '--out', `${id}-arkit.xml`]);
  items.push(`${head}=${id}-rest`);
  for (const e of EXPRESSIONS) {
    await cli(['solve', '--model', head, '--setup', `${id}-arkit.xml`, '--strokes', `${e}.strokes.json`, '--out', `${id}-arkit-${e}.glb`]);
    items.push(`${join(dir, `${id}-arkit-${e}.glb`)}=${id}-${e}`);
  }
}
execFileSync('node', [join(root, 'tools/render-characters/render.js'), '--out', join(dir, 'png'), '--views', JSON.stringify([['front', 0]]), ...items], { stdio: 'ignore' });
const rows = ['rest', ...EXPRESSIONS];
const columns = index.map((c) => {
  const id = c.model.split('/').pop()!.replace('.glb', '');
  return { label: `${c.name} (no bones)`, cells: rows.map((r) => join(dir, 'png', `${id}-${r}-front.png`)) };
});
await composeSheet(columns, out, { cell: 160, rowLabels: rows });
console.log(`sheet ${out}`);
