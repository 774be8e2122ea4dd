// End-to-end: zooming the drawing window (Zoom button / Z, wheel at the cursor, right-drag pan).
// A stroke drawn on a zoomed canvas must pose the face exactly as the same stroke drawn at zoom 1.
// Screenshots go to packages/app/test/output/ (not committed).
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import type { Page } from 'playwright-core';
// @ts-expect-error -- plain JS helper shared with the benchmark
import { chromiumAvailable } from '../scripts/harness.js';
import { openApp, type OpenApp } from './open-app.ts';
import { drawStroke, settle } from './page-strokes.ts';
import { patchStored } from './stored-record.ts';

type Rect = { x: number; y: number; width: number; height: number };
interface CanvasInfo { id: string; label: string; rect: Rect; jointNames: string[] }
interface View extends Rect { zoom: number; following: boolean }
type Joints = Record<string, [number, number, number]>;

const skip = chromiumAvailable() ? '' : 'no /usr/bin/chromium (apt-get install -y chromium)';
if (skip) console.warn(`drawing zoom e2e tests skipped: ${skip}`);
const out = join(import.meta.dirname, 'output');

/** A lid closing half way: ends high, middle low. Canvas-relative 0..1. */
const lidStroke = (u: number): [number, number] => [0.06 + 0.88 * u, 0.35 + 0.45 * Math.sin(Math.PI * u)];

