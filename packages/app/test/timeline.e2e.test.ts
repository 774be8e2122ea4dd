// End-to-end: the timeline in headless chromium. Key, key, scrub, play, onion skin, undo, move,
// copy, export GLB (read back with three.js GLTFLoader + AnimationMixer and the Khronos
// validator), save/load the file, reload, a corrupt saved animation, a tablet.
// Screenshots of each step go to packages/app/test/output/timeline-*.png: look at them.
/// <reference path="../../cli/src/gltf-validator.d.ts" />
import { existsSync, mkdirSync, mkdtempSync, readFileSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import type { Browser, Page } from 'playwright-core';
import { NodeIO } from '@gltf-transform/core';
import type { SkinnedMesh } from 'three';
import { clipMorphWeights, clipWorldPositions, loadGltfInThree } from '../../three/test/support/play-gltf-clip.ts';
import { validateBytes } from 'gltf-validator';
import { ARKIT_SHAPES, parseAnimation, parseFaceCapture, parseSetup, sampleAnimation } from '@sketch-express/core';
// The CLI in-process, to check that the app's export is the file `sketch-express animate` writes.
import { main as cli } from '../../cli/src/main.ts';
import { FIXTURES } from '../../cli/test/fixtures.ts';
import { readModelBytes } from '../../cli/src/model/read-model.ts';
import { drawStroke } from './page-strokes.ts';
import { patchStored } from './stored-record.ts';
import { makeWav, toneBurst } from './make-wav.ts';
import { concat, PETERSON_BARNEY, synthNoise, synthVowel } from '../../core/test/synth-speech.ts';
// @ts-expect-error -- plain JS helper shared with the benchmark
import { characterSource, chromiumAvailable, launchBrowser, startApp } from '../scripts/harness.js';

type Vec3 = [number, number, number];
type Joints = Record<string, Vec3>;
interface CanvasInfo { id: string; label: string; rect: { x: number; y: number; width: number; height: number }; jointNames: string[] }
interface AnimationJson { name: string; fps: number; interpolation: string; keys: { time: number; pose: { name: string; canvases: Record<string, unknown> } }[] }

const source = characterSource() as { query: string; dev: boolean } | null;
const skip = !chromiumAvailable() ? 'no /usr/bin/chromium (apt-get install -y chromium)' : !source ? 'no characters: neither assets/characters/index.json nor the shared MakeHuman fixture' : '';
if (skip) console.warn(`timeline e2e tests skipped: ${skip}`);

const out = join(import.meta.dirname, 'output');
mkdirSync(out, { recursive: true });

const dist = (a: Vec3, b: Vec3) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
function maxError(a: Record<string, ArrayLike<number>>, b: Record<string, ArrayLike<number>>, joints: string[]): number {
  return worstJoint(a, b, joints).error;
}
function worstJoint(a: Record<string, ArrayLike<number>>, b: Record<string, ArrayLike<number>>, joints: string[]): { error: number; joint: string } {
  let worst = { error: 0, joint: '' };
  for (const j of joints) for (let k = 0; k < 3; k++) if (Math.abs(a[j][k] - b[j][k]) > worst.error) worst = { error: Math.abs(a[j][k] - b[j][k]), joint: j };
  return worst;
}

const repo = resolve(import.meta.dirname, '..', '..', '..');
const ROCKETBOX = join(FIXTURES, 'Male_Adult_08.glb');

describe.skipIf(!!skip)('timeline end to end', () => {
  let server: { url: string; close(): Promise<void> };
  let chrome: { browser: Browser; close(): Promise<void> };
  let page: Page;
  let upper: CanvasInfo;
  let characters: string[];
  let rest: Joints;
  let mainName: string;
  /** Main and every retargeting character, per key. */
  const keyA: Record<string, Joints> = {};
  const keyB: Record<string, Joints> = {};
  const errors: string[] = [];

  const api = <T>(fn: string, ...args: unknown[]): Promise<T> =>
    page.evaluate(({ fn, args }) => (window as any).sketchExpress[fn](...args), { fn, args }) as Promise<T>;
  const shot = (name: string, p = page) => p.screenshot({ path: join(out, `timeline-${name}.png`) });
  const open = async (p = page) => {
    await p.goto(server.url + source!.query);
    await p.waitForFunction(() => (window as any).sketchExpress);
    await p.evaluate(async () => { await (window as any).sketchExpress.ready; await (window as any).sketchExpress.castReady; });
  };
  /** A fresh browser context (its own, empty IndexedDB) with the app open; `papi` calls its test API, `errors` collects its page errors. */
  const fresh = async (options: Parameters<Browser['newContext']>[0] = { viewport: { width: 1280, height: 720 } }) => {
    const context = await chrome.browser.newContext(options);
    const p = await context.newPage();
    const errors: string[] = [];
    p.on('pageerror', (e) => errors.push(e.message));
    await open(p);
    const papi = <T>(fn: string, ...args: unknown[]) => p.evaluate(({ fn, args }) => (window as any).sketchExpress[fn](...args), { fn, args }) as Promise<T>;
    return { context, p, papi, errors };
  };
  /** The bytes behind a URL of the page (an exported GLB's Blob URL). */
  const pageBytes = async (p: Page, url: string) => new Uint8Array(Buffer.from(await p.evaluate(async (u) => {
    const buf = new Uint8Array(await (await fetch(u)).arrayBuffer());
    let t = '';
    for (let i = 0; i < buf.length; i += 0x8000) t += String.fromCharCode(...buf.subarray(i, i + 0x8000));
    return btoa(t);
  }, url), 'base64'));
  const corner = () => upper.jointNames[upper.jointNames.length - 1];
  const keyTimes = async () => (await api<AnimationJson>('getAnimation')).keys.map((k) => k.time);
  const allJoints = async () => {
    const j: Record<string, Joints> = { main: await api<Joints>('getJointPositions') };
    for (const n of characters) j[n] = await api<Joints>('getJointPositions', n);
    return j;
  };
  /** Draws on the upper lip with the mouse: v(u) gives the height (0 top … 1 bottom) along the stroke. */
  const draw = async (v: (u: number) => number) => {
    const { x, y, width: w, height: h } = upper.rect;
    const pts = Array.from({ length: 31 }, (_, i) => [x + w * (0.04 + 0.92 * (i / 30)), y + h * v(i / 30)] as const);
    await page.mouse.move(pts[0][0], pts[0][1]);
    await page.mouse.down();
    for (const [px, py] of pts.slice(1)) await page.mouse.move(px, py);
    await page.mouse.up();
  };

  beforeAll(async () => {
    server = await startApp({ dev: source!.dev });
    chrome = await launchBrowser();
    page = await chrome.browser.newPage({ viewport: { width: 1280, height: 720 }, acceptDownloads: true });
    page.on('pageerror', (e) => errors.push(e.message));
    await open();
    upper = (await api<CanvasInfo[]>('getCanvases')).find((c) => /upper.?lip/i.test(c.id))!;
    expect(upper, 'an upper-lip canvas').toBeTruthy();
    characters = await api<string[]>('getCharacters');
    rest = await api<Joints>('getJointPositions');
    mainName = await api<string>('getCharacter');
  });

  afterAll(async () => {
    await chrome?.close();
    await server?.close();
  });

  it('fits under the views at 1280×720 with every control labelled', async () => {
    await shot('01-start');
    const box = (sel: string) => page.locator(sel).boundingBox();
    const tl = (await box('#timeline'))!;
    expect(tl.y + tl.height, 'timeline bottom inside the window').toBeLessThanOrEqual(720);
    expect(tl.width).toBeGreaterThan(1000);
    for (const sel of ['#drawing-host', '#face-view']) {
      const b = (await box(sel))!;
      expect(b.height, `${sel} keeps its height`).toBeGreaterThan(300);
      expect(b.y + b.height).toBeLessThanOrEqual(tl.y);
    }
    for (const name of ['▶ Play', '+ Key', 'Copy', 'Paste', 'Delete', 'Save', 'Export GLB']) {
      await expect(page.getByRole('button', { name, exact: true }).count(), name).resolves.toBe(1);
    }
    expect(await page.getByRole('slider', { name: /Playhead/ }).count()).toBe(1);
    // the bar is one row (a wrapped bar shrinks the views above it): Play and Export on one line
    const [play, exp] = [(await box('#tl-play'))!, (await box('#tl-export'))!];
    expect(Math.abs(play.y - exp.y), 'the timeline bar on one row').toBeLessThan(4);
    expect(errors).toEqual([]);
  });

  it('keys a smile at 0 s and a frown at 1 s', async () => {
    await draw((u) => 0.12 + 0.62 * Math.sin(Math.PI * u)); // ∪: corners up
    keyA.main = await api<Joints>('getJointPositions');
    expect(keyA.main[corner()][1]).toBeGreaterThan(rest[corner()][1]);
    Object.assign(keyA, await allJoints());
    await page.getByRole('button', { name: '+ Key', exact: true }).click();
    expect(await keyTimes()).toEqual([0]);
    await shot('02-key-0');

    await api('setTime', 1);
    await draw((u) => 0.88 - 0.62 * Math.sin(Math.PI * u)); // ∩: corners down
    Object.assign(keyB, await allJoints());
    expect(keyB.main[corner()][1]).toBeLessThan(rest[corner()][1]);
    await api('setGaze', [0.6, 0]); // and the eyes look to the character's left at 1 s
    await page.keyboard.press('k'); // the keyboard way: K adds a key at the playhead
    expect(await keyTimes()).toEqual([0, 1]);
    expect(await page.locator('.tl-key').count()).toBe(2);
    await shot('03-key-1');
  });

  it('scrubbing: the key poses at the key times, the midpoint region at 0.5 s (linear), every character moves', async () => {
    const joints = Object.keys(keyA.main);
    await api('setTime', 0);
    const at0 = await allJoints();
    await api('setTime', 1);
    const at1 = await allJoints();
    for (const name of ['main', ...characters]) {
      expect(maxError(at0[name], keyA[name], joints), `${name} at 0 s = key 0`).toBeLessThan(1e-9);
      expect(maxError(at1[name], keyB[name], joints), `${name} at 1 s = key 1`).toBeLessThan(1e-9);
    }
    // Onion skin of the gaze: between the keys, the next key's gaze (0.6 to the character's left) is a ghost on the pad.
    await api('setTime', 0.5);
    await expect.poll(() => page.locator('.gaze-ghost.next').isVisible()).toBe(true);
    expect(await page.locator('.gaze-ghost.next').evaluate((e) => (e as HTMLElement).style.left)).toBe('80%');
    expect(await page.locator('.gaze-ghost.prev').isVisible()).toBe(false); // key 0 looks straight ahead
    expect((await api<{ gaze?: number[] }>('getPose')).gaze![0]).toBeCloseTo(0.3, 6); // and the eyes are half way
    // Scrub with the mouse on the track to about half way.
    const track = (await page.locator('#tl-track').boundingBox())!;
    const key0 = (await page.locator('.tl-key[data-time="0"]').boundingBox())!;
    const key1 = (await page.locator('.tl-key[data-time="1"]').boundingBox())!;
    const xMid = (key0.x + key0.width / 2 + key1.x + key1.width / 2) / 2;
    await page.mouse.move(xMid - 40, track.y + track.height / 2);
    await page.mouse.down();
    await page.mouse.move(xMid, track.y + track.height / 2, { steps: 4 });
    await page.mouse.up();
    expect(Math.abs((await api<number>('getTime')) - 0.5)).toBeLessThanOrEqual(1 / 30 + 1e-9);
    // A scrub that starts just right of the key at 0 s (at the track's left end) is a scrub: the
    // mouse's key handle is the diamond, not a finger-sized box; and a press on a key that
    // wobbles by 3 px is a tap (go there), not a move.
    const keyTimes = async () => (await api<{ keys: { time: number }[] }>('getAnimation')).keys.map((k) => k.time);
    const c0 = key0.x + key0.width / 2;
    expect(key0.width).toBeLessThanOrEqual(24);
    await page.mouse.move(c0 + 14, track.y + track.height / 2);
    await page.mouse.down();
    await page.mouse.move(xMid, track.y + track.height / 2, { steps: 4 });
    await page.mouse.up();
    expect(await keyTimes()).toEqual([0, 1]);
    expect(Math.abs((await api<number>('getTime')) - 0.5)).toBeLessThanOrEqual(1 / 30 + 1e-9);
    // (on a minute-long track 3 px are several frames)
    await page.fill('#tl-length', '60');
    await page.press('#tl-length', 'Enter');
    const far = (await page.locator('.tl-key[data-time="1"]').boundingBox())!;
    const c1 = far.x + far.width / 2;
    await page.mouse.move(c1, far.y + far.height / 2);
    await page.mouse.down();
    await page.mouse.move(c1 + 3, far.y + far.height / 2, { steps: 2 });
    await page.mouse.up();
    expect(await keyTimes()).toEqual([0, 1]);
    expect(await api<number>('getTime')).toBe(1);
    // not shorter than the last key (1 s): the field shows the length kept, and says why
    await page.fill('#tl-length', '0.5');
    await page.press('#tl-length', 'Enter');
    expect(await page.inputValue('#tl-length')).toBe('1');
    expect((await api<{ text: string }[]>('messages')).some((m) => m.text === 'The timeline runs to 1.00 s, its last key: it cannot be shorter.')).toBe(true);
    await page.fill('#tl-length', '2');
    await page.press('#tl-length', 'Enter');
    expect(await page.inputValue('#tl-length')).toBe('2');
    await api('setTime', 0.5);
    const mid = await allJoints();
    const j = corner();
    const a = keyA.main[j];
    const b = keyB.main[j];
    const m = mid.main[j];
    const centre: Vec3 = [(a[0] + b[0]) / 2, (a[1] + b[1]) / 2, (a[2] + b[2]) / 2];
    console.log(`mouth corner ${j}: key 0 y=${a[1].toFixed(5)}, key 1 y=${b[1].toFixed(5)}, 0.5 s y=${m[1].toFixed(5)}; ` +
      `off the midpoint by ${(dist(m, centre) / dist(a, b) * 100).toFixed(1)}% of the key distance (z tangent)`);
    expect(m[1]).toBeLessThan(Math.max(a[1], b[1]));
    expect(m[1]).toBeGreaterThan(Math.min(a[1], b[1]));
    expect(dist(m, centre)).toBeLessThan(0.25 * dist(a, b));
    for (const name of characters) {
      expect(dist(mid[name][j], keyA[name][j]), `${name} moved from key 0`).toBeGreaterThan(0.1 * dist(keyA[name][j], keyB[name][j]));
      expect(dist(mid[name][j], keyB[name][j]), `${name} moved from key 1`).toBeGreaterThan(0.1 * dist(keyA[name][j], keyB[name][j]));
    }
    // Onion skin: at 0.5 s the smile (previous key, red) and the frown (next key, green) show as ghosts.
    const ghost = await page.evaluate(() => {
      const c = document.getElementById('onion') as HTMLCanvasElement;
      const d = c.getContext('2d')!.getImageData(0, 0, c.width, c.height).data;
      let red = 0; let green = 0;
      for (let i = 0; i < d.length; i += 4) { if (d[i + 3] > 60 && d[i] > 150 && d[i + 1] < 90) red++; if (d[i + 3] > 60 && d[i + 1] > 120 && d[i] < 60) green++; }
      return { red, green };
    });
    expect(ghost.red).toBeGreaterThan(50);
    expect(ghost.green).toBeGreaterThan(50);
    await shot('04-scrub-midpoint-onion');
  });

  it('Stepped (blocking): key 0 holds on every character until key 1, then key 1; one undo step back to Linear', async () => {
    const joints = Object.keys(keyA.main);
    await page.selectOption('#tl-interpolation', 'step');
    expect((await api<AnimationJson>('getAnimation')).interpolation).toBe('step');
    for (const t of [0.25, 0.5, 29 / 30]) {
      await api('setTime', t);
      const at = await allJoints();
      for (const name of ['main', ...characters]) expect(maxError(at[name], keyA[name], joints), `${name} at ${t} s holds key 0`).toBeLessThan(1e-9);
      expect((await api<{ gaze?: number[] }>('getPose')).gaze ?? [0, 0], 'the gaze holds too').toEqual([0, 0]);
    }
    await api('setTime', 1);
    const at1 = await allJoints();
    for (const name of ['main', ...characters]) expect(maxError(at1[name], keyB[name], joints), `${name} at 1 s = key 1`).toBeLessThan(1e-9);
    await api('undo');
    expect((await api<AnimationJson>('getAnimation')).interpolation).toBe('linear');
    expect(await page.locator('#tl-interpolation').inputValue()).toBe('linear');
  });

  it('plays and pauses with Space, looping; the face and the retargeting view move', async () => {
    await api('setTime', 0);
    await page.evaluate(() => (document.activeElement as HTMLElement | null)?.blur()); // Space must work with no control focused
    await page.keyboard.press('Space');
    expect(await api<boolean>('isPlaying')).toBe(true);
    const seen = new Set<string>();
    const seenTarget = new Set<string>();
    for (let i = 0; i < 8; i++) {
      await page.waitForTimeout(150);
      seen.add((await api<Joints>('getJointPositions'))[corner()][1].toFixed(6));
      seenTarget.add((await api<Joints>('getJointPositions', characters[0]))[corner()][1].toFixed(6));
      if (i === 3) await shot('05-playing');
    }
    expect(seen.size).toBeGreaterThan(2);
    expect(seenTarget.size).toBeGreaterThan(2);
    await page.keyboard.press('Space');
    expect(await api<boolean>('isPlaying')).toBe(false);
    const t = await api<number>('getTime');
    await page.waitForTimeout(200);
    expect(await api<number>('getTime')).toBe(t);
  });

  it('selects, deletes, undoes, moves and copies keys', async () => {
    // Tap the key at 1 s: it is selected and the playhead goes there.
    await page.locator('.tl-key[data-time="1"]').click();
    expect(await api<number>('getTime')).toBe(1);
    await page.getByRole('button', { name: 'Delete', exact: true }).click();
    expect(await keyTimes()).toEqual([0]);
    await expect.poll(() => page.locator('#status').textContent()).toMatch(/Deleted the key at 1\.00 s \(Undo brings it back\)/);
    await page.getByRole('button', { name: /Undo/ }).click();
    expect(await keyTimes()).toEqual([0, 1]);
    expect(await page.locator('#status').textContent(), 'the note offering Undo goes once Undo is done').not.toMatch(/Undo brings it back/);
    await page.keyboard.press('Control+Shift+Z');
    expect(await keyTimes()).toEqual([0]);
    await page.keyboard.press('Control+Z');
    expect(await keyTimes()).toEqual([0, 1]);

    // Drag the key at 1 s to about 1.5 s.
    const k1 = (await page.locator('.tl-key[data-time="1"]').boundingBox())!;
    const k0 = (await page.locator('.tl-key[data-time="0"]').boundingBox())!;
    const pxPerSec = k1.x - k0.x;
    await page.mouse.move(k1.x + k1.width / 2, k1.y + k1.height / 2);
    await page.mouse.down();
    await page.mouse.move(k1.x + k1.width / 2 + pxPerSec * 0.5, k1.y + k1.height / 2, { steps: 6 });
    await shot('06-dragging-key');
    await page.mouse.up();
    const moved = await keyTimes();
    expect(moved.length).toBe(2);
    expect(Math.abs(moved[1] - 1.5)).toBeLessThanOrEqual(2 / 30);
    await api('undo');
    expect(await keyTimes()).toEqual([0, 1]);

    // Keyboard on a focused key: → moves it one frame, Delete removes it (not the canvas stroke).
    await page.locator('.tl-key[data-time="1"]').focus();
    await page.keyboard.press('ArrowRight');
    expect((await keyTimes())[1]).toBeCloseTo(1 + 1 / 30, 6);
    await page.keyboard.press('Delete');
    expect(await keyTimes()).toEqual([0]);
    expect(Object.keys((await api<{ canvases: object }>('getPose')).canvases).length).toBeGreaterThan(0);
    await api('undo');
    await api('undo');
    expect(await keyTimes()).toEqual([0, 1]);

    // Copy the smile to 2 s: a smile–frown–smile animation.
    await page.locator('.tl-key[data-time="0"]').click();
    await page.getByRole('button', { name: 'Copy', exact: true }).click();
    await api('setTime', 2);
    await page.getByRole('button', { name: 'Paste', exact: true }).click();
    expect(await keyTimes()).toEqual([0, 1, 2]);
    expect(maxError(await api<Joints>('getJointPositions'), keyA.main, Object.keys(keyA.main))).toBeLessThan(1e-9);
    await shot('07-pasted');
    await api('undo');
    expect(await keyTimes()).toEqual([0, 1]);
  });

  it('a key nudged with the arrows stops a frame short of the next key (it replaced it); a list chosen from with the pointer leaves Space to Play', async () => {
    const { context, p, papi } = await fresh();
    try {
      const times = async () => (await papi<AnimationJson>('getAnimation')).keys.map((k) => k.time);
      await papi('addKey', 0);
      await papi('addKey', 1);
      expect(await times()).toEqual([0, 1]);
      await p.locator('.tl-key[data-time="1"]').focus();
      for (let i = 0; i < 4; i++) await p.keyboard.press('Shift+ArrowLeft');
      expect(await times()).toEqual([0, 0.033333]);
      await expect.poll(() => p.locator('#status').textContent()).toMatch(/The key at 0\.00 s is the next frame: the arrows stop there/);
      for (let i = 0; i < 3; i++) await papi('undo');
      expect(await times()).toEqual([0, 1]);
      // (a press and the focus, as a click gives them: a real click opens the list's popup)
      await p.locator('#tl-fps').dispatchEvent('pointerdown');
      await p.locator('#tl-fps').focus();
      await p.keyboard.press('Space');
      expect(await papi<boolean>('isPlaying'), 'Space on the clicked frame-rate list plays').toBe(true);
      await p.keyboard.press('Space');
      expect(await papi<boolean>('isPlaying')).toBe(false);
      await papi('setTime', 0.5);
      await p.keyboard.press('k');
      expect(await times(), 'K keys').toEqual([0, 0.5, 1]);
      expect((await papi<{ fps: number }>('getAnimation')).fps, 'the list is left as it was').toBe(30);
    } finally {
      await context.close();
    }
  });

  it('paste over a key says it replaced it (one undo step); deleting the key under the playhead shows the animation without it; a new frame rate undoes to the keys\' own times', async () => {
    expect(await keyTimes()).toEqual([0, 1]);
    const messages = async () => (await api<{ kind: string; text: string }[]>('messages')).map((m) => m.text).join('\n');
    // Paste the smile over the frown at 1 s (the face shows the frown, keyed): replaced, no "not keyed" note
    await page.locator('.tl-key[data-time="0"]').click();
    await page.getByRole('button', { name: 'Copy', exact: true }).click();
    await api('setTime', 1);
    await page.getByRole('button', { name: 'Paste', exact: true }).click();
    expect(await messages()).toMatch(/Replaced the key at 1\.00 s with the copied one/);
    expect(await messages()).not.toMatch(/was not keyed/);
    expect(maxError(await api<Joints>('getJointPositions'), keyA.main, Object.keys(keyA.main))).toBeLessThan(1e-9);
    await api('undo');
    expect(await keyTimes()).toEqual([0, 1]);
    expect(maxError(await api<Joints>('getJointPositions'), keyB.main, Object.keys(keyB.main)), 'one undo: the frown key and face back').toBeLessThan(1e-9);

    // A key at 0.5 s of another face, selected and deleted: the face is the animation's at 0.5 s without it
    await api('setTime', 0.7);
    await api('applyStarterPose', 'surprise');
    await page.keyboard.press('k');
    expect(await keyTimes()).toEqual([0, 0.7, 1]);
    const surprise = await api<Joints>('getJointPositions');
    await page.locator('.tl-key[data-time="0.7"]').click();
    await page.getByRole('button', { name: 'Delete', exact: true }).click();
    expect(await keyTimes()).toEqual([0, 1]);
    const after = await api<Joints>('getJointPositions');
    await api('setTime', 0);
    await api('setTime', 0.7);
    const animated = await api<Joints>('getJointPositions');
    expect(maxError(after, animated, Object.keys(animated))).toBeLessThan(1e-9);
    expect(maxError(after, surprise, Object.keys(surprise)), 'no longer the deleted key\'s face').toBeGreaterThan(1e-3);
    await api('undo');
    expect(await keyTimes()).toEqual([0, 0.7, 1]);

    // 12 fps puts 0.7 s on frame 8 (0.666667 s); Undo puts it back at 0.7 s, and Redo at 0.666667 s again
    await page.selectOption('#tl-fps', '12');
    expect(await keyTimes()).toEqual([0, 0.666667, 1]);
    await api('undo');
    expect(await keyTimes()).toEqual([0, 0.7, 1]);
    expect(await page.locator('#tl-fps').inputValue()).toBe('30');
    await api('redo');
    expect(await keyTimes()).toEqual([0, 0.666667, 1]);
    await api('undo');
    await api('undo'); // the key at 0.7 s
    expect(await keyTimes()).toEqual([0, 1]);
    // and the surprise applied at 0.7 s: the session as the test found it (an unkeyed drawing left
    // there would be replaced, and said so, by the next test's scrubbing, and hold an undo step)
    await api('undo');
    expect(await keyTimes()).toEqual([0, 1]);
    await api('setTime', 1);
    expect(maxError(await api<Joints>('getJointPositions'), keyB.main, Object.keys(keyB.main))).toBeLessThan(1e-9);
  });

  it('exports the character as GLB: a named clip that plays the key poses in three.js, blendshapes per key, 0 validator errors', async () => {
    const r = await api<{ url: string; byteLength: number; clip: string; fps: number; samples: number; channels: string[]; morphTargets: string[] }>('exportGlb', { blendshapes: 'keys' });
    expect(r.byteLength).toBeGreaterThan(1000);
    expect(r.fps).toBe(30);
    expect(r.samples).toBe(31);
    expect(r.channels.length).toBeGreaterThan(0);
    expect(r.morphTargets.length).toBe(2);
    const b64 = await page.evaluate(async (url) => {
      const buf = new Uint8Array(await (await fetch(url)).arrayBuffer());
      let s = '';
      for (let i = 0; i < buf.length; i += 0x8000) s += String.fromCharCode(...buf.subarray(i, i + 0x8000));
      return btoa(s);
    }, r.url);
    const bytes = new Uint8Array(Buffer.from(b64, 'base64'));
    expect(bytes.byteLength).toBe(r.byteLength);

    const report = await validateBytes(bytes, { maxIssues: 20 });
    console.log(`exported GLB: ${(bytes.byteLength / 1048576).toFixed(2)} MB, clip "${r.clip}", ${r.samples} samples, ${r.channels.length} channels, ` +
      `morph targets ${r.morphTargets.join(', ')}; validator: ${report.issues.numErrors} errors, ${report.issues.numWarnings} warnings`);
    expect(report.issues.numErrors).toBe(0);

    const gltf = await loadGltfInThree(bytes);
    const clip = gltf.animations.find((a) => a.name === r.clip)!;
    expect(clip, `clip "${r.clip}" in ${gltf.animations.map((a) => a.name).join(', ')}`).toBeTruthy();
    expect(clip.duration).toBeCloseTo(1, 5);
    const joints = Object.keys(keyA.main);
    const world = (t: number) => clipWorldPositions(gltf, clip, t, joints);
    const e0 = maxError(world(0), keyA.main, joints);

    const e1 = maxError(world(1), keyB.main, joints);
    console.log(`three.js AnimationMixer vs the app's key poses: max |error| ${e0.toExponential(2)} m at 0 s, ${e1.toExponential(2)} m at 1 s`);
    expect(e0).toBeLessThan(1e-5);
    expect(e1).toBeLessThan(1e-5);
    // The gaze of the 1 s key plays on the eyes' blendshapes: straight ahead at 0 s, 0.6 at 1 s.
    expect(r.channels).toEqual(expect.arrayContaining(['eye.L.weights', 'eye.R.weights']));
    expect(clipMorphWeights(gltf, clip, 0, 'eye.L').eyeLookOutLeft).toBeCloseTo(0, 6);
    expect(clipMorphWeights(gltf, clip, 1, 'eye.L').eyeLookOutLeft).toBeCloseTo(0.6, 6);
    expect(clipMorphWeights(gltf, clip, 0.5, 'eye.R').eyeLookInRight).toBeCloseTo(0.3, 3);
    let skin: SkinnedMesh | null = null;
    gltf.scene.traverse((o) => { if ((o as SkinnedMesh).morphTargetDictionary && Object.keys((o as SkinnedMesh).morphTargetDictionary!).length) skin ??= o as SkinnedMesh; });
    expect(skin, 'a mesh with morph targets').toBeTruthy();
    for (const n of r.morphTargets) expect(Object.keys(skin!.morphTargetDictionary!)).toContain(n);

    // The same animation through `sketch-express animate`: the same clip, channel for channel.
    const entries = JSON.parse(readFileSync(join(repo, 'assets', 'characters', 'index.json'), 'utf8')) as { name: string; model: string; setup: string }[];
    const entry = entries.find((e) => e.name === mainName);
    if (entry && !source!.dev) {
      const dir = mkdtempSync(join(tmpdir(), 'sketch-express-timeline-'));
      writeFileSync(join(dir, 'animation.json'), JSON.stringify(await api('getAnimation')));
      let log = '';
      const code = await cli(['animate', '--model', entry.model, '--setup', entry.setup, '--animation', join(dir, 'animation.json'), '--blendshapes', 'keys', '--out', join(dir, 'cli.glb'), '--json'],
        { stdout: (t: string) => { log += t; }, stderr: (t: string) => { log += t; }, cwd: repo });
      expect(code, log).toBe(0);
      const report = JSON.parse(log.trim().split('\n').pop()!);
      expect(report.clip).toBe(r.clip);
      expect(report.samples).toBe(r.samples);
      expect(report.morphTargets).toEqual(r.morphTargets);
      const cliGltf = await loadGltfInThree(new Uint8Array(readFileSync(join(dir, 'cli.glb'))));
      const cliClip = cliGltf.animations.find((a) => a.name === report.clip)!;
      expect(cliClip.tracks.map((t) => t.name).sort()).toEqual(clip.tracks.map((t) => t.name).sort());
      let worst = 0;
      for (const t of [0, 0.25, 0.5, 0.75, 1]) worst = Math.max(worst, maxError(clipWorldPositions(cliGltf, cliClip, t, joints), world(t), joints));
      console.log(`app export vs sketch-express animate on ${entry.model}: ${cliClip.tracks.length} tracks each, max |joint difference| ${worst.toExponential(2)} m over 0…1 s`);
      expect(worst).toBeLessThan(1e-5);
    }
    // The button path downloads a file too.
    const [download] = await Promise.all([page.waitForEvent('download'), page.getByRole('button', { name: 'Export GLB', exact: true }).click()]);
    expect(download.suggestedFilename()).toMatch(/\.glb$/);
    expect(readFileSync((await download.path())!).byteLength).toBeGreaterThan(1000);
    await shot('08-exported');
  });

  it.skipIf(!!source?.dev)('with no keys, Export GLB writes the character posed as now: the file `solve --out` writes for that pose', async () => {
    const { context, p, papi, errors: perrors } = await fresh();
    try {
      const lip = (await papi<CanvasInfo[]>('getCanvases')).find((c) => c.id === 'upperLip')!;
      await drawStroke(p, lip, (u) => [0.05 + 0.9 * u, 0.15 + 0.55 * Math.sin(Math.PI * u)]);
      await papi('setGaze', [0.5, 0.2]);
      expect((await papi<AnimationJson>('getAnimation')).keys).toEqual([]);
      expect(await p.isDisabled('#tl-export')).toBe(false);
      const fetchBytes = (url: string) => pageBytes(p, url);
      const r = await papi<{ url: string; still: boolean; channels: string[]; morphTargets: string[] }>('exportGlb', { blendshapes: 'none' });
      expect(r.still).toBe(true);
      expect(r.channels).toEqual(expect.arrayContaining(['lips.L', 'lips.R']));
      const bytes = await fetchBytes(r.url);
      expect((await validateBytes(bytes, { maxIssues: 20 })).issues.numErrors).toBe(0);
      // The oracle: the CLI solving the app's pose on the same model.
      const dir = mkdtempSync(join(tmpdir(), 'sketch-express-still-'));
      writeFileSync(join(dir, 'pose.json'), JSON.stringify(await papi('getPose')));
      const code = await cli(['solve', '--model', join(repo, 'assets/characters/ava.glb'), '--setup', join(repo, 'assets/setups/makehuman-face.xml'), '--pose', 'pose.json', '--out', 'cli.glb'], { stdout: () => {}, stderr: () => {}, cwd: dir });
      expect(code).toBe(0);
      const [app, byCli] = await Promise.all([readModelBytes(bytes, 'app.glb'), readModelBytes(new Uint8Array(readFileSync(join(dir, 'cli.glb'))), 'cli.glb')]);
      const shown = await papi<Joints>('getJointPositions');
      const names = Object.keys(shown);
      const joints = (m: typeof app) => Object.fromEntries(names.map((n) => [n, m.joints.get(n)!]));
      expect(maxError(joints(app), shown, names), 'the file is posed as the app shows it').toBeLessThan(1e-6);
      expect(maxError(joints(app), joints(byCli), names), 'and as the CLI writes it').toBeLessThan(1e-6);
      const eyeWeights = (m: typeof app) => m.document.getRoot().listMeshes().filter((k) => /^eye/.test(k.getName())).map((k) => k.getWeights());
      expect(eyeWeights(app)).toEqual(eyeWeights(byCli));
      expect(Math.max(...eyeWeights(app).flat()), 'the gaze is on the eye shapes').toBeGreaterThan(0.4);
      // At rest with the pose as one blendshape; "every key" asks for keys.
      const shape = await papi<{ url: string; still: boolean; morphTargets: string[] }>('exportGlb', { blendshapes: 'current' });
      expect(shape.morphTargets).toHaveLength(1);
      const rest = await readModelBytes(await fetchBytes(shape.url), 'shape.glb');
      const ava = await readModelBytes(new Uint8Array(readFileSync(join(repo, 'assets/characters/ava.glb'))), 'ava.glb');
      expect(maxError(Object.fromEntries(names.map((n) => [n, rest.joints.get(n)!])), Object.fromEntries(names.map((n) => [n, ava.joints.get(n)!])), names)).toBe(0);
      await expect(papi('exportGlb', { blendshapes: 'keys' })).rejects.toThrow(/no keys yet/);
      // The button: a download and a message that says what it is.
      const download = p.waitForEvent('download');
      await p.click('#tl-export');
      expect((await download).suggestedFilename()).toBe('Ava-pose.glb');
      await p.waitForFunction(() => (window as any).sketchExpress.messages().some((m: { text: string }) => /^Exported Ava posed as now/.test(m.text)));
      expect(perrors).toEqual([]);
    } finally {
      await context.close();
    }
  });

  it.skipIf(!!source?.dev)('+ my poses and + starters: one blendshape per pose, named after it, the same targets the CLI\'s `shapes` bakes', async () => {
    const { context, p, papi, errors: perrors } = await fresh();
    try {
      const lip = (await papi<CanvasInfo[]>('getCanvases')).find((c) => c.id === 'upperLip')!;
      await expect(papi('exportGlb', { blendshapes: 'library' })).rejects.toThrow(/the pose library is empty/);
      const dir = mkdtempSync(join(tmpdir(), 'sketch-express-shapes-'));
      const saved: string[] = [];
      for (const [name, v] of [['grin', 0.15], ['pout', 0.75]] as const) {
        await drawStroke(p, lip, (u) => [0.05 + 0.9 * u, v + (0.5 - v) * Math.sin(Math.PI * u)]);
        await p.fill('#pose-name', name);
        await p.click('#save-pose-form button[type="submit"]');
        writeFileSync(join(dir, `${name}.json`), JSON.stringify(await papi('getPose')));
        saved.unshift(name); // the library lists the newest first
      }
      const fetchBytes = (url: string) => pageBytes(p, url);
      const shown = await papi<Joints>('getJointPositions');
      const lib = await papi<{ url: string; still: boolean; morphTargets: string[] }>('exportGlb', { blendshapes: 'library' });
      expect(lib.still).toBe(true);
      expect(lib.morphTargets).toEqual(saved);
      expect(await papi<Joints>('getJointPositions'), 'the face is as it was after the export').toEqual(shown);
      const bytes = await fetchBytes(lib.url);
      expect((await validateBytes(bytes, { maxIssues: 20 })).issues.numErrors).toBe(0);
      // The oracle: the CLI baking the same pose files on the same model.
      const code = await cli(['shapes', '--model', join(repo, 'assets/characters/ava.glb'), '--setup', join(repo, 'assets/setups/makehuman-face.xml'), ...saved.map((n) => `${n}.json`), '--out', 'cli.glb'], { stdout: () => {}, stderr: () => {}, cwd: dir });
      expect(code).toBe(0);
      const targets = async (b: Uint8Array) => {
        const skin = (await new NodeIO().readBinary(b)).getRoot().listMeshes().find((m) => m.getName() === 'skin')!;
        const names = (skin.getExtras() as { targetNames: string[] }).targetNames;
        return Object.fromEntries(saved.map((n) => [n, Array.from(skin.listPrimitives()[0].listTargets()[names.indexOf(n)].getAttribute('POSITION')!.getArray()!) as number[]]));
      };
      const [a, b] = await Promise.all([targets(bytes), targets(new Uint8Array(readFileSync(join(dir, 'cli.glb'))))]);
      for (const n of saved) {
        expect(Math.max(...a[n]!.map((x) => Math.abs(x))), `${n} moves the skin`).toBeGreaterThan(1e-3);
        expect(Math.max(...a[n]!.map((x, i) => Math.abs(x - b[n]![i]))), n).toBeLessThan(1e-6);
      }
      // The starter set: 17 expressions and mouth shapes, by id.
      await papi('getStarterPoses');
      const starters = await papi<{ morphTargets: string[] }>('exportGlb', { blendshapes: 'starters' });
      expect(starters.morphTargets).toEqual((await papi<{ id: string }[]>('getStarterPoses')).map((s) => s.id));
      expect(starters.morphTargets).toContain('mouthMBP');
      // The select: a message that lists them.
      await p.selectOption('#tl-blendshapes', 'library');
      await p.click('#tl-export');
      await p.waitForFunction(() => (window as any).sketchExpress.messages().some((m: { text: string }) => /^Exported Ava at rest with the poses of your library as 2 blendshapes: pout, grin/.test(m.text)));
      expect(perrors).toEqual([]);
    } finally {
      await context.close();
    }
  });

  it.skipIf(!!source?.dev || !existsSync(ROCKETBOX))('keys on two rigs: the pose and the animation come along when the main character changes, a key made there joins it, and the animation saves, reloads and loads', async () => {
    const { context, p, papi, errors: perrors } = await fresh();
    type Msg = { kind: string; text: string };
    try {
      await p.setInputFiles('#import-model', ROCKETBOX);
      await expect.poll(() => papi<string>('getCharacter'), { timeout: 30_000 }).toBe('Male_Adult_08');
      await p.click('#wiz-done');
      await p.selectOption('#character', 'Ava');
      await expect.poll(() => papi<string>('getCharacter')).toBe('Ava');
      const lip = (await papi<{ id: string; rect: { x: number; y: number; width: number; height: number } }[]>('getCanvases')).find((c) => c.id === 'upperLip')!;
      await drawStroke(p, lip, (u) => [0.05 + 0.9 * u, 0.15 + 0.55 * Math.sin(Math.PI * u)]);
      await p.click('#tl-add');
      // Male_Adult_08 (another setup: 5 joints on its upper lip, Ava 7) shows the smile in its tile; made main, it keeps it
      const tile = await papi<Joints>('getJointPositions', 'Male_Adult_08');
      await p.selectOption('#character', 'Male_Adult_08');
      await expect.poll(() => papi<string>('getCharacter')).toBe('Male_Adult_08');
      const main = await papi<Joints>('getJointPositions');
      expect(maxError(main, tile, Object.keys(tile))).toBeLessThan(1e-6);
      const carried = await papi<{ canvases: Record<string, { editPoints: number[][] }> }>('getPose');
      expect(carried.canvases.upperLip.editPoints).toHaveLength(5);
      // the animation came along too (its key in this rig's terms, as the tile played it), and a key
      // on this rig at 1 s joins it as drawn
      await papi('setTime', 1);
      const lip2 = (await papi<{ id: string; rect: { x: number; y: number; width: number; height: number } }[]>('getCanvases')).find((c) => c.id === 'upperLip')!;
      await drawStroke(p, lip2, (u) => [0.05 + 0.9 * u, 0.7 - 0.5 * Math.sin(Math.PI * u)]);
      await p.click('#tl-add');
      const anim = await papi<AnimationJson>('getAnimation');
      expect(anim.keys.map((k) => k.time)).toEqual([0, 1]);
      expect(anim.keys.map((k) => (k.pose as { canvases: Record<string, { editPoints: unknown[] }> }).canvases.upperLip.editPoints.length)).toEqual([5, 5]);
      // played on this rig, the key at 1 s is the face just drawn, and the key at 0 s the smile its tile showed
      const drawn = await papi<Joints>('getJointPositions');
      await papi('setTime', 0);
      expect(maxError(await papi<Joints>('getJointPositions'), tile, Object.keys(tile))).toBeLessThan(1e-6);
      await papi('setTime', 1);
      expect(maxError(await papi<Joints>('getJointPositions'), drawn, Object.keys(drawn))).toBeLessThan(1e-9);
      // the file reads back, and a reload keeps the animation
      const [download] = await Promise.all([p.waitForEvent('download'), p.getByRole('button', { name: 'Save', exact: true }).click()]);
      expect(parseAnimation(readFileSync((await download.path())!, 'utf8'), download.suggestedFilename()).keys).toHaveLength(2);
      await papi('save');
      await p.reload();
      await p.waitForFunction(() => (window as any).sketchExpress);
      await p.evaluate(async () => { await (window as any).sketchExpress.ready; await (window as any).sketchExpress.castReady; });
      await expect.poll(() => papi<string>('getCharacter'), { timeout: 30_000 }).toBe('Male_Adult_08');
      expect((await papi<AnimationJson>('getAnimation')).keys.map((k) => k.time)).toEqual([0, 1]);
      expect((await papi<Msg[]>('messages')).filter((m) => m.kind === 'error').map((m) => m.text)).toEqual([]);
      expect(perrors).toEqual([]);
    } finally {
      await context.close();
    }
  });

  it.skipIf(!!source?.dev || !existsSync(ROCKETBOX))('+ ARKit 52 on an imported bone rig: the 52 face-tracking shapes, the same targets as `shapes --arkit`; refused on a character that has them', async () => {
    const { context, p, papi, errors: perrors } = await fresh();
    try {
      await expect(papi('exportGlb', { blendshapes: 'arkitShapes' })).rejects.toThrow(/Ava already has ARKit blendshapes \(52\)/);
      await p.setInputFiles('#import-model', ROCKETBOX);
      await expect.poll(() => papi<string>('getCharacter'), { timeout: 30_000 }).toBe('Male_Adult_08');
      await p.click('#wiz-done');
      const r = await papi<{ url: string; still: boolean; morphTargets: string[] }>('exportGlb', { blendshapes: 'arkitShapes' });
      expect(r.still).toBe(true);
      expect(r.morphTargets).toEqual([...ARKIT_SHAPES]);
      const bytes = await pageBytes(p, r.url);
      expect((await validateBytes(bytes, { maxIssues: 20 })).issues.numErrors).toBe(0);
      const dir = mkdtempSync(join(tmpdir(), 'sketch-express-arkit-'));
      writeFileSync(join(dir, 'rb.xml'), await papi<string>('getSetup'));
      const code = await cli(['shapes', '--model', ROCKETBOX, '--setup', 'rb.xml', '--arkit', '--transfer', '--out', 'cli.glb'], { stdout: () => {}, stderr: () => {}, cwd: dir });
      expect(code).toBe(0);
      const targets = async (b: Uint8Array) => {
        const mesh = (await new NodeIO().readBinary(b)).getRoot().listMeshes().find((m) => Array.isArray((m.getExtras() as { targetNames?: unknown }).targetNames))!;
        return mesh.listPrimitives().map((prim) => prim.listTargets().map((t) => Array.from(t.getAttribute('POSITION')!.getArray()!) as number[]));
      };
      const [a, b] = await Promise.all([targets(bytes), targets(new Uint8Array(readFileSync(join(dir, 'cli.glb'))))]);
      let worst = 0;
      let moved = 0;
      a.forEach((prim, i) => prim.forEach((t, k) => t.forEach((x, j) => { worst = Math.max(worst, Math.abs(x - b[i][k][j])); moved = Math.max(moved, Math.abs(x)); })));
      expect(moved).toBeGreaterThan(0.005);
      expect(worst).toBeLessThan(1e-6);
      expect(perrors).toEqual([]);
    } finally {
      await context.close();
    }
  });

  it('saves the animation file and loads it back (smooth), a broken file changes nothing', async () => {
    const [download] = await Promise.all([page.waitForEvent('download'), page.getByRole('button', { name: 'Save', exact: true }).click()]);
    const text = readFileSync((await download.path())!, 'utf8');
    const anim = parseAnimation(text, download.suggestedFilename());
    expect(anim.keys.map((k) => k.timeSec)).toEqual([0, 1]);
    expect(anim.fps).toBe(30);
    const json = JSON.parse(text);
    json.interpolation = 'smooth';
    json.keys.push({ time: 2, pose: json.keys[0].pose });
    await page.setInputFiles('#tl-upload', { name: 'talk.json', mimeType: 'application/json', buffer: Buffer.from(JSON.stringify(json)) });
    await page.waitForFunction(() => (window as any).sketchExpress.getAnimation().keys.length === 3);
    expect(await page.locator('#tl-interpolation').inputValue()).toBe('smooth');
    // a file without a name is named after itself (the clip too), as `sketch-express animate` names it
    expect(json.name ?? '').toBe('');
    expect(await page.locator('#tl-name').inputValue()).toBe('talk');
    await api('setTime', 1);
    expect(maxError(await api<Joints>('getJointPositions'), keyB.main, Object.keys(keyB.main))).toBeLessThan(1e-9);
    // Smooth (Catmull–Rom) over smile–frown–smile: the tangent at the frown is flat, so at 0.5 s the
    // strokes are 0.375·smile + 0.625·frown, where linear is half way.
    await api('setTime', 0.5);
    const j = corner();
    const f = ((await api<Joints>('getJointPositions'))[j][1] - keyA.main[j][1]) / (keyB.main[j][1] - keyA.main[j][1]);
    console.log(`smooth at 0.5 s: the mouth corner is ${(f * 100).toFixed(1)}% of the way from key 0 to key 1 (stroke space: 62.5%)`);
    expect(f).toBeGreaterThan(0.57);
    expect(f).toBeLessThan(0.68);
    await api('setTime', 1);
    await shot('09-loaded-smooth');
    await page.setInputFiles('#tl-upload', { name: 'broken.json', mimeType: 'application/json', buffer: Buffer.from('{"version": 1, "keys": [{"time": 1}, {"time": 0.5}]') });
    await page.waitForFunction(() => (window as any).sketchExpress.messages().some((m: any) => m.kind === 'error' && /broken\.json/.test(m.text)));
    expect((await api<AnimationJson>('getAnimation')).keys.length).toBe(3);
    await api('undo'); // back to the two linear keys
    const back = await api<AnimationJson>('getAnimation');
    expect(back.keys.length).toBe(2);
    expect(back.interpolation).toBe('linear');
  });

  it('loads a face capture (Live Link Face CSV): keys of curves, the jaw opens on every character; a broken capture changes nothing', async () => {
    const rows = ['Timecode,BlendShapeCount,JawOpen,MouthSmileLeft,MouthSmileRight,EyeLookOutLeft,EyeLookInRight,HeadYaw'];
    for (let f = 0; f <= 60; f++) {
      const jaw = Math.sin((Math.PI * f) / 60) ** 2; // open at 0.5 s, and a glance to the character's left
      rows.push(`09:30:0${Math.floor(f / 60)}:${String(f % 60).padStart(2, '0')}.000,61,${jaw.toFixed(4)},0,0,${(0.8 * jaw).toFixed(4)},${(0.8 * jaw).toFixed(4)},0`);
    }
    const rest = await api<Joints>('getJointPositions');
    let logBefore = (await api<unknown[]>('messages')).length;
    const takeFile = { name: 'take.csv', mimeType: 'text/csv', buffer: Buffer.from(rows.join('\n') + '\n') };
    // The capture dialog says what the file holds; Cancel changes nothing.
    const keysBefore = (await api<AnimationJson>('getAnimation')).keys.length;
    await page.setInputFiles('#tl-upload', takeFile);
    await expect.poll(() => page.locator('#capture-dialog').isVisible()).toBe(true);
    expect(await page.locator('#capture-about').textContent()).toBe('take.csv: 61 frames over 1.00 s at 60 fps, 5 blendshapes; keyed at 30 fps.');
    await shot('09a-capture-dialog');
    await page.click('#capture-cancel');
    expect((await api<AnimationJson>('getAnimation')).keys.length).toBe(keysBefore);
    // Fewer keys: only where the motion needs them (a hold, a ramp and a hold keep their corners).
    const hold = ['time,JawOpen', ...Array.from({ length: 61 }, (_, f) => `${(f / 60).toFixed(5)},${Math.min(1, Math.max(0, (f - 20) / 20)).toFixed(4)}`)];
    await page.setInputFiles('#tl-upload', { name: 'hold.csv', mimeType: 'text/csv', buffer: Buffer.from(hold.join('\n')) });
    await page.selectOption('#capture-keys', '0.002');
    await page.click('#capture-load');
    await expect.poll(async () => (await api<AnimationJson>('getAnimation')).keys.length).toBeGreaterThan(2);
    const fewer = (await api<AnimationJson>('getAnimation')).keys.length;
    expect(fewer).toBeLessThan(16); // 13 here: a linear weight ramp bends a little on the canvases (the Z-tangent correction)
    console.log(`a hold, a ramp and a hold (61 frames) keyed at 30 fps with "Fewer" (0.2 % of a canvas): ${fewer} keys instead of 31`);
    await api('undo');
    logBefore = (await api<unknown[]>('messages')).length;
    await page.setInputFiles('#tl-upload', takeFile);
    expect(await page.locator('#capture-keys').inputValue()).toBe('0.002'); // the dialog remembers the last choice
    await page.selectOption('#capture-keys', '0');
    await page.click('#capture-load');
    await page.waitForFunction((from) => (window as any).sketchExpress.messages().slice(from).some((m: any) => /^(Loaded|Could not load) .*take\.csv/.test(m.text)), logBefore);
    const infos = (await api<{ kind: string; text: string }[]>('messages')).filter((m) => m.kind === 'info').map((m) => m.text);
    expect(infos.at(-2)).toBe('Reading the face capture take.csv…');
    const info = infos.at(-1)!;
    expect(info).toMatch(/31 keys at 30 fps, read on Ava's blendshapes \(5 of the capture's 5\)/);
    const anim = await api<AnimationJson>('getAnimation');
    expect(anim.keys.length).toBe(31);
    await api('setTime', 0.5);
    const open = await api<Joints>('getJointPositions');
    // the eye columns became the keys' gaze: the eyes look to the character's left at 0.5 s
    expect((await api<Record<string, number>>('getGazeWeights')).eyeLookOutLeft).toBeCloseTo(0.8, 3);
    expect((await api<Record<string, number>>('getGazeWeights', 'Pip')).eyeLookInRight).toBeCloseTo(0.8, 3);
    expect(open['lip.B'][1] - rest['lip.B'][1]).toBeLessThan(-0.015);
    expect(open['jaw'][1] - rest['jaw'][1]).toBeLessThan(-0.01);
    for (const name of await api<string[]>('getCharacters')) {
      const other = await api<Joints>('getJointPositions', name);
      await api('setTime', 0);
      const otherRest = await api<Joints>('getJointPositions', name);
      await api('setTime', 0.5);
      expect(other['lip.B'][1] - otherRest['lip.B'][1], name).toBeLessThan(-0.008);
    }
    await shot('09b-capture-jaw-open');
    // And back out as ARKit weights: Export with "ARKit CSV" downloads a Live Link Face CSV in
    // which the jaw opens at 0.5 s and is closed at 0 s.
    await page.selectOption('#tl-blendshapes', 'arkit');
    expect(await page.locator('#tl-export').textContent()).toBe('Export CSV');
    const [csv] = await Promise.all([page.waitForEvent('download'), page.click('#tl-export')]);
    expect(csv.suggestedFilename()).toBe('take.csv');
    const back = parseFaceCapture(readFileSync((await csv.path())!, 'utf8'));
    expect(back.fps).toBe(30);
    const jawAt = (t: number) => back.weights[Math.round(t * 30) * back.shapes.length + back.shapes.indexOf('jawOpen')];
    expect(jawAt(0.5)).toBeGreaterThan(0.75);
    expect(jawAt(0)).toBeLessThan(0.05);
    expect((await api<{ kind: string; text: string }[]>('messages')).at(-1)!.text).toMatch(/^Exported the animation as ARKit blendshape weights \(Live Link Face CSV\): 31 frames at 30 fps, fitted on Ava's blendshapes; strongest jawOpen/);
    await page.selectOption('#tl-blendshapes', 'none');
    expect(await page.locator('#tl-export').textContent()).toBe('Export GLB');
    // 31 keys are one Tab stop; PageDown / PageUp move between them.
    expect(await page.locator('.tl-key[tabindex="0"]').count()).toBe(1);
    expect(await page.locator('.tl-key[tabindex="-1"]').count()).toBe(30);
    await page.locator('.tl-key[tabindex="0"]').focus();
    const focused = () => page.evaluate(() => Number((document.activeElement as HTMLElement).dataset.time));
    const from = await focused();
    await page.keyboard.press('PageDown');
    expect(await focused()).toBeCloseTo(from + 1 / 30, 5);
    expect(await page.locator('.tl-key[tabindex="0"]').getAttribute('data-time')).toBe(String(await focused()));
    await page.keyboard.press('PageUp');
    expect(await focused()).toBeCloseTo(from, 9);
    await page.setInputFiles('#tl-upload', { name: 'bad.csv', mimeType: 'text/csv', buffer: Buffer.from('Timecode,JawOpen\n00:00:00:00,0\n00:00:00:01,oops\n') });
    await page.waitForFunction(() => (window as any).sketchExpress.messages().some((m: any) => m.kind === 'error' && /bad\.csv/.test(m.text)));
    const err = (await api<{ kind: string; text: string }[]>('messages')).filter((m) => m.kind === 'error').at(-1)!.text;
    expect(err).toMatch(/Could not load bad\.csv: line 3: JawOpen "oops" is not a number\. Nothing was changed\./);
    expect((await api<AnimationJson>('getAnimation')).keys.length).toBe(31);
    await api('undo'); // back to the two keys
    expect((await api<AnimationJson>('getAnimation')).keys.length).toBe(2);
  });

  it('reload: the animation is still there, and the playhead where it was', async () => {
    await api('setTime', 0.5);
    await page.waitForTimeout(700); // the timeline's view settings are written 0.5 s after a change
    await api('save');
    await page.reload();
    await page.waitForFunction(() => (window as any).sketchExpress);
    await page.evaluate(async () => { await (window as any).sketchExpress.ready; await (window as any).sketchExpress.castReady; });
    await page.waitForFunction(() => (window as any).sketchExpress.getTime() === 0.5, null, { timeout: 5000 });
    const anim = await api<AnimationJson>('getAnimation');
    expect(anim.keys.map((k) => k.time)).toEqual([0, 1]);
    await api('setTime', 1);
    const w = worstJoint(await api<Joints>('getJointPositions'), keyB.main, Object.keys(keyB.main));
    expect(w.error, JSON.stringify(w)).toBeLessThan(1e-9);
    await api('setTime', 0.5);
    await shot('10-reloaded');
    expect(errors).toEqual([]);
  });

  it('a corrupt saved animation is reported and set aside; the strokes still load', async () => {
    await api('save');
    await page.goto(server.url + 'not-the-app');
    await page.evaluate(() => new Promise<void>((ok, fail) => {
      const req = indexedDB.open('sketch-express', 1);
      req.onsuccess = () => {
        const store = req.result.transaction('kv', 'readwrite').objectStore('kv');
        const get = store.get('session');
        get.onsuccess = () => {
          const s = get.result;
          s.doc.animation.keys[1].timeSec = -5;
          const put = store.put(s, 'session');
          put.onsuccess = () => { req.result.close(); ok(); };
          put.onerror = () => fail(put.error);
        };
      };
      req.onerror = () => fail(req.error);
    }));
    await open();
    const messages = await api<{ kind: string; text: string }[]>('messages');
    expect(messages.some((m) => m.kind === 'error' && /saved animation could not be read.*set aside.*corrupt-animation-/.test(m.text)), JSON.stringify(messages)).toBe(true);
    expect((await api<AnimationJson>('getAnimation')).keys).toEqual([]);
    expect(Object.keys((await api<{ canvases: object }>('getPose')).canvases).length).toBeGreaterThan(0);
    const aside = await page.evaluate(() => new Promise<string[]>((ok) => {
      const req = indexedDB.open('sketch-express', 1);
      req.onsuccess = () => { const k = req.result.transaction('kv').objectStore('kv').getAllKeys(); k.onsuccess = () => ok((k.result as string[]).filter((n) => n.startsWith('corrupt-animation-'))); };
    }));
    expect(aside.length).toBeGreaterThan(0);
    await shot('11-corrupt-animation');
  });

  it('between a stroke key and a neutral key every retargeting character fades to its own rest (= animate on that model)', async () => {
    // A fresh session: key 0 smiles on the upper lip, key 1 has no stroke there (neutral).
    const { context, p, papi } = await fresh();
    try {
      const index = JSON.parse(readFileSync(join(repo, 'assets/characters/index.json'), 'utf8')) as { name: string; model: string; setup: string }[];
      if (source!.dev || !index.length) return; // the oracle below needs the bundled cast
      const setupXml = readFileSync(join(repo, index[0].setup), 'utf8');
      const lip = parseSetup(setupXml).canvases.find((c) => c.id === upper.id)!;
      const editPoints = lip.jointNames.map((_, i, a) => { const u = i / (a.length - 1); return [u, 0.55 - 0.35 * (2 * u - 1) ** 2]; });
      const animation = { version: 1, fps: 2, interpolation: 'linear', keys: [
        { time: 0, pose: { version: 1, canvases: { [lip.id]: { editPoints, d: [lip.dx, lip.dy], z: lip.z } } } },
        { time: 1, pose: { version: 1, canvases: {} } },
      ] };
      await papi('loadAnimation', animation);
      await papi('setTime', 0.5);
      const tiles = await papi<string[]>('getCharacters');
      const { createModelSolver } = await import('@sketch-express/three/gltf');
      const { readModelBytes } = await import('../../cli/src/model/read-model.ts');
      for (const name of [await papi<string>('getCharacter'), ...tiles]) {
        const entry = index.find((e) => e.name === name)!;
        const model = await readModelBytes(new Uint8Array(readFileSync(join(repo, entry.model))), entry.model);
        const solver = createModelSolver(model, parseSetup(readFileSync(join(repo, entry.setup), 'utf8')));
        const samples = sampleAnimation(parseAnimation(animation), solver);
        const f = [...samples.timesSec].indexOf(0.5);
        const expected: Joints = {};
        samples.jointNames.forEach((j, k) => { expected[j] = [0, 1, 2].map((a) => samples.positions[3 * (f * samples.jointNames.length + k) + a]) as Vec3; });
        const got = await papi<Joints>('getJointPositions', name);
        const w = worstJoint(got, expected, lip.jointNames);
        expect(w.error, `${name} at 0.5 s, worst ${w.joint}`).toBeLessThan(1e-6);
      }
    } finally {
      await context.close();
    }
  });

  it('starter poses: a click poses every character as the engine solves the pose file; a mouth shape goes over the face drawn; keyed with K', async () => {
    const { context, p, papi } = await fresh();
    try {
      const starters = await papi<{ id: string; name: string; group: string; layer: boolean }[]>('getStarterPoses');
      const index = JSON.parse(readFileSync(join(repo, 'assets/poses/index.json'), 'utf8')) as { poses: { id: string; name: string; group: string; layer?: boolean; pose: string }[] };
      expect(starters).toEqual(index.poses.map((e) => ({ id: e.id, name: e.name, group: e.group, layer: e.layer === true })));
      expect(await p.locator('#starter-poses button[data-starter]').count()).toBe(index.poses.length);
      // The thumbnails show the current character: Ava's, then Pip's after the switch, and loaded (not a broken image).
      const thumb = () => p.locator('#starter-poses button[data-starter="smile"] img').evaluate((img: HTMLImageElement) => ({ src: img.src.split('/').pop(), loaded: img.complete && img.naturalWidth > 0 }));
      await p.locator('#starter-poses button[data-starter="smile"]').scrollIntoViewIfNeeded();
      await expect.poll(thumb).toEqual({ src: 'smile.jpg', loaded: true });
      await papi('setCharacter', 'Pip');
      await expect.poll(thumb).toEqual({ src: 'smile-pip.jpg', loaded: true });
      await p.screenshot({ path: join(out, 'timeline-starter-pip.png') });
      await papi('setCharacter', 'Ava');
      expect((await thumb()).src).toBe('smile.jpg');
      await p.click('#starter-poses button[data-starter="smile"]');
      const tiles = await papi<string[]>('getCharacters');
      const main = await papi<string>('getCharacter');
      const smiled: Record<string, Joints> = {};
      for (const n of [main, ...tiles]) smiled[n] = await papi<Joints>('getJointPositions', n === main ? undefined : n);
      // The oracle: the pose file solved by the engine on each character (what `solve --pose` gives).
      const cast = JSON.parse(readFileSync(join(repo, 'assets/characters/index.json'), 'utf8')) as { name: string; model: string; setup: string }[];
      if (!source!.dev) {
        const { createModelSolver } = await import('@sketch-express/three/gltf');
        const { readModelBytes } = await import('../../cli/src/model/read-model.ts');
        const { parsePose } = await import('@sketch-express/core');
        const pose = parsePose(readFileSync(join(repo, 'assets/poses/smile.json'), 'utf8'));
        for (const n of [main, ...tiles]) {
          const entry = cast.find((e) => e.name === n)!;
          const model = await readModelBytes(new Uint8Array(readFileSync(join(repo, entry.model))), entry.model);
          const solver = createModelSolver(model, parseSetup(readFileSync(join(repo, entry.setup), 'utf8')));
          solver.loadPose(pose, { transfer: true });
          solver.solve();
          const expected: Joints = {};
          solver.jointNames.forEach((j, k) => { expected[j] = [0, 1, 2].map((a) => solver.positions[3 * k + a]) as Vec3; });
          const w = worstJoint(smiled[n], expected, solver.jointNames as string[]);
          expect(w.error, `${n}: the starter smile as the engine solves it, worst ${w.joint}`).toBeLessThan(1e-6);
        }
      }
      const corner = upper.jointNames[upper.jointNames.length - 1];
      expect(smiled[main][corner][1] - rest[corner][1], 'the corner rises').toBeGreaterThan(0.004);

      // A mouth shape: only the lips and the jaw change; the smile's cheeks and lids stay.
      const smilePose = await papi<{ canvases: Record<string, unknown> }>('getPose');
      await p.locator('#starter-poses button[data-starter="mouthA"]').scrollIntoViewIfNeeded();
      await p.click('#starter-poses button[data-starter="mouthA"]');
      const ah = await papi<{ canvases: Record<string, unknown> }>('getPose');
      for (const id of Object.keys(smilePose.canvases)) if (!['upperLip', 'lowerLip', 'jaw'].includes(id)) expect(ah.canvases[id], id).toEqual(smilePose.canvases[id]);
      expect(Object.keys(ah.canvases)).toContain('jaw');
      const ahJoints = await papi<Joints>('getJointPositions');
      expect(ahJoints['jaw'][1] - rest['jaw'][1], 'the jaw opens').toBeLessThan(-0.012);
      expect(ahJoints['cheek.T.L'], 'the cheek keeps the smile').toEqual(smiled[main]['cheek.T.L']);
      await p.screenshot({ path: join(out, 'timeline-15-starter-poses.png') });
      // Key 3 is the third mouth shape (O), the same layer; Undo goes back to A.
      await p.evaluate(() => (document.activeElement as HTMLElement | null)?.blur());
      await p.keyboard.press('3');
      expect(Object.keys((await papi<{ canvases: Record<string, unknown> }>('getPose')).canvases).sort()).toEqual(Object.keys(ah.canvases).sort());
      expect((await papi<{ canvases: Record<string, unknown> }>('getPose')).canvases.upperLip).not.toEqual(ah.canvases.upperLip);
      expect(await p.getAttribute('#starter-poses button[data-starter="mouthO"]', 'aria-keyshortcuts')).toBe('3');
      await papi('undo');
      expect(await papi('getPose')).toMatchObject({ canvases: ah.canvases });
      // K keys it; one undo step takes the mouth shape back off.
      await p.keyboard.press('k');
      expect((await papi<AnimationJson>('getAnimation')).keys.map((k) => Object.keys(k.pose.canvases).length)).toEqual([Object.keys(ah.canvases).length]);
      await papi('undo'); // the key
      await papi('undo'); // the mouth shape
      expect(await papi('getPose')).toMatchObject({ canvases: smilePose.canvases });
      const messages = await papi<{ kind: string; text: string }[]>('messages');
      expect(messages.some((m) => m.text === 'Applied the starter pose "A · I (ah)" to the lips and jaw (K keys it).'), JSON.stringify(messages)).toBe(true);
    } finally {
      await context.close();
    }
  });

  it('a sound to animate to: its waveform under the keys, played as the clock, heard while scrubbing, kept over a reload', async () => {
    const { context, p, papi, errors: perrors } = await fresh();
    try {
      type Audio = { name: string; durationSec: number; playing: boolean; muted: boolean; heardSec: number | null; lastScrubSec: number | null } | null;
      const messages = () => papi<{ kind: string; text: string }[]>('messages');
      /** A record in IndexedDB: the sound's ('audio': bytes, and the start it was loaded with) or where it starts ('audio-start'). */
      const stored = (key: string) => p.evaluate((k) => new Promise<{ name?: string; startSec?: number; byteLength?: number; muted?: boolean } | null>((ok) => {
        const req = indexedDB.open('sketch-express', 1);
        req.onsuccess = () => {
          const g = req.result.transaction('kv').objectStore('kv').get(k);
          g.onsuccess = () => { req.result.close(); const r = g.result; ok(r ? { name: r.name, startSec: r.startSec, byteLength: r.bytes?.byteLength, muted: r.muted } : null); };
        };
      }), key);
      // A "line": silence, a tone from 0.8 s to 1.8 s, silence, 3 s in all (longer than the 2 s timeline).
      await p.setInputFiles('#tl-upload', { name: 'line01.wav', mimeType: 'audio/wav', buffer: toneBurst(3, 0.8, 1.8) });
      await p.waitForFunction(() => (window as any).sketchExpress.getAudio());
      const audio = (await papi<Audio>('getAudio'))!;
      expect(audio.name).toBe('line01.wav');
      expect(audio.durationSec).toBeCloseTo(3, 3);
      expect((await messages()).some((m) => m.kind === 'info' && /Loaded the sound line01\.wav \(3\.00 s\)/.test(m.text))).toBe(true);
      expect(Number(await p.getAttribute('#tl-track', 'aria-valuemax')), 'the timeline spans the whole sound').toBeGreaterThanOrEqual(3);
      const tl = (await p.locator('#timeline').boundingBox())!;
      expect(tl.y + tl.height, 'the taller track still fits').toBeLessThanOrEqual(720);
      // The waveform: tall where the tone is, a hairline in the silence.
      const inkHeight = (t: number, span = 3) => p.evaluate(([t, span]) => {
        const c = document.getElementById('tl-wave') as HTMLCanvasElement;
        const w = c.clientWidth, k = c.width / w;
        const x = Math.round((12 + (t / span) * (w - 24)) * k); // the timeline's xOf
        const data = c.getContext('2d')!.getImageData(x, 0, 1, c.height).data;
        let ink = 0;
        for (let i = 3; i < data.length; i += 4) if (data[i] > 0) ink++;
        return ink / k;
      }, [t, span]);
      const strip = (await p.locator('#tl-wave').boundingBox())!;
      expect(await inkHeight(1.3), 'the tone fills the strip').toBeGreaterThan(0.7 * strip.height);
      expect(await inkHeight(0.4), 'silence is a hairline').toBeLessThanOrEqual(2);
      expect(await inkHeight(2.5)).toBeLessThanOrEqual(2);
      await p.screenshot({ path: join(out, 'timeline-13-sound.png') });

      // Play with no keys yet: the line is heard, and the playhead follows the sound's clock.
      expect(await p.locator('#tl-play').isEnabled()).toBe(true);
      await p.click('#tl-play');
      await p.waitForFunction(() => ((window as any).sketchExpress.getAudio().heardSec ?? 0) > 0.4, null, { timeout: 5000 });
      const playing = await p.evaluate(() => ({ audio: (window as any).sketchExpress.getAudio(), time: (window as any).sketchExpress.getTime() }));
      expect(playing.audio.playing).toBe(true);
      expect(Math.abs(playing.time - playing.audio.heardSec), 'the playhead is on the sound, within two frames').toBeLessThan(2 / 30 + 0.02);
      await p.click('#tl-play');
      expect((await papi<Audio>('getAudio'))!.playing).toBe(false);

      // Scrubbing plays the frame under the playhead; so do the arrow keys.
      const track = (await p.locator('#tl-track').boundingBox())!;
      const xAt = (t: number) => track.x + 1 + 12 + (t / 3) * (track.width - 2 - 24);
      await p.mouse.move(xAt(1.2), track.y + 20);
      await p.mouse.down();
      await p.mouse.move(xAt(1.5), track.y + 20);
      await p.mouse.up();
      const scrubbed = (await papi<Audio>('getAudio'))!;
      expect(scrubbed.lastScrubSec).toBe(await papi<number>('getTime'));
      expect(Math.abs(scrubbed.lastScrubSec! - 1.5)).toBeLessThanOrEqual(1 / 30 + 0.01);
      await p.keyboard.press('ArrowRight');
      expect((await papi<Audio>('getAudio'))!.lastScrubSec).toBeCloseTo(scrubbed.lastScrubSec! + 1 / 30, 5);
      await p.click('#tl-audio-mute');
      expect(await p.getAttribute('#tl-audio-mute', 'aria-pressed')).toBe('true');
      await p.click('#tl-audio-mute');
      // Drag the waveform half a second later: the sound starts there (the label says so); Alt+→ one frame more.
      // The span (3 s) is held while dragging: it grew with the sound's end and ran the sound ahead of the pointer.
      const wave = (await p.locator('#tl-wave').boundingBox())!;
      await p.mouse.move(xAt(1.0), wave.y + wave.height / 2);
      await p.mouse.down();
      for (let i = 1; i <= 10; i++) await p.mouse.move(xAt(1.0 + 0.05 * i), wave.y + wave.height / 2);
      expect((await papi<{ startSec: number }>('getAudio'))!.startSec, 'under the pointer while dragging').toBeCloseTo(0.5, 5);
      await p.mouse.up();
      const moved = (await papi<Audio & { startSec: number }>('getAudio'))!;
      expect(moved.startSec, 'half a second later, on frame 15').toBeCloseTo(0.5, 5);
      expect(Math.abs(moved.startSec * 30 - Math.round(moved.startSec * 30)), 'on the frame grid').toBeLessThan(1e-4);
      expect(await p.locator('#tl-audio .tl-audio-name').textContent()).toBe(`♪ line01.wav · 3.00 s from ${moved.startSec.toFixed(2)} s`);
      expect(Number(await p.getAttribute('#tl-track', 'aria-valuemax')), 'the span covers the moved sound').toBeGreaterThanOrEqual(3.5);
      await p.focus('#tl-track');
      await p.keyboard.press('Alt+ArrowRight');
      const start = (await papi<{ startSec: number }>('getAudio'))!.startSec;
      expect(start).toBeCloseTo(moved.startSec + 1 / 30, 5);
      // The animation file names the sound it was made to and where it starts; one made to another sound says so.
      await papi('addKey', 0);
      expect(await papi<{ sound?: string; soundStart?: number }>('getAnimation')).toMatchObject({ sound: 'line01.wav', soundStart: start });
      const note = await papi<string>('loadAnimation', { version: 1, sound: 'take 2.wav', keys: [{ time: 0, pose: { version: 1, canvases: {} } }] });
      expect(note).toBe('it was made to the sound take 2.wav: Load… that file to hear it under the keys');
      await papi('undo');
      await papi('undo');
      expect((await papi<{ keys: unknown[] }>('getAnimation')).keys).toEqual([]);

      // Files that are not sounds: a clear message, the sound stays.
      await p.setInputFiles('#tl-upload', { name: 'noise.wav', mimeType: 'audio/wav', buffer: Buffer.from('RIFF this is not really a wave file at all') });
      await p.setInputFiles('#tl-upload', { name: 'empty.mp3', mimeType: 'audio/mpeg', buffer: Buffer.alloc(0) });
      await p.setInputFiles('#tl-upload', { name: 'silent.wav', mimeType: 'audio/wav', buffer: makeWav(0, () => 0) });
      await p.waitForFunction(() => (window as any).sketchExpress.messages().filter((m: { kind: string }) => m.kind === 'error').length >= 3);
      const errs = (await messages()).filter((m) => m.kind === 'error').map((m) => m.text);
      expect(errs.some((t) => /Could not load noise\.wav: not a sound this browser can decode.*The sound line01\.wav stays/.test(t)), JSON.stringify(errs)).toBe(true);
      expect(errs.some((t) => /Could not load empty\.mp3: the file is empty/.test(t)), JSON.stringify(errs)).toBe(true);
      expect(errs.some((t) => /Could not load silent\.wav: the sound is empty \(0 s\)/.test(t)), JSON.stringify(errs)).toBe(true);
      expect((await papi<Audio>('getAudio'))!.name).toBe('line01.wav');

      // A WAV cut short (a download that stopped) plays what it holds, and says it is cut short.
      const take = makeWav(3, (t) => 0.5 * Math.sin(2 * Math.PI * 220 * t));
      await p.setInputFiles('#tl-upload', { name: 'cut.wav', mimeType: 'audio/wav', buffer: take.subarray(0, 44 + 2 * Math.round(1.2 * 22050)) });
      await p.waitForFunction(() => (window as any).sketchExpress.getAudio()?.name === 'cut.wav');
      expect((await messages()).map((m) => m.text).join('\n')).toMatch(/Loaded the sound cut\.wav \(1\.20 s\).*It is cut short: its header declares 3\.00 s, the file holds 1\.20 s/);

      // A sound dropped on the window replaces it.
      await p.evaluate((b64) => {
        const bytes = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
        const dt = new DataTransfer();
        dt.items.add(new File([bytes], 'line02.wav', { type: 'audio/wav' }));
        window.dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true, cancelable: true }));
      }, toneBurst(2.5, 0.2, 0.6).toString('base64'));
      await p.waitForFunction(() => (window as any).sketchExpress.getAudio()?.name === 'line02.wav');
      expect((await papi<Audio>('getAudio'))!.durationSec).toBeCloseTo(2.5, 3);
      expect((await papi<{ startSec: number }>('getAudio'))!.startSec, 'a new sound starts at 0 s').toBe(0);
      await p.focus('#tl-track');
      for (let i = 0; i < 3; i++) await p.keyboard.press('Alt+ArrowRight');
      // stored (the write is asynchronous: a reload right away could still find the one before),
      // in a record of its own: a nudge does not write the sound's bytes again
      await p.click('#tl-audio-mute'); // muted, and kept muted over the reload
      await expect.poll(async () => (await stored('audio-start'))?.muted).toBe(true);
      await expect.poll(async () => (await stored('audio-start'))?.startSec).toBeCloseTo(0.1, 5);
      expect((await stored('audio-start'))!.name).toBe('line02.wav');
      const kept = (await stored('audio'))!;
      expect([kept.name, kept.startSec, kept.byteLength]).toEqual(['line02.wav', undefined, toneBurst(2.5, 0.2, 0.6).length]);

      // Reload: the sound comes back from IndexedDB.
      await p.reload();
      await open(p);
      await p.waitForFunction(() => (window as any).sketchExpress.getAudio()?.name === 'line02.wav', null, { timeout: 5000 });
      expect((await papi<{ startSec: number }>('getAudio'))!.startSec, 'where it starts is kept too').toBeCloseTo(0.1, 5);
      expect((await papi<Audio>('getAudio'))!.muted, 'and that it is muted').toBe(true);
      expect(await p.getAttribute('#tl-audio-mute', 'aria-pressed')).toBe('true');
      // the span is 2.6 s now (2.5 s of sound from 0.1 s); the tone is at 0.2–0.6 s of the sound
      expect(await inkHeight(0.5, 2.6), 'the waveform is drawn again, where the sound now is').toBeGreaterThan(0.7 * strip.height);
      expect(await inkHeight(0.15, 2.6)).toBeLessThanOrEqual(2);
      expect(await inkHeight(1.5, 2.6)).toBeLessThanOrEqual(2);
      await p.screenshot({ path: join(out, 'timeline-14-sound-reloaded.png') });
      // A session saved before the start had a record of its own kept it with the bytes: still read.
      await patchStored(p, 'audio', { startSec: 0.2 }, ['audio-start']);
      await p.reload();
      await open(p);
      await p.waitForFunction(() => (window as any).sketchExpress.getAudio()?.name === 'line02.wav', null, { timeout: 5000 });
      expect((await papi<{ startSec: number }>('getAudio'))!.startSec, 'the start kept with the bytes').toBeCloseTo(0.2, 5);

      // A stored sound that no longer decodes: reported, set aside, the app starts without it.
      await p.evaluate(() => new Promise<void>((ok, fail) => {
        const req = indexedDB.open('sketch-express', 1);
        req.onsuccess = () => {
          const store = req.result.transaction('kv', 'readwrite').objectStore('kv');
          const get = store.get('audio');
          get.onsuccess = () => {
            const put = store.put({ ...get.result, bytes: new Uint8Array(64).fill(7).buffer }, 'audio');
            put.onsuccess = () => { req.result.close(); ok(); };
            put.onerror = () => fail(put.error);
          };
        };
        req.onerror = () => fail(req.error);
      }));
      await p.reload();
      await open(p);
      await p.waitForFunction(() => (window as any).sketchExpress.messages().some((m: { text: string }) => /saved sound could not be read/.test(m.text)), null, { timeout: 5000 });
      const set = (await messages()).find((m) => /saved sound could not be read/.test(m.text))!;
      expect(set.kind).toBe('error');
      expect(set.text).toMatch(/line02\.wav: not a sound this browser can decode.*set aside in IndexedDB as "corrupt-audio-/);
      expect(await papi<Audio>('getAudio')).toBeNull();
      expect((await papi<CanvasInfo[]>('getCanvases')).length).toBeGreaterThan(10);

      // Remove: gone, and still gone after a reload.
      await papi('loadAudio', toneBurst(1, 0.1, 0.5).toString('base64'), 'short.wav');
      await p.click('#tl-audio-remove');
      expect(await papi<Audio>('getAudio')).toBeNull();
      // The message's Undo brings it back; remove it again for good.
      await p.locator('.message', { hasText: 'Removed the sound short.wav' }).getByRole('button', { name: 'Undo' }).click();
      await p.waitForFunction(() => (window as any).sketchExpress.getAudio()?.name === 'short.wav');
      await p.click('#tl-audio-remove');
      expect(await papi<Audio>('getAudio')).toBeNull();
      expect(await p.locator('#tl-track').evaluate((el) => el.classList.contains('has-audio'))).toBe(false);
      await expect.poll(() => stored('audio'), { message: 'the stored copy is deleted' }).toBeNull();
      expect(await stored('audio-start')).toBeNull();
      await p.reload();
      await open(p);
      expect(await papi<Audio>('getAudio')).toBeNull();
      expect(perrors).toEqual([]);
    } finally {
      await context.close();
    }
  });

  it('lip sync from the sound: the jaw opens on the syllables and closes between them on every character; the brows keep their key; one undo', async () => {
    const { context, p, papi } = await fresh();
    try {
      const tiles = await papi<string[]>('getCharacters');
      const jaws = async () => {
        const out: Record<string, number> = {};
        for (const n of ['main', ...tiles]) out[n] = (await papi<Joints>('getJointPositions', ...(n === 'main' ? [] : [n]))).jaw[1];
        return out;
      };
      const restJaw = await jaws();
      await papi('applyStarterPose', 'angry');
      await papi('addKey', 0);
      const angry = (await papi<AnimationJson>('getAnimation')).keys[0].pose.canvases;
      // Three "syllables" of a 220 Hz tone in 2 s of silence.
      const syllables: [number, number][] = [[0.3, 0.5], [0.8, 1.0], [1.4, 1.7]];
      const wav = makeWav(2, (t) => (syllables.some(([a, b]) => t >= a && t < b) ? 0.7 * Math.sin(2 * Math.PI * 220 * t) : 0));
      await p.setInputFiles('#tl-upload', { name: 'syllables.wav', mimeType: 'audio/wav', buffer: wav });
      await p.waitForFunction(() => (window as any).sketchExpress.getAudio());
      // The line starts 0.2 s into the scene (six frames later): the angry key at 0 s stays before it.
      const lag = 0.2;
      await p.focus('#tl-track');
      for (let i = 0; i < 6; i++) await p.keyboard.press('Alt+ArrowRight');
      expect((await papi<{ startSec: number }>('getAudio')).startSec).toBeCloseTo(lag, 6);
      await p.click('#tl-audio-lipsync');
      const anim = await papi<AnimationJson>('getAnimation');
      const messages = await papi<{ kind: string; text: string }[]>('messages');
      const note = messages.find((m) => m.text.startsWith('Lip sync from syllables.wav'));
      const synced = anim.keys.length - 1;
      expect(note?.text, JSON.stringify(messages)).toBe(`Lip sync from syllables.wav: ${synced} keys of the jaw and lips over 2.00 s. Undo takes them back.`);
      expect(anim.keys.map((k) => k.time).slice(0, 2)).toEqual([0, lag]);
      expect(synced).toBeGreaterThanOrEqual(6);
      expect(synced, 'reduced: far fewer keys than the 61 frames').toBeLessThan(40);
      for (const k of anim.keys) expect(k.pose.canvases.browL, `the brow at ${k.time} s`).toEqual(angry.browL);
      const report: string[] = [];
      for (const [a, b] of syllables.map(([s, e]) => [s + lag, e + lag])) {
        await papi('setTime', (a + b) / 2);
        const open = await jaws();
        for (const n of Object.keys(open)) expect(open[n] - restJaw[n], `${n}: the jaw opens at ${(a + b) / 2} s`).toBeLessThan(-0.008);
        report.push(`${(a + b) / 2} s: ${((open.main - restJaw.main) * 1000).toFixed(1)} mm`);
      }
      for (const t of [0.1, 0.65, 1.2, 1.9].map((x) => x + lag)) {
        await papi('setTime', t);
        const shut = await jaws();
        for (const n of Object.keys(shut)) expect(Math.abs(shut[n] - restJaw[n]), `${n}: the jaw is closed at ${t} s`).toBeLessThan(0.0025);
        report.push(`${t} s: ${((shut.main - restJaw.main) * 1000).toFixed(1)} mm`);
      }
      console.log(`lip sync, ${anim.keys.length} keys; the main jaw from rest: ${report.join(', ')}`);
      await papi('setTime', 0.9 + lag);
      await p.screenshot({ path: join(out, 'timeline-16-lip-sync.png') });
      await papi('undo');
      expect((await papi<AnimationJson>('getAnimation')).keys.map((k) => k.time)).toEqual([0]);
    } finally {
      await context.close();
    }
  });

  it('lip sync by vowel: a spoken /a/, silence, /u/ and a hiss key the lips to the A, M·B·P, U and F·V mouth shapes', async () => {
    const { context, p, papi } = await fresh();
    try {
      const LIPS = ['upperLip', 'lowerLip', 'jaw'];
      type Canvases = Record<string, { editPoints: number[][] }>;
      const lips = async () => {
        const c = (await papi<{ canvases: Canvases }>('getPose')).canvases;
        return Object.fromEntries(LIPS.map((id) => [id, c[id]?.editPoints ?? null]));
      };
      const shapes: Record<string, Record<string, number[][] | null>> = {};
      for (const id of ['mouthA', 'mouthE', 'mouthO', 'mouthU', 'mouthMBP', 'mouthFV']) {
        await papi('applyStarterPose', id);
        shapes[id] = await lips();
      }
      await p.click('#reset-face');
      const distance = (a: Record<string, number[][] | null>, b: Record<string, number[][] | null>) => {
        let worst = 0;
        for (const id of LIPS) {
          const x = a[id], y = b[id];
          if (!x || !y) continue;
          x.forEach((pt, i) => { worst = Math.max(worst, Math.hypot(pt[0] - y[i][0], pt[1] - y[i][1])); });
        }
        return worst;
      };
      const rate = 22050;
      const quiet = (s: number) => new Float32Array(Math.round(s * rate));
      const line = concat(quiet(0.2), synthVowel(PETERSON_BARNEY.a, 0.4, rate), quiet(0.3), synthVowel(PETERSON_BARNEY.u, 0.4, rate), quiet(0.3), synthNoise(0.3, rate, 7), quiet(0.2));
      const wav = makeWav(line.length / rate, (t) => line[Math.min(line.length - 1, Math.round(t * rate))], rate);
      await p.setInputFiles('#tl-upload', { name: 'a-u-s.wav', mimeType: 'audio/wav', buffer: wav });
      await p.waitForFunction(() => (window as any).sketchExpress.getAudio());
      await p.click('#tl-audio-lipsync');
      const found: string[] = [];
      for (const [t, want] of [[0.4, 'mouthA'], [0.75, 'mouthMBP'], [1.1, 'mouthU'], [1.75, 'mouthFV']] as const) {
        await papi('setTime', t);
        const here = await lips();
        const ranked = Object.keys(shapes).sort((a, b) => distance(here, shapes[a]) - distance(here, shapes[b]));
        found.push(`${t} s: ${ranked[0]} (${distance(here, shapes[want]).toFixed(3)} from ${want})`);
        expect(ranked[0], `${t} s: ${found.at(-1)}`).toBe(want);
        expect(distance(here, shapes[want]), `${t} s`).toBeLessThan(0.03);
      }
      console.log(`lip sync by vowel: ${found.join('; ')}`);
      await papi('setTime', 1.1);
      await p.screenshot({ path: join(out, 'timeline-17-lip-sync-u.png') });
    } finally {
      await context.close();
    }
  });

  it('works on a tablet: touch-sized key handles, tap a key, scrub with a finger', async () => {
    const { context, p: tablet, papi: tapi } = await fresh({ viewport: { width: 1024, height: 768 }, hasTouch: true });
    try {
      await tapi('loadAnimation', { version: 1, fps: 24, keys: [{ time: 0, pose: { version: 1, canvases: {} } }, { time: 1, pose: { version: 1, canvases: {} } }] });
      await tablet.locator('#timeline').scrollIntoViewIfNeeded();
      const key = (await tablet.locator('.tl-key[data-time="1"]').boundingBox())!;
      expect(key.width).toBeGreaterThanOrEqual(32);
      expect(key.height).toBeGreaterThanOrEqual(32);
      await tablet.touchscreen.tap(key.x + key.width / 2, key.y + key.height / 2);
      expect(await tapi<number>('getTime')).toBe(1);
      // A finger on the track between the keys (not on a diamond) moves the playhead there.
      const key0 = (await tablet.locator('.tl-key[data-time="0"]').boundingBox())!;
      const x = key0.x + key0.width / 2 + (key.x - key0.x) * 0.25;
      await tablet.touchscreen.tap(x, key.y + key.height / 2);
      expect(Math.abs((await tapi<number>('getTime')) - 0.25)).toBeLessThanOrEqual(1 / 24 + 1e-9);
      const tl = (await tablet.locator('#timeline').boundingBox())!;
      expect(tl.width).toBeLessThanOrEqual(1024);
      await shot('12-tablet', tablet);
    } finally {
      await context.close();
    }
  });
});
