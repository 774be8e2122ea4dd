#!/usr/bin/env node
// docs/capture.png: a face capture mapped to the curves and played on every character. A small
// hand-made take in Live Link Face's CSV layout (three held expressions) goes through
// `sketch-express mocap` on the default character; its keys are solved on every bundled
// character with `sketch-express solve`. The first column is the capture itself: the default
// character with those blendshape weights applied as morph targets.
//   node tools/render-characters/capture.js [--out docs/capture.png]
import { execFileSync } from 'node:child_process';
import { mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { composeSheet } from './render.js';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '../..');
const args = process.argv.slice(2);
const out = resolve(args.includes('--out') ? args[args.indexOf('--out') + 1] : join(root, 'docs/capture.png'));
const dir = join(root, '.cache/capture');
mkdirSync(dir, { recursive: true });
const index = JSON.parse(readFileSync(join(root, 'assets/characters/index.json'), 'utf8'));
const cli = (...a) => execFileSync('node', [join(root, 'packages/cli/bin/sketch-express.js'), ...a], { cwd: dir, stdio: ['ignore', 'pipe', 'inherit'] }).toString();

// Three expressions, each held for half a second, with neutral in between (weights 0 … 1).
const EXPRESSIONS = {
  smile: { jawOpen: 0.45, mouthSmileLeft: 0.8, mouthSmileRight: 0.8, cheekSquintLeft: 0.4, cheekSquintRight: 0.4 },
  surprise: { browInnerUp: 0.9, browOuterUpLeft: 0.8, browOuterUpRight: 0.8, eyeWideLeft: 0.7, eyeWideRight: 0.7, jawOpen: 0.3 },
  pucker: { mouthPucker: 0.9, browDownLeft: 0.7, browDownRight: 0.7, noseSneerLeft: 0.3, noseSneerRight: 0.3 },
};
const names = [...new Set(Object.values(EXPRESSIONS).flatMap((e) => Object.keys(e)))];
const pascal = (s) => s[0].toUpperCase() + s.slice(1);
const rows = [`Timecode,BlendShapeCount,${names.map(pascal).join(',')},HeadYaw`];
const held = Object.values(EXPRESSIONS);
// 60 fps: 0.5 s neutral, then per expression 0.25 s in, 0.5 s held, 0.25 s out.
const weightsAt = (f) => {
  const t = f / 60 - 0.5;
  const k = Math.floor(t);
  if (t < 0 || k >= held.length) return names.map(() => 0);
  const u = t - k;
  const a = u < 0.25 ? u / 0.25 : u < 0.75 ? 1 : (1 - u) / 0.25;
  return names.map((n) => (held[k][n] ?? 0) * a);
};
const frames = 60 * (held.length + 1);
for (let f = 0; f <= frames; f++) {
  const s = Math.floor(f / 60);
  rows.push(`10:00:${String(s).padStart(2, '0')}:${String(f % 60).padStart(2, '0')}.000,61,${weightsAt(f).map((w) => w.toFixed(4)).join(',')},0`);
}
writeFileSync(join(dir, 'take.csv'), rows.join('\n') + '\n');
console.log(cli('mocap', 'take.csv', '--out', 'take.json').trim());
const animation = JSON.parse(readFileSync(join(dir, 'take.json'), 'utf8'));

// The middle of each hold: the key there, solved on every character.
const items = [];
Object.keys(EXPRESSIONS).forEach((expr, k) => {
  const t = 0.5 + k + 0.5;
  const key = animation.keys.find((x) => Math.abs(x.time - t) < 1e-6);
  const poseFile = join(dir, `key${k}.pose.json`);
  writeFileSync(poseFile, JSON.stringify(key.pose));
  for (const c of index) {
    const id = c.model.split('/').pop().replace('.glb', '');
    const glb = join(dir, `${id}-${k}.glb`);
    cli('solve', '--model', join(root, c.model), '--setup', join(root, c.setup), '--pose', poseFile, '--out', glb);
    items.push(`${glb}=${id}-${k}`);
  }
});
const pngDir = join(root, '.cache/renders-capture');
const render = (views, list) => execFileSync('node', [join(root, 'tools/render-characters/render.js'), '--out', pngDir, '--views', JSON.stringify(views), ...list], { stdio: ['ignore', 'inherit', 'inherit'] });
render([['front', 0]], items);
// The capture itself: the default character's own blendshapes at the same weights.
render(held.map((w, k) => [`capture${k}`, 0, w]), [`${join(root, index[0].model)}=capture`]);

const columns = [
  { label: `${index[0].name}'s blendshapes`, cells: held.map((_, k) => join(pngDir, `capture-capture${k}.png`)) },
  ...index.map((c) => {
    const id = c.model.split('/').pop().replace('.glb', '');
    return { label: `${c.name}, curves`, cells: held.map((_, k) => join(pngDir, `${id}-${k}-front.png`)) };
  }),
];
await composeSheet(columns, out, { cell: 170, rowLabels: Object.keys(EXPRESSIONS) });
console.log(`sheet ${out}`);
