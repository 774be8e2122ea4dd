#!/usr/bin/env node
// The README contact sheet: every bundled character, front and three-quarter, neutral and with
// the same sketched smile (tools/render-characters/smile.js, solved by the CLI).
//   node tools/render-characters/sheet.js [--out docs/characters.png]
import { execFileSync } from 'node:child_process';
import { readFileSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { composeSheet } from './render.js';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '../..');
const args = process.argv.slice(2);
const out = resolve(args.includes('--out') ? args[args.indexOf('--out') + 1] : join(root, 'docs/characters.png'));
const index = JSON.parse(readFileSync(join(root, 'assets/characters/index.json'), 'utf8'));
const smileDir = join(root, '.cache/smile');
const pngDir = join(root, '.cache/renders');
const node = (script, a) => execFileSync('node', [join(root, 'tools/render-characters', script), ...a], { stdio: ['ignore', 'inherit', 'inherit'] });

node('smile.js', ['--out', smileDir]);
const items = [];
for (const c of index) {
  const id = c.model.split('/').pop().replace('.glb', '');
  items.push(`${join(root, c.model)}=${id}`, `${join(smileDir, `${id}-smile.glb`)}=${id}-smile`);
}
node('render.js', ['--out', pngDir, ...items]);
const columns = index.map((c) => {
  const id = c.model.split('/').pop().replace('.glb', '');
  return { label: c.name, cells: [`${id}-front`, `${id}-three-quarter`, `${id}-smile-front`, `${id}-smile-three-quarter`].map((f) => join(pngDir, `${f}.png`)) };
});
await composeSheet(columns, out, { cell: 180, rowLabels: ['neutral', '', 'smile', '(sketched)'] });
