// End-to-end: Export → Video in headless chromium. The file is read back twice, independently:
// demuxed in Node (container, codec, one packet per frame at i / fps) and played by the
// browser's own <video> and audio decoders (the key poses on the right frames, the sound where
// it is on the timeline). Screenshots go to packages/app/test/output/video-*.png: look at them.
import { mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import type { Browser, Page } from 'playwright-core';
import { ALL_FORMATS, BufferSource, EncodedPacketSink, Input } from 'mediabunny';
import { toneBurst } from './make-wav.ts';
import { layoutCast } from '../src/media/export-video.ts';
// @ts-expect-error -- plain JS helper shared with the benchmark
import { characterSource, chromiumAvailable, launchBrowser, startApp } from '../scripts/harness.js';

const source = characterSource() as { query: string; dev: boolean } | null;
const skip = !chromiumAvailable() ? 'no /usr/bin/chromium (apt-get install -y chromium)' : !source ? 'no characters: neither assets/characters/index.json nor the shared MakeHuman fixture' : '';
if (skip) console.warn(`video export e2e tests skipped: ${skip}`);

const out = join(import.meta.dirname, 'output');
mkdirSync(out, { recursive: true });

interface VideoResult { url: string; byteLength: number; mimeType: string; extension: string; videoCodec: string; audioCodec: string | null; frames: number; fps: number; durationSec: number; width: number; height: number }
interface Message { kind: string; text: string }

/** Container, codecs and every video packet's time, read by mediabunny's demuxer (no decoding). */
async function demux(bytes: Uint8Array) {
  const input = new Input({ source: new BufferSource(bytes), formats: ALL_FORMATS });
  const video = (await input.getPrimaryVideoTrack())!;
  const times: number[] = [];
  for await (const p of new EncodedPacketSink(video).packets()) times.push(p.timestamp);
  const audio = await input.getPrimaryAudioTrack();
  return {
    mimeType: await input.getMimeType(), durationSec: await input.computeDuration(),
    video: { codec: video.codec, width: video.displayWidth, height: video.displayHeight, times },
    audio: audio ? { codec: audio.codec, channels: audio.numberOfChannels } : null,
  };
}

describe.skipIf(!!skip)('video export end to end', () => {
  let server: { url: string; close(): Promise<void> };
  let chrome: { browser: Browser; close(): Promise<void> };
  let page: Page;
  const errors: string[] = [];
  const api = <T>(fn: string, ...args: unknown[]): Promise<T> =>
    page.evaluate(({ fn, args }) => (window as any).sketchExpress[fn](...args), { fn, args }) as Promise<T>;
  const messages = () => api<Message[]>('messages');
  const pageBytes = async (url: string) => new Uint8Array(Buffer.from(await page.evaluate(async (u) => {
    const buf = new Uint8Array(await (await fetch(u)).arrayBuffer());
    let t = '';
    for (let i = 0; i < buf.length; i += 0x8000) t += String.fromCharCode(...buf.subarray(i, i + 0x8000));
    return btoa(t);
  }, url), 'base64'));
  /**
   * The video played by the browser's own decoder: at each time, the frame as mean grey levels of
   * 16 × 16 px blocks (row by row) and as a PNG.
   */
  const playFrames = (url: string, times: number[]) => page.evaluate(async ({ url, times }) => {
    const video = document.createElement('video');
    video.muted = true;
    video.src = url;
    await new Promise((ok, ko) => { video.onloadeddata = ok; video.onerror = () => ko(new Error(`the browser cannot play it: ${video.error?.message}`)); });
    const c = document.createElement('canvas');
    c.width = video.videoWidth;
    c.height = video.videoHeight;
    const g = c.getContext('2d', { willReadFrequently: true })!;
    const shots: { pixels: number[]; png: string }[] = [];
    for (const t of times) {
      video.currentTime = t;
      await new Promise((ok) => { video.onseeked = ok; });
      g.drawImage(video, 0, 0);
      // mean grey level of 16 × 16 px blocks
      const { data } = g.getImageData(0, 0, c.width, c.height);
      const bw = Math.floor(c.width / 16), bh = Math.floor(c.height / 16);
      const blocks: number[] = [];
      for (let by = 0; by < bh; by++) for (let bx = 0; bx < bw; bx++) {
        let s = 0;
        for (let y = by * 16; y < by * 16 + 16; y++) for (let x = bx * 16; x < bx * 16 + 16; x++) { const k = 4 * (y * c.width + x); s += data[k] + data[k + 1] + data[k + 2]; }
        blocks.push(s / (16 * 16 * 3));
      }
      shots.push({ pixels: blocks, png: c.toDataURL('image/png') });
    }
    return { width: video.videoWidth, height: video.videoHeight, duration: video.duration, shots };
}, { url, times });
  /** Mean grey-level blocks of a frame that fall inside a rectangle of it. */
  const blocksIn = (blocks: number[], frameWidth: number, r: { x: number; y: number; width: number; height: number }) => {
    const bw = Math.floor(frameWidth / 16);
    return blocks.filter((_, i) => {
      const x = (i % bw) * 16 + 8, y = Math.floor(i / bw) * 16 + 8;
      return x >= r.x && x < r.x + r.width && y >= r.y && y < r.y + r.height;
    });
  };
  const worst = (a: number[], b: number[]) => Math.max(...a.map((v, i) => Math.abs(v - b[i])));
  /** What this browser can encode: the export picks MP4 (H.264, AAC for a sound) when it can. */
  const encoders = () => page.evaluate(async () => {
    const v = async (codec: string) => (await VideoEncoder.isConfigSupported({ codec, width: 640, height: 480 })).supported === true;
    // (the sound is encoded as decoded: a mono WAV at the decoder's 48 kHz)
    const a = async (codec: string) => (await AudioEncoder.isConfigSupported({ codec, sampleRate: 48000, numberOfChannels: 1, bitrate: 128000 })).supported === true;
    return { avc: await v('avc1.42001f'), aac: await a('mp4a.40.2'), opus: await a('opus') };
  });

  beforeAll(async () => {
    server = await startApp({ dev: source!.dev });
    chrome = await launchBrowser();
    page = await chrome.browser.newPage({ viewport: { width: 1280, height: 720 }, acceptDownloads: true });
    page.on('pageerror', (e) => errors.push(e.message));
    await page.goto(server.url + source!.query);
    await page.waitForFunction(() => (window as any).sketchExpress);
    await page.evaluate(async () => { await (window as any).sketchExpress.ready; await (window as any).sketchExpress.castReady; });
  });

  afterAll(async () => {
    await chrome?.close();
    await server?.close();
  });

  it('needs keys: the Video choice names the button, which stays disabled until there is a key', async () => {
    await page.selectOption('#tl-blendshapes', 'video');
    await expect.poll(() => page.textContent('#tl-export')).toBe('Export video');
    expect(await page.isDisabled('#tl-export')).toBe(true);
    await expect(api('exportVideo')).rejects.toThrow(/no keys yet/);
    // the bar stays one row at 1280 px with the longer label
    const play = (await page.locator('#tl-play').boundingBox())!;
    const exp = (await page.locator('#tl-export').boundingBox())!;
    expect(Math.abs(play.y - exp.y)).toBeLessThan(2);
  });

  it('rest → surprise → rest at 12 fps: one frame per 1/12 s, the poses on their frames, downloaded as MP4 (H.264) when the browser can', async () => {
    await page.selectOption('#tl-fps', '12');
    await api('addKey', 0);
    await api('applyStarterPose', 'surprise');
    await api('addKey', 1);
    await page.getByRole('button', { name: 'Reset face' }).click();
    await api('addKey', 2);
    expect(await page.isDisabled('#tl-export')).toBe(false);
    await api('setTime', 0.5);
    await page.screenshot({ path: join(out, 'video-1-keys.png') });

    const [download] = await Promise.all([page.waitForEvent('download', { timeout: 120_000 }), page.click('#tl-export')]);
    const bytes = new Uint8Array(readFileSync((await download.path())!));
    const enc = await encoders();
    const ext = enc.avc ? 'mp4' : 'webm';
    expect(download.suggestedFilename()).toBe(`${await api<string>('getCharacter')}-animation.${ext}`);
    await expect.poll(async () => (await messages()).some((m) => m.kind === 'info' && /^Exported a video of \w+: 2\.08 s, 25 frames at 12 fps, \d+ × 720 px/.test(m.text)), { timeout: 10_000 }).toBe(true);
    await expect.poll(() => page.textContent('#tl-export')).toBe('Export video');
    writeFileSync(join(out, `video-2.${ext}`), bytes);

    // Read back by the demuxer: 25 frames (0 … 2 s, the end included) at i / 12 s.
    const file = await demux(bytes);
    expect(file.mimeType).toMatch(enc.avc ? /^video\/mp4/ : /^video\/webm/);
    expect(file.video.codec).toBe(enc.avc ? 'avc' : 'vp9');
    expect(file.video.times.length).toBe(25);
    file.video.times.forEach((t, i) => expect(t).toBeCloseTo(i / 12, 3));
    expect(file.durationSec).toBeCloseTo(25 / 12, 2);
    expect(file.audio, 'no sound loaded: a silent video').toBeNull();
    expect(file.video.height).toBe(720);
    expect(file.video.width % 2).toBe(0);

    // Played by the browser: frame 0 and frame 24 are the same rest pose, frame 12 the surprise.
    const url = await page.evaluate((b64) => URL.createObjectURL(new Blob([Uint8Array.from(atob(b64), (c) => c.charCodeAt(0))], { type: 'video/mp4' })), Buffer.from(bytes).toString('base64'));
    const frames = await playFrames(url, [0.5 / 12, 12.5 / 12, 24.5 / 12]);
    expect(frames.width).toBe(file.video.width);
    expect(frames.duration).toBeCloseTo(25 / 12, 1);
    frames.shots.forEach((s, i) => writeFileSync(join(out, `video-2-frame${i}.png`), Buffer.from(s.png.split(',')[1], 'base64')));
    const [rest0, surprise, rest2] = frames.shots.map((s) => s.pixels);
    expect(worst(rest0, rest2), 'the same pose, the same picture (up to the codec)').toBeLessThan(6);
    expect(worst(rest0, surprise), 'the surprise moves the brows and mouth').toBeGreaterThan(15);
    // the playhead is back where it was
    expect(await api<number>('getTime')).toBeCloseTo(0.5, 6);
  });

  it('Video, cast: every character side by side, each posed by the same keys (rest = rest, the surprise on every one)', async () => {
    const cast = [await api<string>('getCharacter'), ...await api<string[]>('getCharacters')];
    const r = await api<VideoResult>('exportVideo', { cast: true });
    const layout = layoutCast(cast.length);
    expect([r.width, r.height, r.frames]).toEqual([layout.width, layout.height, 25]);
    const file = await demux(await pageBytes(r.url));
    expect([file.video.width, file.video.height, file.video.times.length]).toEqual([layout.width, layout.height, 25]);
    const frames = await playFrames(r.url, [0.5 / 12, 12.5 / 12, 24.5 / 12]);
    frames.shots.forEach((s, i) => writeFileSync(join(out, `video-cast-frame${i}.png`), Buffer.from(s.png.split(',')[1], 'base64')));
    const [rest0, surprise, rest2] = frames.shots.map((s) => s.pixels);
    // where no view is (beside the centred second row): the background, not black
    const gap = { x: 0, y: layout.tiles[cast.length - 1].y, width: layout.tiles[cast.length - 1].x - layout.tiles[cast.length - 2].width - layout.tiles[cast.length - 2].x + layout.tiles[cast.length - 2].x, height: 64 };
    if (layout.tiles[cast.length - 1].y > 0 && layout.tiles[cast.length - 2].x > 0) {
      const bg = (0xf1 + 0xef + 0xea) / 3;
      for (const v of blocksIn(surprise, r.width, { ...gap, width: layout.tiles[cast.length - 2].x })) expect(Math.abs(v - bg), 'the gap shows the background').toBeLessThan(4);
    }
    layout.tiles.forEach((tile, i) => {
      const [a, b, c] = [rest0, surprise, rest2].map((f) => blocksIn(f, r.width, tile));
      expect(worst(a, c), `${cast[i]}: rest = rest`).toBeLessThan(6);
      expect(worst(a, b), `${cast[i]}: the surprise shows`).toBeGreaterThan(15);
    });
  });

  it('with a sound: the sound track is the sound under the keys, at its place on the timeline; muted, none', async () => {
    // silence, a tone from 0.5 s to 1 s, silence: 1.5 s
    await page.setInputFiles('#tl-upload', { name: 'line.wav', mimeType: 'audio/wav', buffer: toneBurst(1.5, 0.5, 1.0) });
    await page.waitForFunction(() => (window as any).sketchExpress.getAudio());
    // the line starts at 0.25 s (as an animation file made to it says): the tone from 0.75 s to 1.25 s
    await api('loadAnimation', { ...(await api<object>('getAnimation')), sound: 'line.wav', soundStart: 0.25 });
    expect((await api<{ startSec: number }>('getAudio')).startSec).toBeCloseTo(0.25, 6);
    const enc = await encoders();
    const r = await api<VideoResult>('exportVideo');
    expect(r.frames).toBe(25);
    expect(r.audioCodec).toBe(enc.avc && enc.aac ? 'aac' : enc.opus ? 'opus' : 'vorbis');
    expect(r.extension).toBe(enc.avc && enc.aac ? 'mp4' : 'webm');
    const bytes = await pageBytes(r.url);
    const file = await demux(bytes);
    expect(file.audio?.codec).toBe(r.audioCodec);
    expect(file.video.times.length).toBe(25);
    // Decoded by the browser: loud where the tone is, silent before and after it.
    const loudness = await page.evaluate(async (url) => {
      const buf = await new OfflineAudioContext(1, 1, 48000).decodeAudioData(await (await fetch(url)).arrayBuffer());
      const ch = buf.getChannelData(0);
      const rms = (t0: number, t1: number) => {
        let s = 0, n = 0;
        for (let i = Math.floor(t0 * buf.sampleRate); i < Math.min(ch.length, t1 * buf.sampleRate); i++) { s += ch[i] * ch[i]; n++; }
        return Math.sqrt(s / Math.max(1, n));
      };
      return { duration: buf.duration, before: rms(0.05, 0.65), tone: rms(0.85, 1.15), after: rms(1.35, 1.65), end: rms(1.85, 2.05) };
    }, r.url);
    expect(loudness.duration).toBeGreaterThan(1.9);
    expect(loudness.tone, 'the 0.8 tone: RMS ≈ 0.57').toBeGreaterThan(0.4);
    expect(loudness.before).toBeLessThan(0.02);
    expect(loudness.after).toBeLessThan(0.02);
    expect(loudness.end).toBeLessThan(0.02);

    await page.click('#tl-audio-mute');
    const silent = await api<VideoResult>('exportVideo');
    expect(silent.audioCodec).toBeNull();
    expect((await demux(await pageBytes(silent.url))).audio).toBeNull();
    await page.click('#tl-audio-mute');
  });

  it('Cancel stops the rendering: nothing is downloaded, the button comes back, the playhead is where it was', async () => {
    let downloads = 0;
    page.on('download', () => downloads++);
    await page.selectOption('#tl-fps', '60'); // 121 frames: time to cancel
    await api('setTime', 0.5);
    await page.click('#tl-export');
    await page.waitForFunction(() => /^Cancel the video export \(\d+% done\)$/.test(document.getElementById('tl-export')!.getAttribute('aria-label') ?? ''), null, { timeout: 60_000 });
    expect(await page.locator('#tl-export').textContent(), 'the label keeps its width: the progress fills the button').toBe('Cancel');
    await page.screenshot({ path: join(out, 'video-3-rendering.png') });
    // while it renders, undo and + Key wait (the frames would show a changing animation)
    const keys = (await api<{ keys: unknown[] }>('getAnimation')).keys.length;
    await page.keyboard.press('Control+z');
    await page.keyboard.press('k');
    expect((await api<{ keys: unknown[] }>('getAnimation')).keys.length).toBe(keys);
    expect((await messages()).some((m) => /A video is being exported: wait for it, or press Cancel/.test(m.text))).toBe(true);
    await page.click('#tl-export');
    await expect.poll(async () => (await messages()).some((m) => /^Video export cancelled: nothing was written/.test(m.text)), { timeout: 30_000 }).toBe(true);
    await expect.poll(() => page.textContent('#tl-export')).toBe('Export video');
    expect(downloads).toBe(0);
    expect(await api<number>('getTime')).toBeCloseTo(0.5, 6);
    expect(errors).toEqual([]);
  });
});