describe.skipIf(!!skip)('drawing window zoom', () => {
  let app: OpenApp;
  let page: Page;
  const api = <T>(fn: string, ...args: unknown[]): Promise<T> =>
    page.evaluate(({ fn, args }) => (window as any).sketchExpress[fn](...args), { fn, args }) as Promise<T>;
  const canvas = async (id: string) => (await api<CanvasInfo[]>('getCanvases')).find((c) => c.id === id)!;
  const view = () => api<View>('getDrawingView');
  let lidId = '';
  let restRect: Rect;
  let drawnAtZoom1: Joints;

  beforeAll(async () => {
    app = await openApp();
    page = app.page;
    const canvases = await api<CanvasInfo[]>('getCanvases');
    lidId = canvases.find((c) => /upper.?lid.?l|lid.?upper.?l/i.test(c.id))?.id ?? '';
    expect(lidId, `a left upper lid canvas among ${canvases.map((c) => c.id).join(', ')}`).not.toBe('');
  });

  afterAll(async () => {
    await app?.chrome.close();
    await app?.server.close();
  });

  it('starts showing the whole drawing window', async () => {
    const v = await view();
    expect(v.zoom).toBe(1);
    expect(v.following).toBe(false);
    expect(await page.getAttribute('#zoom-canvas', 'aria-pressed')).toBe('false');
    restRect = (await canvas(lidId)).rect;
    await drawStroke(page, { rect: restRect }, lidStroke);
    drawnAtZoom1 = await api<Joints>('getJointPositions');
    await page.click('#reset-face');
    await settle(page);
  });

  it('Z zooms to the selected canvas and a stroke there poses the face as at zoom 1', async () => {
    await page.selectOption('#canvas-select', lidId);
    await page.locator('#ink').focus();
    await page.keyboard.press('z');
    await settle(page);
    const v = await view();
    expect(v.following).toBe(true);
    expect(v.zoom).toBeGreaterThan(2.5);
    expect(await page.getAttribute('#zoom-canvas', 'aria-pressed')).toBe('true');
    const lid = (await canvas(lidId)).rect;
    expect(lid.width / restRect.width).toBeCloseTo(v.zoom, 6);
    // The canvas is shown whole, centred in the drawing window's frame.
    const frame = (await page.locator('#drawing-window').boundingBox())!;
    expect(lid.x).toBeGreaterThanOrEqual(frame.x - 1e-6);
    expect(lid.x + lid.width).toBeLessThanOrEqual(frame.x + frame.width + 1e-6);
    expect(Math.abs(lid.x + lid.width / 2 - (frame.x + frame.width / 2))).toBeLessThan(frame.width * 0.2);

    await drawStroke(page, { rect: lid }, lidStroke);
    const pose = await api<{ canvases: Record<string, { editPoints: [number, number][] }> }>('getPose');
    const ep = pose.canvases[lidId].editPoints;
    // First and last edit points are the stroke's ends, to the half pixel the zoomed canvas allows.
    const tol = 1 / lid.width;
    expect(Math.abs(ep[0][0] - lidStroke(0)[0])).toBeLessThan(tol);
    expect(Math.abs(ep[0][1] - lidStroke(0)[1])).toBeLessThan(tol);
    expect(Math.abs(ep[ep.length - 1][0] - lidStroke(1)[0])).toBeLessThan(tol);
    const joints = await api<Joints>('getJointPositions');
    let worst = 0;
    for (const [name, p] of Object.entries(drawnAtZoom1)) worst = Math.max(worst, Math.hypot(...p.map((x, i) => x - joints[name][i])));
    // At zoom 1 the mouse lands on whole CSS pixels of a ~60 px canvas: that rounding is all that differs.
    expect(worst).toBeLessThan(0.5e-3);
    await page.screenshot({ path: join(out, 'zoom-01-lid.png') });
  });

  it('renders the picture of the zoomed part at screen resolution', async () => {
    // Until then the whole face's picture is stretched (zoom × the frame wide, blurred); then one of
    // the part shown replaces it: as wide as the frame, with a pixel per screen pixel.
    await expect.poll(() => page.evaluate(() => {
      const img = document.getElementById('face-image') as HTMLCanvasElement;
      const frame = document.getElementById('drawing-window')!;
      return Math.abs(img.getBoundingClientRect().width / frame.clientWidth - 1);
    }), { message: 'the picture is re-rendered for the zoomed view', timeout: 5000 }).toBeLessThan(0.01);
    const pixels = await page.evaluate(() => (document.getElementById('face-image') as HTMLCanvasElement).width / document.getElementById('drawing-window')!.clientWidth);
    expect(pixels).toBeGreaterThan(0.95);
  });

  it('follows the selection to another canvas', async () => {
    const other = (await api<CanvasInfo[]>('getCanvases')).find((c) => /lower.?lip|lip.?lower/i.test(c.id))!;
    await page.selectOption('#canvas-select', other.id);
    await settle(page);
    const v = await view();
    expect(v.following).toBe(true);
    const r = (await canvas(other.id)).rect;
    const frame = (await page.locator('#drawing-window').boundingBox())!;
    expect(r.x).toBeGreaterThanOrEqual(frame.x - 1e-6);
    expect(r.x + r.width).toBeLessThanOrEqual(frame.x + frame.width + 1e-6);
    expect(r.y + r.height).toBeLessThanOrEqual(frame.y + frame.height + 1e-6);
  });

  it('the wheel zooms at the cursor; a right-button drag, or a drag from between the canvases, pans', async () => {
    await page.click('#zoom-canvas'); // show all
    await settle(page);
    expect((await view()).zoom).toBe(1);
    expect((await canvas(lidId)).rect).toEqual(restRect);
    // The lid's point under the cursor stays there while the wheel zooms in (mouse events land on whole pixels).
    const c0 = { x: Math.round(restRect.x + restRect.width / 2), y: Math.round(restRect.y + restRect.height / 2) };
    const f = { x: (c0.x - restRect.x) / restRect.width, y: (c0.y - restRect.y) / restRect.height };
    await page.mouse.move(c0.x, c0.y);
    await page.mouse.wheel(0, -300);
    await settle(page);
    const v = await view();
    expect(v.zoom).toBeGreaterThan(1.5);
    expect(v.following).toBe(false);
    const r = (await canvas(lidId)).rect;
    expect(r.x + f.x * r.width).toBeCloseTo(c0.x, 3);
    expect(r.y + f.y * r.height).toBeCloseTo(c0.y, 3);
    // Right-drag 30 px to the left: the picture follows the hand (unless an edge stops it).
    await page.mouse.down({ button: 'right' });
    await page.mouse.move(c0.x - 30, c0.y, { steps: 4 });
    await page.mouse.up({ button: 'right' });
    const moved = (await canvas(lidId)).rect;
    const after = await view();
    expect(after.zoom).toBeCloseTo(v.zoom, 9);
    expect(moved.x - r.x).toBeCloseTo(-30, 3);
    // The pan drew nothing: the lid still has the stroke drawn above, unchanged.
    const poseAfterPan = await api<{ canvases: Record<string, { editPoints: [number, number][] }> }>('getPose');
    expect(poseAfterPan.canvases[lidId].editPoints[0][0]).toBeCloseTo(lidStroke(0)[0], 1);
    // A left drag that starts between the canvases pans too (and draws nothing).
    const empty = await page.evaluate(() => {
      const f = document.getElementById('drawing-window')!.getBoundingClientRect();
      const cs = (window as any).sketchExpress.getCanvases() as { rect: { x: number; y: number; width: number; height: number } }[];
      for (let gy = 0.15; gy < 0.9; gy += 0.05) {
        for (let gx = 0.1; gx < 0.75; gx += 0.05) {
          const x = Math.round(f.left + gx * f.width);
          const y = Math.round(f.top + gy * f.height);
          if (!cs.some(({ rect: r }) => x >= r.x - 3 && x <= r.x + r.width + 3 && y >= r.y - 3 && y <= r.y + r.height + 3)) return { x, y };
        }
      }
      return null;
    });
    expect(empty, 'a point of the zoomed view outside every canvas').not.toBeNull();
    await page.mouse.move(empty!.x, empty!.y);
    await page.mouse.down();
    await page.mouse.move(empty!.x + 25, empty!.y, { steps: 4 });
    await page.mouse.up();
    expect((await canvas(lidId)).rect.x - moved.x).toBeCloseTo(25, 3);
    expect(await api<unknown>('getPose')).toEqual(poseAfterPan);
    await page.screenshot({ path: join(out, 'zoom-02-wheel.png') });
  });

  it('two fingers pinch and pan; the stroke the first finger began is taken back', async () => {
    if ((await view()).zoom > 1) await page.click('#zoom-canvas');
    await settle(page);
    expect((await view()).zoom).toBe(1);
    const cdp = await page.context().newCDPSession(page);
    await cdp.send('Emulation.setTouchEmulationEnabled', { enabled: true, maxTouchPoints: 5 });
    const nose = (await api<CanvasInfo[]>('getCanvases')).find((c) => /nose/i.test(c.id))!;
    const poseBefore = await api<unknown>('getPose');
    const jointsBefore = await api<Joints>('getJointPositions');
    const m = { x: Math.round(nose.rect.x + nose.rect.width / 2), y: Math.round(nose.rect.y + nose.rect.height / 2) };
    const f = { x: (m.x - nose.rect.x) / nose.rect.width, y: (m.y - nose.rect.y) / nose.rect.height };
    const touch = (type: 'touchStart' | 'touchMove' | 'touchEnd', points: [number, number][]) =>
      cdp.send('Input.dispatchTouchEvent', { type, touchPoints: points.map(([x, y], id) => ({ x, y, id })) });
    // One finger starts a stroke on the nose…
    await touch('touchStart', [[m.x - 20, m.y]]);
    await touch('touchMove', [[m.x - 16, m.y + 6]]);
    await touch('touchMove', [[m.x - 12, m.y + 9]]);
    // …a second lands: that was a pinch, not a stroke. The fingers spread to twice their distance, midpoint kept.
    await touch('touchStart', [[m.x - 12, m.y + 9], [m.x + 28, m.y + 9]]);
    const mid = { x: m.x + 8, y: m.y + 9 };
    for (let i = 1; i <= 5; i++) {
      const half = 20 * (1 + i / 5);
      await touch('touchMove', [[mid.x - half, mid.y], [mid.x + half, mid.y]]);
    }
    await touch('touchEnd', []);
    await settle(page);
    const v = await view();
    expect(v.zoom).toBeCloseTo(2, 1);
    expect(v.following).toBe(false);
    const r = (await canvas(nose.id)).rect;
    expect(r.width / nose.rect.width).toBeCloseTo(v.zoom, 6);
    // The point first under the fingers' midpoint is under it still.
    const fMid = { x: (mid.x - nose.rect.x) / nose.rect.width, y: (mid.y - nose.rect.y) / nose.rect.height };
    expect(Math.abs(r.x + fMid.x * r.width - mid.x)).toBeLessThan(1.5);
    expect(Math.abs(r.y + fMid.y * r.height - mid.y)).toBeLessThan(1.5);
    expect(f.x).toBeGreaterThan(0);
    // Nothing was drawn: the pose and the face are as before.
    expect(await api<unknown>('getPose')).toEqual(poseBefore);
    const jointsAfter = await api<Joints>('getJointPositions');
    for (const [name, p] of Object.entries(jointsBefore)) expect(jointsAfter[name]).toEqual(p);
    // One finger alone draws again (on the zoomed nose).
    const r2 = (await canvas(nose.id)).rect;
    await touch('touchStart', [[r2.x + r2.width * 0.1, r2.y + r2.height * 0.3]]);
    for (let i = 1; i <= 8; i++) await touch('touchMove', [[r2.x + r2.width * (0.1 + 0.1 * i), r2.y + r2.height * (0.3 + 0.04 * i)]]);
    await touch('touchEnd', []);
    const drawn = await api<{ canvases: Record<string, unknown> }>('getPose');
    expect(Object.keys(drawn.canvases)).toContain(nose.id);
    await cdp.send('Emulation.setTouchEmulationEnabled', { enabled: false });
    await page.screenshot({ path: join(out, 'zoom-03-pinch.png') });
  });

  it('the setup wizard shows the whole window and turns zoom off until it closes', async () => {
    await api('openSetup');
    await settle(page);
    expect((await view()).zoom).toBe(1);
    expect(await page.isDisabled('#zoom-canvas')).toBe(true);
    await page.locator('#ink').focus();
    await page.keyboard.press('z');
    expect((await view()).zoom).toBe(1);
    await api('closeSetup');
    await settle(page);
    expect(await page.isDisabled('#zoom-canvas')).toBe(false);
    expect(app.errors).toEqual([]);
  });

  it('the zoom comes back after a reload: following the selection, or the same view; a damaged one shows all', async () => {
    const reload = async () => {
      await api('save');
      await page.reload();
      await page.waitForFunction(() => (window as any).sketchExpress);
      await page.evaluate(async () => { await (window as any).sketchExpress.ready; });
      await settle(page);
    };
    await page.locator('#canvas-select').selectOption(lidId);
    await page.locator('#ink').focus();
    await page.keyboard.press('z');
    await settle(page);
    const focused = await view();
    expect(focused.following).toBe(true);
    await reload();
    const back = await view();
    expect(back.following).toBe(true);
    for (const k of ['x', 'y', 'width', 'height', 'zoom'] as const) expect(back[k], k).toBeCloseTo(focused[k], 6);
    expect(await page.locator('#zoom-canvas').textContent()).toBe('Show all');
    // Not following: a wheel zoom somewhere else, kept as it is.
    await page.click('#zoom-canvas'); // show all
    const host = (await page.locator('#drawing-window').boundingBox())!;
    await page.mouse.move(host.x + host.width * 0.4, host.y + host.height * 0.7);
    await page.mouse.wheel(0, -200);
    await settle(page);
    const wheeled = await view();
    expect(wheeled.following).toBe(false);
    expect(wheeled.zoom).toBeGreaterThan(1.2);
    await reload();
    const again = await view();
    expect(again.following).toBe(false);
    for (const k of ['x', 'y', 'width', 'height', 'zoom'] as const) expect(again[k], k).toBeCloseTo(wheeled[k], 6);
    // A view that is not one (a hand-edited or damaged record): the whole window, no error.
    // (Leave the app first: it saves on the way out.)
    await page.goto(app.server.url + 'not-the-app');
    await patchStored(page, 'session', { view: { x: 'left', y: 0, width: -5, height: 1 } });
    await page.goto(app.server.url);
    await page.waitForFunction(() => (window as any).sketchExpress);
    await page.evaluate(async () => { await (window as any).sketchExpress.ready; });
    expect(await view()).toMatchObject({ zoom: 1, following: false });
    expect((await api<{ kind: string }[]>('messages')).filter((m) => m.kind === 'error')).toEqual([]);
    expect(app.errors).toEqual([]);
  });
});
