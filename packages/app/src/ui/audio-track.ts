import { MAX_ANIMATION_SECONDS, SketchExpressError } from '@sketch-express/core';
import { deleteValue, readValue, writeValue } from '../state/storage.ts';

/** IndexedDB key of the sound under the timeline (its file's bytes, name and type). */
const STORE_KEY = 'audio';
/**
 * IndexedDB key of where that sound starts ({name, startSec}): apart from the bytes, so nudging
 * the sound a frame writes a few bytes, not the whole file again.
 */
const START_KEY = 'audio-start';
/** Waveform resolution: one peak per 5 ms, fine enough for a frame at 200 fps. */
export const PEAKS_PER_SECOND = 200;
/** Larger sound files are refused before they are read (a dialogue line is a few MB). */
export const MAX_AUDIO_BYTES = 200 * 1024 * 1024;
/** A scrubbed frame is heard for at least this long (one frame at 30 fps is too short to hear). */
const SNIPPET_SEC = 0.08;
/** Fade in and out of a scrub snippet, so it does not click. */
const FADE_SEC = 0.005;

const AUDIO_EXTENSIONS = /\.(wav|wave|mp3|ogg|oga|opus|m4a|aac|flac|webm)$/i;

/** A file the timeline reads as its sound (by type, else by extension). */
export function isAudioFile(file: { name: string; type: string }): boolean {
  return file.type.startsWith('audio/') || AUDIO_EXTENSIONS.test(file.name);
}

/**
 * The stored form of a sound: the file as it was loaded, decoded again on the next visit.
 * `startSec` is where it starts in sessions saved before START_KEY (and in what remove returns).
 */
interface StoredAudio { name: string; type: string; bytes: ArrayBuffer; startSec?: number }

/**
 * The loudest sample of each 1/PEAKS_PER_SECOND s over every channel (0…1), for drawing the
 * waveform: a pixel column shows the largest peak of the buckets it covers.
 */
/** Whether the bytes are a RIFF WAVE file whose data chunk holds no samples. */
export function isEmptyWav(bytes: ArrayBuffer): boolean {
  const v = new DataView(bytes);
  const tag = (at: number) => String.fromCharCode(v.getUint8(at), v.getUint8(at + 1), v.getUint8(at + 2), v.getUint8(at + 3));
  if (v.byteLength < 12 || tag(0) !== 'RIFF' || tag(8) !== 'WAVE') return false;
  for (let at = 12; at + 8 <= v.byteLength;) {
    const size = v.getUint32(at + 4, true);
    if (tag(at) === 'data') return size === 0 || at + 8 >= v.byteLength;
    at += 8 + size + (size & 1);
  }
  return false;
}

/**
 * A RIFF WAVE file cut short (a download or a recording that stopped): the seconds its data
 * chunk declares and the seconds it holds; null when it is whole, not a WAV, or declares no size
 * (0xFFFFFFFF, as streaming recorders write).
 */
export function wavShortfall(bytes: ArrayBuffer): { declaredSec: number; presentSec: number } | null {
  const v = new DataView(bytes);
  const tag = (at: number) => String.fromCharCode(v.getUint8(at), v.getUint8(at + 1), v.getUint8(at + 2), v.getUint8(at + 3));
  if (v.byteLength < 12 || tag(0) !== 'RIFF' || tag(8) !== 'WAVE') return null;
  let byteRate = 0;
  for (let at = 12; at + 8 <= v.byteLength;) {
    const size = v.getUint32(at + 4, true);
    if (tag(at) === 'fmt ' && at + 20 <= v.byteLength) byteRate = v.getUint32(at + 16, true);
    if (tag(at) === 'data') {
      const present = v.byteLength - (at + 8);
      if (size === 0xffffffff || !(byteRate > 0) || present >= size) return null;
      return { declaredSec: size / byteRate, presentSec: present / byteRate };
    }
    at += 8 + size + (size & 1);
  }
  return null;
}

export function waveformPeaks(channels: readonly Float32Array[], sampleRate: number, perSecond = PEAKS_PER_SECOND): Float32Array {
  const n = channels.length ? channels[0].length : 0;
  const bucket = sampleRate / perSecond;
  const peaks = new Float32Array(Math.ceil(n / bucket));
  for (const ch of channels) {
    for (let b = 0; b < peaks.length; b++) {
      const end = Math.min(n, Math.round((b + 1) * bucket));
      let m = peaks[b];
      for (let i = Math.round(b * bucket); i < end; i++) {
        const a = Math.abs(ch[i]);
        if (a > m) m = a;
      }
      peaks[b] = Math.min(1, m);
    }
  }
  return peaks;
}

