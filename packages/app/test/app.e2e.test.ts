// End-to-end: the app in headless chromium, driven like a user (mouse, files, keys).
// Screenshots of each step go to packages/app/test/output/ (not committed): look at them.
import { mkdirSync } from 'node:fs';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import type { Browser, Page } from 'playwright-core';
import { interpolateNurbs, sampleNurbs } from '@sketch-express/core';
// @ts-expect-error -- plain JS helper shared with the benchmark
import { characterSource, chromiumAvailable, launchBrowser, startApp } from '../scripts/harness.js';

type Vec3 = [number, number, number];
type Joints = Record<string, Vec3>;
interface CanvasInfo { id: string; label: string; rect: { x: number; y: number; width: number; height: number }; jointNames: string[] }
interface PoseJson { canvases: Record<string, { editPoints: [number, number][]; d: [number, number]; z: string; neutral?: [number, number][] }> }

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
    await page.evaluate(async () => { await (window as any).sketchExpress.ready; await (window as any).sketchExpress.castReady; });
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
    const pose = await api<PoseJson>('getPose');
    expect(Object.keys(pose.canvases)).toContain(upper.id);
    // The canvas label moved to a corner away from the curve: no edit point under it.
    await page.waitForTimeout(50);
    const label = (await page.locator('.canvas-label', { hasText: upper.label }).boundingBox())!;
    for (const [u, v] of pose.canvases[upper.id].editPoints) {
      const [px, py] = [x + u * w, y + v * h];
      const under = px >= label.x && px <= label.x + label.width && py >= label.y && py <= label.y + label.height;
      expect(under, `edit point (${u.toFixed(2)}, ${v.toFixed(2)}) under the "${upper.label}" label`).toBe(false);
    }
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

  /** Edit points of a canvas in page CSS px, from the current pose. */
  const editPointsOnPage = async (c: CanvasInfo) => {
    const pose = await api<PoseJson>('getPose');
    return pose.canvases[c.id].editPoints.map(([u, v]) => [c.rect.x + u * c.rect.width, c.rect.y + v * c.rect.height] as [number, number]);
  };
  const drawStroke = async (points: (readonly [number, number])[]) => {
    await page.mouse.move(points[0][0], points[0][1]);
    await page.mouse.down();
    for (const p of points.slice(1)) await page.mouse.move(p[0], p[1]);
    await page.mouse.up();
  };

  it('a short stroke from the curve back to the curve replaces just that part', async () => {
    const eps = await editPointsOnPage(upper);
    expect(eps.length, 'room between the corners (the bundled upper lip has 7)').toBeGreaterThanOrEqual(5);
    const before = (await api<PoseJson>('getPose')).canvases[upper.id].editPoints;
    const samples = sampleNurbs(interpolateNurbs(eps.flat()), 400);
    // Curve samples away from any edit point (a press on an edit point would drag it).
    const pick = (from: number, to: number) => {
      let best = from;
      let bestD = -1;
      for (let i = Math.round(from * 399); i <= Math.round(to * 399); i++) {
        const d = Math.min(...eps.map(([x, y]) => Math.hypot(samples[2 * i] - x, samples[2 * i + 1] - y)));
        if (d > bestD) { bestD = d; best = i; }
      }
      return [samples[2 * best], samples[2 * best + 1]] as const;
    };
    const a = pick(0.2, 0.4);
    const b = pick(0.6, 0.8);
    const lift = upper.rect.height * 0.25;
    const stroke = Array.from({ length: 9 }, (_, i) => {
      const u = i / 8;
      return [a[0] + (b[0] - a[0]) * u, a[1] + (b[1] - a[1]) * u - lift * Math.sin(Math.PI * u)] as const;
    });
    await drawStroke(stroke);
    const after = (await api<PoseJson>('getPose')).canvases[upper.id].editPoints;
    await shot('06b-partial-modification');
    // The corners stay where they were; the middle rose.
    expect(after[0][0]).toBeCloseTo(before[0][0], 2);
    expect(after[0][1]).toBeCloseTo(before[0][1], 2);
    expect(after.at(-1)![0]).toBeCloseTo(before.at(-1)![0], 2);
    expect(after.at(-1)![1]).toBeCloseTo(before.at(-1)![1], 2);
    const mid = after.length >> 1;
    expect(after[mid][1]).toBeLessThan(before[mid][1] - 0.05);
    await page.keyboard.press('Control+z');
    expect((await api<PoseJson>('getPose')).canvases[upper.id].editPoints).toEqual(before);
  });

  it('a partial stroke may start and end on edit points: it redraws that stretch, it is no drag', async () => {
    const eps = await editPointsOnPage(upper);
    expect(eps.length).toBeGreaterThanOrEqual(5);
    const before = (await api<PoseJson>('getPose')).canvases[upper.id].editPoints;
    const [a, b] = [eps[1], eps.at(-2)!];
    const lift = upper.rect.height * 0.25;
    const stroke = Array.from({ length: 13 }, (_, i) => {
      const u = i / 12;
      return [a[0] + (b[0] - a[0]) * u, a[1] + (b[1] - a[1]) * u - lift * Math.sin(Math.PI * u)] as const;
    });
    await drawStroke(stroke);
    const after = (await api<PoseJson>('getPose')).canvases[upper.id].editPoints;
    await shot('06b2-partial-from-an-edit-point');
    // Not a drag: the pressed edit point did not jump to where the pointer was let go.
    expect(Math.abs(after[1][0] - (b[0] - upper.rect.x) / upper.rect.width)).toBeGreaterThan(0.1);
    for (const k of [0, after.length - 1]) {
      expect(after[k][0]).toBeCloseTo(before[k][0], 2);
      expect(after[k][1]).toBeCloseTo(before[k][1], 2);
    }
    const mid = after.length >> 1;
    expect(after[mid][1]).toBeLessThan(before[mid][1] - 0.1);
    await page.keyboard.press('Control+z');
    expect((await api<PoseJson>('getPose')).canvases[upper.id].editPoints).toEqual(before);
  });

  it('a stroke from an end\'s edit point to the other end redraws the whole curve (either way), it is no drag of that point', async () => {
    const eps = await editPointsOnPage(upper);
    const before = (await api<PoseJson>('getPose')).canvases[upper.id].editPoints;
    const r = upper.rect;
    for (const [a, b] of [[eps[0], eps.at(-1)!], [eps.at(-1)!, eps[0]]]) {
      // 5 px off the end points (on their handles), a deeper curve between
      const stroke = Array.from({ length: 17 }, (_, i) => {
        const u = i / 16;
        return [a[0] + (b[0] - a[0]) * u, a[1] + (b[1] - a[1]) * u + 5 + r.height * 0.3 * Math.sin(Math.PI * u)] as const;
      });
      await drawStroke(stroke);
      const after = (await api<PoseJson>('getPose')).canvases[upper.id].editPoints;
      if (a === eps[0]) await shot('06b3-redraw-from-an-end-point');
      // the corners are the stroke's ends (left to right whichever way it was drawn), the middle its lowest point
      const left = a[0] < b[0] ? a : b;
      const right = a[0] < b[0] ? b : a;
      expect(after[0][0]).toBeCloseTo((left[0] - r.x) / r.width, 2);
      expect(after.at(-1)![0]).toBeCloseTo((right[0] - r.x) / r.width, 2);
      const mid = after.length >> 1;
      expect(after[mid][1]).toBeCloseTo(((a[1] + b[1]) / 2 + 5 + r.height * 0.3 - r.y) / r.height, 1);
      for (let k = 1; k < after.length; k++) expect(after[k][0], 'edit points in order, none dragged across').toBeGreaterThan(after[k - 1][0]);
      await page.keyboard.press('Control+z');
      expect((await api<PoseJson>('getPose')).canvases[upper.id].editPoints).toEqual(before);
    }
    // ... and when it ends well away from the old far end (a frown whose right corner drops 35 px)
    const [a, b] = [eps[0], eps.at(-1)!];
    const frown = Array.from({ length: 17 }, (_, i) => {
      const u = i / 16;
      return [a[0] + (b[0] - a[0]) * u, a[1] + 3 + 35 * u - r.height * 0.2 * Math.sin(Math.PI * u)] as const;
    });
    await drawStroke(frown);
    const after = (await api<PoseJson>('getPose')).canvases[upper.id].editPoints;
    expect(after[0][0]).toBeCloseTo((a[0] - r.x) / r.width, 2);
    expect(after.at(-1)![0]).toBeCloseTo((b[0] - r.x) / r.width, 2);
    expect(after.at(-1)![1]).toBeCloseTo(Math.min(1, (b[1] + 38 - r.y) / r.height), 1);
    for (let k = 1; k < after.length; k++) expect(after[k][0]).toBeGreaterThan(after[k - 1][0]);
    await page.keyboard.press('Control+z');
    expect((await api<PoseJson>('getPose')).canvases[upper.id].editPoints).toEqual(before);
  });

  it('dragging an edit point moves just that point and its joint', async () => {
    const eps = await editPointsOnPage(upper);
    const before = (await api<PoseJson>('getPose')).canvases[upper.id].editPoints;
    const joints = await api<Joints>('getJointPositions');
    const k = eps.length >> 1;
    const [x0, y0] = eps[k];
    await drawStroke([[x0, y0], [x0, y0 - 4], [x0, y0 - 9], [x0, y0 - 14]]);
    const after = (await api<PoseJson>('getPose')).canvases[upper.id].editPoints;
    await shot('06c-edit-point-dragged');
    expect(after[k][1]).toBeCloseTo(before[k][1] - 14 / upper.rect.height, 2);
    after.forEach((p, i) => { if (i !== k) expect(p).toEqual(before[i]); });
    const moved = await api<Joints>('getJointPositions');
    expect(moved[upper.jointNames[k]][1]).toBeGreaterThan(joints[upper.jointNames[k]][1]);
    await page.getByRole('button', { name: /undo/i }).click();
    expect((await api<PoseJson>('getPose')).canvases[upper.id].editPoints).toEqual(before);
  });

  it('keyboard: [ ] pick an edit point, arrows move it (one undo step per press), Escape takes a held move back, { } change canvas', async () => {
    const before = (await api<PoseJson>('getPose')).canvases[upper.id].editPoints;
    const joints = await api<Joints>('getJointPositions');
    await page.locator('#canvas-select').selectOption(upper.id);
    await page.focus('#ink');
    await page.keyboard.press(']'); // edit point 2
    expect(await page.locator('#ink-status').textContent()).toBe(`${upper.label}: edit point 2 of ${upper.jointNames.length} (${upper.jointNames[1]})`);
    await page.keyboard.press('ArrowUp');
    await page.keyboard.press('Shift+ArrowUp');
    let after = (await api<PoseJson>('getPose')).canvases[upper.id].editPoints;
    expect(after[1][1]).toBeCloseTo(before[1][1] - 0.12, 6); // 2 % + 10 % of the canvas height
    after.forEach((p, i) => { if (i !== 1) expect(p).toEqual(before[i]); });
    expect((await api<Joints>('getJointPositions'))[upper.jointNames[1]][1]).toBeGreaterThan(joints[upper.jointNames[1]][1]);
    await shot('06c2-keyboard-edit-point');
    // A held arrow (key down, no key up yet) and Escape: back to where the press started.
    await page.keyboard.down('ArrowLeft');
    expect((await api<PoseJson>('getPose')).canvases[upper.id].editPoints[1][0]).toBeLessThan(after[1][0]);
    await page.keyboard.press('Escape');
    await page.keyboard.up('ArrowLeft');
    expect((await api<PoseJson>('getPose')).canvases[upper.id].editPoints).toEqual(after);
    await page.keyboard.press('Control+z');
    after = (await api<PoseJson>('getPose')).canvases[upper.id].editPoints;
    expect(after[1][1]).toBeCloseTo(before[1][1] - 0.02, 6);
    await page.keyboard.press('Control+z');
    expect((await api<PoseJson>('getPose')).canvases[upper.id].editPoints).toEqual(before);
    // } goes to the next canvas in the setup.
    const list = await api<CanvasInfo[]>('getCanvases');
    await page.keyboard.press('}');
    const next = list[(list.findIndex((c) => c.id === upper.id) + 1) % list.length];
    expect(await page.locator('#canvas-select').inputValue()).toBe(next.id);
    expect(await page.locator('#ink-status').textContent()).toMatch(new RegExp(`: edit point 1 of ${next.jointNames.length} `));
    await page.keyboard.press('{');
    expect(await page.locator('#canvas-select').inputValue()).toBe(upper.id);
  });

  it('d, z mode and collisions update the face at once, and undo', async () => {
    const joints = await api<Joints>('getJointPositions');
    const [, right] = corners();
    await page.locator('#canvas-select').selectOption(upper.id);
    const dx = page.locator('#dx');
    const max = Number(await dx.getAttribute('max'));
    const dyMax = await page.locator('#dy').getAttribute('max');
    await dx.fill(String(max));
    // at its end the slider's range stays (it grew by half at each drag to the end), and d y's is its own
    expect(Number(await dx.getAttribute('max'))).toBe(max);
    expect(await page.locator('#dy').getAttribute('max')).toBe(dyMax);
    const wide = await api<Joints>('getJointPositions');
    expect(Math.abs(wide[right][0])).toBeGreaterThan(Math.abs(joints[right][0]));
    // Collisions off for this canvas (the bundled lips rest on the teeth, which would decide depth).
    await page.locator('#collisions').uncheck();
    const free = await api<Joints>('getJointPositions');
    await page.getByLabel('Z mode of the selected canvas').selectOption('normal');
    const pushed = await api<Joints>('getJointPositions');
    // Z-normal moves the joints along their rest normals only: the face changes at once.
    expect(Math.max(...upper.jointNames.map((j) => Math.hypot(...pushed[j].map((v, k) => v - free[j][k]))))).toBeGreaterThan(1e-4);
    expect((await api<PoseJson>('getPose')).canvases[upper.id].z).toBe('normal');
    await page.locator('#dx-all').fill('2');
    expect((await api<PoseJson>('getPose')).canvases[upper.id].d[0]).toBeCloseTo(2 * max, 9);
    await shot('06d-settings');
    for (let i = 0; i < 4; i++) await page.getByRole('button', { name: /undo/i }).click();
    const back = await api<Joints>('getJointPositions');
    for (const [name, p] of Object.entries(joints)) expect(back[name]).toEqual(p);
  });

  it('the Limits boxes free joints the setup\'s limit held (every canvas, then the selected one), and undo', async () => {
    const before = await api<Joints>('getJointPositions');
    const { x, y, width: w, height: h } = upper.rect;
    // Every edit point far to the right: the left corner would travel over half the mouth.
    await drawStroke(Array.from({ length: 13 }, (_, i) => [x + w * (0.62 + 0.36 * i / 12), y + h * 0.5] as const));
    const held = await api<Joints>('getJointPositions');
    const left = upper.jointNames[0];
    const limitedUpper = async () => (await api<{ limited: string[] }>('diagnostics')).limited.filter((j) => upper.jointNames.includes(j));
    expect((await limitedUpper()).length).toBeGreaterThanOrEqual(1);
    expect(await limitedUpper()).toContain(left);
    await page.locator('#limits-all').uncheck();
    const free = await api<Joints>('getJointPositions');
    expect(await limitedUpper()).toEqual([]);
    // off for all, the selected canvas's own boxes do nothing: unavailable, saying why
    await page.locator('#canvas-select').selectOption(upper.id);
    expect(await page.locator('#limits').isDisabled()).toBe(true);
    expect(await page.locator('#limits').locator('..').getAttribute('title')).toMatch(/off for all canvases/);
    await page.locator('#collisions-all').uncheck();
    expect(await page.locator('#collisions').isDisabled()).toBe(true);
    await page.locator('#collisions-all').check();
    expect(await page.locator('#collisions').isDisabled()).toBe(false);
    await page.getByRole('button', { name: /undo/i }).click(); // (the two collision switches: one step back)
    await page.getByRole('button', { name: /undo/i }).click();
    expect(await api<Joints>('getJointPositions')).toEqual(free);
    expect(free[left][0] - held[left][0]).toBeGreaterThan(0.003); // it goes on right, mm further
    await shot('06d2-limits-off');
    await page.locator('#limits-all').check();
    expect(await api<Joints>('getJointPositions')).toEqual(held);
    await page.locator('#canvas-select').selectOption(upper.id);
    await expect.poll(() => page.locator('#limits').isDisabled()).toBe(false);
    await page.locator('#limits').uncheck();
    expect(await api<Joints>('getJointPositions')).toEqual(free);
    for (let i = 0; i < 3; i++) await page.getByRole('button', { name: /undo/i }).click();
    expect(await api<Joints>('getJointPositions')).toEqual(held);
    await page.getByRole('button', { name: /undo/i }).click(); // the stroke
    expect(await api<Joints>('getJointPositions')).toEqual(before);
  });

  it('mirror drawing copies a stroke to the twin canvas, flipped', async () => {
    const canvases = await api<CanvasInfo[]>('getCanvases');
    const brow = canvases.find((c) => /brow/i.test(c.id) && canvases.some((k) => k.id !== c.id && /brow/i.test(k.id)))!;
    const twin = canvases.find((c) => c.id !== brow.id && /brow/i.test(c.id))!;
    await page.getByLabel('Mirror drawing').check();
    const { x, y, width: w, height: h } = brow.rect;
    await drawStroke(Array.from({ length: 7 }, (_, i) => [x + w * (0.1 + 0.8 * i / 6), y + h * (0.7 - 0.5 * i / 6)] as const));
    const pose = await api<PoseJson>('getPose');
    await shot('06e-mirror');
    const a = pose.canvases[brow.id].editPoints;
    const b = pose.canvases[twin.id]?.editPoints;
    expect(b, `twin ${twin.id} got a curve`).toBeTruthy();
    a.forEach(([u, v], i) => {
      expect(b[a.length - 1 - i][0]).toBeCloseTo(1 - u, 9);
      expect(b[a.length - 1 - i][1]).toBeCloseTo(v, 9);
    });
    await page.getByLabel('Mirror drawing').uncheck();
    await page.getByRole('button', { name: /undo/i }).click();
    const undone = await api<PoseJson>('getPose');
    expect(undone.canvases[brow.id]).toBeUndefined();
    expect(undone.canvases[twin.id]).toBeUndefined();
  });

  it('Flip ⇋ turns a wink on one eye into a wink on the other (the mirror image on the face), one undo step', async () => {
    const canvases = await api<CanvasInfo[]>('getCanvases');
    const lid = canvases.find((c) => c.id === 'upperLidL')!;
    const before = (await api<PoseJson>('getPose')).canvases; // what the tests before left (not on the lids)
    expect(Object.keys(before).filter((id) => /Lid/.test(id))).toEqual([]);
    const rest = await api<Joints>('getJointPositions');
    const { x, y, width: w, height: h } = lid.rect;
    await drawStroke(Array.from({ length: 9 }, (_, i) => [x + w * (0.05 + 0.9 * i / 8), y + h * (0.8 + 0.05 * Math.sin(Math.PI * i / 8))] as const));
    const wink = await api<Joints>('getJointPositions');
    const moved = (j: Joints, name: string) => j[name].map((v, k) => v - rest[name][k]);
    expect(moved(wink, 'lid.T.L.002')[1]).toBeLessThan(-0.003); // the left upper lid came down
    await page.getByRole('button', { name: /flip/i }).click();
    const flipped = await api<Joints>('getJointPositions');
    const pose = await api<PoseJson>('getPose');
    expect(Object.keys(pose.canvases).filter((id) => /Lid/.test(id))).toEqual(['upperLidR']);
    await shot('06e2-flipped');
    for (const name of ['lid.T.L.001', 'lid.T.L.002', 'lid.T.L.003']) {
      const a = moved(wink, name);
      const b = moved(flipped, name.replace('.L.', '.R.'));
      // the mirror image across x = 0 (Ava's skin is symmetric): x negated, y and z the same, within
      // 0.1 mm — a lid drawn this low rides over the eyeball (slideGap), and the two eyeballs'
      // triangles are not exact mirror images (measured 0.09 mm; 0.003 mm on the skin alone)
      expect(Math.hypot(a[0] + b[0], a[1] - b[1], a[2] - b[2]), name).toBeLessThan(1e-4);
      expect(Math.hypot(...moved(flipped, name))).toBeLessThan(1e-9); // and the left lid is back at rest
    }
    await page.keyboard.press('Shift+F'); // and back
    expect(Object.keys((await api<PoseJson>('getPose')).canvases).filter((id) => /Lid/.test(id))).toEqual(['upperLidL']);
    await page.getByRole('button', { name: /undo/i }).click();
    await page.getByRole('button', { name: /undo/i }).click();
    expect(await api<Joints>('getJointPositions')).toEqual(wink);
    await page.getByRole('button', { name: /undo/i }).click();
    expect((await api<PoseJson>('getPose')).canvases).toEqual(before);
  });

  it('gaze pad: drag and the eyes follow the pen live, on the cast too; release is one undo step; keys and Flip move the gaze', async () => {
    const pad = page.locator('#gaze-pad');
    await expect.poll(() => pad.isVisible()).toBe(true);
    const box = (await pad.boundingBox())!;
    expect(box.width).toBeGreaterThan(40);
    const before = (await api<PoseJson & { gaze?: number[] }>('getPose')).gaze;
    expect(before).toBeUndefined();
    await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
    await page.mouse.down();
    await page.mouse.move(box.x + box.width * 0.95, box.y + box.height * 0.3, { steps: 4 }); // the viewer's right, up
    const live = await api<Record<string, number>>('getGazeWeights');
    expect(live.eyeLookOutLeft).toBeGreaterThan(0.8); // the left eye turns out, toward the character's left
    expect(live.eyeLookInRight).toBeGreaterThan(0.8);
    expect(live.eyeLookUpLeft).toBeGreaterThan(0.3);
    expect(live.eyeLookInLeft).toBe(0);
    expect((await api<Record<string, number>>('getGazeWeights', 'Walter')).eyeLookOutLeft).toBeGreaterThan(0.8); // the cast looks along
    await shot('06e3-gaze');
    await page.mouse.up();
    const g = (await api<{ gaze?: [number, number] }>('getPose')).gaze!;
    expect(g[0]).toBeCloseTo(0.9, 1);
    expect(g[1]).toBeCloseTo(0.4, 1);
    await page.getByRole('button', { name: /flip/i }).click();
    expect((await api<{ gaze?: [number, number] }>('getPose')).gaze![0]).toBeCloseTo(-g[0], 9);
    await page.getByRole('button', { name: /undo/i }).click();
    await page.getByRole('button', { name: /undo/i }).click();
    expect((await api<{ gaze?: number[] }>('getPose')).gaze).toBeUndefined();
    expect(Object.values(await api<Record<string, number>>('getGazeWeights')).every((w) => w === 0)).toBe(true);
    await pad.focus();
    await page.keyboard.press('ArrowLeft');
    await page.keyboard.press('ArrowDown');
    expect((await api<{ gaze?: number[] }>('getPose')).gaze).toEqual([-0.1, -0.1]);
    await page.keyboard.press('Home');
    expect((await api<{ gaze?: number[] }>('getPose')).gaze).toBeUndefined();
    await page.getByRole('button', { name: /undo/i }).click(); // back to [-0.1, -0.1]
    await page.getByRole('button', { name: 'Reset face' }).click(); // the neutral face looks ahead too
    expect((await api<{ gaze?: number[] }>('getPose')).gaze).toBeUndefined();
    await page.getByRole('button', { name: /undo/i }).click();
    expect((await api<{ gaze?: number[] }>('getPose')).gaze).toEqual([-0.1, -0.1]);
    for (let i = 0; i < 2; i++) await page.getByRole('button', { name: /undo/i }).click();
    expect((await api<{ gaze?: number[] }>('getPose')).gaze).toBeUndefined();
  });

  it('the character picker swaps the main character and keeps the strokes', async () => {
    const pose = await api<PoseJson>('getPose');
    const main = await api<string>('getCharacter');
    const other = characters[0];
    await page.getByLabel('Character', { exact: true }).selectOption(other);
    await expect.poll(() => api<string>('getCharacter')).toBe(other);
    expect(await api<string[]>('getCharacters')).toContain(main);
    // the strokes stay; each canvas's neutral curve is the new main character's own
    const strokesOf = (p: PoseJson) => Object.fromEntries(Object.entries(p.canvases).map(([id, { neutral, ...c }]) => {
      expect(neutral).toHaveLength(c.editPoints.length);
      return [id, c];
    }));
    const onOther = await api<PoseJson>('getPose');
    expect(strokesOf(onOther)).toEqual(strokesOf(pose));
    expect(onOther.canvases.upperLip.neutral).not.toEqual(pose.canvases.upperLip.neutral);
    await shot('06f-other-character');
    await api('setCharacter', main);
    expect(await api('getPose')).toEqual(pose);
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
    await page.evaluate(async () => { await (window as any).sketchExpress.ready; await (window as any).sketchExpress.castReady; });
    expect(await api('getPose')).toEqual(pose);
    const back = await api<Joints>('getJointPositions');
    // The strokes come back exactly, and so do the joints: the solve depends only on the pose.
    for (const [name, p] of Object.entries(joints)) for (let k = 0; k < 3; k++) expect(Math.abs(back[name][k] - p[k]), name).toBeLessThan(1e-9);
    expect(await page.locator('#library li[data-pose="Smile"]').count()).toBe(1);
    await shot('07-reloaded');
  });

  it('pose library: apply, rename, delete (with undo)', async () => {
    const smile = await api<PoseJson>('getPose');
    await page.getByRole('button', { name: 'Reset face' }).click();
    expect(Object.keys((await api<PoseJson>('getPose')).canvases)).toEqual([]);
    await page.getByRole('button', { name: 'Apply pose: Smile' }).click();
    expect(await api('getPose')).toEqual(smile);
    await page.getByRole('button', { name: 'Rename pose: Smile' }).click();
    await page.getByLabel('New name for Smile').fill('Big smile');
    await page.keyboard.press('Enter');
    await expect.poll(() => page.locator('#library li[data-pose="Big smile"]').count()).toBe(1);
    await page.getByRole('button', { name: 'Delete pose: Big smile' }).click();
    expect(await page.locator('#library li[data-pose="Big smile"]').count()).toBe(0);
    await page.locator('.message button', { hasText: 'Undo' }).click();
    expect(await page.locator('#library li[data-pose="Big smile"]').count()).toBe(1);
    // Ctrl+Z brings a deleted pose back too (not the pose applied before it); the keyboard's
    // focus goes on to the next pose's Apply, so a second Enter deletes nothing
    const face = await api('getPose');
    await page.getByRole('button', { name: 'Delete pose: Big smile' }).focus();
    await page.keyboard.press('Enter');
    await expect.poll(() => page.locator('#library li[data-pose="Big smile"]').count()).toBe(0);
    expect(await page.evaluate(() => document.activeElement?.getAttribute('aria-label') ?? document.activeElement?.id)).not.toMatch(/^Delete pose/);
    await page.locator('#ink').focus();
    await page.keyboard.press('Control+z');
    await expect.poll(() => page.locator('#library li[data-pose="Big smile"]').count()).toBe(1);
    expect(await api('getPose')).toEqual(face);
    expect(await page.locator('.message', { hasText: 'Deleted pose "Big smile"' }).count()).toBe(0);
    await shot('07b-library');
  });

  it('downloads the pose as JSON and uploads it back into the library', async () => {
    const pose = await api<PoseJson>('getPose');
    const [download] = await Promise.all([page.waitForEvent('download'), page.getByRole('button', { name: 'Download', exact: true }).click()]);
    const file = await download.path();
    const text = (await import('node:fs')).readFileSync(file, 'utf8');
    expect(JSON.parse(text).canvases).toEqual(pose.canvases);
    await page.getByRole('button', { name: 'Reset face' }).click();
    await page.setInputFiles('#upload-pose', { name: 'my-smile.json', mimeType: 'application/json', buffer: Buffer.from(text) });
    await expect.poll(() => page.locator('#library li[data-pose="pose"], #library li[data-pose="my-smile"]').count()).toBe(1);
    expect((await api<PoseJson>('getPose')).canvases).toEqual(pose.canvases);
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
    // Either the copy the page left on its way out is used and the damaged record set aside, or
    // (that copy already in IndexedDB) the record is read without its damaged strokes and kept
    // whole: both say so, and keep it.
    await expect.poll(async () => (await api<{ kind: string; text: string }[]>('messages')).filter((m) => m.kind === 'error').map((m) => m.text).join('\n'))
      .toMatch(/saved session could not be read.*(set aside as "corrupt-|kept as "corrupt-)/);
    expect((await api<CanvasInfo[]>('getCanvases')).length).toBeGreaterThan(0);
    await shot('09-corrupt-session');
  });

  it('draws with touch on a tablet', async () => {
    const context = await chrome.browser.newContext({ viewport: { width: 1024, height: 768 }, hasTouch: true, isMobile: false });
    const tablet = await context.newPage();
    try {
      await tablet.goto(server.url + source!.query);
      await tablet.waitForFunction(() => (window as any).sketchExpress);
      await tablet.evaluate(async () => { await (window as any).sketchExpress.ready; await (window as any).sketchExpress.castReady; });
      const canvases = await tablet.evaluate(() => (window as any).sketchExpress.getCanvases()) as CanvasInfo[];
      const c = canvases.find((k) => k.id === upper.id)!;
      const rest = await tablet.evaluate(() => (window as any).sketchExpress.getJointPositions()) as Joints;
      const cdp = await context.newCDPSession(tablet);
      const touch = (type: 'touchStart' | 'touchMove' | 'touchEnd', x: number, y: number) => cdp.send('Input.dispatchTouchEvent', {
        type, touchPoints: type === 'touchEnd' ? [] : [{ x, y, radiusX: 4, radiusY: 4, force: 0.7, id: 1 }],
      });
      const { x, y, width: w, height: h } = c.rect;
      await touch('touchStart', x + w * 0.04, y + h * 0.12);
      for (let i = 1; i <= 12; i++) {
        const u = i / 12;
        await touch('touchMove', x + w * (0.04 + 0.92 * u), y + h * (0.12 + 0.62 * Math.sin(Math.PI * u)));
      }
      await touch('touchEnd', 0, 0);
      await expect.poll(async () => Object.keys(((await tablet.evaluate(() => (window as any).sketchExpress.getPose())) as PoseJson).canvases)).toContain(upper.id);
      const after = await tablet.evaluate(() => (window as any).sketchExpress.getJointPositions()) as Joints;
      const [left, right] = corners();
      expect(after[left][1]).toBeGreaterThan(rest[left][1]);
      expect(after[right][1]).toBeGreaterThan(rest[right][1]);
      await tablet.screenshot({ path: join(out, '11-touch.png') });
    } finally {
      await context.close();
    }
  });

  it('fits a tablet-sized viewport', async () => {
    await page.setViewportSize({ width: 1024, height: 768 });
    await page.waitForTimeout(200);
    const canvases = await api<CanvasInfo[]>('getCanvases');
    for (const c of canvases) expect(c.rect.x + c.rect.width).toBeLessThanOrEqual(1024);
    // in landscape, the desktop's columns: the timeline's keys in sight with the canvases, no scrolling
    const fit = await page.evaluate(() => ({ scroll: document.documentElement.scrollHeight - innerHeight, track: document.getElementById('tl-track')!.getBoundingClientRect().bottom }));
    expect(fit.scroll).toBeLessThanOrEqual(0);
    expect(fit.track).toBeLessThanOrEqual(768);
    await shot('10-tablet');
    // upright, the page scrolls under the drawing window and the face, side by side
    await page.setViewportSize({ width: 820, height: 1180 });
    await page.waitForTimeout(200);
    const [draw, face] = await Promise.all(['.drawing-panel', '.face-panel'].map((q) => page.locator(q).boundingBox()));
    expect(Math.abs(draw!.y - face!.y)).toBeLessThan(2);
    expect(draw!.x + draw!.width).toBeLessThanOrEqual(face!.x);
    expect(draw!.height).toBeGreaterThan(0.5 * 1180);
    await shot('10b-tablet-upright');
    expect(errors).toEqual([]);
  });
});
