#!/usr/bin/env node
// docs/expressions.png: each expression sketched once (tools/render-characters/smile.js --expr)
// and solved on every bundled character, front views: sketch once, use many.
//   node tools/render-characters/expressions.js [--out docs/expressions.png]
import { execFileSync } from 'node:child_process';
import { readFileSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { composeSheet } from './render.js';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '../..');
const args = process.argv.slice(2);
const out = resolve(args.includes('--out') ? args[args.indexOf('--out') + 1] : join(root, 'docs/expressions.png'));
const index = JSON.parse(readFileSync(join(root, 'assets/characters/index.json'), 'utf8'));
const EXPRESSIONS = ['smile', 'blink', 'glance', 'surprise'];
const pngDir = join(root, '.cache/renders-expressions');
const node = (script, a) => execFileSync('node', [join(root, 'tools/render-characters', script), ...a], { stdio: ['ignore', 'inherit', 'inherit'] });

const items = [];
for (const expr of EXPRESSIONS) {
  const dir = join(root, '.cache', `expr-${expr}`);
  node('smile.js', ['--expr', expr, '--out', dir]);
  for (const c of index) {
    const id = c.model.split('/').pop().replace('.glb', '');
    items.push(`${join(dir, `${id}-${expr}.glb`)}=${id}-${expr}`);
  }
}
node('render.js', ['--out', pngDir, '--views', JSON.stringify([['front', 0]]), ...items]);
const columns = index.map((c) => {
  const id = c.model.split('/').pop().replace('.glb', '');
  return { label: c.name, cells: EXPRESSIONS.map((e) => join(pngDir, `${id}-${e}-front.png`)) };
});
await composeSheet(columns, out, { cell: 180, rowLabels: EXPRESSIONS });
console.log(`sheet ${out}`);