/** The largest peak between two times (seconds), 0 outside the sound. */
export function peakBetween(peaks: Float32Array, t0: number, t1: number, perSecond = PEAKS_PER_SECOND): number {
  const b0 = Math.max(0, Math.floor(t0 * perSecond));
  const b1 = Math.min(peaks.length, Math.max(b0 + 1, Math.ceil(t1 * perSecond)));
  let m = 0;
  for (let b = b0; b < b1; b++) if (peaks[b] > m) m = peaks[b];
  return m;
}

/**
 * The sound under the timeline, for lip sync: a dialogue line (WAV, MP3, Ogg, … — what the
 * browser decodes) drawn as a waveform under the keys, played with the animation (the sound is
 * the clock, so the mouth stays on the words), heard frame by frame while scrubbing, and kept
 * in IndexedDB so a reload brings it back. It is not part of the animation file or the export.
 */
export class AudioTrack {
  name = '';
  durationSec = 0;
  /** Where the sound begins on the timeline, seconds ≥ 0 (a line that starts after a beat). */
  startSec = 0;
  muted = false;
  /** Where the last scrub snippet started (seconds), for tests and automation; NaN = none yet. */
  lastSnippetSec = NaN;
  private buffer: AudioBuffer | null = null;
  private peaks: Float32Array = new Float32Array(0);
  private ctx: AudioContext | null = null;
  private gain: GainNode | null = null;
  private source: AudioBufferSourceNode | null = null;
  private snippet: AudioBufferSourceNode | null = null;
  /** Playing: the animation time at `ctxStart` of the audio clock. */
  private playFromSec = 0;
  private ctxStart = 0;
  private drawnKey = '';
  /** The loaded file, kept for the autosave. */
  private stored: StoredAudio | null = null;

  constructor(private readonly strip: HTMLCanvasElement) {}

  get loaded(): boolean { return this.buffer !== null; }
  /** The decoded samples, one array per channel (empty without a sound), and their rate. */
  channelData(): Float32Array[] {
    const b = this.buffer;
    return b ? Array.from({ length: b.numberOfChannels }, (_, c) => b.getChannelData(c)) : [];
  }
  get sampleRate(): number { return this.buffer?.sampleRate ?? 48000; }
  get playing(): boolean { return this.source !== null; }

  /**
   * Decodes a sound file and makes it the timeline's sound. Throws a SketchExpressError naming
   * the file, changing nothing, when it is too large, too long or not a sound.
   */
  async load(bytes: ArrayBuffer, name: string, type = ''): Promise<void> {
    if (bytes.byteLength > MAX_AUDIO_BYTES) throw new SketchExpressError(`${name}: ${Math.round(bytes.byteLength / 1048576)} MB is too large for a sound (at most ${MAX_AUDIO_BYTES / 1048576} MB)`);
    if (bytes.byteLength === 0) throw new SketchExpressError(`${name}: the file is empty`);
    let buffer: AudioBuffer;
    try {
      // decodeAudioData detaches what it is given: keep the bytes for the autosave.
      buffer = await new OfflineAudioContext(1, 1, 48000).decodeAudioData(bytes.slice(0));
    } catch {
      // (a WAV with no samples is a sound, just an empty one: browsers refuse to decode it)
      throw new SketchExpressError(isEmptyWav(bytes) ? `${name}: the sound is empty (0 s)` : `${name}: not a sound this browser can decode (try WAV, MP3 or Ogg)`);
    }
    if (!(buffer.duration > 0)) throw new SketchExpressError(`${name}: the sound is empty (0 s)`);
    if (buffer.duration > MAX_ANIMATION_SECONDS) throw new SketchExpressError(`${name}: ${Math.round(buffer.duration)} s is longer than an animation can be (${MAX_ANIMATION_SECONDS} s)`);
    this.stop();
    const channels = Array.from({ length: buffer.numberOfChannels }, (_, c) => buffer.getChannelData(c));
    this.peaks = waveformPeaks(channels, buffer.sampleRate);
    this.buffer = buffer;
    this.name = name;
    this.durationSec = buffer.duration;
    this.drawnKey = '';
    this.startSec = 0;
    this.stored = { name, type, bytes };
    this.shortfall = wavShortfall(bytes);
  }

  /** The loaded WAV was cut short: the seconds its header declares and those it holds (wavShortfall); else null. */
  shortfall: { declaredSec: number; presentSec: number } | null = null;

