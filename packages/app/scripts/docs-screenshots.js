#!/usr/bin/env node
// Writes the README pictures of the app: docs/app-main.png (1280×720, a smile with raised
// brows and a glance, drawn with the mouse, saved as a pose; then a spoken line's sound under the
// timeline, lip-synced) and docs/app-tablet.png (1024×768). Needs /usr/bin/chromium.
//   node packages/cli/bin/run-ts.js packages/app/scripts/docs-screenshots.js
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { characterSource, launchBrowser, startApp } from './harness.js';
import { makeWav } from '../test/make-wav.ts';

/** A made-up "line" of five syllables: a voiced buzz (pitch gliding 140 → 180 Hz) under a syllable envelope. */
function spokenLine() {
  const syllables = [[0.15, 0.38], [0.46, 0.62], [0.7, 1.02], [1.2, 1.4], [1.48, 1.85]];
  return makeWav(2.1, (t) => {
    const s = syllables.find(([a, b]) => t >= a && t < b);
    if (!s) return 0;
    const env = Math.sin((Math.PI * (t - s[0])) / (s[1] - s[0])) ** 0.7;
    const f = 140 + 40 * (t / 2.1);
    return 0.6 * env * (0.6 * Math.sin(2 * Math.PI * f * t) + 0.3 * Math.sin(4 * Math.PI * f * t) + 0.1 * Math.sin(6 * Math.PI * f * t));
  });
}

const repoDir = resolve(dirname(fileURLToPath(import.meta.url)), '..', '..', '..');
const source = characterSource();
if (!source) throw new Error('no characters to show');
const server = await startApp({ dev: source.dev });
const chrome = await launchBrowser();
try {
  const page = await chrome.browser.newPage({ viewport: { width: 1280, height: 720 } });
  await page.goto(server.url + source.query);
  await page.waitForFunction(() => window.sketchExpress);
  await page.evaluate(async () => { await window.sketchExpress.ready; await window.sketchExpress.castReady; });
  const canvases = await page.evaluate(() => window.sketchExpress.getCanvases());
  const draw = async (id, f, n = 14) => {
    const c = canvases.find((k) => k.id === id);
    if (!c) return;
    const { x, y, width: w, height: h } = c.rect;
    await page.mouse.move(x + w * 0.06, y + h * f(0));
    await page.mouse.down();
    for (let i = 1; i <= n; i++) { const u = i / n; await page.mouse.move(x + w * (0.06 + 0.88 * u), y + h * f(u)); }
    await page.mouse.up();
  };
  await page.check('#mirror');
  await draw('upperLip', (u) => 0.15 + 0.55 * Math.sin(Math.PI * u));
  await draw('lowerLip', (u) => 0.2 + 0.55 * Math.sin(Math.PI * u));
  await draw('browL', (u) => 0.55 - 0.45 * Math.sin(Math.PI * (0.3 + 0.7 * u)));
  await page.uncheck('#mirror');
  // and a glance up to the viewer's right, on the gaze pad
  const pad = await page.locator('#gaze-pad').boundingBox();
  if (pad) {
    await page.mouse.move(pad.x + pad.width / 2, pad.y + pad.height / 2);
    await page.mouse.down();
    await page.mouse.move(pad.x + pad.width * 0.72, pad.y + pad.height * 0.4, { steps: 5 });
    await page.mouse.up();
  }
  await page.fill('#pose-name', 'Happy');
  await page.click('#save-pose');
  // A line of dialogue under the timeline, lip-synced over the face drawn; the playhead on a syllable.
  await page.setInputFiles('#tl-upload', { name: 'line01.wav', mimeType: 'audio/wav', buffer: spokenLine() });
  await page.waitForFunction(() => window.sketchExpress.getAudio());
  await page.evaluate(() => window.sketchExpress.getStarterPoses());
  await page.click('#tl-audio-lipsync');
  await page.evaluate(() => window.sketchExpress.setTime(0.86));
  await page.evaluate(() => document.querySelectorAll('.message').forEach((m) => m.remove())); // a clean picture
  await page.mouse.move(700, 300);
  await page.waitForTimeout(600);
  await page.screenshot({ path: join(repoDir, 'docs', 'app-main.png') });
  await page.setViewportSize({ width: 1024, height: 768 });
  await page.waitForTimeout(600);
  await page.screenshot({ path: join(repoDir, 'docs', 'app-tablet.png') });
  console.log('wrote docs/app-main.png and docs/app-tablet.png');
} finally {
  await chrome.close();
  await server.close();
}
