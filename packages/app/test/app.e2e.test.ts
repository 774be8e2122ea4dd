// End-to-end: the app in headless chromium, driven like a user (mouse, files, keys).
// Screenshots of each step go to packages/app/test/output/ (not committed): look at them.
import { mkdirSync } from 'node:fs';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import type { Browser, Page } from 'playwright-core';
// @ts-expect-error -- plain JS helper shared with the benchmark
import { characterSource, chromiumAvailable, launchBrowser, startApp } from '../scripts/harness.js';

type Vec3 = [number, number, number];
type Joints = Record<string, Vec3>;
interface CanvasInfo { id: string; label: string; rect: { x: number; y: number; width: number; height: number }; jointNames: string[] }

const source = characterSource() as { query: string; dev: boolean } | null;
const skip = !chromiumAvailable() ? 'no /usr/bin/chromium (apt-get install -y chromium)' : !source ? 'no characters: neither assets/characters/index.json nor the shared MakeHuman fixture' : '';
if (skip) console.warn(`app e2e tests skipped: ${skip}`);

const out = join(import.meta.dirname, 'output');
mkdirSync(out, { recursive: true });

describe.skipIf(!!skip)('web app end to end', () => {
  let server: { url: string; close(): Promise<void> };
  let chrome: { browser: Browser; close(): Promise<void> };
  let page: Page;
  let upper: CanvasInfo;
  let restByCharacter: Record<string, Joints>;
  let smileByCharacter: Record<string, Joints>;
  let characters: string[];
  const errors: string[] = [];

  const api = <T>(fn: string, ...args: unknown[]): Promise<T> =>
    page.evaluate(({ fn, args }) => (window as any).sketchExpress[fn](...args), { fn, args }) as Promise<T>;
  const shot = (name: string) => page.screenshot({ path: join(out, `${name}.png`) });
  const corners = () => [upper.jointNames[0], upper.jointNames[upper.jointNames.length - 1]];
  const open = async () => {
    await page.goto(server.url + source!.query);
    await page.waitForFunction(() => (window as any).sketchExpress);
    await page.evaluate(() => (window as any).sketchExpress.ready);
  };

  beforeAll(async () => {
    server = await startApp({ dev: source!.dev });
    chrome = await launchBrowser();
    page = await chrome.browser.newPage({ viewport: { width: 1280, height: 720 } });
    page.on('pageerror', (e) => errors.push(e.message));
    await open();
    const canvases = await api<CanvasInfo[]>('getCanvases');
    upper = canvases.find((c) => /upper.?lip/i.test(c.id))!;
    expect(upper, `an upper-lip canvas among ${canvases.map((c) => c.id).join(', ')}`).toBeTruthy();
    characters = await api<string[]>('getCharacters');
    restByCharacter = { main: await api<Joints>('getJointPositions') };
    for (const name of characters) restByCharacter[name] = await api<Joints>('getJointPositions', name);
  });

  afterAll(async () => {
    await chrome?.close();
    await server?.close();
  });

  it('starts with labelled canvases over the face and no errors', async () => {
    await shot('01-start');
    const canvases = await api<CanvasInfo[]>('getCanvases');
    expect(canvases.length).toBeGreaterThanOrEqual(2);
    for (const c of canvases) {
      expect(c.rect.width).toBeGreaterThan(10);
      expect(c.jointNames.length).toBeGreaterThan(0);
    }
    expect(errors).toEqual([]);
  });

  it('draws a smile on the upper lip and the mouth corners rise while drawing', async () => {
    const { x, y, width: w, height: h } = upper.rect;
    // A U: ends high, middle low, drawn left to right with the mouse.
    const points = Array.from({ length: 41 }, (_, i) => {
      const u = i / 40;
      return [x + w * (0.04 + 0.92 * u), y + h * (0.12 + 0.62 * Math.sin(Math.PI * u))] as const;
    });
    const [left, right] = corners();
    const rest = restByCharacter.main;
    await page.mouse.move(points[0][0], points[0][1]);
    await page.mouse.down();
    const seen: number[] = [];
    for (let i = 1; i < points.length; i++) {
      await page.mouse.move(points[i][0], points[i][1]);
      if (i % 10 === 0) seen.push((await api<Joints>('getJointPositions'))[right][1]);
    }
    const during = await api<Joints>('getJointPositions');
    await shot('02-smile-while-drawing');
    // The face followed the pen before release: the right corner moved while the stroke went on.
    expect(new Set(seen.map((v) => v.toFixed(6))).size).toBeGreaterThan(1);
    expect(during[left][1]).toBeGreaterThan(rest[left][1]);
    expect(during[right][1]).toBeGreaterThan(rest[right][1]);
    await page.mouse.up();
    const after = await api<Joints>('getJointPositions');
    expect(after[left][1]).toBeGreaterThan(rest[left][1]);
    expect(after[right][1]).toBeGreaterThan(rest[right][1]);
    const pose = await api<{ canvases: Record<string, unknown> }>('getPose');
    expect(Object.keys(pose.canvases)).toContain(upper.id);
    await shot('03-smile');
  });

  it('retargeting view shows the same pose on at least 3 characters', async () => {
    expect(characters.length).toBeGreaterThanOrEqual(3);
    smileByCharacter = {};
    const [left, right] = corners();
    for (const name of characters) {
      const j = await api<Joints>('getJointPositions', name);
      smileByCharacter[name] = j;
      expect(j[left][1], `${name} left corner`).toBeGreaterThan(restByCharacter[name][left][1]);
      expect(j[right][1], `${name} right corner`).toBeGreaterThan(restByCharacter[name][right][1]);
    }
    const tiles = await page.locator('.tile').count();
    expect(tiles).toBeGreaterThanOrEqual(3);
    await shot('04-retargeting');
  });

  it('undo and redo, with the buttons and the keyboard', async () => {
    const [left] = corners();
    const smiling = (await api<Joints>('getJointPositions'))[left];
    await page.getByRole('button', { name: /undo/i }).click();
    expect((await api<Joints>('getJointPositions'))[left][1]).toBeCloseTo(restByCharacter.main[left][1], 6);
    await shot('05-undone');
    await page.getByRole('button', { name: /redo/i }).click();
    expect((await api<Joints>('getJointPositions'))[left][1]).toBeCloseTo(smiling[1], 9);
    await page.locator('body').click({ position: { x: 5, y: 715 } });
    await page.keyboard.press('Control+z');
    expect((await api<Joints>('getJointPositions'))[left][1]).toBeCloseTo(restByCharacter.main[left][1], 6);
    await page.keyboard.press('Control+Shift+z');
    expect((await api<Joints>('getJointPositions'))[left][1]).toBeCloseTo(smiling[1], 9);
    await shot('06-redone');
  });

  it('save, reload, and the pose is back', async () => {
    const pose = await api<unknown>('getPose');
    const joints = await api<Joints>('getJointPositions');
    await page.getByLabel('Name for the new pose').fill('Smile');
    await page.getByRole('button', { name: 'Save pose' }).click();
    await expect.poll(() => page.locator('#library li[data-pose="Smile"]').count()).toBe(1);
    await api('save');
    await page.reload();
    await page.waitForFunction(() => (window as any).sketchExpress);
    await page.evaluate(() => (window as any).sketchExpress.ready);
    expect(await api('getPose')).toEqual(pose);
    const back = await api<Joints>('getJointPositions');
    for (const [name, p] of Object.entries(joints)) for (let k = 0; k < 3; k++) expect(back[name][k]).toBeCloseTo(p[k], 9);
    expect(await page.locator('#library li[data-pose="Smile"]').count()).toBe(1);
    await shot('07-reloaded');
  });

  it('a corrupt pose upload gives a clear message and keeps the session', async () => {
    const pose = await api<unknown>('getPose');
    const library = await page.locator('#library li').count();
    await page.setInputFiles('#upload-pose', { name: 'broken-pose.json', mimeType: 'application/json', buffer: Buffer.from('{"version": 1, "canvases": {"upperLip": ') });
    const message = page.locator('.message.error').last();
    await expect.poll(() => message.textContent()).toMatch(/broken-pose\.json.*not valid JSON.*Nothing was changed/);
    expect(await api('getPose')).toEqual(pose);
    expect(await page.locator('#library li').count()).toBe(library);
    await shot('08-corrupt-upload');
  });

  it('a corrupt saved session is reported and set aside, never fatal', async () => {
    // Leave the app first (it saves on the way out), then damage the record from a plain page of
    // the same origin, as a crash mid-write or a bad browser upgrade would.
    await page.goto(server.url + 'not-the-app');
    await page.evaluate(() => new Promise<void>((ok, fail) => {
      const req = indexedDB.open('sketch-express', 1);
      req.onsuccess = () => {
        const tx = req.result.transaction('kv', 'readwrite');
        tx.objectStore('kv').put({ version: 1, doc: { canvases: 'garbage' } }, 'session');
        tx.oncomplete = () => { req.result.close(); ok(); };
        tx.onerror = () => fail(tx.error);
      };
      req.onerror = () => fail(req.error);
    }));
    await open();
    const messages = await api<{ kind: string; text: string }[]>('messages');
    expect(messages.some((m) => m.kind === 'error' && /saved session could not be read.*set aside/.test(m.text))).toBe(true);
    expect((await api<CanvasInfo[]>('getCanvases')).length).toBeGreaterThan(0);
    await shot('09-corrupt-session');
  });

  it('fits a tablet-sized viewport', async () => {
    await page.setViewportSize({ width: 1024, height: 768 });
    await page.waitForTimeout(200);
    const canvases = await api<CanvasInfo[]>('getCanvases');
    for (const c of canvases) expect(c.rect.x + c.rect.width).toBeLessThanOrEqual(1024);
    await shot('10-tablet');
    expect(errors).toEqual([]);
  });
});
