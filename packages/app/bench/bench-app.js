#!/usr/bin/env node
// npm run bench:app — headless chromium: pointer-move handler time (solve + skin update) at a
// 240 Hz input rate (also on a head posed by blendshapes), navigation → ready time, and the
// gzipped JS bundle size (models excluded).
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readdirSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { gzipSync } from 'node:zlib';
import { characterSource, chromiumAvailable, launchBrowser, startApp } from '../scripts/harness.js';

const json = process.argv.includes('--json');
const root = resolve(dirname(fileURLToPath(import.meta.url)), '../../..');
const RATE_HZ = 240;
// Chromium coalesces CDP mouse input per frame (a few frames a second in software GL): 12 one-second
// strokes give some 60 handler calls, enough for a p95 that is not just the slowest one.
const SECONDS = 12;

function quantile(sorted, q) {
  if (!sorted.length) return NaN;
  const i = Math.min(sorted.length - 1, Math.max(0, Math.round(q * (sorted.length - 1))));
  return sorted[i];
}

/**
 * Gzipped JS of the build: every chunk, and those index.html loads at start (the rest load on
 * first use: the video encoder, glTF-Transform for exports).
 */
function bundleGzipBytes(dist) {
  const dir = join(dist, 'app-assets');
  const html = readFileSync(join(dist, 'index.html'), 'utf8');
  let total = 0;
  let atStart = 0;
  for (const f of readdirSync(dir)) {
    if (!f.endsWith('.js')) continue;
    const n = gzipSync(readFileSync(join(dir, f)), { level: 9 }).length;
    total += n;
    if (html.includes(`app-assets/${f}"`)) atStart += n;
  }
  return { total, atStart };
}

/** Pen strokes dispatched in the page on a 240 Hz clock over a canvas; the handler times, sorted. */
async function pacedPen(page, canvas) {
    const before2 = await page.evaluate(() => window.sketchExpress.stats().handlerMs.length);
    await page.evaluate(({ x, y, w, h, rate, seconds }) => new Promise((done) => {
      const ink = document.getElementById('ink');
      const period = 1000 / rate;
      const fire = (type, u, s) => ink.dispatchEvent(new PointerEvent(type, {
        bubbles: true, cancelable: true, pointerId: 7, pointerType: 'pen', isPrimary: true, pressure: type === 'pointerup' ? 0 : 0.6, buttons: type === 'pointerup' ? 0 : 1,
        clientX: x + w * (0.05 + 0.9 * u), clientY: y + h * (0.3 + 0.4 * Math.sin(Math.PI * u * (1 + s % 2))),
      }));
      const channel = new MessageChannel();
      let stroke = 0, i = 0, t0 = performance.now();
      fire('pointerdown', 0, 0);
      channel.port1.onmessage = () => {
        const due = t0 + (i + 1) * period;
        if (performance.now() >= due) {
          i++;
          fire('pointermove', i / rate, stroke);
          if (i === rate) {
            fire('pointerup', 1, stroke);
            stroke++;
            if (stroke === seconds) return done();
            i = 0; t0 = performance.now();
            fire('pointerdown', 0, stroke);
          }
        }
        channel.port2.postMessage(0);
      };
      channel.port2.postMessage(0);
    }), { x: canvas.rect.x, y: canvas.rect.y, w: canvas.rect.width, h: canvas.rect.height, rate: RATE_HZ, seconds: SECONDS });
    return (await page.evaluate(() => window.sketchExpress.stats().handlerMs)).slice(before2).sort((a, b) => a - b);
}

