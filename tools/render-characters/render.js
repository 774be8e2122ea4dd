#!/usr/bin/env node
// Renders GLBs (front and three-quarter) to PNG with three.js in headless Chromium, and
// optionally composes a contact sheet.
//   node tools/render-characters/render.js [--out DIR] [--sheet docs/characters.png] [--chromium PATH] a.glb[=Label] ...
// With no GLBs, renders every character of assets/characters/index.json.
import { createServer } from 'node:http';
import { mkdtempSync, readFileSync, writeFileSync, mkdirSync, existsSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { dirname, extname, join, resolve, relative, basename } from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '../..');
const args = process.argv.slice(2);
const opt = (name, def) => { const i = args.indexOf(name); if (i < 0) return def; const v = args[i + 1]; args.splice(i, 2); return v; };
const outDir = resolve(opt('--out', join(root, '.cache/renders')));
const sheet = opt('--sheet', null);
const executablePath = opt('--chromium', '/usr/bin/chromium');
const viewArg = opt('--views', null); // JSON: [[name, yawDeg, morphs?, {focus, zoom, pitchDeg}?], ...]
const views = viewArg ? JSON.parse(viewArg) : [['front', 0], ['three-quarter', 35]];

const isMain = process.argv[1] && resolve(process.argv[1]) === fileURLToPath(import.meta.url);
let items = !isMain ? [] : args.map((a) => { const [file, label] = a.split('='); return { file: resolve(file), label: label ?? basename(file, '.glb') }; });
if (isMain && !items.length) {
  items = JSON.parse(readFileSync(join(root, 'assets/characters/index.json'), 'utf8')).map((c) => ({ file: join(root, c.model), label: c.name }));
}

const types = { '.html': 'text/html', '.js': 'text/javascript', '.glb': 'model/gltf-binary', '.json': 'application/json' };
const server = !isMain ? null : createServer((req, res) => {
  const url = decodeURIComponent(new URL(req.url, 'http://x').pathname);
  const file = url === '/' ? join(root, 'tools/render-characters/page.html') : url.startsWith('/abs/') ? url.slice(4) : join(root, url);
  if (!existsSync(file)) { res.writeHead(404); res.end(); return; }
  res.writeHead(200, { 'content-type': types[extname(file)] ?? 'application/octet-stream' });
  res.end(readFileSync(file));
});

const outputs = [];
if (isMain) {
await new Promise((r) => server.listen(0, '127.0.0.1', r));
const port = server.address().port;
const browser = await chromium.launch({
  executablePath,
  ignoreDefaultArgs: true,
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
    '--disable-component-update', '--disable-sync', '--enable-unsafe-swiftshader', '--remote-debugging-pipe',
    '--user-data-dir=' + mkdtempSync(join(tmpdir(), 'render-characters-'))],
});
try {
  const page = await browser.newPage();
  page.on('console', (m) => { if (m.type() === 'error') console.error('[page]', m.text()); });
  await page.goto(`http://127.0.0.1:${port}/`);
  await page.waitForFunction(() => window.ready === true);
  mkdirSync(outDir, { recursive: true });
  for (const it of items) {
    const rel = relative(root, it.file);
    const url = rel.startsWith('..') ? `/abs${it.file}` : `/${rel}`;
    const row = [];
    for (const [view, yaw, morphs = {}, cam = {}] of views) {
      const data = await page.evaluate(([u, y, m, c]) => window.renderGlb(u, y, m, c), [url, yaw, morphs, cam]);
      const png = Buffer.from(data.split(',')[1], 'base64');
      const out = join(outDir, `${it.label}-${view}.png`);
      writeFileSync(out, png);
      row.push(out);
      console.log(out);
    }
    outputs.push({ label: it.label, files: row });
  }
} finally {
  await browser.close();
  server.close();
}
}

if (sheet) await composeSheet(outputs.map((o) => ({ label: o.label, cells: o.files })), resolve(sheet));

/** Columns of images (one per character) with a label on top → one PNG. */
export async function composeSheet(columns, file, { cell = 256, rowLabels = [] } = {}) {
  const { default: sharp } = await import('sharp');
  const rows = Math.max(...columns.map((c) => c.cells.length));
  const head = 28, side = rowLabels.length ? 90 : 0;
  const composites = [];
  const text = (w, h, s, anchor = 'middle') => Buffer.from(`<svg width="${w}" height="${h}" xmlns="http://www.w3.org/2000/svg"><text x="${anchor === 'middle' ? w / 2 : 6}" y="${h / 2 + 6}" font-family="sans-serif" font-size="16" text-anchor="${anchor}" fill="#333">${s}</text></svg>`);
  columns.forEach((c, i) => {
    composites.push({ input: text(cell, head, c.label), left: side + i * cell, top: 0 });
  });
  for (let i = 0; i < columns.length; i++) {
    for (let r = 0; r < columns[i].cells.length; r++) {
      composites.push({ input: await sharp(columns[i].cells[r]).resize(cell, cell).toBuffer(), left: side + i * cell, top: head + r * cell });
    }
  }
  rowLabels.forEach((l, r) => composites.push({ input: text(side, cell, l, 'start'), left: 0, top: head + r * cell }));
  await sharp({ create: { width: side + columns.length * cell, height: head + rows * cell, channels: 3, background: '#e9e6e1' } })
    .composite(composites).png({ compressionLevel: 9, palette: true, colours: 128, dither: 0.6 }).toFile(file);
  console.log('sheet', file);
}
