// End-to-end: bring your own rigged face (issue 5) in headless chromium. Imports the third-party
// rigs of ../shared/fixtures/rigs through the file picker, accepts the auto-setup, draws, edits
// the setup in the wizard (3D picking, list, mirror, grips), saves the XML and loads it on the
// bundled cast, and checks that bad files leave the session alone. Screenshots go to
// packages/app/test/output/wizard-*.png: look at them.
import { existsSync, mkdirSync, mkdtempSync, readFileSync, rmSync, truncateSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import type { Browser, Page } from 'playwright-core';
import { NodeIO } from '@gltf-transform/core';
import { readModelBytes } from '../../cli/src/model/read-model.ts';
import { REPO_ROOT } from '../../cli/src/repo-root.ts';
import { FIXTURES } from '../../cli/test/fixtures.ts';
import { cliSolve, largestGap } from './cli-solve.ts';
import { drawStroke as drawOnCanvas, settle as settleFrames } from './page-strokes.ts';
import { parseSetup as parseSetupXml } from '@sketch-express/core';
// @ts-expect-error -- plain JS helper shared with the benchmark
import { characterSource, chromiumAvailable } from '../scripts/harness.js';
import { openApp } from './open-app.ts';

type Vec3 = [number, number, number];
type Joints = Record<string, Vec3>;
interface CanvasInfo { id: string; label: string; rect: { x: number; y: number; width: number; height: number }; jointNames: string[] }
interface PoseJson { canvases: Record<string, { editPoints: [number, number][] }> }

const ROCKETBOX = join(FIXTURES, 'Male_Adult_08.glb');
const MAKEHUMAN = join(FIXTURES, 'makehuman_default_rig.glb');
const source = characterSource() as { query: string; dev: boolean } | null;
const skip = !chromiumAvailable() ? 'no /usr/bin/chromium (apt-get install -y chromium)'
  : !source || source.dev ? 'needs the bundled cast (assets/characters/index.json; npm run build:characters)'
  : !existsSync(ROCKETBOX) || !existsSync(MAKEHUMAN) ? `no third-party rigs in ${FIXTURES} (../shared/fixtures/rigs: Male_Adult_08.glb, makehuman_default_rig.glb)` : '';
if (skip) console.warn(`setup wizard e2e tests skipped: ${skip}`);

const out = join(import.meta.dirname, 'output');
mkdirSync(out, { recursive: true });

/** A valid GLB with one triangle mesh and no skin. */
function glbWithoutSkin(): Buffer {
  const bin = Buffer.from(new Float32Array([0, 0, 0, 1, 0, 0, 0, 1, 0]).buffer);
  const json = {
    asset: { version: '2.0' }, scene: 0, scenes: [{ nodes: [0] }], nodes: [{ mesh: 0, name: 'Triangle' }],
    meshes: [{ primitives: [{ attributes: { POSITION: 0 } }] }],
    accessors: [{ bufferView: 0, componentType: 5126, count: 3, type: 'VEC3', min: [0, 0, 0], max: [1, 1, 0] }],
    bufferViews: [{ buffer: 0, byteLength: 36 }], buffers: [{ byteLength: 36 }],
  };
  let text = JSON.stringify(json);
  while (text.length % 4) text += ' ';
  const jsonChunk = Buffer.from(text);
  const header = Buffer.alloc(12);
  const total = 12 + 8 + jsonChunk.length + 8 + bin.length;
  header.writeUInt32LE(0x46546c67, 0); header.writeUInt32LE(2, 4); header.writeUInt32LE(total, 8);
  const c0 = Buffer.alloc(8); c0.writeUInt32LE(jsonChunk.length, 0); c0.writeUInt32LE(0x4e4f534a, 4);
  const c1 = Buffer.alloc(8); c1.writeUInt32LE(bin.length, 0); c1.writeUInt32LE(0x004e4942, 4);
  return Buffer.concat([header, c0, jsonChunk, c1, bin]);
}

/** Deterministic RNG (mulberry32) so a failing fuzz case can be replayed from the seed in the test name. */
function rng(seed: number): () => number {
  return () => {
    seed |= 0; seed = (seed + 0x6d2b79f5) | 0;
    let t = Math.imul(seed ^ (seed >>> 15), 1 | seed);
    t = (t + Math.imul(t ^ (t >>> 7), 61 | t)) ^ t;
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

describe.skipIf(!!skip)('setup wizard end to end', () => {
  let server: { url: string; close(): Promise<void> };
  let chrome: { browser: Browser; close(): Promise<void> };
  let page: Page;
  let tmp: string;
  let errors: string[] = [];
  const xml: Record<string, string> = {};
  /** The smile drawn on the bundled character before any import (with its neutral curves). */
  let avaPose: PoseJson;

  const api = <T>(fn: string, ...args: unknown[]): Promise<T> =>
    page.evaluate(({ fn, args }) => (window as any).sketchExpress[fn](...args), { fn, args }) as Promise<T>;
  /** Calls the API and returns the rejection message ('' when it resolved). */
  const apiError = (fn: string, ...args: unknown[]): Promise<string> =>
    page.evaluate(({ fn, args }) => (window as any).sketchExpress[fn](...args).then(() => '', (e: Error) => e.message || String(e)), { fn, args });
  const shot = (name: string) => page.screenshot({ path: join(out, `wizard-${name}.png`) });
  const lastError = async () => (await api<{ kind: string; text: string }[]>('messages')).filter((m) => m.kind === 'error').at(-1)?.text ?? '';
  const canvases = () => api<CanvasInfo[]>('getCanvases');
  const settle = () => settleFrames(page);

  const drawStroke = (c: CanvasInfo, f: (u: number) => [number, number]) => drawOnCanvas(page, c, f);
  const moved = (a: Joints, b: Joints, names: string[]) => Math.max(...names.map((n) => Math.hypot(a[n][0] - b[n][0], a[n][1] - b[n][1], a[n][2] - b[n][2])));

  /** The session a user would lose: the pose and the pose library. */
  const session = async () => ({
    pose: await api<PoseJson>('getPose'),
    library: await page.locator('#library li[data-pose]').count(),
    character: await api<string>('getCharacter'),
  });

  beforeAll(async () => {
    tmp = mkdtempSync(join(tmpdir(), 'sketch-express-wizard-'));
    ({ server, chrome, page, errors } = await openApp());
    // A session worth keeping: a smile on the bundled character, saved to the library.
    const upper = (await canvases()).find((c) => c.id === 'upperLip')!;
    await drawStroke(upper, (u) => [0.05 + 0.9 * u, 0.15 + 0.6 * Math.sin(Math.PI * u)]);
    await page.fill('#pose-name', 'before import');
    await page.click('#save-pose');
    avaPose = await api<PoseJson>('getPose');
  });

  afterAll(async () => {
    await chrome?.close();
    await server?.close();
    if (tmp) rmSync(tmp, { recursive: true, force: true });
  });

  for (const [file, character, brow] of [[ROCKETBOX, 'Male_Adult_08', 'brows'], [MAKEHUMAN, 'makehuman_default_rig', 'browL']] as const) {
    it(`imports ${character} with the file picker, accepts the auto-setup, and draws on the mouth and a brow`, async () => {
      const t0 = Date.now();
      await page.setInputFiles('#import-model', file);
      await expect.poll(() => api<string>('getCharacter'), { timeout: 30_000 }).toBe(character);
      const importMs = Date.now() - t0;
      console.log(`import ${character}: ${importMs} ms to the main character (SwiftShader)`);
      await expect.poll(() => page.locator('#setup-panel').isVisible()).toBe(true);
      await page.waitForTimeout(300);
      await shot(`${character}-1-imported`);
      const pickable = await api<string[]>('setupPickableJoints');
      expect(pickable.length).toBeGreaterThan(10);
      // The auto-setup found the eye joints the gaze turns; the wizard shows them, and can unset them.
      const eyes = character === 'Male_Adult_08' ? ['Bip01 LEye', 'Bip01 REye'] : ['eye.L', 'eye.R'];
      expect([await page.locator('#wiz-eye-left').inputValue(), await page.locator('#wiz-eye-right').inputValue()]).toEqual(eyes);
      await page.selectOption('#wiz-eye-left', '');
      expect(await api<string>('getSetup')).not.toMatch(/<eyes /);
      await page.selectOption('#wiz-eye-left', eyes[0]);
      expect(await api<string>('getSetup')).toContain(`<eyes left="${eyes[0]}" right="${eyes[1]}"/>`);
      // One glTF mesh holds the whole body (its primitives): no other mesh to collide with, and the
      // skin is never offered as its own collider; its materials are, as parts (MakeHuman's eyes
      // and teeth, which the auto-setup chose for the lids and lips).
      const parts = character === 'Male_Adult_08' ? ['m014_body', 'm014_head', 'm014_opacity'] : ['skin', 'eye', 'teeth', 'tongue'];
      expect((await page.locator('#wiz-colliders').textContent())!.replace(/\s+/g, ' ')).toBe(`Colliders: no other mesh.Parts of the skin (its materials; a part made a collider leaves the skin): ${parts.join(' ')}`);
      if (character !== 'Male_Adult_08') {
        await page.selectOption('#wiz-canvas-list', 'upperLidR');
        expect(await page.getByLabel('Collider MakeHuman_base_hm08/eye', { exact: true }).isChecked()).toBe(true);
        expect(await page.getByLabel('Collider MakeHuman_base_hm08/teeth', { exact: true }).isChecked()).toBe(false);
        // ... but its lid bones sit at the centres of the eyeballs: the wizard says they do not collide with them
        expect(await page.locator('#wiz-summary').textContent()).toContain('Note: upperLidR: joint "orbicularis03.R" sits inside collider mesh "MakeHuman_base_hm08/eye" at rest, so it does not collide with it;');
      }
      // Markers are on the face view.
      const p = await api<{ x: number; y: number } | null>('setupJointScreenPoint', pickable[0]);
      const view = await page.locator('#face-view').boundingBox();
      expect(p).toBeTruthy();
      expect(p!.x).toBeGreaterThan(view!.x);
      expect(p!.x).toBeLessThan(view!.x + view!.width);

      await page.click('#wiz-done');
      await settle(); // accept the proposal
      await expect.poll(() => page.locator('#setup-panel').isVisible()).toBe(false);
      const list = await canvases();
      const upper = list.find((c) => c.id === 'upperLip')!;
      const browC = list.find((c) => c.id === brow)!;
      expect(upper, list.map((c) => c.id).join(', ')).toBeTruthy();
      expect(browC).toBeTruthy();
      // A canvas without a stroke takes the imported setup's own d, not the previous character's
      // for the same canvas id (the upper lip keeps the stroke drawn before, and its d).
      const proposed = Number(/<canvas id="lowerLip"[^>]* dx="([^"]+)"/.exec(await api<string>('getSetup'))![1]);
      await page.locator('#canvas-select').selectOption('lowerLip');
      await expect.poll(() => page.locator('#dx-out').textContent()).toBe(`${(proposed * 1000).toFixed(1)} mm`);
      // The bundled cast in the retargeting view has another rig: clear the stroke drawn on Ava
      // first, so its upper lip is at rest too.
      await page.locator('#canvas-select').selectOption('upperLip');
      await page.click('#clear-canvas');
      const rest = await api<Joints>('getJointPositions');
      expect(await api<string[]>('getCharacters')).toContain('Ava');
      const avaRest = await api<Joints>('getJointPositions', 'Ava');
      await drawStroke(upper, (u) => [0.2 + 0.6 * u, 0.1 + 0.65 * Math.sin(Math.PI * u)]);
      const smile = await api<Joints>('getJointPositions');
      expect(moved(smile, rest, upper.jointNames)).toBeGreaterThan(1e-4);
      // The corners (first and last edit point) rise for a U-shaped stroke.
      expect(smile[upper.jointNames[0]][1]).toBeGreaterThan(rest[upper.jointNames[0]][1]);
      // ... and Ava smiles along: the stroke transfers to her 7-joint upper lip by the neutral
      // curves (sketched on one rig, used on another).
      await expect.poll(async () => {
        const ava = await api<Joints>('getJointPositions', 'Ava');
        return Math.min(...['lips.L', 'lips.R'].map((j) => ava[j][1] - avaRest[j][1]));
      }).toBeGreaterThan(5e-4);
      // The library pose saved on Ava applies to this rig: its upper lip (7 edit points) is
      // carried to this rig's joints, and the mouth moves; undo goes back to the drawn smile.
      await page.getByRole('button', { name: 'Apply pose: before import' }).click();
      expect((await api<{ kind: string; text: string }[]>('messages')).at(-1)!.text).toMatch(/^Applied pose "before import"; carried to this rig's joints by the neutral curves: upperLip\.$/);
      expect(moved(await api<Joints>('getJointPositions'), rest, upper.jointNames)).toBeGreaterThan(1e-4);
      await api('undo');
      expect(moved(await api<Joints>('getJointPositions'), smile, upper.jointNames)).toBeLessThan(1e-9);
      // So does an animation keyed on Ava: every key is carried over; at its smile key the mouth moves.
      const note = await api<string>('loadAnimation', { version: 1, fps: 30, keys: [{ time: 0, pose: { version: 1, canvases: {} } }, { time: 1, pose: avaPose }] });
      expect(note).toBe("carried to this rig's joints by the neutral curves: upperLip");
      await api('setTime', 1);
      expect(moved(await api<Joints>('getJointPositions'), rest, upper.jointNames)).toBeGreaterThan(1e-4);
      await api('undo'); // the animation load
      // A face capture too: this rig has no blendshapes, so it is read on Ava's and carried over;
      // at the jaw-open key this rig's lower lip goes down.
      const lower = list.find((c) => c.id === 'lowerLip')!;
      const take = ['time,JawOpen'];
      for (let f = 0; f <= 30; f++) take.push(`${(f / 30).toFixed(4)},${(Math.sin((Math.PI * f) / 30) ** 2).toFixed(4)}`);
      const logBefore = (await api<unknown[]>('messages')).length;
      await page.setInputFiles('#tl-upload', { name: 'take.csv', mimeType: 'text/csv', buffer: Buffer.from(take.join('\n')) });
      await page.click('#capture-load');
      await page.waitForFunction((from) => (window as any).sketchExpress.messages().slice(from).some((m: any) => /^(Loaded|Could not load) .*take\.csv/.test(m.text)), logBefore);
      expect((await api<{ kind: string; text: string }[]>('messages')).at(-1)!.text).toMatch(/^Loaded the face capture take\.csv: \d+ keys at 30 fps, read on Ava's blendshapes \(1 of the capture's 1\)/);
      await api('setTime', 0.5);
      const jawOpen = await api<Joints>('getJointPositions');
      const drop = lower.jointNames.reduce((m, j) => Math.min(m, jawOpen[j][1] - rest[j][1]), 0);
      expect(drop).toBeLessThan(-2e-3);
      await api('undo'); // the capture load
      await api('setTime', 0);
      await drawStroke(browC, (u) => [0.05 + 0.9 * u, 0.6 - 0.45 * Math.sin(Math.PI * u)]);
      const browUp = await api<Joints>('getJointPositions');
      expect(moved(browUp, smile, browC.jointNames)).toBeGreaterThan(1e-4);
      if (brow === 'brows') {
        // ... and Ava's brows rise along: Rocketbox's one canvas across the face ("brows", a brow
        // joint on the centre line) feeds both of hers (browR, browL)
        await expect.poll(async () => {
          const ava = await api<Joints>('getJointPositions', 'Ava');
          return Math.min(...['brow.T.R.002', 'brow.T.L.002'].map((j) => ava[j][1] - avaRest[j][1]));
        }).toBeGreaterThan(1e-3);
      }
      // What the app shows is what a batch writes: `sketch-express solve` of this setup and pose
      // on the same file puts every joint where the app has it (the skin is all of the model's
      // primitives in both, with the file's normals).
      expect(largestGap(browUp, await cliSolve(file, await api<string>('getSetup'), await api<unknown>('getPose')))).toBeLessThan(1e-6);
      // Gaze: this rig has no eye shapes, so the auto-setup's <eyes> joints turn (30° at the pad's edge)
      // while Ava in the retargeting view looks through her eye blendshapes.
      expect(await page.locator('#gaze-pad').isVisible()).toBe(true);
      await api('setGaze', [1, 0]);
      const turns = await api<Record<string, number>>('getEyeTurns');
      expect(Object.keys(turns)).toHaveLength(2);
      for (const [eye, deg] of Object.entries(turns)) expect(deg, eye).toBeCloseTo(30, 3);
      expect((await api<Record<string, number>>('getGazeWeights', 'Ava')).eyeLookOutLeft).toBe(1);
      await page.waitForTimeout(300);
      await shot(`${character}-2-drawn`);
      await api('undo');
      expect(Object.values(await api<Record<string, number>>('getEyeTurns')).every((d) => d < 1e-6)).toBe(true);
      xml[character] = await api<string>('getSetup');
      expect(xml[character]).toContain('<canvas id="upperLip"');
      expect(xml[character]).toMatch(/<eyes left="[^"]+" right="[^"]+"\/>/);
      // The starter poses show this character, rendered here (the files are of the bundled cast),
      // each its own picture; drawing meanwhile lost nothing (the pose is as it was).
      const before = await api<PoseJson>('getPose');
      const starterSrcs = () => page.locator('#starter-poses img').evaluateAll((imgs) => imgs.map((i) => (i as HTMLImageElement).src));
      await expect.poll(async () => (await starterSrcs()).filter((src) => src.startsWith('data:image/jpeg')).length, { timeout: 20_000 }).toBe((await starterSrcs()).length);
      expect(new Set(await starterSrcs()).size).toBe((await starterSrcs()).length);
      expect(await api<PoseJson>('getPose')).toEqual(before);
      if (character === 'Male_Adult_08') {
        // Same joint count, another rig: Rocketbox's cheek (RCheek, RCaninus) and Ava's (cheek.B.R,
        // cheek.T.R) sit differently in their windows. A stroke on this rig's neutral cheek curve
        // leaves Ava's cheek at rest too (the neutral curves carry it), not 5–9 mm off.
        const cheek = list.find((c) => c.id === 'cheekR')!;
        await drawStroke(cheek, (u) => [0.1 + 0.8 * u, 0.5]);
        const drawn = (await api<PoseJson>('getPose')).canvases.cheekR as PoseJson['canvases'][string] & { neutral: [number, number][] };
        await api('loadPose', { format: 'sketch-express-pose', version: 1, name: 'cheek at rest', canvases: { cheekR: { ...drawn, editPoints: drawn.neutral } } });
        const avaCheek = ['cheek.B.R', 'cheek.T.R'];
        expect(moved(await api<Joints>('getJointPositions'), rest, cheek.jointNames)).toBeLessThan(1e-4);
        expect(moved(await api<Joints>('getJointPositions', 'Ava'), avaRest, avaCheek)).toBeLessThan(2e-4);
        // ... and a stroke lifting this rig's cheek lifts Ava's
        await drawStroke(cheek, (u) => [0.1 + 0.8 * u, 0.15]);
        const ava = await api<Joints>('getJointPositions', 'Ava');
        for (const j of avaCheek) expect(ava[j][1] - avaRest[j][1], j).toBeGreaterThan(1e-3);
        await api('undo');
        await api('undo');
        await api('undo');
        expect(await api<PoseJson>('getPose')).toEqual(before);
      }
      expect(errors).toEqual([]);
    });
  }

  it('picks joints in 3D and from the list, reorders, mirrors, renames, places and deletes canvases', async () => {
    await api('setCharacter', 'Male_Adult_08');
    await page.click('#setup-button');
    await expect.poll(() => page.locator('#setup-panel').isVisible()).toBe(true);
    await settle();
    await page.click('#wiz-new');
    await page.fill('#wiz-canvas-name', 'Right masseter');
    await page.press('#wiz-canvas-name', 'Enter');
    // Into the free top-left corner with the number fields.
    for (const [id, v] of [['#wiz-x', '0'], ['#wiz-y', '0'], ['#wiz-w', '140'], ['#wiz-h', '80']]) { await page.fill(id, v); await page.press(id, 'Tab'); }
    // Click a joint the auto-setup left out, on the 3D face (raycast against its marker).
    const p = await api<{ x: number; y: number } | null>('setupJointScreenPoint', 'Bip01 RMasseter');
    expect(p).toBeTruthy();
    await page.mouse.click(p!.x, p!.y);
    await expect.poll(async () => (await canvases()).find((c) => c.label === 'Right masseter')?.jointNames).toEqual(['Bip01 RMasseter']);
    // And one from the searchable list.
    await page.fill('#wiz-joint-search', 'rcheek');
    await page.getByRole('button', { name: /Add Bip01 RCheek/ }).click();
    let mine = (await canvases()).find((c) => c.label === 'Right masseter')!;
    expect(mine.jointNames).toEqual(['Bip01 RMasseter', 'Bip01 RCheek']);
    await page.getByRole('button', { name: 'Move up Bip01 RCheek' }).click();
    mine = (await canvases()).find((c) => c.label === 'Right masseter')!;
    expect(mine.jointNames).toEqual(['Bip01 RCheek', 'Bip01 RMasseter']);
    await page.waitForTimeout(300);
    await shot('3-picked');
    // Move with the keyboard on the move grip, resize by dragging the resize grip.
    const before = (await canvases()).find((c) => c.label === 'Right masseter')!;
    await page.getByRole('button', { name: /^Move canvas Right masseter/ }).focus();
    await page.keyboard.press('Shift+ArrowRight');
    await page.keyboard.press('ArrowRight');
    await expect.poll(async () => (await canvases()).find((c) => c.label === 'Right masseter')!.rect.x).toBeGreaterThan(before.rect.x + 5);
    // Mirror left ↔ right by names.
    await page.click('#wiz-mirror');
    const twin = (await canvases()).find((c) => c.jointNames.includes('Bip01 LMasseter'))!;
    expect(twin.jointNames).toEqual(['Bip01 LMasseter', 'Bip01 LCheek']);
    expect(twin.label).toBe('Left masseter');
    expect((await api<{ text: string }[]>('messages')).at(-1)?.text).toBe('Mirrored "Right masseter" to "Left masseter"; "Left masseter" is now the canvas selected.');
    // Save XML names the file after the setup, without the model's .glb
    const [download] = await Promise.all([page.waitForEvent('download'), page.click('#wiz-save')]);
    expect(download.suggestedFilename()).toMatch(/^Auto-setup_for_Male_Adult_08\.xml$/);
    // (the mirror selected the twin: grips show on the selected canvas only)
    await page.selectOption('#wiz-canvas-list', { label: 'Right masseter (2)' });
    const grip = await page.getByRole('button', { name: /^Resize canvas Right masseter/ }).boundingBox();
    await page.mouse.move(grip!.x + grip!.width / 2, grip!.y + grip!.height / 2);
    await page.mouse.down();
    await page.mouse.move(grip!.x + 40, grip!.y + 30, { steps: 4 });
    await page.mouse.up();
    const after = (await canvases()).find((c) => c.label === 'Right masseter')!;
    expect(after.rect.width).toBeGreaterThan(before.rect.width + 20);
    // Setup edits undo like strokes, one step each: the resize (one step for the whole drag),
    // then the mirror; redo brings both back.
    const masseter = async () => (await canvases()).find((c) => c.label === 'Right masseter')!;
    const hasTwin = async () => (await canvases()).some((c) => c.jointNames.includes('Bip01 LMasseter'));
    await page.keyboard.press('Control+z');
    await expect.poll(async () => (await masseter()).rect.width).toBeCloseTo(before.rect.width, 0);
    expect(await hasTwin()).toBe(true);
    await page.keyboard.press('Control+z');
    await expect.poll(hasTwin).toBe(false);
    await page.keyboard.press('Control+Shift+z');
    await expect.poll(hasTwin).toBe(true);
    await page.keyboard.press('Control+Shift+z');
    await expect.poll(async () => (await masseter()).rect.width).toBeCloseTo(after.rect.width, 0);
    await page.waitForTimeout(300);
    await shot('4-mirrored-placed');
    // Draw on the new canvas while setting up: the face moves.
    const rest = await api<Joints>('getJointPositions');
    await drawStroke(after, (u) => [0.1 + 0.8 * u, 0.7 - 0.4 * u]);
    expect(moved(await api<Joints>('getJointPositions'), rest, after.jointNames)).toBeGreaterThan(1e-5);
    // Delete both new canvases again; the joints go back to nobody.
    await page.selectOption('#wiz-canvas-list', { label: `${twin.label} (2)` });
    await page.click('#wiz-delete');
    await page.selectOption('#wiz-canvas-list', { label: 'Right masseter (2)' });
    await page.click('#wiz-delete');
    const ids = (await canvases()).map((c) => c.label);
    expect(ids).not.toContain('Right masseter');
    // Undo brings the last deleted canvas back with its joints; redo deletes it again.
    await page.click('#undo');
    await expect.poll(async () => (await canvases()).find((c) => c.label === 'Right masseter')?.jointNames).toEqual(['Bip01 RCheek', 'Bip01 RMasseter']);
    await page.click('#redo');
    await expect.poll(async () => (await canvases()).map((c) => c.label)).not.toContain('Right masseter');
    // Undo from another character: the setup edit is undone on the rig it was made on, which
    // comes back as the main character; redo from elsewhere re-applies it there too.
    const labels = async () => (await canvases()).map((c) => c.label);
    await api('setCharacter', 'Ava');
    expect(await labels()).not.toContain('Right masseter');
    await api('undo');
    expect(await api<string>('getCharacter')).toBe('Male_Adult_08');
    expect(await labels()).toContain('Right masseter');
    const infos = (await api<{ kind: string; text: string }[]>('messages')).filter((m) => m.kind === 'info');
    expect(infos.at(-1)?.text).toMatch(/Back on Male_Adult_08/);
    await api('setCharacter', 'Ava');
    await api('redo');
    expect(await api<string>('getCharacter')).toBe('Male_Adult_08');
    expect(await labels()).not.toContain('Right masseter');
    // A centre canvas has no twin: a message, nothing changes.
    const setup = await api<string>('getSetup');
    await page.selectOption('#wiz-canvas-list', 'upperLip');
    await page.click('#wiz-mirror');
    expect(await lastError()).toMatch(/Upper lip.*spans both sides/);
    expect(await api<string>('getSetup')).toBe(setup);
    expect(errors).toEqual([]);
  });

  it('sets what a canvas stops at, its collision gap and slide gap (empty: automatic); undo takes them back', async () => {
    const canvasXml = (xml: string, id: string) => xml.match(new RegExp(`<canvas id="${id}"[^>]*>`))?.[0] ?? '';
    await page.selectOption('#wiz-canvas-list', 'lowerLip');
    // What the Rocketbox auto-setup proposes: the lower lip stops at the upper lip, automatic gap.
    expect(await page.inputValue('#wiz-stop-at')).toBe('upperLip');
    expect(await page.inputValue('#wiz-gap')).toBe('');
    await page.selectOption('#wiz-stop-at', '');
    expect(canvasXml(await api<string>('getSetup'), 'lowerLip')).not.toContain('stopAt=');
    await page.selectOption('#wiz-stop-at', 'upperLip');
    await page.fill('#wiz-gap', '1.5');
    await page.press('#wiz-gap', 'Tab');
    await page.fill('#wiz-slide-gap', '0.8');
    await page.press('#wiz-slide-gap', 'Tab');
    let lower = canvasXml(await api<string>('getSetup'), 'lowerLip');
    expect(lower).toContain('stopAt="upperLip"');
    expect(lower).toContain('collisionDistance="0.0015"');
    expect(lower).toContain('slideGap="0.0008"');
    // Another canvas shows its own values; back on the lower lip, the fields show what was set.
    await page.selectOption('#wiz-canvas-list', 'upperLip');
    expect(await page.inputValue('#wiz-gap')).toBe('');
    await page.selectOption('#wiz-canvas-list', 'lowerLip');
    expect(await page.inputValue('#wiz-gap')).toBe('1.5');
    expect(await page.inputValue('#wiz-slide-gap')).toBe('0.8');
    // Emptied, the gap is automatic again (no attribute); undo brings the 1.5 mm back.
    await page.fill('#wiz-gap', '');
    await page.press('#wiz-gap', 'Tab');
    expect(canvasXml(await api<string>('getSetup'), 'lowerLip')).not.toContain('collisionDistance=');
    await page.click('#undo');
    await expect.poll(async () => canvasXml(await api<string>('getSetup'), 'lowerLip')).toContain('collisionDistance="0.0015"');
    // Undo the slide gap and the gap: as proposed again.
    await page.click('#undo');
    await page.click('#undo');
    lower = canvasXml(await api<string>('getSetup'), 'lowerLip');
    expect(lower).not.toContain('collisionDistance=');
    expect(lower).not.toContain('slideGap=');
    expect(lower).toContain('stopAt="upperLip"');
    expect(errors).toEqual([]);
  });

  it('sets a canvas limit in mm from rest (soft, spacing): drawn past it, the joints stop there, tethered on the curve; emptied, the window alone', async () => {
    const block = (xml: string, id: string) => xml.match(new RegExp(`<canvas id="${id}"[\\s\\S]*?</canvas>`))?.[0] ?? '';
    await page.selectOption('#wiz-canvas-list', 'upperLip');
    // The auto-setup proposed a limit (the bundled setup's, scaled by this face's size): in the fields, in mm.
    const proposed = parseSetupXml(await api<string>('getSetup')).canvases.find((c) => c.id === 'upperLip')!.limit!;
    expect(proposed.x![1]).toBeGreaterThan(0.005);
    expect(Number(await page.inputValue('#wiz-limit-x1'))).toBeCloseTo(proposed.x![1] * 1000, 1);
    expect(Number(await page.inputValue('#wiz-limit-y0'))).toBeCloseTo(proposed.y![0] * 1000, 1);
    // Every bound emptied and no spacing: no limit, the window alone.
    for (const id of ['#wiz-limit-x0', '#wiz-limit-y0']) {
      await page.fill(id, '');
      await page.press(id, 'Tab');
    }
    await page.fill('#wiz-limit-spacing', '0');
    await page.press('#wiz-limit-spacing', 'Tab');
    expect(block(await api<string>('getSetup'), 'upperLip')).not.toContain('<limit');
    expect(await page.inputValue('#wiz-limit-x1')).toBe('');
    await page.click('#clear-canvas');
    const rest = await api<Joints>('getJointPositions');
    // one side typed: the other mirrors it, soft starts at 25 %
    await page.fill('#wiz-limit-x1', '3');
    await page.press('#wiz-limit-x1', 'Tab');
    expect(block(await api<string>('getSetup'), 'upperLip')).toContain('<limit x="-0.003 0.003" soft="0.25"/>');
    expect(await page.inputValue('#wiz-limit-x0')).toBe('-3');
    await page.fill('#wiz-limit-x0', '2'); // the sign is implied: left is negative
    await page.press('#wiz-limit-x0', 'Tab');
    await page.fill('#wiz-limit-spacing', '20');
    await page.press('#wiz-limit-spacing', 'Tab');
    expect(block(await api<string>('getSetup'), 'upperLip')).toContain('<limit x="-0.002 0.003" soft="0.25" spacing="0.2"/>');
    const upper = (await canvases()).find((c) => c.id === 'upperLip')!;
    // The wizard draws where each joint may go: boxes 5 mm wide (−2 … +3) around the rest curve, y free
    const boxes = await api<number[][]>('setupLimitBoxes', 'upperLip');
    expect(boxes).toHaveLength(upper.jointNames.length);
    const setupLip = parseSetupXml(await api<string>('getSetup')).canvases.find((c) => c.id === 'upperLip')!;
    // (the canvas's d now, shown under the drawing window: the limit grows with it from the setup's)
    const d = Number((await page.locator('#dx-out').textContent())!.replace(' mm', '')) / 1000;
    const window = 2 * d + (rest[upper.jointNames.at(-1)!][0] - rest[upper.jointNames[0]][0]); // the canvas's width in model units
    for (const [x0, y0, x1, y1] of boxes) {
      expect(((x1 - x0) / setupLip.width) * window / (0.005 * d / setupLip.dx)).toBeCloseTo(1, 2);
      expect([y0, y1]).toEqual([0, setupLip.height]);
    }
    await drawStroke(upper, (u) => [0.6 + 0.4 * u, 0.5]); // every edit point far to the right
    await settle();
    const held = await api<Joints>('getJointPositions');
    for (const j of upper.jointNames) {
      const dx = held[j][0] - rest[j][0];
      expect(dx, j).toBeLessThanOrEqual(0.003 + 5e-4); // (Z-tangent moves x a little with the skin's slope)
      expect(dx, j).toBeGreaterThanOrEqual(-0.002 - 5e-4);
    }
    const diag = await api<{ limited: string[]; held: Record<string, unknown[]> }>('diagnostics');
    expect(diag.limited.filter((j) => upper.jointNames.includes(j)).length).toBeGreaterThanOrEqual(3);
    expect(diag.held.upperLip?.length).toBeGreaterThanOrEqual(3);
    await shot('limit');
    // Emptied: x free again, and with spacing 0 there is no limit at all; the stroke reaches further.
    await page.fill('#wiz-limit-x0', '');
    await page.press('#wiz-limit-x0', 'Tab');
    expect(await page.inputValue('#wiz-limit-x1')).toBe('');
    await page.fill('#wiz-limit-spacing', '0');
    await page.press('#wiz-limit-spacing', 'Tab');
    expect(block(await api<string>('getSetup'), 'upperLip')).not.toContain('<limit');
    const free = await api<Joints>('getJointPositions');
    expect(Math.max(...upper.jointNames.map((j) => free[j][0] - rest[j][0]))).toBeGreaterThan(0.006);
    // undo: the spacing again (x stays free, as emptied before it)
    await page.click('#undo');
    await expect.poll(async () => block(await api<string>('getSetup'), 'upperLip')).toContain('<limit soft="0.25" spacing="0.2"/>');
    expect(errors).toEqual([]);
  });

  it('shows the wizard usably on a tablet viewport', async () => {
    await page.setViewportSize({ width: 1024, height: 768 });
    await page.waitForTimeout(400);
    await page.locator('#setup-panel').scrollIntoViewIfNeeded();
    await shot('5-tablet');
    for (const id of ['#wiz-canvas-list', '#wiz-joint-search', '#wiz-done', '#wiz-save']) {
      const b = await page.locator(id).boundingBox();
      expect(b, id).toBeTruthy();
      expect(b!.x + b!.width, id).toBeLessThanOrEqual(1024);
      expect(b!.width, id).toBeGreaterThan(20);
    }
    // The selected canvas's label keeps clear of its move and resize grips (they hold its right corners).
    const ids = await page.locator('#wiz-canvas-list option').evaluateAll((o) => o.map((e) => (e as HTMLOptionElement).value));
    expect(ids.length).toBeGreaterThan(8);
    for (const id of ids) {
      await page.selectOption('#wiz-canvas-list', id);
      const label = page.locator('.canvas-label.selected');
      await expect.poll(() => label.count()).toBe(1);
      const l = (await label.boundingBox())!;
      const grips = page.locator('.canvas-frame.selected .frame-grip');
      expect(await grips.count(), id).toBe(2);
      for (let i = 0; i < 2; i++) {
        const g = (await grips.nth(i).boundingBox())!;
        const apart = g.x + g.width <= l.x || l.x + l.width <= g.x || g.y + g.height <= l.y || l.y + l.height <= g.y;
        expect(apart, `${id}: a grip over the label`).toBe(true);
      }
    }
    // A message while the wizard is open sits in its column, in the flow: it covers no field.
    await page.selectOption('#wiz-canvas-list', 'upperLip');
    await page.click('#wiz-mirror'); // a centre canvas has no mirror twin: an error that stays
    const message = page.locator('#wiz-messages .message.error', { hasText: 'has no mirror twin' });
    await expect.poll(() => message.count()).toBe(1);
    await message.scrollIntoViewIfNeeded();
    await shot('5b-tablet-message');
    const m = (await message.boundingBox())!;
    const fields = page.locator('#setup-panel input, #setup-panel select, #setup-panel button:not(.message button)');
    for (let i = 0, n = await fields.count(); i < n; i++) {
      const f = await fields.nth(i).boundingBox();
      if (!f) continue; // hidden
      const apart = f.x + f.width <= m.x || m.x + m.width <= f.x || f.y + f.height <= m.y || m.y + m.height <= f.y;
      expect(apart, `message over ${await fields.nth(i).evaluate((e) => e.id || e.textContent)}`).toBe(true);
    }
    await page.setViewportSize({ width: 1280, height: 720 });
    await page.waitForTimeout(300);
    await page.click('#wiz-done');
    // Closed: the message goes back to the bottom of the screen with the others.
    const back = page.locator('#status .message.error', { hasText: 'has no mirror twin' });
    expect(await back.count()).toBe(1);
    await back.locator('button[aria-label="Dismiss message"]').click();
  });

  it('saves the setup XML and loads it on a bundled character; a setup that does not fit lists the missing joints', async () => {
    const cast = (await api<string[]>('getCharacters')).filter((n) => !/Male_Adult|makehuman/.test(n));
    const [first, second] = cast;
    // A setup made in the wizard on one character of the cast: auto-setup, one canvas renamed.
    await api('setCharacter', first);
    await page.click('#setup-button');
    await settle();
    await page.click('#wiz-auto');
    await page.selectOption('#wiz-canvas-list', 'upperLip');
    await page.fill('#wiz-canvas-name', 'Top lip');
    await page.press('#wiz-canvas-name', 'Enter');
    await page.click('#wiz-done');
    await settle();
    const made = await api<string>('getSetup');
    expect(made).toContain('label="Top lip"');
    const madeLip = (await canvases()).find((c) => c.id === 'upperLip')!;
    // …applies to another character with the same joint names.
    await api('setCharacter', second);
    await api('loadSetup', made, 'cast-setup.xml');
    await settle();
    const list = await canvases();
    expect(list.find((c) => c.id === 'upperLip')!.label).toBe('Top lip');
    expect(list.find((c) => c.id === 'upperLip')!.jointNames).toEqual(madeLip.jointNames);
    const rest = await api<Joints>('getJointPositions');
    const upper = list.find((c) => c.id === 'upperLip')!;
    await drawStroke(upper, (u) => [0.2 + 0.6 * u, 0.1 + 0.65 * Math.sin(Math.PI * u)]);
    expect(moved(await api<Joints>('getJointPositions'), rest, upper.jointNames)).toBeGreaterThan(1e-4);
    await page.waitForTimeout(300);
    await shot('6-setup-on-cast');
    // The Rocketbox setup on the same character: every missing joint is named, nothing changes.
    const setupBefore = await api<string>('getSetup');
    const file = join(tmp, 'rocketbox-auto.xml');
    writeFileSync(file, xml.Male_Adult_08);
    await page.click('#setup-button');
    await page.setInputFiles('#wiz-load-input', file);
    await expect.poll(lastError).toMatch(/rocketbox-auto\.xml.*does not fit/);
    const text = await lastError();
    // the message names a few and says how many more; the wizard's panel lists every one
    expect(text).toMatch(/: 23 joints are missing \((".+", ){5}".+" and 17 more, listed in Setup\)/);
    const panel = await page.locator('#wiz-problems').textContent();
    for (const j of ['Bip01 MUpperLip', 'Bip01 LMouthCorner', 'Bip01 MJaw']) expect(panel).toContain(j);
    expect(await api<string>('getSetup')).toBe(setupBefore);
    const viaApi = await apiError('loadSetup', xml.makehuman_default_rig, 'makehuman-auto.xml');
    expect(viaApi).toMatch(/makehuman-auto\.xml.*joints are missing \(".+" and \d+ more, listed in Setup\)/);
    expect(await api<string>('getSetup')).toBe(setupBefore);
    await page.waitForTimeout(200);
    await shot('7-missing-joints');
    // The bundled setup with its d in centimetres (×100): it loads, and says it looks made for other units.
    const cm = join(tmp, 'centimetres.xml');
    writeFileSync(cm, readFileSync(join(REPO_ROOT, 'assets/setups/makehuman-face.xml'), 'utf8').replace(/ (dx|dy)="([\d.]+)"/g, (_, k, v) => ` ${k}="${Number(v) * 100}"`));
    await page.setInputFiles('#wiz-load-input', cm);
    await expect.poll(lastError).toMatch(/^Loaded setup centimetres\.xml, but the setup's d \(canvas "[^"]+": [\d.]+\) is [\d.]+ times the face's size on this model .*was it made for a model in other units\?/);
    await page.setInputFiles('#wiz-load-input', join(REPO_ROOT, 'assets/setups/makehuman-face.xml'));
    await expect.poll(async () => (await api<{ kind: string; text: string }[]>('messages')).at(-1)).toEqual({ kind: 'info', text: 'Loaded setup makehuman-face.xml.' });
    await page.click('#wiz-done');
  });

  it('a truncated GLB, a GLB without skin and an oversized file each get a clear message; the session stays', async () => {
    const before = await session();
    const cases: [string, string | { name: string; mimeType: string; buffer: Buffer }, RegExp][] = [];
    const glb = readFileSync(ROCKETBOX);
    cases.push(['truncated', { name: 'truncated.glb', mimeType: 'model/gltf-binary', buffer: glb.subarray(0, glb.length >> 1) }, /truncated\.glb.*truncated/]);
    cases.push(['no-skin', { name: 'triangle.glb', mimeType: 'model/gltf-binary', buffer: glbWithoutSkin() }, /triangle\.glb.*no skin/]);
    cases.push(['no-scene', { name: 'nothing.gltf', mimeType: 'model/gltf+json', buffer: Buffer.from('{"asset":{"version":"2.0"}}') }, /nothing\.gltf: has no scene \(no nodes, meshes or skin\): there is nothing to show or pose/]);
    const huge = join(tmp, 'huge.glb');
    writeFileSync(huge, '');
    truncateSync(huge, 101 * 2 ** 20); // sparse: 101 MiB
    cases.push(['oversized', huge, /huge\.glb.*over the 100 MiB limit/]);
    const gltf = { asset: { version: '2.0' }, buffers: [{ uri: 'scene.bin', byteLength: 10 }] };
    cases.push(['external-buffers', { name: 'scene.gltf', mimeType: 'model/gltf+json', buffer: Buffer.from(JSON.stringify(gltf)) }, /scene\.gltf.*separate files/]);
    const draco = { asset: { version: '2.0' }, extensionsRequired: ['KHR_draco_mesh_compression'], extensionsUsed: ['KHR_draco_mesh_compression'] };
    cases.push(['draco', { name: 'draco.gltf', mimeType: 'model/gltf+json', buffer: Buffer.from(JSON.stringify(draco)) }, /draco\.gltf.*Draco/]);
    for (const [name, input, re] of cases) {
      const n = (await api<unknown[]>('messages')).length;
      await page.setInputFiles('#import-model', input as never);
      await expect.poll(async () => (await api<{ kind: string; text: string }[]>('messages')).slice(n).find((m) => m.kind === 'error')?.text ?? '', { timeout: 20_000 }).toMatch(re);
      expect(await lastError()).toContain('Your session is unchanged');
      expect(await session(), name).toEqual(before);
      await shot(`8-bad-${name}`);
    }
    expect(errors).toEqual([]);
  });

  it('drag-and-drop: a dropped GLB is imported the same way (here one without skin: a message, nothing changes)', async () => {
    const before = await session();
    const n = (await api<unknown[]>('messages')).length;
    await page.evaluate((bytes) => {
      const dt = new DataTransfer();
      dt.items.add(new File([new Uint8Array(bytes)], 'dropped.glb', { type: 'model/gltf-binary' }));
      for (const type of ['dragenter', 'dragover', 'drop']) window.dispatchEvent(new DragEvent(type, { dataTransfer: dt, bubbles: true, cancelable: true }));
    }, [...glbWithoutSkin()]);
    await expect.poll(async () => (await api<{ kind: string; text: string }[]>('messages')).slice(n).find((m) => m.kind === 'error')?.text ?? '').toMatch(/dropped\.glb.*no skin/);
    expect(await session()).toEqual(before);
  });

  it('a .gltf picked together with its .bin imports as one model (packed to a GLB); without the .bin, a message naming it', async () => {
    const dir = mkdtempSync(join(tmpdir(), 'sketch-express-separate-'));
    const io = new NodeIO();
    await io.write(join(dir, 'walter.gltf'), await io.read(join(REPO_ROOT, 'assets/characters/walter.glb')));
    const before = await session();
    const n = (await api<unknown[]>('messages')).length;
    await page.setInputFiles('#import-model', [join(dir, 'walter.gltf')]);
    await expect.poll(async () => (await api<{ kind: string; text: string }[]>('messages')).slice(n).find((m) => m.kind === 'error')?.text ?? '')
      .toMatch(/walter\.gltf: its buffers are in separate files \(walter\.bin\): pick or drop the \.gltf together with them/);
    expect(await session()).toEqual(before);
    await page.setInputFiles('#import-model', [join(dir, 'walter.gltf'), join(dir, 'walter.bin')]);
    await expect.poll(() => api<string>('getCharacter'), { timeout: 30_000 }).toBe('walter');
    expect((await api<{ text: string }[]>('messages')).at(-1)!.text).toMatch(/^Imported walter\.gltf as "walter"\./);
    await page.click('#wiz-done');
    await expect.poll(() => page.locator('#setup-panel').isVisible()).toBe(false);
    await page.click('#reset-face'); // (the strokes drawn earlier pose it too): at rest it is Walter's rest
    const joints = await api<Joints>('getJointPositions');
    await api('undo');
    const walter = await readModelBytes(new Uint8Array(readFileSync(join(REPO_ROOT, 'assets/characters/walter.glb'))), 'walter.glb');
    expect(Math.max(...['lips.L', 'brow.T.L.002'].map((j) => Math.hypot(...joints[j].map((v, k) => v - walter.joints.get(j)![k]))))).toBeLessThan(1e-6);
    await api('setCharacter', 'Male_Adult_08');
    expect(errors).toEqual([]);
  });

  it('fuzz (seed 5): truncated, bit-flipped and garbage bytes → a message, no crash, no hang', async () => {
    const random = rng(5);
    const glb = readFileSync(ROCKETBOX);
    const before = await session();
    const inputs: [string, Buffer][] = [['empty', Buffer.alloc(0)], ['magic only', Buffer.from('glTF')]];
    for (let i = 0; i < 8; i++) inputs.push([`truncated ${i}`, glb.subarray(0, Math.floor(random() * 4000))]);
    for (let i = 0; i < 8; i++) {
      const b = Buffer.from(glb.subarray(0, 6000));
      for (let k = 0; k < 4; k++) b[Math.floor(random() * 2000)] ^= 1 << Math.floor(random() * 8);
      inputs.push([`flipped ${i}`, b]);
    }
    for (let i = 0; i < 6; i++) inputs.push([`garbage ${i}`, Buffer.from(Array.from({ length: 1 + Math.floor(random() * 3000) }, () => Math.floor(random() * 256)))]);
    inputs.push(['json garbage', Buffer.from('{"asset":{"version":"2.0"},"nodes":[{"mesh":99}],"scenes":[{"nodes":[0]}]}')]);
    let maxMs = 0;
    for (const [name, bytes] of inputs) {
      const t = Date.now();
      const message = await apiError('importModel', bytes.toString('base64'), `fuzz-${name.replace(/ /g, '-')}.glb`);
      maxMs = Math.max(maxMs, Date.now() - t);
      expect(message, name).toMatch(/^fuzz-/);
      expect(await lastError(), name).toContain('Your session is unchanged');
    }
    console.log(`importer fuzz: ${inputs.length} inputs, slowest ${maxMs} ms`);
    expect(await session()).toEqual(before);
    expect(Object.keys(await api<Joints>('getJointPositions')).length).toBeGreaterThan(5);
    expect(errors).toEqual([]);
    await shot('9-after-fuzz');
  });

  it('a reload while on an imported rig brings it back posed exactly as it was (its d are not read in Ava\'s terms)', async () => {
    const context = await chrome.browser.newContext({ viewport: { width: 1280, height: 720 } });
    const p = await context.newPage();
    const papi = <T>(fn: string, ...args: unknown[]) => p.evaluate(({ fn, args }) => (window as any).sketchExpress[fn](...args), { fn, args }) as Promise<T>;
    const open = async () => {
      await p.waitForFunction(() => (window as any).sketchExpress);
      await p.evaluate(async () => { await (window as any).sketchExpress.ready; await (window as any).sketchExpress.castReady; });
    };
    try {
      await p.goto(server.url);
      await open();
      await p.setInputFiles('#import-model', ROCKETBOX);
      await expect.poll(() => papi<string>('getCharacter'), { timeout: 30_000 }).toBe('Male_Adult_08');
      await p.click('#wiz-done');
      await expect.poll(() => p.locator('#setup-panel').isVisible()).toBe(false);
      await settleFrames(p);
      const upper = (await papi<CanvasInfo[]>('getCanvases')).find((c) => c.id === 'upperLip')!;
      await drawOnCanvas(p, upper, (u) => [0.1 + 0.8 * u, 0.2 + 0.6 * Math.sin(Math.PI * u)]);
      const posed = await papi<Joints>('getJointPositions');
      const pose = await papi<PoseJson & { canvases: Record<string, { d: [number, number] }> }>('getPose');
      await papi('save');
      await p.reload();
      await open();
      // The app starts on Ava while the import is restored, then goes back to it.
      await expect.poll(() => papi<string>('getCharacter'), { timeout: 30_000 }).toBe('Male_Adult_08');
      expect((await papi<typeof pose>('getPose')).canvases.upperLip.d).toEqual(pose.canvases.upperLip.d);
      expect(moved(await papi<Joints>('getJointPositions'), posed, Object.keys(posed))).toBeLessThan(1e-9);
      // A second tab opened (and left alone) restores the import too, without saving: the first
      // tab keeps saving (it found its session saved by the idle tab and set its work aside).
      const q = await context.newPage();
      await q.goto(server.url);
      await q.waitForFunction(() => (window as any).sketchExpress);
      await q.evaluate(async () => { await (window as any).sketchExpress.ready; await (window as any).sketchExpress.castReady; });
      await expect.poll(() => q.evaluate(() => (window as any).sketchExpress.getCharacter()), { timeout: 30_000 }).toBe('Male_Adult_08');
      await q.waitForTimeout(1500); // (longer than the autosave's delay)
      await drawOnCanvas(p, upper, (u) => [0.1 + 0.8 * u, 0.7 - 0.4 * Math.sin(Math.PI * u)]);
      await papi('save');
      const texts = (await papi<{ text: string }[]>('messages')).map((m) => m.text).join('\n');
      expect(texts).not.toMatch(/saved from another tab/);
      await q.close();
    } finally {
      await context.close();
    }
  });

  it('after a reload the imported models are back with the setups edited in the wizard', async () => {
    await api('save');
    await page.reload();
    await page.waitForFunction(() => (window as any).sketchExpress);
    await page.evaluate(async () => { await (window as any).sketchExpress.ready; await (window as any).sketchExpress.castReady; });
    await expect.poll(async () => [await api<string>('getCharacter'), ...await api<string[]>('getCharacters')].sort().join(','), { timeout: 30_000 })
      .toContain('Male_Adult_08');
    await expect.poll(async () => [await api<string>('getCharacter'), ...await api<string[]>('getCharacters')].join(','), { timeout: 30_000 })
      .toContain('makehuman_default_rig');
    await api('setCharacter', 'Male_Adult_08');
    const restored = await api<string>('getSetup');
    // The wizard test moved the cheek joints into canvases it then deleted: the kept setup says so.
    expect(restored).toContain('Bip01 MUpperLip');
    expect(restored).not.toContain('Bip01 RCheek');
    await settle();
    await shot('10-restored');
    expect(errors).toEqual([]);
  });
});
