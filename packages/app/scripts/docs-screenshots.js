#!/usr/bin/env node
// Writes the README pictures of the app: docs/app-main.png (1280×720, a smile with raised
// brows and a glance, drawn with the mouse) and docs/app-tablet.png (1024×768). Needs /usr/bin/chromium.
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { characterSource, launchBrowser, startApp } from './harness.js';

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
  for (const b of await page.locator('.message button[aria-label="Dismiss message"]').all()) await b.click();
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
