import { SketchExpressError } from '@sketch-express/core';

/** The longest side of an exported video is at most this (px). */
export const MAX_VIDEO_SIDE_PX = 1920;
/** Default height of an exported video (px); its width follows the 3D view's shape. */
export const VIDEO_HEIGHT_PX = 720;

export interface VideoExportOptions {
  /**
   * The canvas the frames are drawn on; its size is the video's (even sides: H.264 and VP9
   * store colour at half resolution).
   */
  canvas: HTMLCanvasElement;
  fps: number;
  /** Frame i is shown from i / fps for 1 / fps seconds. */
  frames: number;
  /** Draws frame i (the pose at i / fps) on the canvas. */
  drawFrame(i: number): void;
  /** The sound track, already as long as the video (null or absent: a silent video). */
  audio?: AudioBuffer | null;
  /** Called after each frame is handed to the encoder (it may still be encoding). */
  onProgress?(done: number, total: number): void;
  /** Aborting stops the encoding: the promise rejects with an AbortError and nothing is kept. */
  signal?: AbortSignal;
}

export interface VideoExportResult {
  bytes: Uint8Array;
  mimeType: string;
  /** File name extension without the dot: `mp4` or `webm`. */
  extension: string;
  videoCodec: string;
  audioCodec: string | null;
  frames: number;
  fps: number;
  durationSec: number;
  width: number;
  height: number;
}

/** The size of a video frame for a view of `viewWidth` × `viewHeight`: VIDEO_HEIGHT_PX high, the view's shape, even sides. */
export function fitVideoSize(viewWidth: number, viewHeight: number, height = VIDEO_HEIGHT_PX): { width: number; height: number } {
  const aspect = viewWidth > 0 && viewHeight > 0 ? viewWidth / viewHeight : 16 / 9;
  let w = height * aspect;
  let h = height;
  const k = Math.min(1, MAX_VIDEO_SIDE_PX / Math.max(w, h));
  w *= k;
  h *= k;
  const even = (v: number) => Math.max(2, 2 * Math.round(v / 2));
  return { width: even(w), height: even(h) };
}

/**
 * The frame of a video of the whole cast: `count` views of 4:5 side by side, in one row up to
 * three (720 px high), else in rows of at most four, 1080 px high in all, the last row centred;
 * even sides.
 */
export function layoutCast(count: number): { width: number; height: number; tiles: { x: number; y: number; width: number; height: number }[] } {
  if (!(count >= 1)) throw new SketchExpressError(`a cast video needs at least one character (got ${count})`);
  const cols = count <= 3 ? count : Math.min(4, Math.ceil(count / 2));
  const rows = Math.ceil(count / cols);
  const th = rows === 1 ? VIDEO_HEIGHT_PX : 2 * Math.floor(1080 / rows / 2);
  const tw = 2 * Math.round((th * 0.8) / 2);
  const tiles = Array.from({ length: count }, (_, i) => {
    const r = Math.floor(i / cols);
    const inRow = Math.min(cols, count - r * cols);
    return { x: ((cols - inRow) * tw) / 2 + (i - r * cols) * tw, y: r * th, width: tw, height: th };
  });
  return { width: cols * tw, height: rows * th, tiles };
}

/**
 * Encodes frames drawn on demand into a video file, frame-exact (frame i at i / fps, whatever
 * the machine's speed: nothing is recorded in real time, so nothing is dropped). The container
 * and codecs are the most widely playable this browser can encode: MP4 with H.264 (and AAC
 * for a sound) when it can, else WebM with VP9 / VP8 / AV1 (and Opus). The encoder library
 * (mediabunny, WebCodecs) is loaded on first use, so the app's first load does not carry it.
 */