async function main() {
  if (!chromiumAvailable()) throw new Error('no /usr/bin/chromium (apt-get install -y chromium)');
  const source = characterSource();
  if (!source) throw new Error('no characters: neither assets/characters/index.json nor the shared MakeHuman fixture');
  const server = await startApp({ dev: source.dev });
  const chrome = await launchBrowser();
  try {
    const page = await chrome.browser.newPage({ viewport: { width: 1280, height: 720 } });
    const readyRuns = [];
    const castRuns = [];
    for (let run = 0; run < 3; run++) {
      await page.goto(server.url + source.query);
      await page.waitForFunction(() => window.sketchExpress);
      await page.evaluate(() => window.sketchExpress.ready);
      readyRuns.push(await page.evaluate(() => window.sketchExpress.stats().readyMs));
      // the rest of the cast joins the retargeting view after ready; measure input with it there
      await page.evaluate(() => window.sketchExpress.castReady);
      castRuns.push(await page.evaluate(() => window.sketchExpress.stats().castMs));
    }
    const canvases = await page.evaluate(() => window.sketchExpress.getCanvases());
    const canvas = canvases.find((c) => /upper.?lip/i.test(c.id)) ?? canvases[0];
    const cdp = await page.context().newCDPSession(page);
    const { x, y, width: w, height: h } = canvas.rect;
    const send = (type, px, py) => cdp.send('Input.dispatchMouseEvent', { type, x: px, y: py, button: 'left', buttons: type === 'mouseReleased' ? 0 : 1, clickCount: 1 });
    const before = (await page.evaluate(() => window.sketchExpress.stats().handlerMs.length));
    // Strokes of one second each, samples spaced 1/240 s apart in wall-clock time.
    const period = 1000 / RATE_HZ;
    for (let s = 0; s < SECONDS; s++) {
      const n = RATE_HZ;
      await send('mousePressed', x + w * 0.05, y + h * 0.3);
      const t0 = performance.now();
      const pending = [];
      for (let i = 1; i <= n; i++) {
        const u = i / n;
        const target = t0 + i * period;
        while (performance.now() < target) await new Promise((r) => setImmediate(r));
        pending.push(send('mouseMoved', x + w * (0.05 + 0.9 * u), y + h * (0.3 + 0.4 * Math.sin(Math.PI * u * (1 + s % 2)))));
      }
      await Promise.all(pending);
      await send('mouseReleased', x + w * 0.95, y + h * 0.3);
    }
    await page.waitForTimeout(200);
    const samples = (await page.evaluate(() => window.sketchExpress.stats().handlerMs)).slice(before).sort((a, b) => a - b);

    // The same strokes as pen events dispatched in the page on a 240 Hz clock: Chromium does not
    // coalesce these, so every sample runs the handler (the worst case for a high-rate pen).
    const paced = await pacedPen(page, canvas);

    // A head posed by blendshapes (the default character without bones): the handler also fits
    // the morph weights, and the face is drawn with its morph targets.
    let blend = null;
    if (!source.dev) {
      const dir = mkdtempSync(join(tmpdir(), 'sketch-express-bench-'));
      const headFile = join(dir, 'head.glb');
      const first = JSON.parse(readFileSync(join(root, 'assets/characters/index.json'), 'utf8'))[0];
      execFileSync('node', [join(root, 'packages/cli/bin/run-ts.js'), join(root, 'packages/app/bench/strip-head.ts'), join(root, first.model), headFile]);
      await page.evaluate((b64) => window.sketchExpress.importModel(b64, 'bench-head.glb'), readFileSync(headFile).toString('base64'));
      await page.evaluate(() => window.sketchExpress.closeSetup());
      await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(() => setTimeout(r, 50)))));
      const c2 = (await page.evaluate(() => window.sketchExpress.getCanvases())).find((c) => c.id === canvas.id) ?? canvas;
      blend = await pacedPen(page, c2);
      rmSync(dir, { recursive: true, force: true });
    }
    const bundle = bundleGzipBytes(server.dist);
    const result = {
      handlerMs: { p50: quantile(samples, 0.5), p95: quantile(samples, 0.95), max: samples[samples.length - 1], events: samples.length },
      pacedHandlerMs: { p50: quantile(paced, 0.5), p95: quantile(paced, 0.95), max: paced[paced.length - 1], events: paced.length },
      ...(blend ? { blendshapeHeadHandlerMs: { p50: quantile(blend, 0.5), p95: quantile(blend, 0.95), max: blend[blend.length - 1], events: blend.length } } : {}),
      inputHz: RATE_HZ,
      readyMs: { first: readyRuns[0], median: [...readyRuns].sort((a, b) => a - b)[1] },
      castMs: { first: castRuns[0], median: [...castRuns].sort((a, b) => a - b)[1] },
      bundleGzipKB: bundle.total / 1024,
      bundleAtStartGzipKB: bundle.atStart / 1024,
      characters: source.dev ? 'dev fixture (MakeHuman default rig)' : 'bundled cast',
    };
    if (json) console.log(JSON.stringify(result));
    else {
      console.log(`Sketch Express app benchmark (headless chromium, software GL; characters: ${result.characters})`);
      console.log(`  pointer-move handler (solve + skin update), mouse input at ${RATE_HZ} Hz through CDP (Chromium coalesces it per frame), ${samples.length} handler calls:`);
      console.log(`    p50 ${result.handlerMs.p50.toFixed(3)} ms   p95 ${result.handlerMs.p95.toFixed(3)} ms   max ${result.handlerMs.max.toFixed(3)} ms   (target p95 ≤ 2 ms)`);
      console.log(`  the same strokes as pen events dispatched in the page at ${RATE_HZ} Hz (one handler call per sample), ${paced.length} calls:`);
      console.log(`    p50 ${result.pacedHandlerMs.p50.toFixed(3)} ms   p95 ${result.pacedHandlerMs.p95.toFixed(3)} ms   max ${result.pacedHandlerMs.max.toFixed(3)} ms`);
      if (result.blendshapeHeadHandlerMs) {
        const b = result.blendshapeHeadHandlerMs;
        console.log(`  the same pen strokes on a head posed by blendshapes (the default character without bones; solve + weight fit + morphs), ${b.events} calls:`);
        console.log(`    p50 ${b.p50.toFixed(3)} ms   p95 ${b.p95.toFixed(3)} ms   max ${b.max.toFixed(3)} ms`);
      }
      console.log(`  navigation → ready: first load ${result.readyMs.first.toFixed(0)} ms, median of 3 ${result.readyMs.median.toFixed(0)} ms   (target ≤ 2000 ms)`);
      console.log(`  navigation → whole cast in the retargeting view: first load ${result.castMs.first.toFixed(0)} ms, median of 3 ${result.castMs.median.toFixed(0)} ms`);
      console.log(`  JS bundle, gzipped, models excluded: ${result.bundleGzipKB.toFixed(1)} kB, every chunk   (target ≤ 400 kB); ${result.bundleAtStartGzipKB.toFixed(1)} kB of it loaded at start (the rest on first use: video and glTF export)`);
    }
  } finally {
    await chrome.close();
    await server.close();
  }
}

main().catch((e) => { console.error(`error: ${e.message ?? e}`); process.exit(1); });
