// End-to-end: what an exploratory test session found, each fixed and kept fixed. Two tabs on one
// session, a drawing left unkeyed when the playhead moves, the keyboard on boxes and fields,
// undo in the middle of a stroke, no-op edits, exports that cannot work, wizard values out of
// range, a pose file dropped as a model. Screenshots go to packages/app/test/output/robust-*.png.
import { existsSync, mkdirSync, readFileSync } from 'node:fs';
import { FIXTURES } from '../../cli/test/fixtures.ts';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import type { Browser, BrowserContext, Page } from 'playwright-core';
import { parseSetup } from '@sketch-express/core';
import { patchStored } from './stored-record.ts';
import { drawStroke } from './page-strokes.ts';
// @ts-expect-error -- plain JS helper shared with the benchmark
import { characterSource, chromiumAvailable, launchBrowser, startApp } from '../scripts/harness.js';

const source = characterSource() as { query: string; dev: boolean } | null;
const skip = !chromiumAvailable() ? 'no /usr/bin/chromium (apt-get install -y chromium)' : !source ? 'no characters: neither assets/characters/index.json nor the shared MakeHuman fixture' : '';
if (skip) console.warn(`robustness e2e tests skipped: ${skip}`);

const out = join(import.meta.dirname, 'output');
mkdirSync(out, { recursive: true });

interface CanvasInfo { id: string; label: string; rect: { x: number; y: number; width: number; height: number }; jointNames: string[] }
interface Message { kind: string; text: string }

/** Strokes across a canvas (u: 0…1 along it → canvas-relative x, y, y down). */
const smile = (u: number): [number, number] => [0.04 + 0.92 * u, 0.7 - 0.4 * Math.sin(Math.PI * u)];
const raise = (u: number): [number, number] => [0.04 + 0.92 * u, 0.5 - 0.4 * Math.sin(Math.PI * u)];

