#!/usr/bin/env node
// npm run build:characters — rebuilds assets/characters/*.glb, index.json, PROVENANCE.md and
// assets/setups/makehuman-face.xml from the anny wheel (downloaded once into .cache/).
//   node tools/build-characters/run.js [characterId ...]   (ids restrict the GLBs rebuilt)
import { writeFileSync, mkdirSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { ensureWheel, ANNY_WHEEL, ANNY_WHEEL_SHA256, ANNY_VERSION, openZip } from './lib/wheel.js';
import { loadSources, loadMasks, buildCharacter } from './lib/build.js';
import { CAST } from './lib/cast.js';
import { setupXml } from './lib/setup.js';
import { validateGlb } from './lib/validate.js';
import { provenance } from './lib/provenance.js';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '../..');
const log = (...a) => console.log('[build-characters]', ...a);
const SETUP = 'assets/setups/makehuman-face.xml';

const only = process.argv.slice(2);
const wheel = ensureWheel(join(root, '.cache/anny'), log);
log('reading', wheel);
const src = loadSources(wheel);
const masks = await loadMasks(src);
mkdirSync(join(root, 'assets/characters/licenses'), { recursive: true });
mkdirSync(join(root, 'assets/setups'), { recursive: true });
const infos = [];
let failed = false;
for (const ch of CAST) {
  if (only.length && !only.includes(ch.id)) continue;
  const t0 = Date.now();
  const { glb, info, joints } = await buildCharacter(src, ch, masks);
  const file = `assets/characters/${ch.id}.glb`;
  const v = await validateGlb(glb);
  writeFileSync(join(root, file), glb);
  if (ch === CAST[0]) writeFileSync(join(root, SETUP), setupXml(joints));
  infos.push({ ...info, file, bytes: glb.byteLength, validator: { errors: v.numErrors, warnings: v.numWarnings, infos: v.numInfos } });
  log(`${file}: ${(glb.byteLength / 1024).toFixed(0)} kB, validator ${v.numErrors} errors / ${v.numWarnings} warnings, ` +
    `${info.vertices} skin vertices, rel. mouth ${info.relativeMouthWidth.toFixed(3)}, ` +
    `weights: ${info.weightSmoothing.passes} passes, max |grad w| ${info.weightSmoothing.maxGradientPerM.toFixed(1)}/m (${Date.now() - t0} ms)`);
  for (const m of v.messages.filter((m) => m.severity === 0).slice(0, 10)) log('  error', m.code, m.pointer ?? '', m.message);
  if (v.numErrors || glb.byteLength > 3 * 1024 * 1024 || info.weightSmoothing.unresolvedVertices) failed = true;
}
if (!only.length) {
  const index = CAST.map((c) => ({ name: c.name, model: `assets/characters/${c.id}.glb`, setup: SETUP, description: c.description }));
  writeFileSync(join(root, 'assets/characters/index.json'), JSON.stringify(index, null, 2) + '\n');
  const zip = openZip((await import('node:fs')).readFileSync(wheel));
  const prov = provenance({ zip, version: ANNY_VERSION, wheel: ANNY_WHEEL, sha256: ANNY_WHEEL_SHA256, infos });
  for (const [name, text] of Object.entries(prov.files)) writeFileSync(join(root, 'assets/characters', name), text);
}
mkdirSync(join(root, '.cache'), { recursive: true });
writeFileSync(join(root, '.cache/build-characters-report.json'), JSON.stringify(infos, null, 2));
if (failed) { console.error('[build-characters] error: a character failed validation, size or weight checks'); process.exit(1); }
