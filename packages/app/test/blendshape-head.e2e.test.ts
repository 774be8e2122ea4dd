// End-to-end: a head with ARKit blendshapes and no bones (like a face-capture or avatar head) is
// imported, set up by carrying the bundled setup over, and follows the strokes through its morph
// weights; poses from the bundled cast apply to it, and it comes back after a reload.
// Screenshots: packages/app/test/output/blendshape-*.png.
import { mkdirSync, mkdtempSync, readFileSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import type { Browser, Page } from 'playwright-core';
import { meshopt } from '@gltf-transform/functions';
import { validateBytes } from 'gltf-validator';
import { MeshoptEncoder } from 'meshoptimizer';
import { createIO, readModelBytes } from '../../cli/src/model/read-model.ts';
import { REPO_ROOT } from '../../cli/src/repo-root.ts';
import { splitSkinPrimitive, stripToBlendshapeHead } from '../../cli/test/blendshape-head.ts';
import { cliSolve, cliSuggest, largestGap } from './cli-solve.ts';
import { drawStroke as drawOnCanvas, settle as settleFrames } from './page-strokes.ts';
// @ts-expect-error -- plain JS helper shared with the benchmark
import { characterSource, chromiumAvailable } from '../scripts/harness.js';
import { openApp } from './open-app.ts';

type Joints = Record<string, [number, number, number]>;
interface CanvasInfo { id: string; rect: { x: number; y: number; width: number; height: number }; jointNames: string[] }

const source = characterSource() as { query: string; dev: boolean } | null;
const skip = !chromiumAvailable() ? 'no /usr/bin/chromium (apt-get install -y chromium)'
  : !source || source.dev ? 'needs the bundled cast (assets/characters/index.json; npm run build:characters)' : '';
if (skip) console.warn(`blendshape head e2e tests skipped: ${skip}`);

const out = join(import.meta.dirname, 'output');
mkdirSync(out, { recursive: true });

describe.skipIf(!!skip)('a head posed by blendshapes, end to end', () => {
  let server: { url: string; close(): Promise<void> };
  let chrome: { browser: Browser; close(): Promise<void> };
  let page: Page;
  let glb: Uint8Array;
  let errors: string[] = [];
  const api = <T>(fn: string, ...args: unknown[]): Promise<T> =>
    page.evaluate(({ fn, args }) => (window as any).sketchExpress[fn](...args), { fn, args }) as Promise<T>;
  const shot = (name: string) => page.screenshot({ path: join(out, `blendshape-${name}.png`) });
  const settle = () => settleFrames(page);
  const drawStroke = (c: CanvasInfo, f: (u: number) => [number, number]) => drawOnCanvas(page, c, f);

  beforeAll(async () => {
    const file = join(REPO_ROOT, 'assets/characters/milo.glb');
    const m = await readModelBytes(new Uint8Array(readFileSync(file)), file);
    glb = await (await createIO()).writeBinary(stripToBlendshapeHead(m.document));
    ({ server, chrome, page, errors } = await openApp());
  });

  afterAll(async () => {
    await chrome?.close();
    await server?.close();
  });

  it('imports the head, carries the bundled setup over, and smiles through its blendshapes; Ava smiles along', async () => {
    const name = await api<string>('importModel', Buffer.from(glb).toString('base64'), 'milo-arkit.glb');
    expect(name).toBe('milo-arkit');
    expect((await api<{ kind: string; text: string }[]>('messages')).at(-1)!.text)
      .toMatch(/^Imported milo-arkit\.glb as "milo-arkit"\. 12 canvases of the bundled setup, on 40 skin points: no facial bones, so the face follows your strokes through its ARKit blendshapes\./);
    // The wizard shows the skin points as markers; a click on the skin adds a point to the
    // selected canvas (the nearest vertex), a click on its marker takes it away again.
    expect((await api<string[]>('setupPickableJoints')).length).toBe(40);
    await page.locator('#canvas-select').selectOption('nose');
    const view = (await page.locator('#face-view').boundingBox())!;
    const at = { x: view.x + view.width / 2, y: view.y + view.height * 0.52 };
    await page.mouse.click(at.x, at.y);
    const added = /<canvas id="nose"[\s\S]*?<\/canvas>/.exec(await api<string>('getSetup'))![0];
    expect(added).toMatch(/<joint name="skin\.\d+" vertex="\d+"\/>\s*(<limit [^>]*\/>\s*)?<\/canvas>/); // the last joint (the bundled limit, scaled to the head, follows)
    expect(await api<string[]>('setupPickableJoints')).toHaveLength(41);
    await shot('1b-skin-point');
    await page.mouse.click(at.x, at.y);
    expect(/<canvas id="nose"[\s\S]*?<\/canvas>/.exec(await api<string>('getSetup'))![0]).not.toMatch(/skin\./);
    // Mirror on skin points: a new canvas with one point on the left cheek gets a twin whose
    // point is the vertex at the mirror image across the face's centre line.
    await page.click('#wiz-new');
    await page.mouse.click(view.x + view.width * 0.62, view.y + view.height * 0.55);
    const one = /<canvas id="canvas\d+"[\s\S]*?<\/canvas>/.exec(await api<string>('getSetup'))![0];
    const v = Number(/vertex="(\d+)"/.exec(one)![1]);
    await page.click('#wiz-mirror');
    const xml = await api<string>('getSetup');
    const twin = /<canvas id="canvas\d+Mirror"[\s\S]*?<\/canvas>/.exec(xml)![0];
    const tw = Number(/vertex="(\d+)"/.exec(twin)![1]);
    expect(tw).not.toBe(v);
    const pos = await api<Joints>('getJointPositions');
    const jointAt = (vertex: number) => new RegExp(`<joint name="([^"]+)" vertex="${vertex}"/>`).exec(xml)![1];
    const [a, b] = [pos[jointAt(v)], pos[jointAt(tw)]];
    expect(a[0] * b[0]).toBeLessThan(0); // opposite sides
    expect(Math.abs(a[1] - b[1])).toBeLessThan(0.004);
    await page.click('#wiz-delete'); // the twin (selected)
    await page.locator('#wiz-canvas-list').selectOption(/<canvas id="([^"]+)"/.exec(one)![1]);
    await page.click('#wiz-delete');
    expect(await api<string>('getSetup')).not.toMatch(/canvas\d+/);
    await page.click('#wiz-done');
    await expect.poll(() => page.locator('#setup-panel').isVisible()).toBe(false);
    await settle();
    expect(await api<string>('getSetup')).toMatch(/<joint name="lips\.L" vertex="\d+"\/>/);
    await shot('1-imported');

    const upper = (await api<CanvasInfo[]>('getCanvases')).find((c) => c.id === 'upperLip')!;
    expect(upper.jointNames).toEqual(['lips.R', 'lip.T.R.001', 'lip.T.R', 'lip.T', 'lip.T.L', 'lip.T.L.001', 'lips.L']);
    const rest = await api<Joints>('getJointPositions');
    expect(Object.values(await api<Record<string, number>>('getBlendshapeWeights')).every((w) => w === 0)).toBe(true);
    const avaRest = await api<Joints>('getJointPositions', 'Ava');
    await drawStroke(upper, (u) => [0.02 + 0.96 * u, 0.1 + 0.55 * Math.sin(Math.PI * u)]);
    const smile = await api<Joints>('getJointPositions');
    for (const corner of ['lips.L', 'lips.R']) expect(smile[corner][1]).toBeGreaterThan(rest[corner][1]);
    await expect.poll(async () => (await api<Record<string, number>>('getBlendshapeWeights')).mouthSmileLeft).toBeGreaterThan(0.2);
    const w = await api<Record<string, number>>('getBlendshapeWeights');
    expect(w.mouthSmileRight).toBeGreaterThan(0.2);
    expect(w.eyeLookUpLeft).toBeUndefined();
    // The bone rig in the retargeting view takes the same stroke: same canvases, same joint names.
    await expect.poll(async () => {
      const ava = await api<Joints>('getJointPositions', 'Ava');
      return Math.min(...['lips.L', 'lips.R'].map((j) => ava[j][1] - avaRest[j][1]));
    }).toBeGreaterThan(5e-4);
    await shot('2-smile');
    // The gaze shows through the head's own eye shapes, and a stroke (the driver's fit) leaves it.
    await api('setGaze', [-0.5, 0.4]);
    const look = await api<Record<string, number>>('getGazeWeights');
    expect(look.eyeLookInLeft).toBeCloseTo(0.5, 6);
    expect(look.eyeLookUpRight).toBeCloseTo(0.4, 6);
    await drawStroke(upper, (u) => [0.02 + 0.96 * u, 0.15 + 0.5 * Math.sin(Math.PI * u)]);
    expect((await api<Record<string, number>>('getGazeWeights')).eyeLookInLeft).toBeCloseTo(0.5, 6);
    await api('undo');
    await api('undo');
    expect(Object.values(await api<Record<string, number>>('getGazeWeights')).every((v) => v === 0)).toBe(true);
    expect(errors).toEqual([]);
  });

  it('a meshopt-compressed head (gltfpack output) imports too', async () => {
    const m = await readModelBytes(glb, 'milo-arkit.glb');
    await MeshoptEncoder.ready;
    await m.document.transform(meshopt({ encoder: MeshoptEncoder, level: 'medium' }));
    const packed = await (await createIO()).writeBinary(m.document);
    const name = await api<string>('importModel', Buffer.from(packed).toString('base64'), 'milo-packed.glb');
    expect(name).toBe('milo-packed');
    await page.click('#wiz-done');
    await expect.poll(() => page.locator('#setup-panel').isVisible()).toBe(false);
    await settle();
    const upper = (await api<CanvasInfo[]>('getCanvases')).find((c) => c.id === 'upperLip')!;
    // The smile drawn before is still on the upper lip: a stroke starting on its first edit point
    // would drag that point, so clear the canvas first.
    await page.locator('#canvas-select').selectOption('upperLip');
    await page.click('#clear-canvas');
    await drawStroke(upper, (u) => [0.02 + 0.96 * u, 0.1 + 0.55 * Math.sin(Math.PI * u)]);
    await shot('packed');
    await expect.poll(async () => (await api<Record<string, number>>('getBlendshapeWeights')).mouthSmileLeft).toBeGreaterThan(0.2);
    await api('setCharacter', 'milo-arkit');
    expect(errors).toEqual([]);
  });

  it('a head whose skin is two primitives (the lower lip a material of its own) is one skin, set up and solved as the CLI does', async () => {
    const file = join(REPO_ROOT, 'assets/characters/milo.glb');
    const m = await readModelBytes(new Uint8Array(readFileSync(file)), file);
    const [top, bottom] = ['lip.T', 'lip.B'].map((j) => m.joints.get(j)![1]);
    splitSkinPrimitive(stripToBlendshapeHead(m.document), (top + bottom) / 2);
    expect(m.document.getRoot().listMeshes().find((k) => k.getName() === 'skin')!.listPrimitives()).toHaveLength(2);
    const split = join(mkdtempSync(join(tmpdir(), 'sketch-express-split-')), 'milo-split.glb');
    writeFileSync(split, await (await createIO()).writeBinary(m.document));
    expect(await api<string>('importModel', readFileSync(split).toString('base64'), 'milo-split.glb')).toBe('milo-split');
    const note = (await api<{ text: string }[]>('messages')).at(-1)!.text;
    expect(note).toMatch(/on 40 skin points/);
    expect(note).not.toMatch(/Weakest matches/); // the lower lip's points found on its own primitive
    const xml = await api<string>('getSetup');
    // The skin by its glTF name (GLTFLoader calls the primitives skin and skin_1), its points
    // the vertices the CLI's auto-setup picks on the same file.
    expect(xml).toContain('<skin mesh="skin"/>');
    const points = (text: string) => text.match(/<joint name="[^"]+" vertex="\d+"\/>/g);
    expect(points(xml)).toEqual(points(await cliSuggest(split)));
    await page.click('#wiz-done');
    await expect.poll(() => page.locator('#setup-panel').isVisible()).toBe(false);
    await settle();
    const list = await api<CanvasInfo[]>('getCanvases');
    for (const id of ['upperLip', 'lowerLip']) {
      await page.locator('#canvas-select').selectOption(id);
      if (await page.locator('#clear-canvas').isEnabled()) await page.click('#clear-canvas'); // a stroke from an earlier test
      await drawStroke(list.find((c) => c.id === id)!, (u) => [0.02 + 0.96 * u, 0.1 + 0.55 * Math.sin(Math.PI * u)]);
    }
    const posed = await api<Joints>('getJointPositions');
    expect(largestGap(posed, await cliSolve(split, xml, await api<unknown>('getPose')))).toBeLessThan(1e-6);
    await expect.poll(async () => (await api<Record<string, number>>('getBlendshapeWeights')).mouthSmileLeft).toBeGreaterThan(0.2);
    await shot('split-skin');
    expect(errors).toEqual([]);
  });

  it('a pose made on a bone character applies, and the head comes back after a reload', async () => {
    await api('setCharacter', 'Ava');
    const lid = (await api<CanvasInfo[]>('getCanvases')).find((c) => c.id === 'upperLidL')!;
    await drawStroke(lid, (u) => [0.02 + 0.96 * u, 0.95]); // close the left eye
    const pose = await api<unknown>('getPose');
    await api('setCharacter', 'milo-arkit');
    await api('loadPose', pose);
    await expect.poll(async () => (await api<Record<string, number>>('getBlendshapeWeights')).eyeBlinkLeft).toBeGreaterThan(0.5);
    await shot('3-blink-from-ava');
    await api('save');
    await page.reload();
    await page.waitForFunction(() => (window as any).sketchExpress);
    await page.evaluate(async () => { await (window as any).sketchExpress.ready; await (window as any).sketchExpress.castReady; });
    await expect.poll(() => api<string>('getCharacter'), { timeout: 30_000 }).toBe('milo-arkit');
    await expect.poll(async () => (await api<Record<string, number>>('getBlendshapeWeights')).eyeBlinkLeft ?? 0).toBeGreaterThan(0.5);
    await shot('4-after-reload');
    expect(errors).toEqual([]);
  });

  it('a bundled character (bones and blendshapes) can be switched to posing by blendshapes in the wizard, and back', async () => {
    await api('setCharacter', 'Walter');
    await api('openSetup');
    await expect.poll(() => page.locator('#wiz-auto-bs').isVisible()).toBe(true);
    await page.click('#wiz-auto-bs');
    expect(await api<string>('getSetup')).toMatch(/<joint name="lid\.T\.L\.002" vertex="\d+"\/>/);
    expect(await api<string[]>('setupPickableJoints')).toHaveLength(40);
    await page.click('#wiz-done');
    await expect.poll(() => page.locator('#setup-panel').isVisible()).toBe(false);
    await settle();
    const lid = (await api<CanvasInfo[]>('getCanvases')).find((c) => c.id === 'upperLidL')!;
    await page.locator('#canvas-select').selectOption('upperLidL');
    await page.click('#clear-canvas');
    await drawStroke(lid, (u) => [0.02 + 0.96 * u, 0.95]);
    // the lid stops at the lower lid (stopAt); Walter's sculpt closes there at about 0.7 (measured 0.72)
    await expect.poll(async () => (await api<Record<string, number>>('getBlendshapeWeights')).eyeBlinkLeft).toBeGreaterThan(0.5);
    await shot('6-walter-by-blendshapes');
    // Auto-setup goes back to the bones (the model has facial joints)
    await api('openSetup');
    await page.click('#wiz-auto');
    expect(await api<string>('getSetup')).not.toMatch(/vertex=/);
    expect(await api<Record<string, number>>('getBlendshapeWeights')).toEqual({});
    await page.click('#wiz-done');
    expect(errors).toEqual([]);
  });

  it('a head of another scale (10×, decimetres) drives the cast in the retargeting view at their own scale', async () => {
    const clearLip = async () => {
      await page.locator('#canvas-select').selectOption('upperLip');
      if (await page.locator('#clear-canvas').isEnabled()) await page.click('#clear-canvas');
    };
    const smileOn = async (character: string) => {
      if (await api<string>('getCharacter') !== character) await api('setCharacter', character);
      await settle();
      await clearLip();
      const rest = await api<Joints>('getJointPositions', 'Ava');
      const upper = (await api<CanvasInfo[]>('getCanvases')).find((c) => c.id === 'upperLip')!;
      await drawStroke(upper, (u) => [0.02 + 0.96 * u, 0.1 + 0.55 * Math.sin(Math.PI * u)]);
      await settle();
      const ava = await api<Joints>('getJointPositions', 'Ava');
      return Math.hypot(...[0, 1, 2].map((k) => ava['lips.L'][k] - rest['lips.L'][k]));
    };
    const normal = await smileOn('milo-arkit');
    // A canvas without a stroke takes the imported setup's d (the giant's, 10× larger).
    await clearLip();
    const avaRest = await api<Joints>('getJointPositions', 'Ava');
    const avaSmile = async () => {
      const a = await api<Joints>('getJointPositions', 'Ava');
      return Math.hypot(...[0, 1, 2].map((k) => a['lips.L'][k] - avaRest['lips.L'][k]));
    };
    const m = await readModelBytes(glb, 'milo-arkit.glb');
    const root = m.document.getRoot();
    const scale = m.document.createNode('scale10').setScale([10, 10, 10]);
    for (const n of root.listScenes()[0].listChildren()) { root.listScenes()[0].removeChild(n); scale.addChild(n); }
    root.listScenes()[0].addChild(scale);
    const giant = await (await createIO()).writeBinary(m.document);
    expect(await api<string>('importModel', Buffer.from(giant).toString('base64'), 'milo-giant.glb')).toBe('milo-giant');
    await page.click('#wiz-done');
    const big = await smileOn('milo-giant');
    expect(normal).toBeGreaterThan(5e-4);
    expect(big / normal).toBeGreaterThan(0.5);
    expect(big / normal).toBeLessThan(2); // the doc's d is the giant's; Ava takes it in proportion to her own
    await shot('7-giant-main');
    await page.locator('#tiles').evaluate((e) => { e.scrollTop = e.scrollHeight; });
    await settle();
    await shot('7b-tiles-scrolled');
    // The giant's stroke stays when milo-arkit becomes the main character: the doc's d follow
    // milo-arkit's setup (10× smaller), so Ava keeps the same smile.
    type LipPose = { canvases: Record<string, { d: number[]; setupD?: number[] }> };
    const giantPose = await api<LipPose>('getPose');
    const giantLip = giantPose.canvases.upperLip;
    expect(giantLip.setupD![0]).toBeGreaterThan(0);
    await api('setCharacter', 'milo-arkit');
    await settle();
    expect(Math.abs((await avaSmile()) - big) / big).toBeLessThan(0.02);
    // The giant's pose loaded on milo-arkit: d in proportion to milo-arkit's setup (setupD), the same smile.
    await clearLip();
    await api('loadPose', giantPose);
    await settle();
    expect(Math.abs((await avaSmile()) - big) / big).toBeLessThan(0.02);
    const lip = (await api<LipPose>('getPose')).canvases.upperLip;
    expect(lip.d[0] / giantLip.d[0]).toBeCloseTo(lip.setupD![0] / giantLip.setupD![0], 6);
    expect(lip.setupD![0] / giantLip.setupD![0]).toBeCloseTo(0.1, 2);
    await clearLip();
    expect(errors).toEqual([]);
  });

  it('keys export as a GLB whose clip animates the morph weights', async () => {
    await api('setCharacter', 'milo-arkit');
    await api('addKey', 0); // the wink
    await page.click('#reset-face');
    await api('setTime', 1);
    await api('addKey', 1);
    const r = await api<{ channels: string[]; samples: number; durationSec: number; morphTargets: string[] }>('exportGlb');
    expect(r.channels).toContain('skin'); // a weights channel on the skin (and teeth, tongue with same-named targets)
    expect(r.samples).toBe(31);
    expect(r.durationSec).toBeCloseTo(1, 6);
    expect(r.morphTargets).toEqual([]);
    // The meshopt-packed import exports too (decoded, written uncompressed) and passes the validator.
    await api('setCharacter', 'milo-packed');
    const packed = await api<{ url: string; channels: string[] }>('exportGlb');
    expect(packed.channels).toContain('skin');
    const bytes = new Uint8Array(await page.evaluate(async (url) => Array.from(new Uint8Array(await (await fetch(url)).arrayBuffer())), packed.url));
    const report = await validateBytes(bytes, { maxIssues: 20 });
    expect(report.issues.numErrors, JSON.stringify(report.issues.messages.slice(0, 3))).toBe(0);
    await api('setCharacter', 'milo-arkit');
    // A face capture reads through the head's own blendshapes (not another character's).
    const take = ['time,JawOpen,EyeBlinkLeft'];
    for (let f = 0; f <= 30; f++) take.push(`${(f / 30).toFixed(4)},${(0.6 * Math.sin((Math.PI * f) / 30) ** 2).toFixed(4)},${(Math.sin((Math.PI * f) / 30) ** 2).toFixed(4)}`);
    const logBefore = (await api<unknown[]>('messages')).length;
    await page.setInputFiles('#tl-upload', { name: 'take.csv', mimeType: 'text/csv', buffer: Buffer.from(take.join('\n')) });
    await page.click('#capture-load'); // the capture dialog: as captured, a key per frame
    await page.waitForFunction((from) => (window as any).sketchExpress.messages().slice(from).some((m: any) => /^(Loaded|Could not load) .*take\.csv/.test(m.text)), logBefore);
    expect((await api<{ kind: string; text: string }[]>('messages')).at(-1)!.text).toMatch(/^Loaded the face capture take\.csv: \d+ keys at 30 fps, read on milo-arkit's blendshapes \(2 of the capture's 2\)/);
    await api('setTime', 0.5);
    // 1 and 0.6 in the take; the doc's d (changed by the tests before) shapes the curves a little
    await expect.poll(async () => (await api<Record<string, number>>('getBlendshapeWeights')).eyeBlinkLeft).toBeGreaterThan(0.75);
    const jaw = (await api<Record<string, number>>('getBlendshapeWeights')).jawOpen;
    expect(Math.abs(jaw - 0.6)).toBeLessThan(0.15);
    await shot('5-capture');
    await api('undo'); // the capture load
    const refused = await page.evaluate(() => (window as any).sketchExpress.exportGlb({ blendshapes: 'keys' }).then(() => '', (e: Error) => e.message));
    expect(refused).toMatch(/is posed by its own blendshapes: the clip animates their weights/);
    expect(errors).toEqual([]);
  });
});