  /** Where the sound ends on the timeline. */
  get endSec(): number { return this.loaded ? this.startSec + this.durationSec : 0; }

  /**
   * The sound as heard under the first `durationSec` of the timeline (silence before its
   * start, cut at the end), for a video's sound track; null without a sound or when muted.
   */
  async mixdown(durationSec: number): Promise<AudioBuffer | null> {
    const b = this.buffer;
    if (!b || this.muted || !(durationSec > 0)) return null;
    const ctx = new OfflineAudioContext(b.numberOfChannels, Math.max(1, Math.ceil(durationSec * b.sampleRate)), b.sampleRate);
    const src = ctx.createBufferSource();
    src.buffer = b;
    src.connect(ctx.destination);
    src.start(this.startSec);
    return ctx.startRendering();
  }

  /** Moves the sound on the timeline (not below 0 s); the next save keeps it. */
  setStart(startSec: number): void {
    this.stop();
    this.startSec = Math.min(MAX_ANIMATION_SECONDS - this.durationSec, Math.max(0, startSec));
    this.drawnKey = '';
  }

  /** Saves the sound for the next visit; rejects when the browser's storage refuses it. */
  async save(): Promise<void> {
    if (!this.stored) { await Promise.all([deleteValue(STORE_KEY), deleteValue(START_KEY)]); return; }
    await writeValue(STORE_KEY, this.stored);
    await this.saveStart();
  }

  /** Saves where the sound starts (after setStart) and whether it is muted, without writing its bytes again. */
  saveStart(): Promise<unknown> {
    return this.stored ? writeValue(START_KEY, { name: this.stored.name, startSec: this.startSec, muted: this.muted }) : Promise.resolve();
  }

  /**
   * The sound saved by an earlier visit, if any. A stored sound that no longer decodes is set
   * aside under `corrupt-audio-<time>` and reported by the returned message; the app starts.
   */
  async restore(): Promise<{ restored: boolean; error?: string }> {
    let v: unknown;
    let at: unknown;
    try { [v, at] = await Promise.all([readValue(STORE_KEY), readValue(START_KEY)]); } catch { return { restored: false }; }
    if (v === undefined) return { restored: false };
    const s = v as Partial<StoredAudio>;
    try {
      if (!s || typeof s.name !== 'string' || !(s.bytes instanceof ArrayBuffer)) throw new SketchExpressError('the stored record is not a sound file');
      await this.load(s.bytes, s.name, typeof s.type === 'string' ? s.type : '');
      // Where it starts: its own record when that names this sound, else the one kept with the bytes (older sessions).
      const start = at as { name?: unknown; startSec?: unknown; muted?: unknown } | undefined;
      const own = !!start && start.name === s.name;
      const startSec = own && typeof start.startSec === 'number' ? start.startSec : s.startSec;
      if (typeof startSec === 'number' && Number.isFinite(startSec)) this.setStart(startSec);
      if (own && typeof start.muted === 'boolean') this.setMuted(start.muted);
      return { restored: true };
    } catch (e) {
      const aside = `corrupt-audio-${new Date().toISOString()}`;
      try { await writeValue(aside, v); await deleteValue(STORE_KEY); } catch { /* still start */ }
      return { restored: false, error: `The saved sound could not be read (${(e as Error).message}). It was set aside in IndexedDB as "${aside}" (Help → Kept copies); load it again with Load….` };
    }
  }

  /** Removes the sound (and its autosave); returns the file it was, so it can be loaded back. */
  async remove(): Promise<StoredAudio | null> {
    const was = this.stored && { ...this.stored, startSec: this.startSec };
    this.stop();
    this.buffer = null;
    this.stored = null;
    this.peaks = new Float32Array(0);
    this.name = '';
    this.durationSec = 0;
    this.startSec = 0;
    this.drawnKey = '';
    await Promise.all([deleteValue(STORE_KEY), deleteValue(START_KEY)]);
    return was;
  }

  setMuted(muted: boolean): void {
    this.muted = muted;
    if (this.gain) this.gain.gain.value = muted ? 0 : 1;
  }

  /** The audio context, made on first use (a click or a key, so the browser lets it sound). */
  private context(): AudioContext | null {
    if (!this.ctx) {
      try {
        this.ctx = new AudioContext({ latencyHint: 'interactive' });
        this.gain = this.ctx.createGain();
        this.gain.gain.value = this.muted ? 0 : 1;
        this.gain.connect(this.ctx.destination);
      } catch {
        return null; // no audio output: the timeline plays on its own clock
      }
    }
    if (this.ctx.state === 'suspended') void this.ctx.resume().catch(() => {});
    return this.ctx;
  }