describe.skipIf(!!skip)('robustness end to end', () => {
  let server: { url: string; close(): Promise<void> };
  let chrome: { browser: Browser; close(): Promise<void> };

  const call = <T>(p: Page, fn: string, ...args: unknown[]): Promise<T> =>
    p.evaluate(({ fn, args }) => (window as any).sketchExpress[fn](...args), { fn, args }) as Promise<T>;
  const open = async (p: Page) => {
    await p.goto(server.url + source!.query);
    await p.waitForFunction(() => (window as any).sketchExpress);
    await p.evaluate(async () => { await (window as any).sketchExpress.ready; await (window as any).sketchExpress.castReady; });
  };
  /** A fresh browser context (its own IndexedDB) with the app open at 1280×720. */
  const fresh = async (): Promise<{ context: BrowserContext; p: Page; errors: string[] }> => {
    const context = await chrome.browser.newContext({ viewport: { width: 1280, height: 720 } });
    const p = await context.newPage();
    const errors: string[] = [];
    p.on('pageerror', (e) => errors.push(e.message));
    await open(p);
    return { context, p, errors };
  };
  /** Runs a test body in a fresh tab; no page error may happen in it; the context is closed after. */
  const inFreshTab = async (body: (p: Page, context: BrowserContext, errors: string[]) => Promise<void>) => {
    const { context, p, errors } = await fresh();
    try {
      await body(p, context, errors);
      expect(errors).toEqual([]);
    } finally {
      await context.close();
    }
  };
  /** A smile keyed at 0 s, then at 1 s a raised brow drawn and not keyed. */
  const browUnkeyedAt1s = async (p: Page) => {
    const upper = await canvas(p, /upper.?lip/i);
    const brow = await canvas(p, /brow/i);
    await drawStroke(p, upper, smile);
    await call(p, 'addKey', 0);
    await call(p, 'setTime', 1);
    await drawStroke(p, brow, raise);
    return { upper, brow };
  };
  /** The synchronous copies pages left (state/unload-backup.ts). */
  const copiesLeft = (p: Page) => p.evaluate(() => Object.keys(localStorage).filter((k) => k.startsWith('sketch-express-unload-')));
  const canvas = async (p: Page, re: RegExp) => (await call<CanvasInfo[]>(p, 'getCanvases')).find((c) => re.test(c.id))!;
  /** Keys of the IndexedDB store. */
  const storedKeys = (p: Page) => p.evaluate(() => new Promise<string[]>((ok) => {
    const req = indexedDB.open('sketch-express', 1);
    req.onsuccess = () => {
      const g = req.result.transaction('kv').objectStore('kv').getAllKeys();
      g.onsuccess = () => { req.result.close(); ok(g.result.map(String)); };
    };
  }));

  beforeAll(async () => {
    server = await startApp({ dev: source!.dev });
    chrome = await launchBrowser();
  });

  afterAll(async () => {
    await chrome?.close();
    await server?.close();
  });

  it('two tabs: a tab left open since cannot overwrite the newer work of another; its own work is kept apart, and it says so', async () => {
    await inFreshTab(async (a, context, errors) => {
      const b = await context.newPage();
      b.on('pageerror', (e) => errors.push(e.message));
      await open(b); // both tabs read the same (empty) session
      const upper = await canvas(a, /upper.?lip/i);
      await drawStroke(a, upper, smile);
      await a.fill('#pose-name', 'Tab A smile');
      await a.click('#save-pose');
      await call(a, 'save');
      // the older tab changes something: its save must not replace A's session
      await b.click('#mirror');
      await call(b, 'save');
      await expect.poll(async () => (await call<Message[]>(b, 'messages')).some((m) => m.kind === 'error' && /saved from another tab.*kept as a separate copy, "conflict-/.test(m.text))).toBe(true);
      await b.screenshot({ path: join(out, 'robust-1-other-tab.png') });
      const keys = await storedKeys(a);
      expect(keys.some((k) => k.startsWith('conflict-')), keys.join(', ')).toBe(true);
      // A's work survives a reload of A
      await b.close();
      // a tab that is only opened and left (no change) never locks the working one out
      const c = await context.newPage();
      await open(c);
      await call(c, 'save');
      await c.close();
      await drawStroke(a, await canvas(a, /brow/i), raise);
      await call(a, 'save');
      expect((await call<Message[]>(a, 'messages')).some((m) => /another tab/.test(m.text)), 'no conflict for a tab that changed nothing').toBe(false);
      await open(a);
      expect(Object.keys((await call<{ canvases: Record<string, unknown> }>(a, 'getPose')).canvases)).toContain(upper.id);
      expect(await a.locator('#library').textContent()).toContain('Tab A smile');
    });
  });

  it('moving the playhead over a drawing not keyed yet: it says so, and Undo brings the drawing back', async () => {
    await inFreshTab(async (p) => {
      const upper = await canvas(p, /upper.?lip/i);
      const brow = await canvas(p, /brow/i);
      await drawStroke(p, upper, smile);
      await call(p, 'addKey', 0);
      await drawStroke(p, brow, raise);
      const drawn = await call<{ canvases: Record<string, { editPoints: number[][] }> }>(p, 'getPose');
      expect(Object.keys(drawn.canvases)).toContain(brow.id);
      await call(p, 'setTime', 0.8); // the playhead leaves the unkeyed brow
      const shown = await call<{ canvases: Record<string, unknown> }>(p, 'getPose');
      expect(Object.keys(shown.canvases), 'the animation shows: the brow was never keyed').not.toContain(brow.id);
      expect((await call<Message[]>(p, 'messages')).some((m) => /The drawing at 0\.00 s was not keyed.*Undo brings it back at 0\.00 s, then K keys it there/.test(m.text))).toBe(true);
      await p.locator('.message', { hasText: 'was not keyed' }).getByRole('button', { name: 'Undo' }).click(); // (the note's own button)
      const back = await call<{ canvases: Record<string, { editPoints: number[][] }> }>(p, 'getPose');
      expect(back.canvases[brow.id]?.editPoints).toEqual(drawn.canvases[brow.id].editPoints);
      expect(await call<number>(p, 'getTime'), 'the playhead is back where the drawing was').toBe(0);
      // keyed (at 0 s, over the lip key), the same moves lose nothing and say nothing
      await call(p, 'addKey');
      const before = (await call<Message[]>(p, 'messages')).length;
      await call(p, 'setTime', 0.4);
      await call(p, 'setTime', 0);
      expect((await call<Message[]>(p, 'messages')).slice(before).some((m) => /not keyed/.test(m.text))).toBe(false);
      expect((await call<{ canvases: Record<string, { editPoints: number[][] }> }>(p, 'getPose')).canvases[brow.id]?.editPoints).toEqual(drawn.canvases[brow.id].editPoints);
    });
  });

  it('an animation loaded in a fresh session: no "not keyed" note for the rest face, and one undo step', async () => {
    await inFreshTab(async (p) => {
      const talk = readFileSync(join(import.meta.dirname, '..', '..', '..', 'examples', 'talk.json'), 'utf8');
      await call(p, 'loadAnimation', talk);
      const keys = async () => (await call<{ keys: unknown[] }>(p, 'getAnimation')).keys.length;
      expect(await keys()).toBeGreaterThan(1);
      expect((await call<Message[]>(p, 'messages')).some((m) => /not keyed/.test(m.text))).toBe(false);
      await p.click('#undo');
      expect(await keys(), 'one Undo takes the whole load back').toBe(0);
    });
  });

  it('a new interpolation keeps a drawing not keyed yet', async () => {
    await inFreshTab(async (p) => {
      const { brow } = await browUnkeyedAt1s(p);
      const drawn = await call<{ canvases: Record<string, { editPoints: number[][] }> }>(p, 'getPose');
      const said = (await call<Message[]>(p, 'messages')).length;
      await p.selectOption('#tl-interpolation', 'smooth');
      const after = await call<{ canvases: Record<string, { editPoints: number[][] }> }>(p, 'getPose');
      expect(after.canvases[brow.id]?.editPoints, 'the unkeyed brow stays').toEqual(drawn.canvases[brow.id].editPoints);
      expect((await call<Message[]>(p, 'messages')).slice(said).some((m) => /not keyed/.test(m.text))).toBe(false);
      expect((await call<{ interpolation: string }>(p, 'getAnimation')).interpolation).toBe('smooth');
    });
  });

  it('dragging the key just made away from the playhead: no "not keyed" message, its name follows its time, and one Undo puts the key back', async () => {
    await inFreshTab(async (p) => {
      const upper = await canvas(p, /upper.?lip/i);
      const frown = (u: number): [number, number] => [0.04 + 0.92 * u, 0.3 + 0.4 * Math.sin(Math.PI * u)];
      await drawStroke(p, upper, smile);
      await call(p, 'addKey', 0);
      await call(p, 'setTime', 1);
      await drawStroke(p, upper, frown);
      await call(p, 'addKey');
      const keyTimes = async () => (await call<{ keys: { time: number }[] }>(p, 'getAnimation')).keys.map((k) => k.time);
      expect(await keyTimes()).toEqual([0, 1]);
      const before = (await call<Message[]>(p, 'messages')).length;
      const k1 = (await p.locator('.tl-key[data-time="1"]').boundingBox())!;
      const k0 = (await p.locator('.tl-key[data-time="0"]').boundingBox())!;
      await p.mouse.move(k1.x + k1.width / 2, k1.y + k1.height / 2);
      await p.mouse.down();
      await p.mouse.move(k1.x + k1.width / 2 + (k1.x - k0.x) * 0.5, k1.y + k1.height / 2, { steps: 6 });
      await p.mouse.up();
      const moved = await keyTimes();
      expect(Math.abs(moved[1] - 1.5)).toBeLessThanOrEqual(2 / 30);
      const names = (await call<{ keys: { pose: { name: string } }[] }>(p, 'getAnimation')).keys.map((k) => k.pose.name);
      expect(names[1], 'a name made from its time follows the key').toBe(`key ${moved[1].toFixed(2)}`);
      expect((await call<Message[]>(p, 'messages')).slice(before).map((m) => m.text).join(' ')).not.toMatch(/not keyed/);
      await p.keyboard.press('Control+z');
      expect(await keyTimes()).toEqual([0, 1]);
      // K again on the same face: no replacement, no undo step that changes nothing
      await call(p, 'setTime', 1);
      await call(p, 'addKey');
      expect((await call<Message[]>(p, 'messages')).at(-1)?.text).toBe('The key at 1.00 s already holds this pose.');
      await p.keyboard.press('Control+z');
      expect(await keyTimes(), 'one undo takes back the key made at 1 s, not a step that changed nothing').toEqual([0]);
    });
  });

  it('file messages: three bad pose uploads then a good one leave one message (a PNG is named as such), on the 3D view, over no control; the help closes from its top and by a tap beside it; the ruler\'s last label reads whole', async () => {
    await inFreshTab(async (p) => {
      const upper = await canvas(p, /upper.?lip/i);
      await drawStroke(p, upper, smile);
      const pose = JSON.stringify(await call(p, 'getPose'));
      const png = Buffer.from([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0, 0, 0, 13, 0x49, 0x48, 0x44, 0x52]);
      await p.setInputFiles('#upload-pose', { name: 'face.png', mimeType: 'image/png', buffer: png });
      await expect.poll(() => p.locator('.message.error').last().textContent()).toMatch(/face\.png: this is a PNG image, not a JSON pose\. Nothing was changed/);
      // the error lies on the 3D view, over none of the controls, the canvases or the timeline
      const covered = await p.evaluate(() => {
        const m = document.querySelector('.message.error')!.getBoundingClientRect();
        const hit = (r: DOMRect) => m.left < r.right && r.left < m.right && m.top < r.bottom && r.top < m.bottom;
        const view = document.querySelector('.face-panel')!.getBoundingClientRect();
        const inView = m.left >= view.left && m.right <= view.right && m.top >= view.top && m.bottom <= view.bottom;
        return { inView, over: ['.controls-panel', '.drawing-panel', '.timeline-panel', '.side'].filter((q) => hit(document.querySelector(q)!.getBoundingClientRect())) };
      });
      expect(covered).toEqual({ inView: true, over: [] });
      await p.setInputFiles('#upload-pose', { name: 'makehuman-face.xml', mimeType: 'application/xml', buffer: Buffer.from('<?xml version="1.0"?>\n<sketchExpressSetup version="1"/>') });
      await expect.poll(() => p.locator('.message.error').last().textContent()).toMatch(/makehuman-face\.xml: this is a setup \(XML\), not a JSON pose\. Nothing was changed\. Load a setup with Setup → Load XML…/);
      await p.setInputFiles('#upload-pose', { name: 'broken.json', mimeType: 'application/json', buffer: Buffer.from('{"version": 1,') });
      await p.setInputFiles('#upload-pose', { name: 'bom.json', mimeType: 'application/json', buffer: Buffer.from('\uFEFF' + pose) });
      await expect.poll(() => p.locator('.message').allTextContents()).toEqual([expect.stringMatching(/Loaded pose .* from bom\.json/)]);
      await p.screenshot({ path: join(out, 'robust-file-messages.png') });
      // help: the Close at its top is in reach without scrolling; a tap beside the dialog closes it
      await p.getByRole('button', { name: '? Help' }).click();
      const close = p.getByRole('button', { name: 'Close help' });
      const box = (await close.boundingBox())!;
      expect(box.y + box.height).toBeLessThan(720);
      await close.click();
      expect(await p.evaluate(() => (document.getElementById('help') as HTMLDialogElement).open)).toBe(false);
      await p.getByRole('button', { name: '? Help' }).click();
      await p.mouse.click(8, 360);
      expect(await p.evaluate(() => (document.getElementById('help') as HTMLDialogElement).open)).toBe(false);
      // the ruler's labels all lie inside the track
      const clipped = await p.evaluate(() => {
        const track = document.getElementById('tl-track')!.getBoundingClientRect();
        return [...document.querySelectorAll('.tl-tick.major span')].filter((s) => s.getBoundingClientRect().right > track.right + 0.5).map((s) => s.textContent);
      });
      expect(clipped).toEqual([]);
    });
  });

  it('arrow-key nudges of a d slider in a row are one undo step, whether Ctrl+Z comes after the keys rest or at once', async () => {
    await inFreshTab(async (p) => {
      const upper = await canvas(p, /upper.?lip/i);
      await drawStroke(p, upper, smile);
      const value = () => p.locator('#dx').inputValue();
      const start = await value();
      await p.locator('#dx').focus();
      for (let i = 0; i < 5; i++) await p.keyboard.press('ArrowRight');
      expect(Number(await value())).toBeGreaterThan(Number(start));
      await p.waitForTimeout(1000); // the keys rest: the nudges are committed
      await p.keyboard.press('Control+z');
      expect(await value()).toBe(start);
      expect(Object.keys((await call<{ canvases: object }>(p, 'getPose')).canvases), 'one undo took back the nudges only, not the stroke').toContain(upper.id);
      for (let i = 0; i < 4; i++) await p.keyboard.press('ArrowRight');
      await p.keyboard.press('Control+z'); // at once
      expect(await value()).toBe(start);
      await p.keyboard.press('Control+Shift+z');
      expect(Number(await value())).toBeGreaterThan(Number(start));
      // nudges on one canvas, then (within the 0.7 s) on another: two undo steps
      await p.locator('#dx').focus();
      for (let i = 0; i < 2; i++) await p.keyboard.press('ArrowRight');
      const lipD = await value();
      const brow = await canvas(p, /brow/i);
      await p.selectOption('#canvas-select', brow.id);
      const browStart = await value();
      await p.locator('#dx').focus();
      for (let i = 0; i < 3; i++) await p.keyboard.press('ArrowRight');
      await p.keyboard.press('Control+z');
      expect(await value()).toBe(browStart);
      await p.selectOption('#canvas-select', upper.id);
      expect(await value(), 'the lip keeps its nudges').toBe(lipD);
    });
  });

  it('a reload right after a stroke keeps it (a synchronous copy as the page goes; IndexedDB alone could not finish in time)', async () => {
    await inFreshTab(async (p) => {
      const upper = await canvas(p, /upper.?lip/i);
      await drawStroke(p, upper, smile);
      const drawn = await call<{ canvases: Record<string, unknown> }>(p, 'getPose');
      await p.reload(); // at once: the 300 ms autosave has not run
      await p.waitForFunction(() => (window as any).sketchExpress);
      await p.evaluate(async () => { await (window as any).sketchExpress.ready; });
      expect(await call(p, 'getPose')).toEqual(drawn);
      // saved to IndexedDB at start, the copy goes
      await expect.poll(() => copiesLeft(p)).toEqual([]);
      await open(p);
      expect(await call(p, 'getPose')).toEqual(drawn);
    });
  });

  it.skipIf(!existsSync(join(FIXTURES, 'Male_Adult_08.glb')))('a reload right after drawing on an imported main character keeps the character and the stroke (the start save no longer names the bundled one it started on)', async () => {
    await inFreshTab(async (p) => {
      await p.setInputFiles('#import-model', join(FIXTURES, 'Male_Adult_08.glb'));
      await p.waitForFunction(() => (window as any).sketchExpress.messages().some((m: Message) => /Imported Male_Adult_08/.test(m.text)), null, { timeout: 120000 });
      await call(p, 'closeSetup');
      await call(p, 'save');
      const brows = await canvas(p, /^brows$/);
      await drawStroke(p, brows, raise);
      const drawn = await call<{ canvases: Record<string, unknown> }>(p, 'getPose');
      expect(Object.keys(drawn.canvases)).toContain('brows');
      await p.reload(); // at once
      await p.waitForFunction(() => (window as any).sketchExpress);
      await p.evaluate(async () => { await (window as any).sketchExpress.ready; });
      await expect.poll(() => call<string>(p, 'getCharacter'), { timeout: 60000 }).toBe('Male_Adult_08');
      expect(await call(p, 'getPose')).toEqual(drawn);
    });
  });

  it('copies left by pages: one made while the page\'s own save was being written becomes the session; one another tab\'s save came after is kept aside; an unreadable one is set aside; each said', async () => {
    await inFreshTab(async (p) => {
      const upper = await canvas(p, /upper.?lip/i);
      await drawStroke(p, upper, smile);
      await call(p, 'save');
      const saved = await call<{ canvases: Record<string, unknown> }>(p, 'getPose');
      /** Leaves a copy as a page would: the stored session with mirror drawing switched (other work), over the stored revision + `offset`, with `inFlight` saves; returns the copy's mirror. */
      const leave = (offset: number, inFlight: number, key: string) => p.evaluate(({ offset, inFlight, key }) => new Promise<boolean>((ok) => {
        const req = indexedDB.open('sketch-express', 1);
        req.onsuccess = () => {
          const store = req.result.transaction('kv').objectStore('kv');
          const g = store.get('session');
          const r = store.get('session-rev');
          r.onsuccess = () => {
            req.result.close();
            localStorage.setItem(key, JSON.stringify({ rev: r.result + offset, inFlight, stale: false, session: { ...g.result, mirror: !g.result.mirror } }));
            ok(!g.result.mirror);
          };
        };
      }), { offset, inFlight, key });
      // made over the revision before, while one save of its own was being written (it landed after): the newer work
      const mirror = await leave(-1, 1, 'sketch-express-unload-a');
      await open(p);
      expect(await p.locator('#mirror').isChecked()).toBe(mirror);
      expect((await storedKeys(p)).filter((k) => k.startsWith('conflict-'))).toEqual([]);
      await expect.poll(() => copiesLeft(p)).toEqual([]); // saved at start, the copy goes
      await p.locator('#mirror').setChecked(!mirror);
      await call(p, 'save');
      // made two revisions back with none of its own in flight: another tab saved after it
      await leave(-2, 0, 'sketch-express-unload-b');
      await open(p);
      expect(await call(p, 'getPose')).toEqual(saved);
      expect(await p.locator('#mirror').isChecked()).toBe(!mirror);
      expect((await storedKeys(p)).filter((k) => k.startsWith('conflict-'))).toHaveLength(1);
      expect((await call<Message[]>(p, 'messages')).map((m) => m.text).join(' ')).toMatch(/kept as a copy/);
      expect(await copiesLeft(p)).toEqual([]);
      await p.evaluate(() => localStorage.setItem('sketch-express-unload-c', '{"rev": 1, "sess'));
      await open(p);
      expect(await call(p, 'getPose')).toEqual(saved);
      expect((await storedKeys(p)).filter((k) => k.startsWith('corrupt-unload-'))).toHaveLength(1);
      expect((await call<Message[]>(p, 'messages')).find((m) => m.kind === 'error')?.text).toMatch(/could not be read; it was set aside as "corrupt-unload-/);
    });
  });

  it('a drawing the playhead replaced does not come back with a reload: the session saved is the face shown', async () => {
    await inFreshTab(async (p) => {
      const { brow } = await browUnkeyedAt1s(p);
      await p.waitForTimeout(800); // the drawing is autosaved
      await call(p, 'setTime', 0.5); // replaces the unkeyed brow (Undo would bring it back)
      const shown = await call<{ canvases: Record<string, unknown> }>(p, 'getPose');
      expect(Object.keys(shown.canvases)).not.toContain(brow.id);
      // the autosave writes it by itself (a reload's own last save may not finish before the page goes)
      await p.waitForTimeout(1200);
      const stored = await p.evaluate(() => new Promise<Record<string, { editPoints: unknown }>>((ok) => {
        const req = indexedDB.open('sketch-express', 1);
        req.onsuccess = () => {
          const g = req.result.transaction('kv').objectStore('kv').get('session');
          g.onsuccess = () => { req.result.close(); ok(g.result.doc.canvases); };
        };
      }));
      expect(stored[brow.id].editPoints, 'the saved session no longer has the replaced brow').toBeNull();
      await open(p);
      const back = await call<{ canvases: Record<string, unknown> }>(p, 'getPose');
      expect(Object.keys(back.canvases).sort()).toEqual(Object.keys(shown.canvases).sort());
      expect(await call<number>(p, 'getTime')).toBe(0.5);
    });
  });

  it('a key of a starter or library pose, unchanged, is named after it; a drawn one after its time', async () => {
    await inFreshTab(async (p) => {
      await call(p, 'applyStarterPose', 'smile');
      await call(p, 'addKey', 0);
      await drawStroke(p, await canvas(p, /brow/i), raise);
      await call(p, 'addKey', 1);
      const keys = (await call<{ keys: { time: number; pose: { name: string } }[] }>(p, 'getAnimation')).keys;
      expect(keys.map((k) => k.pose.name)).toEqual(['Smile', 'key 1.00']);
    });
  });

  it('the keyboard: Space ticks a box reached with Tab (a clicked one keeps Space for Play); "?" and Ctrl+Z stay in a search field; hidden file inputs are no Tab stops', async () => {
    await inFreshTab(async (p) => {
      // Tab to "Mirror drawing" (from the control before it) and press Space
      await p.focus('#flip-face');
      await p.keyboard.press('Tab');
      expect(await p.evaluate(() => document.activeElement?.id)).toBe('mirror');
      const was = await p.isChecked('#mirror');
      await p.keyboard.press('Space');
      expect(await p.isChecked('#mirror')).toBe(!was);
      expect(await call<boolean>(p, 'isPlaying')).toBe(false);
      // clicked with the mouse, then Space: the animation plays (as in an animation package)
      await call(p, 'addKey', 0);
      await call(p, 'addKey', 1);
      await p.click('#tl-loop');
      const loop = await p.isChecked('#tl-loop');
      await p.keyboard.press('Space');
      expect(await call<boolean>(p, 'isPlaying')).toBe(true);
      expect(await p.isChecked('#tl-loop')).toBe(loop);
      await call(p, 'pause');
      // the wizard's joint search takes "?" and its own Ctrl+Z
      await p.click('#setup-button');
      await p.fill('#wiz-joint-search', '');
      await p.focus('#wiz-joint-search');
      await p.keyboard.type('lip?');
      expect(await p.inputValue('#wiz-joint-search')).toBe('lip?');
      expect(await p.evaluate(() => (document.getElementById('help') as HTMLDialogElement).open)).toBe(false);
      const keysBefore = (await call<{ keys: unknown[] }>(p, 'getAnimation')).keys.length;
      await p.keyboard.press('Control+z');
      expect((await call<{ keys: unknown[] }>(p, 'getAnimation')).keys.length, 'the app did not undo').toBe(keysBefore);
      await p.click('#setup-button');
      for (const id of ['import-model', 'upload-pose', 'tl-upload']) expect(await p.getAttribute(`#${id}`, 'tabindex'), id).toBe('-1');
    });
  });

  it('a tap that jitters by a pixel, a click that slips by a few, or a stroke straight across the curve, draws nothing (the curve stays)', async () => {
    await inFreshTab(async (p) => {
      const upper = await canvas(p, /upper.?lip/i);
      await drawStroke(p, upper, smile);
      const before = (await call<{ canvases: Record<string, { editPoints: number[][] }> }>(p, 'getPose')).canvases[upper.id].editPoints;
      const { x, y, width: w, height: h } = upper.rect;
      await p.mouse.move(x + 0.5 * w, y + 0.95 * h); // away from the curve
      await p.mouse.down();
      await p.mouse.move(x + 0.5 * w + 1, y + 0.95 * h);
      await p.mouse.up();
      expect((await call<{ canvases: Record<string, { editPoints: number[][] }> }>(p, 'getPose')).canvases[upper.id].editPoints).toEqual(before);
      // a click that slipped by 6 px (past the tap's 4) would squeeze the whole curve together: taken back, and said so
      await p.mouse.move(x + 0.5 * w, y + 0.95 * h);
      await p.mouse.down();
      for (let i = 1; i <= 3; i++) await p.mouse.move(x + 0.5 * w + 2 * i, y + 0.95 * h);
      await p.mouse.up();
      expect((await call<{ canvases: Record<string, { editPoints: number[][] }> }>(p, 'getPose')).canvases[upper.id].editPoints).toEqual(before);
      expect((await call<Message[]>(p, 'messages')).some((m) => new RegExp(`That stroke was too short for ${upper.label}: it would squeeze its ${upper.jointNames.length} joints together`).test(m.text))).toBe(true);
      // a stroke straight up the lips would stack their joints and fold the mouth: taken back, and said so
      await p.mouse.move(x + 0.5 * w, y + 0.05 * h);
      await p.mouse.down();
      for (let i = 1; i <= 6; i++) await p.mouse.move(x + 0.5 * w, y + (0.05 + 0.15 * i) * h);
      await p.mouse.up();
      expect((await call<{ canvases: Record<string, { editPoints: number[][] }> }>(p, 'getPose')).canvases[upper.id].editPoints).toEqual(before);
      expect((await call<Message[]>(p, 'messages')).some((m) => /That stroke ran across Upper lip's curve/.test(m.text))).toBe(true);
      // the newer note replaced the older one on screen (notes piled up over the canvas settings)
      expect(await p.locator('#status .message.info').allTextContents()).toEqual([expect.stringMatching(/^That stroke ran across/)]);
      // a real stroke from there still draws
      await p.mouse.move(x + 0.1 * w, y + 0.9 * h);
      await p.mouse.down();
      for (let i = 1; i <= 8; i++) await p.mouse.move(x + (0.1 + 0.1 * i) * w, y + 0.9 * h);
      await p.mouse.up();
      expect((await call<{ canvases: Record<string, { editPoints: number[][] }> }>(p, 'getPose')).canvases[upper.id].editPoints).not.toEqual(before);
    });
  });

  it('a double-click on the gaze pad ("look ahead") is one undo step, back to the gaze before it', async () => {
    await inFreshTab(async (p) => {
      await call(p, 'setGaze', [0.5, 0]);
      const pad = (await p.locator('#gaze-pad').boundingBox())!;
      await p.mouse.dblclick(pad.x + pad.width * 0.85, pad.y + pad.height * 0.15);
      const gaze = async () => (await call<{ gaze?: number[] }>(p, 'getPose')).gaze ?? null;
      expect(await gaze()).toBeNull();
      await p.click('#undo');
      expect(await gaze()).toEqual([0.5, 0]);
    });
  });

  it('Ctrl+Z in the middle of a stroke is ignored: the key before it stays', async () => {
    await inFreshTab(async (p) => {
      const upper = await canvas(p, /upper.?lip/i);
      const brow = await canvas(p, /brow/i);
      await drawStroke(p, upper, smile);
      await call(p, 'addKey', 0);
      const { x, y, width: w, height: h } = brow.rect;
      await p.mouse.move(x + 0.05 * w, y + 0.5 * h);
      await p.mouse.down();
      for (let i = 1; i <= 6; i++) await p.mouse.move(x + (0.05 + 0.08 * i) * w, y + (0.5 - 0.05 * i) * h);
      await p.keyboard.press('Control+z');
      for (let i = 7; i <= 11; i++) await p.mouse.move(x + (0.05 + 0.08 * i) * w, y + (0.5 - 0.05 * i) * h);
      await p.mouse.up();
      expect((await call<{ keys: unknown[] }>(p, 'getAnimation')).keys.length).toBe(1);
      expect(Object.keys((await call<{ canvases: Record<string, unknown> }>(p, 'getPose')).canvases)).toEqual(expect.arrayContaining([upper.id, brow.id]));
    });
  });

  it('no-ops and exports that cannot work: Reset face at rest adds no undo step; Export is disabled, with the reason, for key shapes without keys and my poses without poses', async () => {
    await inFreshTab(async (p) => {
      expect(await p.isDisabled('#undo')).toBe(true);
      await p.click('#reset-face');
      expect(await p.isDisabled('#undo'), 'nothing changed, nothing to undo').toBe(true);
      await p.selectOption('#tl-blendshapes', 'keys');
      expect(await p.isDisabled('#tl-export')).toBe(true);
      expect(await p.getAttribute('#tl-export', 'title')).toMatch(/No keys yet/);
      await p.selectOption('#tl-blendshapes', 'library');
      expect(await p.isDisabled('#tl-export')).toBe(true);
      expect(await p.getAttribute('#tl-export', 'title')).toMatch(/pose library is empty/);
      await p.fill('#pose-name', 'rest');
      await p.click('#save-pose');
      await expect.poll(() => p.isDisabled('#tl-export')).toBe(false);
      await p.selectOption('#tl-blendshapes', 'arkit');
      expect(await p.getAttribute('#tl-export', 'title')).toMatch(/No keys yet/);
      await p.selectOption('#tl-blendshapes', 'none');
      expect(await p.isDisabled('#tl-export')).toBe(false);
      expect(await p.getAttribute('#tl-export', 'title')).toMatch(/as GLB/);
    });
  });

  it('wizard values out of range are brought into range and said so; a non-number is refused and the field shows the value kept', async () => {
    await inFreshTab(async (p) => {
      await p.click('#setup-button');
      const drawingWindow = parseSetup(await call<string>(p, 'getSetup')).drawingWindow;
      await p.fill('#wiz-w', '900');
      await p.press('#wiz-w', 'Enter');
      await expect.poll(async () => (await call<Message[]>(p, 'messages')).some((m) => /^width 900 is outside 30…\d+ \(the drawing window\): set to \d+/.test(m.text))).toBe(true);
      const w = Number(await p.inputValue('#wiz-w'));
      const x = Number(await p.inputValue('#wiz-x'));
      expect(x + w).toBeLessThanOrEqual(drawingWindow.width);
      expect(w).toBeLessThan(900);
      const dx = await p.inputValue('#wiz-dx');
      await p.fill('#wiz-dx', '-5');
      await p.press('#wiz-dx', 'Enter');
      await expect.poll(() => p.inputValue('#wiz-dx')).toBe('0.00');
      await p.fill('#wiz-gap', '-1');
      await p.press('#wiz-gap', 'Enter');
      await expect.poll(async () => (await call<Message[]>(p, 'messages')).some((m) => m.kind === 'error' && /Gap, mm: "-1" is not a length of 0 mm or more/.test(m.text))).toBe(true);
      await p.fill('#wiz-limit-soft', '500');
      await p.press('#wiz-limit-soft', 'Enter');
      await expect.poll(async () => (await call<Message[]>(p, 'messages')).some((m) => m.kind === 'error' && /Soft, %: "500" is not a value it takes \(0 to 100\)/.test(m.text))).toBe(true);
      expect(dx).not.toBe('');
      await p.screenshot({ path: join(out, 'robust-2-wizard-range.png') });
      // a pose file given to Import… says what it is and where it goes
      const pose = await call<object>(p, 'getPose');
      const message = await p.evaluate(async (json) => {
        try { await (window as any).sketchExpress.importModel(new TextEncoder().encode(json), 'smile.json'); return ''; } catch (e) { return (e as Error).message; }
      }, JSON.stringify(pose));
      expect(message).toMatch(/smile\.json: this is a pose file: load it with Upload… under Poses/);
    });
  });

  it('a canvas of two edit points (a cheek): a drag along it towards the other point moves just that point, and stops before passing it', async () => {
    await inFreshTab(async (p) => {
      const cheek = (await call<CanvasInfo[]>(p, 'getCanvases')).find((c) => /cheek/i.test(c.id) && c.jointNames.length === 2)!;
      expect(cheek, 'the bundled setup has a two-joint cheek canvas').toBeTruthy();
      await drawStroke(p, cheek, (u) => [0.2 + 0.6 * u, 0.3 + 0.4 * u]);
      const points = async () => (await call<{ canvases: Record<string, { editPoints: number[][] }> }>(p, 'getPose')).canvases[cheek.id].editPoints;
      const r = cheek.rect;
      const onPage = ([u, v]: number[]) => [r.x + u * r.width, r.y + v * r.height] as const;
      const drag = async (from: readonly [number, number], to: readonly [number, number]) => {
        await p.mouse.move(...from);
        await p.mouse.down();
        for (let i = 1; i <= 12; i++) await p.mouse.move(from[0] + (to[0] - from[0]) * i / 12, from[1] + (to[1] - from[1]) * i / 12);
        await p.mouse.up();
      };
      const [a, b] = (await points()).map(onPage);
      // 70 % of the way along: the point goes there (it used to snap back, read as a redraw)
      const to = [a[0] + 0.7 * (b[0] - a[0]), a[1] + 0.7 * (b[1] - a[1])] as const;
      await drag(a, to);
      const moved = (await points()).map(onPage);
      expect(moved[0][0]).toBeCloseTo(to[0], 0);
      expect(moved[0][1]).toBeCloseTo(to[1], 0);
      expect(moved[1][0]).toBeCloseTo(b[0], 0);
      expect(moved[1][1]).toBeCloseTo(b[1], 0);
      // on past the other point: it stops before it (the joints would swap); the other stays
      await drag(moved[0], [b[0] + 0.3 * (b[0] - a[0]), b[1] + 0.3 * (b[1] - a[1])]);
      const [c, d] = (await points()).map(onPage);
      expect(d[0]).toBeCloseTo(b[0], 0);
      expect(d[1]).toBeCloseTo(b[1], 0);
      const along = ((d[0] - c[0]) * (b[0] - a[0]) + (d[1] - c[1]) * (b[1] - a[1])) / Math.hypot(b[0] - a[0], b[1] - a[1]);
      expect(along, 'still before the other point, a handle apart').toBeGreaterThan(4);
      await p.screenshot({ path: join(out, 'robust-11-two-point-drag.png') });
    });
  });

  it('palm rejection on a tablet: a pen coming down while a resting hand draws takes over, the hand\'s stroke is taken back', async () => {
    const context = await chrome.browser.newContext({ viewport: { width: 1024, height: 768 }, hasTouch: true });
    try {
      const p = await context.newPage();
      await open(p);
      const cdp = await context.newCDPSession(p);
      const cheek = await canvas(p, /cheek/i);
      const brow = await canvas(p, /brow/i);
      const at = (c: CanvasInfo, u: number, v: number) => [c.rect.x + u * c.rect.width, c.rect.y + v * c.rect.height] as const;
      const palm = (type: 'touchStart' | 'touchMove' | 'touchEnd', [x, y]: readonly [number, number]) => cdp.send('Input.dispatchTouchEvent', { type, touchPoints: type === 'touchEnd' ? [] : [{ x, y, id: 1, radiusX: 20, radiusY: 20, force: 0.5 }] });
      const pen = (type: 'mousePressed' | 'mouseMoved' | 'mouseReleased', [x, y]: readonly [number, number]) => cdp.send('Input.dispatchMouseEvent', { type, x, y, button: 'left', buttons: type === 'mouseReleased' ? 0 : 1, clickCount: 1, pointerType: 'pen', force: 0.6 });
      // the hand lands on the cheek and slides a little, then the pen draws a raised brow
      await palm('touchStart', at(cheek, 0.5, 0.5));
      for (let i = 1; i <= 4; i++) await palm('touchMove', at(cheek, 0.5 + 0.05 * i, 0.5 + 0.04 * i));
      await pen('mousePressed', at(brow, 0.05, 0.6));
      for (let i = 1; i <= 12; i++) await pen('mouseMoved', at(brow, 0.05 + 0.9 * i / 12, 0.6 - 0.4 * Math.sin(Math.PI * i / 12)));
      await pen('mouseReleased', at(brow, 0.95, 0.6));
      await palm('touchMove', at(cheek, 0.8, 0.8));
      await palm('touchEnd', at(cheek, 0.8, 0.8));
      const drawn = Object.keys((await call<{ canvases: Record<string, unknown> }>(p, 'getPose')).canvases);
      expect(drawn).toEqual([brow.id]);
    } finally {
      await context.close();
    }
  });

  it('a phone (390×844, touch): nothing is wider than the screen, the 3D views are drawn where their panels are, Help fits', async () => {
    const context = await chrome.browser.newContext({ viewport: { width: 390, height: 844 }, hasTouch: true, isMobile: true });
    try {
      const p = await context.newPage();
      await open(p);
      const sizes = await p.evaluate(() => {
        const gl = document.getElementById('gl') as HTMLCanvasElement;
        return { page: document.documentElement.scrollWidth, buffer: [gl.width, gl.height], shown: [gl.clientWidth * devicePixelRatio, gl.clientHeight * devicePixelRatio] };
      });
      expect(sizes.page, 'no sideways scrolling (the timeline\'s file buttons wrap)').toBeLessThanOrEqual(390);
      expect(sizes.buffer, 'the drawing buffer is the canvas as shown').toEqual(sizes.shown);
      await p.evaluate(() => window.scrollTo(0, 1500));
      await p.screenshot({ path: join(out, 'robust-12-phone.png') });
      await p.evaluate(() => window.scrollTo(0, 0));
      await p.locator('#help-button').tap();
      const help = (await p.locator('#help').boundingBox())!;
      expect(help.x).toBeGreaterThanOrEqual(0);
      expect(help.x + help.width).toBeLessThanOrEqual(390);
    } finally {
      await context.close();
    }
  });

  it('a saved session with a damaged canvas and a damaged library pose, on a character this browser no longer has: the rest comes back, each loss is said, the record is kept whole', async () => {
    await inFreshTab(async (p) => {
      const upper = await canvas(p, /upper.?lip/i);
      const brow = await canvas(p, /brow/i);
      await drawStroke(p, upper, smile);
      await drawStroke(p, brow, raise);
      for (const name of ['Good one', 'Bad one']) {
        await p.fill('#pose-name', name);
        await p.click('#save-pose');
      }
      await call(p, 'save');
      const drawn = await call<{ canvases: Record<string, unknown> }>(p, 'getPose');
      // damaged from a plain page of the same origin (the app saves on the way out)
      await p.goto(server.url + 'not-the-app');
      await p.evaluate((browId) => new Promise<void>((ok, fail) => {
        const req = indexedDB.open('sketch-express', 1);
        req.onsuccess = () => {
          const tx = req.result.transaction('kv', 'readwrite');
          const store = tx.objectStore('kv');
          const get = store.get('session');
          get.onsuccess = () => {
            const s = get.result;
            s.doc.canvases[browId].editPoints = ['x', 0.5];
            s.library.find((e: { name: string }) => e.name === 'Bad one').pose = 'garbage';
            s.character = 'Nobody';
            store.put(s, 'session');
          };
          tx.oncomplete = () => { req.result.close(); ok(); };
          tx.onerror = () => fail(tx.error);
        };
      }), brow.id);
      await open(p);
      await expect.poll(() => call<Message[]>(p, 'messages').then((m) => m.map((x) => x.text).join('\n'))).toMatch(/"Nobody", a character this browser no longer has.*shown on Ava/);
      const messages = await call<Message[]>(p, 'messages');
      const error = messages.find((m) => m.kind === 'error')?.text ?? '';
      expect(error).toMatch(new RegExp(`Part of the saved session could not be read \\(canvas "${brow.id}" has bad edit points; library pose "Bad one": .*\\); the rest is restored\\. The session as it was saved is kept as "corrupt-`));
      const pose = await call<{ canvases: Record<string, unknown> }>(p, 'getPose');
      expect(pose.canvases[upper.id]).toEqual(drawn.canvases[upper.id]);
      expect(pose.canvases[brow.id], 'the damaged canvas is back at rest').toBeUndefined();
      expect((await p.locator('#library').textContent()) ?? '').toContain('Good one');
      expect((await p.locator('#library').textContent()) ?? '').not.toContain('Bad one');
      // the whole record, damage and all, is kept, and opens again from Help → Kept copies
      const aside = (await storedKeys(p)).filter((k) => k.startsWith('corrupt-'));
      expect(aside).toHaveLength(1);
      const kept = await p.evaluate((key) => new Promise<{ library: { name: string }[]; character: string }>((ok) => {
        const req = indexedDB.open('sketch-express', 1);
        req.onsuccess = () => { const g = req.result.transaction('kv').objectStore('kv').get(key); g.onsuccess = () => { req.result.close(); ok(g.result); }; };
      }), aside[0]);
      expect(kept.library.map((e) => e.name)).toEqual(['Bad one', 'Good one']);
      expect(kept.character).toBe('Nobody');
      await p.click('#help-button');
      await p.click('#kept-button');
      const row = p.locator('#kept-list > li').first();
      await expect.poll(() => row.textContent()).toMatch(/Nobody: 1 canvas drawn, 1 pose in the library, 0 keys.*Damaged, opened without: canvas/);
      expect(await row.getByRole('button', { name: /^Open/ }).count()).toBe(1);
      await p.screenshot({ path: join(out, 'robust-10-damaged-session.png') });
    });
  });

  it('an error up for a while stays behind when the wizard opens (a fresh one goes along into it, and back out)', async () => {
    await inFreshTab(async (p) => {
      // (an animation file's error, then a pose file's: two topics, so the second does not replace the first)
      await p.setInputFiles('#tl-upload', { name: 'old.json', mimeType: 'application/json', buffer: Buffer.from('{"hello": "world"}') });
      const old = p.locator('.message.error', { hasText: 'old.json' });
      await expect.poll(() => old.count()).toBe(1);
      await old.evaluate((el) => { (el as HTMLElement).dataset.shown = String(Date.now() - 60_000); }); // (a minute ago)
      await p.setInputFiles('#upload-pose', { name: 'fresh.json', mimeType: 'application/json', buffer: Buffer.from('[1, 2') });
      await expect.poll(() => p.locator('.message.error', { hasText: 'fresh.json' }).count()).toBe(1);
      expect(await old.count()).toBe(1);
      await p.click('#setup-button');
      await expect.poll(() => p.locator('#wiz-messages .message.error', { hasText: 'fresh.json' }).count()).toBe(1);
      expect(await p.locator('.message.error', { hasText: 'old.json' }).count()).toBe(0);
      await p.click('#wiz-done');
      await expect.poll(() => p.locator('#status .message.error', { hasText: 'fresh.json' }).count()).toBe(1);
    });
  });

  it('a saved session whose strokes are not an object at all: the library comes back, the face at rest, the loss said', async () => {
    await inFreshTab(async (p) => {
      await drawStroke(p, await canvas(p, /upper.?lip/i), smile);
      await p.fill('#pose-name', 'Still here');
      await p.click('#save-pose');
      await call(p, 'save');
      await p.goto(server.url + 'not-the-app');
      await patchStored(p, 'session', { doc: 42 });
      await open(p);
      await expect.poll(() => call<Message[]>(p, 'messages').then((m) => m.find((x) => x.kind === 'error')?.text ?? ''))
        .toMatch(/^Part of the saved session could not be read \(the strokes and the timeline are not an object\); the rest is restored\./);
      expect((await call<{ canvases: Record<string, unknown> }>(p, 'getPose')).canvases).toEqual({});
      expect((await p.locator('#library').textContent()) ?? '').toContain('Still here');
    });
  });

  it('the keyboard: Delete clears the canvas from the drawing window, not from a focused "button" label, summary or the timeline track; with Help open no shortcut acts behind it', async () => {
    await inFreshTab(async (p) => {
      const upper = await canvas(p, /upper.?lip/i);
      await drawStroke(p, upper, smile);
      const drawn = () => call<{ canvases: Record<string, unknown> }>(p, 'getPose').then((x) => Object.keys(x.canvases));
      expect(await drawn()).toEqual([upper.id]);
      for (const target of ['#upload-label', '#import-label', 'summary', '#tl-track']) {
        const el = p.locator(target).first();
        if (!(await el.count())) throw new Error(`no ${target} on the page`);
        await el.focus();
        await p.keyboard.press('Delete');
        await p.keyboard.press('Backspace');
        expect(await drawn(), `Delete on ${target}`).toEqual([upper.id]);
      }
      await p.click('#help-button');
      await expect.poll(() => p.evaluate(() => !!document.querySelector('dialog[open]'))).toBe(true);
      for (const key of ['Delete', 'Control+z', 'Shift+F', '1']) await p.keyboard.press(key);
      expect(await drawn(), 'behind the Help dialog').toEqual([upper.id]);
      await p.keyboard.press('Escape');
      await expect.poll(() => p.evaluate(() => !!document.querySelector('dialog[open]'))).toBe(false);
      // an uploaded pose's name from another tool: on one line, trimmed, 60 characters at most (as a typed one)
      const pose = await call<{ name?: string }>(p, 'getPose');
      const long = '  Big\n\tsmile   ' + 'x'.repeat(100) + ' ';
      await p.setInputFiles('#upload-pose', { name: 'other-tool.json', mimeType: 'application/json', buffer: Buffer.from(JSON.stringify({ ...pose, name: long })) });
      await expect.poll(() => p.locator('#library > li').first().getAttribute('data-pose')).toBe(('Big smile ' + 'x'.repeat(100)).slice(0, 60));
      // a name saved twice is told apart (the list and the downloaded files)
      for (let i = 0; i < 2; i++) {
        await p.fill('#pose-name', 'Twice');
        await p.click('#save-pose');
      }
      expect(await p.locator('#library > li').evaluateAll((li) => li.slice(0, 2).map((e) => (e as HTMLElement).dataset.pose))).toEqual(['Twice (2)', 'Twice']);
      await p.locator('#ink').focus();
      await p.keyboard.press('Delete');
      expect(await drawn()).toEqual([]);
    });
  });

  it('kept copies: another tab\'s work and an unreadable session are listed (Help → Kept copies); one downloads, opens in place of the session (kept in turn), and deletes on a second click', async () => {
    await inFreshTab(async (p) => {
      const upper = await canvas(p, /upper.?lip/i);
      await drawStroke(p, upper, smile);
      await p.fill('#pose-name', 'Kept smile');
      await p.click('#save-pose');
      await call(p, 'save');
      // what a second tab's conflict and a corrupt start would have left
      await p.evaluate(() => new Promise<void>((ok) => {
        const req = indexedDB.open('sketch-express', 1);
        req.onsuccess = () => {
          const tx = req.result.transaction('kv', 'readwrite');
          const store = tx.objectStore('kv');
          const get = store.get('session');
          get.onsuccess = () => {
            store.put(get.result, 'conflict-2026-01-02T03:04:05.000Z');
            store.put({ version: 7 }, 'corrupt-2026-01-01T00:00:00.000Z');
          };
          tx.oncomplete = () => { req.result.close(); ok(); };
        };
      }));
      // the session moves on without them: the face reset, the library emptied
      await p.click('#reset-face');
      await p.getByRole('button', { name: /delete pose/i }).click();
      await call(p, 'save');
      expect(await p.locator('#library').textContent()).not.toContain('Kept smile');

      await p.click('#help-button');
      // Help opens at its top (its title has the focus, not the Close button at the end)
      expect(await p.evaluate(() => [document.getElementById('help')!.scrollTop, document.activeElement?.id])).toEqual([0, 'help-title']);
      await expect.poll(() => p.locator('#kept-button').textContent()).toBe('Kept copies (2)…');
      await p.click('#kept-button');
      const rows = p.locator('#kept-list > li');
      await expect.poll(() => rows.count()).toBe(2);
      const conflict = rows.nth(0);
      expect(await conflict.textContent()).toMatch(/Work from another tab.*Ava: 1 canvas drawn, 1 pose in the library, 0 keys/);
      expect(await rows.nth(1).textContent()).toMatch(/Unreadable session.*Cannot be opened: unknown version 7\./);
      expect(await rows.nth(1).getByRole('button', { name: /^Open/ }).count(), 'an unreadable session cannot be opened').toBe(0);
      await p.screenshot({ path: join(out, 'robust-9-kept-copies.png') });

      const [download] = await Promise.all([p.waitForEvent('download'), conflict.getByRole('button', { name: /^Download/ }).click()]);
      expect(download.suggestedFilename()).toBe('sketch-express-conflict-2026-01-02T03_04_05.000Z.json');
      const kept = JSON.parse(readFileSync(await download.path(), 'utf8'));
      expect(kept.library.map((e: { name: string }) => e.name)).toEqual(['Kept smile']);

      await Promise.all([p.waitForEvent('load'), conflict.getByRole('button', { name: /^Open/ }).click()]);
      await p.waitForFunction(() => (window as any).sketchExpress);
      await p.evaluate(async () => { await (window as any).sketchExpress.ready; });
      expect(await p.locator('#library').textContent()).toContain('Kept smile');
      expect(Object.keys((await call<{ canvases: Record<string, unknown> }>(p, 'getPose')).canvases)).toContain(upper.id);
      const keys = await storedKeys(p);
      expect(keys).not.toContain('conflict-2026-01-02T03:04:05.000Z');
      expect(keys.filter((k) => k.startsWith('replaced-')), 'the session it replaced is kept').toHaveLength(1);

      // the replaced one lists first (newest); the unreadable one deletes on a second click
      await p.keyboard.press('?');
      await p.click('#kept-button');
      await expect.poll(() => rows.count()).toBe(2);
      expect(await rows.nth(0).textContent()).toMatch(/Session replaced by an opened copy.*Ava: 0 canvases drawn, 0 poses in the library/);
      const del = rows.nth(1).getByRole('button', { name: /^Delete/ });
      await del.click();
      expect(await del.textContent()).toBe('Delete for good?');
      expect(await storedKeys(p)).toContain('corrupt-2026-01-01T00:00:00.000Z');
      await del.click();
      await expect.poll(() => rows.count()).toBe(1);
      expect(await storedKeys(p)).not.toContain('corrupt-2026-01-01T00:00:00.000Z');
    });
  });
});