export async function exportVideo(options: VideoExportOptions): Promise<VideoExportResult> {
  const { canvas, fps, frames, drawFrame, audio, onProgress, signal } = options;
  const { width, height } = canvas;
  if (!(frames >= 1)) throw new SketchExpressError(`a video needs at least one frame (got ${frames})`);
  if (!(fps > 0)) throw new SketchExpressError(`the frame rate must be positive (got ${fps})`);
  if (width % 2 || height % 2 || width < 2 || height < 2) throw new SketchExpressError(`video frames need even sides of at least 2 px (got ${width} × ${height})`);
  if (typeof VideoEncoder === 'undefined') {
    throw new SketchExpressError('this browser cannot encode video (no WebCodecs; it needs a recent Chrome, Edge, Firefox or Safari, and a page served over https or from localhost)');
  }
  const mb = await import('./mediabunny-output.ts');
  const channels = audio?.numberOfChannels ?? 0;
  const sampleRate = audio?.sampleRate ?? 48000;
  const videoOptions = { width, height, frameRate: fps, quality: mb.QUALITY_HIGH };
  const audioOptions = { numberOfChannels: channels, sampleRate, quality: mb.QUALITY_HIGH };
  // MP4 / H.264 plays everywhere (phones, QuickTime, video sites); with a sound it needs AAC.
  const mp4Video = await mb.canEncodeVideo('avc', videoOptions) ? 'avc' : null;
  const mp4Audio = audio ? await mb.canEncodeAudio('aac', audioOptions) ? 'aac' : null : null;
  let mp4 = mp4Video !== null && (!audio || mp4Audio !== null);
  let videoCodec = mp4 ? mp4Video : await mb.getFirstEncodableVideoCodec(['vp9', 'vp8', 'av1'], videoOptions);
  let audioCodec = !audio ? null : mp4 ? mp4Audio : await mb.getFirstEncodableAudioCodec(['opus', 'vorbis'], audioOptions);
  if (!videoCodec && mp4Video) { mp4 = true; videoCodec = mp4Video; audioCodec = null; }
  if (!videoCodec) throw new SketchExpressError(`this browser can encode none of H.264, VP9, VP8 or AV1 at ${width} × ${height}`);
  if (audio && !audioCodec) throw new SketchExpressError('this browser can encode the picture but not the sound (no AAC or Opus encoder): mute the sound to export a silent video');

  signal?.throwIfAborted();
  const output = new mb.Output({
    format: mp4 ? new mb.Mp4OutputFormat({ fastStart: 'in-memory' }) : new mb.WebMOutputFormat(),
    target: new mb.BufferTarget(),
  });
  const video = new mb.CanvasSource(canvas, { codec: videoCodec, quality: mb.QUALITY_HIGH, keyFrameInterval: 2 });
  output.addVideoTrack(video, { frameRate: fps });
  const sound = audio && audioCodec ? new mb.AudioBufferSource({ codec: audioCodec, quality: mb.QUALITY_HIGH }) : null;
  if (sound) output.addAudioTrack(sound);
  try {
    await output.start();
    for (let i = 0; i < frames; i++) {
      signal?.throwIfAborted();
      drawFrame(i);
      signal?.throwIfAborted();
      await video.add(i / fps, 1 / fps);
      onProgress?.(i + 1, frames);
    }
    video.close();
    if (sound && audio) {
      await sound.add(audio);
      sound.close();
    }
    signal?.throwIfAborted();
    await output.finalize();
  } catch (e) {
    if (output.state !== 'finalized' && output.state !== 'canceled') await output.cancel().catch(() => { /* already failing */ });
    throw e;
  }
  const buffer = output.target.buffer;
  if (!buffer) throw new SketchExpressError('the video encoder finished without writing a file');
  return {
    bytes: new Uint8Array(buffer),
    mimeType: await output.getMimeType(),
    extension: mp4 ? 'mp4' : 'webm',
    videoCodec,
    audioCodec: sound ? audioCodec : null,
    frames,
    fps,
    durationSec: frames / fps,
    width,
    height,
  };
}