  /**
   * Starts playing at an animation time: the sound from there, or from its start time when that
   * is later (silence until then); beyond its end, silence until the loop comes back.
   */
  start(atSec: number): void {
    this.stop();
    const buffer = this.buffer;
    const ctx = buffer ? this.context() : null;
    if (!buffer || !ctx || !this.gain) return;
    this.cancelSnippet();
    const src = ctx.createBufferSource();
    src.buffer = buffer;
    src.connect(this.gain);
    this.playFromSec = atSec;
    this.ctxStart = ctx.currentTime;
    const local = atSec - this.startSec; // where in the sound the playhead is
    if (local < buffer.duration) src.start(this.ctxStart + Math.max(0, -local), Math.max(0, local));
    this.source = src;
  }

  stop(): void {
    const src = this.source;
    this.source = null;
    if (src) {
      try { src.stop(); } catch { /* never started (past the end) */ }
      src.disconnect();
    }
  }

  /**
   * Where the playing sound is, in animation seconds (what is heard now, output latency taken
   * off), or null when there is no sound playing or its clock is not running: the timeline then
   * keeps its own clock.
   */
  clockSec(): number | null {
    const ctx = this.ctx;
    if (!this.source || !ctx || ctx.state !== 'running') return null;
    const latency = (ctx.outputLatency || 0) + (ctx.baseLatency || 0);
    return this.playFromSec + Math.max(0, ctx.currentTime - this.ctxStart - latency);
  }

  /** Plays a short piece at a time, so scrubbing is heard (the animator's way to find a word). */
  scrub(timeSec: number, frameSec: number): void {
    const buffer = this.buffer;
    const atSec = timeSec - this.startSec; // in the sound
    if (!buffer || this.muted || this.playing || atSec < 0 || atSec >= buffer.duration) return;
    const ctx = this.context();
    if (!ctx || !this.gain) return;
    this.cancelSnippet();
    const dur = Math.min(buffer.duration - atSec, Math.max(SNIPPET_SEC, frameSec));
    const src = ctx.createBufferSource();
    src.buffer = buffer;
    const fade = ctx.createGain();
    const t0 = ctx.currentTime;
    fade.gain.setValueAtTime(0, t0);
    fade.gain.linearRampToValueAtTime(1, t0 + FADE_SEC);
    fade.gain.setValueAtTime(1, t0 + Math.max(FADE_SEC, dur - FADE_SEC));
    fade.gain.linearRampToValueAtTime(0, t0 + dur);
    src.connect(fade).connect(this.gain);
    src.start(t0, atSec, dur);
    src.onended = () => { fade.disconnect(); if (this.snippet === src) this.snippet = null; };
    this.snippet = src;
    this.lastSnippetSec = timeSec;
  }

  private cancelSnippet(): void {
    const s = this.snippet;
    this.snippet = null;
    if (s) { try { s.stop(); } catch { /* ended */ } }
  }

  /**
   * Draws the waveform on the strip under the keys; `xOf` places a time in the strip's CSS
   * pixels. Redrawn only when the width, the span or the sound changes.
   */
  draw(spanSec: number, xOf: (t: number, width: number) => number): void {
    const strip = this.strip;
    const width = strip.clientWidth;
    const height = strip.clientHeight;
    const key = `${width}x${height}|${spanSec}|${this.name}|${this.durationSec}|${this.startSec}`;
    if (key === this.drawnKey) return;
    this.drawnKey = key;
    const dpr = Math.min(window.devicePixelRatio || 1, 2);
    strip.width = Math.max(1, Math.round(width * dpr));
    strip.height = Math.max(1, Math.round(height * dpr));
    const g = strip.getContext('2d');
    if (!g) return;
    g.setTransform(dpr, 0, 0, dpr, 0, 0);
    g.clearRect(0, 0, width, height);
    if (!this.buffer || width <= 0) return;
    const x0 = xOf(this.startSec, width);
    const secPerPx = (xOf(this.startSec + 1, width) - x0) > 0 ? 1 / (xOf(this.startSec + 1, width) - x0) : 0;
    const mid = height / 2;
    g.fillStyle = '#94a3b8';
    const xEnd = Math.min(width, xOf(this.endSec, width));
    for (let x = Math.max(0, Math.floor(x0)); x < xEnd; x++) {
      const t = (x - x0) * secPerPx;
      const a = peakBetween(this.peaks, t, t + secPerPx);
      const h = Math.max(1, a * (height - 2));
      g.fillRect(x, mid - h / 2, 1, h);
    }
  }
}
