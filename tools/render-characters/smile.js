#!/usr/bin/env node
// Sketches one smile (strokes on upperLip, lowerLip, both cheeks and lower lids) in canvas
// pixels from the default character's rest joints, solves it on every character with the CLI
// (`sketch-express solve --out`), so the posed GLBs can be rendered. Sketch once, use many.
//   node tools/render-characters/smile.js [--out DIR] [--expr smile|blink|glance|surprise]
import { execFileSync } from 'node:child_process';
import { mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { NodeIO } from '@gltf-transform/core';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '../..');
const args = process.argv.slice(2);
const outDir = resolve(args[args.indexOf('--out') + 1] && args.includes('--out') ? args[args.indexOf('--out') + 1] : join(root, '.cache/smile'));
const index = JSON.parse(readFileSync(join(root, 'assets/characters/index.json'), 'utf8'));
const setupPath = join(root, index[0].setup);
const xml = readFileSync(setupPath, 'utf8');
const canvases = [...xml.matchAll(/<canvas ([^>]*)>([\s\S]*?)<\/canvas>/g)].map((m) => ({
  ...Object.fromEntries([...m[1].matchAll(/(\w+)="([^"]*)"/g)].map((a) => [a[1], a[2]])),
  joints: [...m[2].matchAll(/<joint name="([^"]+)"/g)].map((j) => j[1]),
}));

const doc = await new NodeIO().read(join(root, index[0].model));
const world = new Map(doc.getRoot().listNodes().map((n) => [n.getName(), n.getWorldTranslation()]));

// Expressions as offsets in metres per edit point, functions of u ∈ [-1, 1] (left → right
// along the canvas). The smile is the default; the others help tune the setup.
const EXPRESSIONS = {
  smile: {
    upperLip: (u) => [0.005 * u * Math.abs(u), 0.008 * u * u + 0.0008],
    lowerLip: (u) => [0.004 * u * Math.abs(u), 0.005 * u * u - 0.001],
    cheekL: () => [0.0015, 0.004], cheekR: () => [-0.0015, 0.004],
    lowerLidL: () => [0, 0.0015], lowerLidR: () => [0, 0.0015],
  },
  blink: {
    upperLidL: () => [0, -0.03], upperLidR: () => [0, -0.03], // past the lower lid: stopAt closes the eye
    lowerLidL: () => [0, 0.002], lowerLidR: () => [0, 0.002],
  },
  // a sly glance: the eyes to the character's left and down (solve --gaze), a lopsided smile
  glance: {
    gaze: [0.75, -0.25],
    upperLip: (u) => [0.002 * Math.max(0, u), 0.005 * Math.max(0, u) ** 2],
    upperLidL: () => [0, -0.0015], upperLidR: () => [0, -0.0015],
  },
  surprise: {
    browL: (u) => [0, 0.009 - 0.002 * u], browR: (u) => [0, 0.009 + 0.002 * u],
    upperLidL: () => [0, 0.003], upperLidR: () => [0, 0.003],
    jaw: () => [0, -0.015],
    lowerLip: (u) => [0, -0.004 * (1 - u * u)],
  },
};
const exprName = args.includes('--expr') ? args[args.indexOf('--expr') + 1] : 'smile';
const SMILE = EXPRESSIONS[exprName];
if (!SMILE) throw new Error(`smile.js: unknown --expr "${exprName}"; known: ${Object.keys(EXPRESSIONS).join(', ')}`);

const strokes = [];
for (const c of canvases) {
  const f = SMILE[c.id];
  if (!f) continue;
  const ps = c.joints.map((n) => world.get(n));
  const w0 = [Math.min(...ps.map((p) => p[0])) - +c.dx, Math.min(...ps.map((p) => p[1])) - +c.dy];
  const w1 = [Math.max(...ps.map((p) => p[0])) + +c.dx, Math.max(...ps.map((p) => p[1])) + +c.dy];
  const toCanvas = (x, y) => [((x - w0[0]) / (w1[0] - w0[0])) * +c.width, ((w1[1] - y) / (w1[1] - w0[1])) * +c.height];
  const targets = ps.map((p, i) => {
    const u = ps.length === 1 ? 0 : (2 * i) / (ps.length - 1) - 1;
    const [dx, dy] = f(u);
    const [x, y] = toCanvas(p[0] + dx, p[1] + dy);
    return [Math.min(+c.width, Math.max(0, x)), Math.min(+c.height, Math.max(0, y))];
  });
  // equal sample counts between consecutive targets: index resampling (paper Eq. 1) then puts
  // the edit points exactly on the targets
  const points = [];
  const per = 8;
  for (let i = 0; i + 1 < targets.length; i++) {
    for (let k = 0; k < per; k++) {
      const t = k / per;
      points.push(targets[i].map((v, a) => +(v + t * (targets[i + 1][a] - v)).toFixed(2)));
    }
  }
  points.push(targets.at(-1).map((v) => +v.toFixed(2)));
  strokes.push({ canvas: c.id, points });
}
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
