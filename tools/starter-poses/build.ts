// Builds the starter poses (tools/starter-poses/poses.js) into assets/poses/: one pose file per
// pose, made by `sketch-express solve --pose-out` on the default character from strokes, with a
// front-view thumbnail of it on each character of the cast (the app shows the current one's); an index for the app's pose library; and docs/starter-poses.png,
// every pose solved on every character (sketch once, use many). Deterministic but for the PNG
// encoder: run it again after changing the poses, the setup or the cast.
//   npm run build:poses [-- --keep]   (node packages/cli/bin/run-ts.js tools/starter-poses/build.ts; --keep: keep the renders)
import { execFileSync } from 'node:child_process';
import { mkdirSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { dirname, join, relative, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { parsePose, serializePose } from '@sketch-express/core';
import { main as cli } from '../../packages/cli/src/main.ts';
// @ts-expect-error -- plain JS module of the tools
import { POSES, readDefault, strokesFor } from './poses.js';
// @ts-expect-error -- plain JS module of the tools
import { composeSheet } from '../render-characters/render.js';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '../..');
const outDir = join(root, 'assets/poses');
const work = mkdtempSync(join(tmpdir(), 'starter-poses-'));
const { index, setupPath, canvases, world } = await readDefault(root);
const idOf = (c: { model: string }) => c.model.split('/').pop()!.replace('.glb', '');

async function run(args: string[]): Promise<string> {
  let out = '';
  let err = '';
  const code = await cli(args, { stdout: (t) => { out += t; }, stderr: (t) => { err += t; }, cwd: root });
  if (code !== 0) throw new Error(`sketch-express ${args.join(' ')}: exit ${code}: ${err}`);
  return out;
}

rmSync(outDir, { recursive: true, force: true });
mkdirSync(outDir, { recursive: true });
const entries: { id: string; name: string; group: string; layer?: true; pose: string; thumbnail: string; thumbnails: Record<string, string> }[] = [];
/** The thumbnail of a pose on a character: `<pose>.jpg` on the default one, `<pose>-<character>.jpg` on the others. */
const thumbnailOf = (id: string, c: { model: string }) => (c === index[0] ? `${id}.jpg` : `${id}-${idOf(c)}.jpg`);
const renders: string[] = [];
const report: Record<string, Record<string, number>> = {};
for (const [id, def] of Object.entries(POSES as Record<string, { name: string; group: string; layer?: true; gaze?: [number, number] }>)) {
  const strokesFile = join(work, `${id}.strokes.json`);
  writeFileSync(strokesFile, JSON.stringify({ strokes: strokesFor(def, canvases, world) }));
  const poseTmp = join(work, `${id}.pose.json`);
  await run(['solve', '--model', join(root, index[0].model), '--setup', setupPath, '--strokes', strokesFile,
    ...(def.gaze ? ['--gaze', def.gaze.join(',')] : []), '--pose-out', poseTmp]);
  const pose = parsePose(readFileSync(poseTmp, 'utf8'), poseTmp);
  pose.name = def.name;
  const poseFile = join(outDir, `${id}.json`);
  writeFileSync(poseFile, serializePose(pose));
  entries.push({
    id, name: def.name, group: def.group, ...(def.layer ? { layer: true as const } : {}), pose: `${id}.json`, thumbnail: `${id}.jpg`,
    thumbnails: Object.fromEntries(index.map((c: { name: string; model: string }) => [c.name, thumbnailOf(id, c)])),
  });
  report[id] = {};
  for (const c of index) {
    const glb = join(work, `${id}-${idOf(c)}.glb`);
    const json = JSON.parse(await run(['solve', '--model', join(root, c.model), '--setup', join(root, c.setup), '--pose', poseFile, '--out', glb, '--json']));
    let max = 0;
    for (const j of Object.values(json.joints as Record<string, { rest: number[]; posed: number[] }>)) {
      max = Math.max(max, Math.hypot(j.posed[0] - j.rest[0], j.posed[1] - j.rest[1], j.posed[2] - j.rest[2]));
    }
    report[id][c.name] = +(max * 1000).toFixed(1); // largest joint move, mm
    renders.push(`${glb}=${id}-${idOf(c)}`);
  }
  console.log(`${id}: largest joint move (mm) ${JSON.stringify(report[id])}`);
}
writeFileSync(join(outDir, 'index.json'), JSON.stringify({
  about: 'Starter poses of the pose library: strokes sketched once on the default character (tools/starter-poses/poses.js), solved on any character with the same setup. Built by npm run build:poses.',
  setup: relative(outDir, setupPath),
  poses: entries,
}, null, 2) + '\n');

const pngDir = join(work, 'png');
execFileSync('node', [join(root, 'tools/render-characters/render.js'), '--out', pngDir, '--views', JSON.stringify([['front', 0, {}, { zoom: 0.8 }], ['face', 0, {}, { zoom: 0.45 }]]), ...renders], { stdio: ['ignore', 'ignore', 'inherit'] });
const { default: sharp } = await import('sharp');
for (const e of entries) {
  for (const c of index) await sharp(join(pngDir, `${e.id}-${idOf(c)}-face.png`)).resize(96, 96).jpeg({ quality: 82, mozjpeg: true }).toFile(join(outDir, thumbnailOf(e.id, c)));
}
await composeSheet(entries.map((e) => ({ label: e.name.replace(/ \(.*\)$/, ''), cells: index.map((c: { model: string }) => join(pngDir, `${e.id}-${idOf(c)}-front.png`)) })),
  join(root, 'docs/starter-poses.png'), { cell: 128, rowLabels: index.map((c: { name: string }) => c.name) });
if (process.argv.includes('--keep')) console.log(`renders kept in ${pngDir}`); else rmSync(work, { recursive: true, force: true });
console.log(`${entries.length} poses in ${relative(root, outDir)}; docs/starter-poses.png`);
