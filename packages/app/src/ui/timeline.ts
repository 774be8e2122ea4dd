import {
  MAX_ANIMATION_FPS,
  MAX_ANIMATION_SECONDS,
  MAX_ANIMATION_KEYS,
  classifyVisemes,
  isNeutralCanvas,
  mouthOpenness,
  visemeKeys,
  parseAnimation,
  parseFaceCapture,
  samplePose,
  serializeAnimation,
  SketchExpressError,
  type Animation,
  type FaceCapture,
  type Gaze,
  type Interpolation,
  type MouthShapes,
  type NeutralCanvas,
  type PoseTransferReport,
  type Pose,
  type Setup,
} from '@sketch-express/core';
import {
  animationFile,
  checkAnimationFits,
  deleteKey,
  keyIndexAt,
  keyNameAt,
  moveKey,
  neighbourKeys,
  setKey,
  snapKeysToFrames,
  snapToFrame,
  type TimelineAnimation,
} from '../state/animation.ts';
import { BLENDSHAPE_CHOICES, type BlendshapeChoice, type ExportGlbResult } from '../three/export-glb.ts';
import { readValue, writeValue } from '../state/storage.ts';
import type { Messages } from './messages.ts';
import { OnionSkin } from './onion-skin.ts';
import type { DrawingView } from './drawing-view.ts';
import { safeFileName, saveBlob, takesSpace, typesText, watchFocusOrigin } from './dom.ts';
import { exportVideo, type VideoExportResult } from '../media/export-video.ts';
import { AudioTrack, isAudioFile, MAX_AUDIO_BYTES } from './audio-track.ts';

/** What the timeline needs from the app. */
/** How a face capture becomes keys (the capture dialog): Gaussian smoothing in seconds, key reduction tolerance in canvas units. */
export interface CaptureChoice {
  smooth: number;
  tolerance: number;
}

export interface TimelineHost {
  readonly setup: Setup;
  readonly characterName: string;
  /** The doc's animation (undoable state). */
  animation(): TimelineAnimation;
  /** An undoable edit of the animation (one undo step). */
  editAnimation(fn: (a: TimelineAnimation) => void): void;
  /** The pose drawn now (the doc), as the pose file has it. */
  currentPose(name?: string): Pose;
  /** The starter or library pose the face still is, by name ('' when drawn since): its key takes the name. */
  appliedPoseName(): string;
  /**
   * Shows a pose on every character without an undo step; false while a stroke is being drawn.
   * `sampleFor` samples the same time with another character's neutral canvases, so a canvas
   * fading to or from rest fades to that character's own rest.
   */
  showPose(pose: Pose, sampleFor?: (neutral: NeutralCanvas) => Pose | null): boolean;
  /** Whether the strokes (or gaze) are the user's own since showPose last put a pose on them: a drawing, a pose applied, a reload. */
  poseEditedSinceShown(): boolean;
  /** Whether showPose would show a pose now (not while a stroke or a slider drag is under way). */
  canShowPose(): boolean;
  /** Records the doc as it is now as an undo step whose undo also puts the playhead back at `playheadSec` (before showPose replaces an unkeyed drawing). */
  keepUndoable(playheadSec: number): void;
  /** The app's Undo (Ctrl+Z), for a note's Undo button. */
  undo(): void;
  /** Remembers the face as it is (strokes, gaze, whether they are the user's own); the function returned puts it back. */
  holdFace(): () => void;
  /** How many poses the pose library holds (+ my poses needs one). */
  librarySize(): number;
  /** The main character's neutral canvases at the setup's d. */
  neutral(): NeutralCanvas;
  /** A pose (a key) fitted to the main setup by canvas id, made on this rig or another (transferPose). */
  fitPose(pose: Pose): PoseTransferReport & { pose: Pose };
  /**
   * The pose drawn now as a new key: in the terms of the rig the animation's keys were made on
   * (one file holds one edit-point count per canvas), when that is not the main character's.
   * Throws, saying why, when that rig is not loaded and the counts differ.
   */
  keyPose(pose: Pose): Pose;
  exportGlb(animation: TimelineAnimation, blendshapes: BlendshapeChoice): Promise<ExportGlbResult>;
  /**
   * Draws the 3D view (its camera, the main character as posed now) offscreen at a video's
   * size, frame after frame, on `canvas` — or, `cast`, every character side by side, seen from
   * the 3D view's direction; `dispose` frees it.
   */
  videoRenderer(cast: boolean): { canvas: HTMLCanvasElement; draw(): void; dispose(): void };
  /**
   * A face capture (CSV of ARKit blendshape weights, e.g. Live Link Face) as an animation in
   * stroke space, keyed at `fps`, read on a character that has those blendshapes; with a note
   * saying which.
   */
  readCapture(text: string, fileName: string, fps: number, options: CaptureChoice): { animation: Animation; note: string };
  /** The reverse: the animation as ARKit blendshape weights per frame (Live Link Face CSV), with a note. */
  writeCapture(animation: Animation): { text: string; note: string };
  /** The part of the drawing window shown (it may be zoomed), for the onion skin. */
  drawingView?(): DrawingView;
  /** Onion skin of the gaze: where the previous and next keys look (null: no key, or straight ahead). */
  showOnionGaze?(prev: Gaze | null, next: Gaze | null): void;
  /** The closed (M·B·P) and open (A) mouth shapes fitted to this setup, for lip sync; null when unavailable, with the reason. */
  mouthShapes(): { shapes: MouthShapes } | { error: string };
  readonly messages: Messages;
}

const FPS_CHOICES = [12, 15, 24, 25, 30, 48, 50, 60];

/** What the Export button writes (the choice beside it). */
export type ExportFormat = 'glb' | 'arkit' | 'video' | 'videoCast';
const EXPORT_FORMATS: readonly ExportFormat[] = ['glb', 'arkit', 'video', 'videoCast'];
const EXPORT_TITLES: Record<ExportFormat, string> = {
  glb: 'Download the character as GLB with this animation as a glTF clip (no keys yet: posed as now)',
  arkit: 'Download the animation as ARKit blendshape weights per frame (Live Link Face CSV)',
  video: 'Render the animation as the 3D view shows it, frame by frame, with the sound under the keys (MP4, else WebM), and download it',
  videoCast: 'Render the animation on every character side by side (seen from the 3D view\'s direction), frame by frame, with the sound under the keys (MP4, else WebM), and download it',
};
/** IndexedDB key of the timeline's view settings (not undoable, not part of the animation file). */
const PREFS_KEY = 'timeline';
const PREFS_DELAY_MS = 500;
const DEFAULT_LENGTH_SEC = 2;

/**
 * The timeline under the views (paper §5, Facial Animation): keys are whole poses at times,
 * interpolated in stroke space by the core's samplePose, so every character plays along. The
 * playhead shows the animation's pose at its time (as the doc's strokes, no undo step); drawing
 * then changes the current pose, and "Add key" stores it at the playhead.
 */
export class Timeline {
  timeSec = 0;
  playing = false;
  loop = true;
  lengthSec = DEFAULT_LENGTH_SEC;
  onion = true;
  /** The capture dialog's last choice. */
  private capture: CaptureChoice = { smooth: 0, tolerance: 0 };
  blendshapes: BlendshapeChoice = 'none';
  /**
   * What Export writes: the GLB (with the blendshapes chosen), ARKit blendshape weights (a Live
   * Link Face CSV) or a video of the 3D view.
   */
  exportAs: ExportFormat = 'glb';
  /** An export is running (the button shows its progress); a video's can be cancelled. */
  private exporting = false;
  private videoAbort: AbortController | null = null;
  /** Time of the selected key (keys move, so the time, not an index); NaN = none. */
  private selectedSec = NaN;
  /** Time of the key that last had the focus: the one Tab comes back to (one tab stop for all keys). */
  private focusSec = NaN;
  private clipboard: Pose | null = null;
  private playStartMs = 0;
  private playStartSec = 0;
  private raf = 0;
  private drag: { pointerId: number; index: number; fromSec: number; toSec: number; handle: HTMLElement; moved: boolean; fromX: number } | null = null;
  private scrubbing: number | null = null;
  /** Dragging the waveform moves the sound on the timeline. */
  private soundDrag: { pointerId: number; x0: number; start0: number; spanSec: number } | null = null;
  private lastExportUrl = '';
  private lastSampleError = '';
  private prefsTimer = 0;
  private prefsPending = false;

  private readonly el: Record<string, HTMLElement> = {};
  private readonly onionSkin: OnionSkin | null;
  /** The sound under the keys, for lip sync (ui/audio-track.ts). */
  readonly audio: AudioTrack;

  constructor(private readonly host: TimelineHost, private readonly root: HTMLElement, onionLayer: HTMLCanvasElement | null) {
    this.onionSkin = onionLayer ? new OnionSkin(onionLayer, () => host.drawingView?.() ?? null) : null;
    // Drawing while it plays would be overwritten by the next frame: a pen down pauses playback.
    onionLayer?.parentElement?.addEventListener('pointerdown', () => this.pause(), { capture: true });
    this.build();
    this.audio = new AudioTrack(this.el.wave as HTMLCanvasElement);
    this.bindKeys();
    this.refresh();
    void this.readPrefs();
    void this.audio.restore().then(({ restored, error }) => {
      if (error) this.host.messages.error(error);
      if (restored) this.refresh();
    });
  }

  /**
   * Playhead, length, loop, onion skin and the export choice come back after a reload. The
   * playhead is only placed: the strokes shown are the saved session's, which may hold a drawing
   * not keyed yet.
   */
  private async readPrefs(): Promise<void> {
    let v: unknown;
    try { v = await readValue(PREFS_KEY); } catch { return; }
    if (!v || typeof v !== 'object') return;
    const p = v as Record<string, unknown>;
    const num = (x: unknown, lo: number, hi: number) => (typeof x === 'number' && Number.isFinite(x) && x >= lo && x <= hi ? x : null);
    this.lengthSec = num(p.lengthSec, MIN_LENGTH_SEC, MAX_ANIMATION_SECONDS) ?? this.lengthSec;
    this.timeSec = num(p.timeSec, 0, MAX_ANIMATION_SECONDS) ?? this.timeSec;
    if (typeof p.loop === 'boolean') this.loop = p.loop;
    if (typeof p.onion === 'boolean') this.onion = p.onion;
    if ((BLENDSHAPE_CHOICES as readonly unknown[]).includes(p.blendshapes)) this.blendshapes = p.blendshapes as BlendshapeChoice;
    this.exportAs = EXPORT_FORMATS.includes(p.exportAs as ExportFormat) ? p.exportAs as ExportFormat : p.arkit === true ? 'arkit' : 'glb';
    const c = p.capture as Partial<CaptureChoice> | undefined;
    if (c && typeof c === 'object') this.capture = { smooth: num(c.smooth, 0, 10) ?? 0, tolerance: num(c.tolerance, 0, 0.5) ?? 0 };
    (document.getElementById('tl-loop') as HTMLInputElement).checked = this.loop;
    (document.getElementById('tl-onion') as HTMLInputElement).checked = this.onion;
    (document.getElementById('tl-blendshapes') as HTMLSelectElement).value = this.exportAs === 'glb' ? this.blendshapes : this.exportAs;
    this.refresh();
  }

  private savePrefs(): void {
    this.prefsPending = true;
    clearTimeout(this.prefsTimer);
    this.prefsTimer = window.setTimeout(() => { void this.flushPrefs(); }, PREFS_DELAY_MS);
  }

  /** Writes the playhead and view settings now when a change waits to be written (the page hidden, a test's save). */
  flushPrefs(): Promise<void> {
    clearTimeout(this.prefsTimer);
    if (!this.prefsPending) return Promise.resolve();
    this.prefsPending = false;
    const prefs = { timeSec: this.timeSec, lengthSec: this.lengthSec, loop: this.loop, onion: this.onion, blendshapes: this.blendshapes, exportAs: this.exportAs, capture: this.capture };
    // (view settings only: the session's autosave reports storage trouble)
    return writeValue(PREFS_KEY, prefs).then(() => {}, () => {});
  }

  // ---- model -----------------------------------------------------------------------------------

  private get anim(): TimelineAnimation { return this.host.animation(); }
  /** The doc's animation (keys may be empty). */
  get animation(): TimelineAnimation { return this.anim; }
  private get fps(): number { return this.anim.fps; }

  /** Visible span: the set length, extended to show the last key and the whole sound. */
  get spanSec(): number {
    // Held while the sound is dragged: a span that grew with the sound's end ran it ahead of the pointer.
    if (this.soundDrag) return this.soundDrag.spanSec;
    const keys = this.anim.keys;
    const last = keys.length ? keys[keys.length - 1].timeSec : 0;
    return Math.max(this.lengthSec, last + (last > 0 ? 0.25 : 0), this.audio?.endSec ?? 0, 0.5);
  }

  /** End of playback: the last key, the set length or the end of the sound, whichever is last. */
  private get endSec(): number {
    const keys = this.anim.keys;
    return Math.max(this.lengthSec, keys.length ? keys[keys.length - 1].timeSec : 0, this.audio.endSec);
  }

  /** The animation's pose at timeSec, sampled in stroke space; canvases that are neutral stay at rest. */
  sample(timeSec: number, neutral: NeutralCanvas = this.host.neutral()): Pose | null {
    const a = this.anim;
    if (!a.keys.length) return null;
    const pose = samplePose(a.keys, timeSec, a.interpolation, neutral);
    for (const [id, c] of Object.entries(pose.canvases)) if (isNeutralCanvas(c, neutral(id))) delete pose.canvases[id];
    return pose;
  }

  /**
   * Moves the playhead (snapped to the frame grid) and shows the pose there; false when it could
   * not be shown (a stroke is being drawn, or the keys no longer fit the setup).
   */
  setTime(timeSec: number, snap = true, keepDrawing = true): boolean {
    const t = snap ? snapToFrame(timeSec, this.fps) : Math.min(MAX_ANIMATION_SECONDS, Math.max(0, timeSec));
    const before = this.timeSec;
    this.timeSec = t;
    let pose: Pose | null = null;
    try {
      pose = this.sample(t);
    } catch (e) {
      // Keys that no longer fit (the setup changed under them): say so once, keep the strokes.
      this.pause();
      const text = `The animation cannot be shown at ${formatTime(t)} s: ${(e as Error).message}`;
      if (text !== this.lastSampleError) this.host.messages.error(text);
      this.lastSampleError = text;
    }
    // A drawing (or a starter pose) not keyed yet would be replaced without a trace: it becomes
    // an undo step first, and the user is told.
    if (pose && keepDrawing && this.host.canShowPose() && this.host.poseEditedSinceShown() && !this.restShown()) {
      let here: Pose | null = null;
      try { here = this.sample(before); } catch { /* reported above */ }
      if (here && !isSamePose(this.host.currentPose(), here, this.host.neutral())) {
        this.host.keepUndoable(before);
        this.host.messages.info(`The drawing at ${formatTime(before)} s was not keyed, so the animation's pose replaced it: Undo brings it back at ${formatTime(before)} s, then K keys it there.`, { label: 'Undo', run: () => this.host.undo() });
      }
    }
    const shown = pose ? this.host.showPose(pose, (neutral) => this.sample(t, neutral)) : this.anim.keys.length === 0;
    this.render();
    return shown;
  }

  /** Moves the playhead without showing the pose there (the strokes already are what it should show: an undo). */
  placePlayhead(timeSec: number): void {
    this.timeSec = Math.min(MAX_ANIMATION_SECONDS, Math.max(0, timeSec));
    this.render();
  }

  addKey(timeSec = this.timeSec): void {
    if (this.busyExporting()) return;
    const t = snapToFrame(timeSec, this.fps);
    let pose: Pose;
    try {
      pose = this.host.keyPose(this.host.currentPose());
    } catch (e) {
      this.host.messages.error(`Could not add a key: ${(e as Error).message}.`);
      return;
    }
    const at = keyIndexAt(this.anim, t);
    const existed = at >= 0;
    // K again on the same face: nothing to replace, no undo step that changes nothing
    const kept = existed ? this.anim.keys[at].pose : null;
    const sameZ = (a: Pose, b: Pose) => Object.entries(a.canvases).every(([id, c]) => (b.canvases[id]?.z ?? c.z) === c.z);
    if (kept && isSamePose(pose, kept, this.host.neutral()) && sameZ(pose, kept) && sameZ(kept, pose)) {
      this.selectedSec = t;
      this.timeSec = t;
      this.host.messages.info(`The key at ${formatTime(t)} s already holds this pose.`);
      this.refresh();
      return;
    }
    this.host.editAnimation((a) => { setKey(a, t, { ...pose, name: pose.name || this.host.appliedPoseName() || keyNameAt(t) }); });
    this.selectedSec = t;
    this.timeSec = t;
    if (t > this.lengthSec) this.lengthSec = t;
    // The new diamond is the feedback; only an overwritten key is worth a message.
    if (existed) this.host.messages.info(`Replaced the key at ${formatTime(t)} s (Undo restores it).`);
    this.refresh();
  }

  selectedIndex(): number {
    return Number.isNaN(this.selectedSec) ? -1 : keyIndexAt(this.anim, this.selectedSec);
  }

  deleteSelected(): void {
    if (this.busyExporting()) return;
    const i = this.selectedIndex();
    if (i < 0) return;
    const t = this.anim.keys[i].timeSec;
    const shown = this.showsKeys();
    this.host.editAnimation((a) => deleteKey(a, i));
    this.selectedSec = NaN;
    this.host.messages.info(`Deleted the key at ${formatTime(t)} s (Undo brings it back).`);
    this.refresh();
    // the face shows the animation without it (it showed the deleted key's pose); a drawing not keyed stays
    if (shown && this.anim.keys.length) this.setTime(this.timeSec, true, false);
  }

  copySelected(): void {
    const i = this.selectedIndex();
    if (i < 0) return;
    this.clipboard = structuredClone(this.anim.keys[i].pose);
    this.host.messages.info(`Copied the key at ${formatTime(this.anim.keys[i].timeSec)} s; move the playhead and Paste.`);
    this.render();
  }

  paste(timeSec = this.timeSec): void {
    if (!this.clipboard || this.busyExporting()) return;
    const t = snapToFrame(timeSec, this.fps);
    let pose: Pose;
    try {
      pose = this.host.keyPose(this.clipboard); // (copied from another animation: in this one's terms)
    } catch (e) {
      this.host.messages.error(`Could not paste the key: ${(e as Error).message}.`);
      return;
    }
    // as for a moved key: a face the keys gave (the key just made, say) is no unkeyed drawing lost
    const shown = this.showsKeys();
    const existed = keyIndexAt(this.anim, t) >= 0;
    this.host.editAnimation((a) => { setKey(a, t, pose); });
    this.selectedSec = t;
    if (t > this.lengthSec) this.lengthSec = t;
    if (existed) this.host.messages.info(`Replaced the key at ${formatTime(t)} s with the copied one (Undo restores it).`);
    this.setTime(t, true, !shown);
  }

  moveKeyTo(index: number, timeSec: number): void {
    const t = snapToFrame(timeSec, this.fps);
    let replaced = false;
    // The face at the playhead as the keys were: a key it shows (the one just keyed, say) is
    // moved, not lost, so showing the pose there after is no unkeyed drawing replaced.
    const shown = this.showsKeys();
    this.host.editAnimation((a) => { replaced = moveKey(a, index, t).replaced; });
    this.selectedSec = t;
    if (replaced) this.host.messages.info(`The moved key replaced the one at ${formatTime(t)} s (Undo restores it).`);
    this.setTime(this.timeSec, true, !shown);
  }

  /** Whether the face is at rest: no curve drawn, the eyes ahead — nothing a pose shown there could lose (a fresh session). */
  private restShown(): boolean {
    const mine = this.host.currentPose();
    return Object.keys(mine.canvases).length === 0 && !mine.gaze;
  }

  /** Whether the face is what the keys give at the playhead (nothing unkeyed would be replaced there). */
  private showsKeys(): boolean {
    if (!this.host.poseEditedSinceShown() || this.restShown()) return true;
    try {
      const here = this.sample(this.timeSec);
      return !here || isSamePose(this.host.currentPose(), here, this.host.neutral());
    } catch {
      return false;
    }
  }

  setFps(fps: number): void {
    if (!(fps > 0 && fps <= MAX_ANIMATION_FPS)) return;
    let shared: [number, number] | null = null;
    this.host.editAnimation((a) => { a.fps = fps; shared = snapKeysToFrames(a, fps); });
    if (shared) {
      const [t0, t1] = shared as [number, number];
      this.host.messages.info(`The keys at ${formatTime(t0)} and ${formatTime(t1)} s would share one frame at ${fps} fps, so the keys stay where they were (between frames); move one, then choose ${fps} fps again to put them on its frames.`);
    }
    this.refresh();
  }

  setInterpolation(i: Interpolation): void {
    // The face the keys gave shows as the new interpolation gives it; a drawing not keyed yet stays.
    const shown = this.showsKeys();
    this.host.editAnimation((a) => { a.interpolation = i; });
    if (shown) this.setTime(this.timeSec);
    else this.render();
  }

  play(): void {
    if (this.playing || this.busyExporting()) return;
    // With a sound and no keys yet, Play lets the animator hear the line first.
    if (!this.anim.keys.length && !this.audio.loaded) { this.host.messages.info('Add a key first: draw a pose, then press "+ Key".'); return; }
    if (this.timeSec >= this.endSec - 1e-9) this.timeSec = 0;
    this.playing = true;
    this.playStartMs = performance.now();
    this.playStartSec = this.timeSec;
    this.audio.start(this.timeSec);
    this.raf = requestAnimationFrame(this.tick);
    this.render();
  }

  pause(): void {
    if (!this.playing) return;
    this.playing = false;
    this.audio.stop();
    cancelAnimationFrame(this.raf);
    this.render();
  }

  toggle(): void { if (this.playing) this.pause(); else this.play(); }

  private tick = (now: number): void => {
    if (!this.playing) return;
    const end = this.endSec;
    // The sound, when there is one, is the clock: the mouth stays on the words it hears.
    let t = this.audio.clockSec() ?? this.playStartSec + (now - this.playStartMs) / 1000;
    if (t >= end) {
      if (this.loop && end > 0) {
        t %= end;
        this.playStartSec = t;
        this.playStartMs = now;
        this.audio.start(t);
      } else {
        this.playing = false;
        this.audio.stop();
        this.setTime(end);
        return;
      }
    }
    // Played at the animation's frame rate: the pose changes (and is solved) once per frame of the animation.
    const frame = Math.floor(t * this.fps + 1e-6) / this.fps;
    if (frame !== this.timeSec) this.setTime(frame, false);
    this.raf = requestAnimationFrame(this.tick);
  };

  /** Called after undo/redo, a character change or a loaded animation. */
  refresh(): void {
    if (!Number.isNaN(this.selectedSec) && keyIndexAt(this.anim, this.selectedSec) < 0) this.selectedSec = NaN;
    (this.el.fps as HTMLSelectElement).value = String(this.anim.fps);
    if (!FPS_CHOICES.includes(this.anim.fps)) {
      const s = this.el.fps as HTMLSelectElement;
      if (![...s.options].some((o) => o.value === String(this.anim.fps))) s.append(new Option(`${this.anim.fps} fps`, String(this.anim.fps)));
      s.value = String(this.anim.fps);
    }
    (this.el.interpolation as HTMLSelectElement).value = this.anim.interpolation;
    (this.el.length as HTMLInputElement).value = String(Math.round(this.lengthSec * 100) / 100);
    if (document.activeElement !== this.el.name) (this.el.name as HTMLInputElement).value = this.anim.name;
    this.render();
  }

  // ---- files -----------------------------------------------------------------------------------

  /** The animation file's JSON text (naming the sound under the keys, if any); throws when there are no keys. */
  fileText(): string {
    const file = animationFile(this.anim);
    if (!file) throw new SketchExpressError('the animation has no keys yet: draw a pose and press "+ Key"');
    return serializeAnimation(this.withSound(file));
  }

  /** The animation as its file is written: naming the sound loaded under the keys (else the one its file named). */
  fileAnimation(): TimelineAnimation { return this.withSound(this.anim); }

  private withSound<T extends TimelineAnimation>(a: T): T {
    if (!this.audio.loaded) return a;
    const out = { ...a, sound: this.audio.name };
    if (this.audio.startSec > 0) out.soundStart = this.audio.startSec; else delete out.soundStart;
    return out;
  }

  /** Moves the sound to start at a time (snapped to the frame grid), keeps it for the next visit. */
  moveAudio(startSec: number, save = true): void {
    if (!this.audio.loaded) return;
    this.pause();
    this.audio.setStart(snapToFrame(startSec, this.fps));
    this.render();
    if (save) this.audio.saveStart().catch(() => { /* reported when the sound was loaded */ });
  }

  /**
   * Loads an animation file as one undoable edit. Keys made on another rig are fitted to this
   * setup by canvas id (transferPose); returns what was carried over or skipped, as a note ('' when
   * nothing was). Throws, changing nothing, when a key does not fit.
   */
  load(input: unknown, fileName?: string): string {
    const a = parseAnimation(input, fileName);
    // A file without a name is named after itself, as `sketch-express animate` names its clip.
    if (!a.name && fileName) a.name = fileName.replace(/^.*[\\/]/, '').replace(/\.[^.]*$/, '').slice(0, 60);
    const transferred = new Set<string>();
    const skipped = new Set<string>();
    try {
      a.keys = a.keys.map((k, i) => {
        if (Object.keys(k.pose.canvases).length === 0) return k;
        try {
          const fit = this.host.fitPose(k.pose);
          fit.transferred.forEach((c) => transferred.add(c));
          fit.skipped.forEach((c) => skipped.add(c));
          return { ...k, pose: fit.pose };
        } catch (e) {
          throw new SketchExpressError(`keys[${i}].pose: ${(e as Error).message}`);
        }
      });
      checkAnimationFits(a, this.host.setup);
    } catch (e) {
      throw new SketchExpressError(`${fileName ? `${fileName}: ` : ''}${(e as Error).message}`);
    }
    this.host.editAnimation((cur) => {
      Object.assign(cur, a, { keys: a.keys });
      if (!a.sound) delete cur.sound;
      if (a.soundStart === undefined) delete cur.soundStart;
    });
    // The file's own sound, loaded already: put it where the file says it starts.
    if (a.sound && a.sound === this.audio.name && a.soundStart !== undefined) this.moveAudio(a.soundStart);
    this.selectedSec = NaN;
    this.lengthSec = Math.max(DEFAULT_LENGTH_SEC, a.keys[a.keys.length - 1].timeSec);
    this.refresh();
    this.setTime(0);
    return [
      transferred.size ? `carried to this rig's joints by the neutral curves: ${[...transferred].join(', ')}` : '',
      skipped.size ? `canvases this setup lacks were skipped: ${[...skipped].join(', ')}` : '',
      a.sound && a.sound !== this.audio.name ? `it was made to the sound ${a.sound}: Load… that file to hear it under the keys` : '',
    ].filter(Boolean).join('; ');
  }

  private download(): void {
    let text: string;
    try { text = this.fileText(); } catch (e) { this.host.messages.error((e as Error).message); return; }
    const name = this.anim.name || `sketch-express-animation-${new Date().toISOString().slice(0, 19).replace(/[:T]/g, '-')}`;
    saveBlob(new Blob([text], { type: 'application/json' }), `${safeName(name)}.json`);
  }

  /**
   * Makes a sound file (WAV, MP3, Ogg, … as the browser decodes) the timeline's sound; reports
   * success or a clear error, and the sound already there stays when the new one cannot be read.
   */
  async loadAudioFile(file: File): Promise<void> {
    try {
      if (file.size > MAX_AUDIO_BYTES) throw new SketchExpressError(`${Math.round(file.size / 1048576)} MB is too large for a sound (at most ${MAX_AUDIO_BYTES / 1048576} MB)`);
      await this.loadAudio(await file.arrayBuffer(), file.name, file.type);
    } catch (e) {
      this.host.messages.error(`Could not load ${file.name}: ${(e as Error).message.replace(`${file.name}: `, '')}.${this.audio.loaded ? ` The sound ${this.audio.name} stays.` : ''}`, undefined, 'timeline-file');
    }
  }

  /** The bytes of a sound file as the timeline's sound; throws (changing nothing) when they are not one. */
  async loadAudio(bytes: ArrayBuffer, name: string, type = '', startSec = 0): Promise<void> {
    this.pause();
    await this.audio.load(bytes, name, type);
    if (startSec) this.audio.setStart(startSec);
    this.refresh();
    const cut = this.audio.shortfall;
    const short = cut ? ` It is cut short: its header declares ${formatTime(cut.declaredSec)} s, the file holds ${formatTime(cut.presentSec)} s (a download or recording that stopped?).` : '';
    this.host.messages.info(`Loaded the sound ${name} (${formatTime(this.audio.durationSec)} s) under the keys: Play plays it, scrubbing lets you hear each frame.${short}`, undefined, 'timeline-file');
    try {
      await this.audio.save();
    } catch (e) {
      this.host.messages.error(`The sound ${name} plays, but the browser would not store it (${(e as Error).message || 'storage refused'}): after a reload, load it again.`);
    }
  }

  /**
   * Rough lip sync from the sound: keys of the jaw and lips, each frame's mouth shape by its sound
   * (A, E, O, U by the vowel's formants, F·V on a hiss: classifyVisemes) opened from M·B·P by its
   * loudness (blended in stroke space: visemeKeys), reduced to the keys a linear blend needs, laid
   * over the face the animation has at each time (brows and eyes keep their motion). Keys within
   * the sound's span are replaced; one undo step. Returns the number of keys, or 0 with a message.
   */
  lipSync(): number {
    const a = this.audio;
    if (!a.loaded) { this.host.messages.info('Load a sound first (Load… takes WAV, MP3 or Ogg).'); return 0; }
    const shapes = this.host.mouthShapes();
    if ('error' in shapes) { this.host.messages.error(`Lip sync needs the mouth shapes: ${shapes.error}.`); return 0; }
    this.pause();
    const fps = this.fps;
    const channels = a.channelData();
    const open = mouthOpenness(channels, a.sampleRate, fps);
    const neutral = this.host.neutral();
    const drawn = this.host.currentPose();
    const animated = this.anim.keys.length > 0;
    let keys;
    try {
      // Each frame's shape from the sound (A, E, O, U by its vowel, F·V on a hiss, M·B·P in
      // silence), opened by its loudness. A stepped animation holds each key: then every frame
      // keeps its own (the reduction assumes a blend).
      keys = visemeKeys(classifyVisemes(channels, a.sampleRate, fps), open, fps, shapes.shapes, (t) => (animated ? this.sample(t, neutral) : null) ?? drawn, neutral,
        { startSec: snapToFrame(a.startSec, fps), ...(this.anim.interpolation === 'step' ? { tolerance: 0 } : {}) });
    } catch (e) {
      this.host.messages.error(`Lip sync failed: ${(e as Error).message}`);
      return 0;
    }
    // Keys within the sound's span are replaced; those before and after it stay.
    const outside = (t: number) => t < keys[0].timeSec - 1e-6 || t > keys[keys.length - 1].timeSec + 1e-6;
    const kept = this.anim.keys.filter((k) => outside(k.timeSec)).length;
    if (keys.length + kept > MAX_ANIMATION_KEYS) {
      this.host.messages.error(`Lip sync would make ${keys.length + kept} keys; an animation holds at most ${MAX_ANIMATION_KEYS}. Use a shorter sound.`);
      return 0;
    }
    const replaced = this.anim.keys.length - kept;
    // in the terms of the rig the other keys were made on, when that is not this one
    let fitted: typeof keys;
    try {
      fitted = kept ? keys.map((k) => ({ ...k, pose: this.host.keyPose(k.pose) })) : keys;
    } catch (e) {
      this.host.messages.error(`Lip sync failed: ${(e as Error).message}`);
      return 0;
    }
    const shown = this.showsKeys();
    this.host.editAnimation((an) => {
      an.keys = an.keys.filter((k) => outside(k.timeSec));
      for (const k of fitted) setKey(an, k.timeSec, k.pose);
    });
    this.selectedSec = NaN;
    if (keys[keys.length - 1].timeSec > this.lengthSec) this.lengthSec = keys[keys.length - 1].timeSec;
    this.refresh();
    this.setTime(this.timeSec, true, !shown);
    this.host.messages.info(`Lip sync from ${a.name}: ${plural(keys.length, 'key')} of the jaw and lips over ${formatTime(a.durationSec)} s${replaced ? ` (replacing ${plural(replaced, 'key')} there; the brows and eyes keep their motion)` : ''}. Undo takes them back.`);
    return keys.length;
  }

  async removeAudio(): Promise<void> {
    if (!this.audio.loaded) return;
    const name = this.audio.name;
    this.pause();
    const removing = this.audio.remove(); // gone at once; the stored copy is deleted after
    this.refresh();
    let was: Awaited<ReturnType<AudioTrack['remove']>> = null;
    try { was = await removing; } catch { /* the record stays; the next visit shows it again */ }
    this.host.messages.info(`Removed the sound ${name} (the keys are unchanged).`, was ? {
      label: 'Undo',
      run: () => {
        void this.loadAudio(was!.bytes, was!.name, was!.type, was!.startSec ?? 0)
          .catch((e) => this.host.messages.error(`Could not bring back ${name}: ${(e as Error).message}`));
      },
    } : undefined);
  }

  /** An animation file (JSON), a face capture (CSV) turned into one, or a sound (lip sync). */
  private async upload(file: File): Promise<void> {
    if (isAudioFile(file)) return this.loadAudioFile(file);
    try {
      if (/\.(glb|gltf|vrm)$/i.test(file.name)) throw new SketchExpressError(`${file.name}: this is a model, not an animation: bring it in with Import… at the top (or drop it on the window)`);
      const capture = /\.(csv|tsv|txt)$/i.test(file.name) || /csv/.test(file.type);
      if (file.size > 64 * 1024 * 1024) throw new SketchExpressError(`${file.name}: ${Math.round(file.size / 1048576)} MB is too large for ${capture ? 'a face capture' : 'an animation file'}`);
      const text = await file.text();
      if (capture) {
        // Read first (a broken file says so at once), then ask how to key it.
        const take = parseFaceCapture(text, { fileName: file.name });
        const choice = await this.askCapture(file.name, take);
        if (!choice) return;
        // Reading solves every key (a second or two for a minute of capture): say so first.
        const reading = this.host.messages.info(`Reading the face capture ${file.name}…`);
        await new Promise((r) => requestAnimationFrame(() => setTimeout(r, 0)));
        let read;
        try { read = this.host.readCapture(text, file.name, this.anim.fps, choice); } finally { reading(); }
        const { animation, note: readOn } = read;
        const note = this.load(serializeAnimation(animation), file.name); // validated like a file
        this.host.messages.info(`Loaded the face capture ${file.name}: ${plural(this.anim.keys.length, 'key')} at ${this.anim.fps} fps, ${readOn}${note ? `; ${note}` : ''}.`, undefined, 'timeline-file');
        return;
      }
      const note = this.load(text, file.name);
      this.host.messages.info(`Loaded the animation from ${file.name}: ${plural(this.anim.keys.length, 'key')}${note ? `; ${note}` : ''}.`, undefined, 'timeline-file');
    } catch (e) {
      this.host.messages.error(`Could not load ${file.name}: ${(e as Error).message.replace(`${file.name}: `, '')}. Nothing was changed.`, undefined, 'timeline-file');
    }
  }

  /** The capture dialog: smoothing and key reduction (remembered), or null when cancelled. */
  private askCapture(fileName: string, take: FaceCapture): Promise<CaptureChoice | null> {
    const dialog = document.getElementById('capture-dialog') as HTMLDialogElement | null;
    if (!dialog) return Promise.resolve({ ...this.capture });
    const smooth = document.getElementById('capture-smooth') as HTMLSelectElement;
    const keys = document.getElementById('capture-keys') as HTMLSelectElement;
    smooth.value = String(this.capture.smooth);
    keys.value = String(this.capture.tolerance);
    const seconds = take.times[take.times.length - 1];
    document.getElementById('capture-about')!.textContent =
      `${fileName}: ${plural(take.times.length, 'frame')} over ${seconds.toFixed(2)} s at ${take.fps} fps, ${plural(take.shapes.length, 'blendshape')}; keyed at ${this.anim.fps} fps.`;
    return new Promise((resolve) => {
      dialog.addEventListener('close', () => {
        if (dialog.returnValue !== 'load') return resolve(null);
        this.capture = { smooth: Number(smooth.value) || 0, tolerance: Number(keys.value) || 0 };
        this.savePrefs();
        resolve({ ...this.capture });
      }, { once: true });
      dialog.returnValue = '';
      dialog.showModal();
      (document.getElementById('capture-load') as HTMLButtonElement).focus();
    });
  }

  /**
   * Exports the main character with the animation as a GLB (no keys yet: posed as it is now);
   * returns it and a Blob URL for it.
   */
  async exportGlb(blendshapes = this.blendshapes): Promise<ExportGlbResult & { url: string }> {
    const a = this.anim;
    this.pause();
    const r = await this.host.exportGlb(this.withSound(a), blendshapes);
    if (this.lastExportUrl) URL.revokeObjectURL(this.lastExportUrl);
    this.lastExportUrl = URL.createObjectURL(new Blob([r.bytes as BlobPart], { type: 'model/gltf-binary' }));
    // (sampling used the main solver; the host put the doc's pose back on it: a drawing not keyed stays)
    return { ...r, url: this.lastExportUrl };
  }

  /** The animation as ARKit blendshape weights, downloaded as a Live Link Face CSV. */
  private exportCsv(): void {
    try {
      const file = animationFile(this.anim);
      if (!file) throw new SketchExpressError('the animation has no keys yet: draw a pose and press "+ Key"');
      this.pause();
      const { text, note } = this.host.writeCapture(file);
      saveBlob(new Blob([text], { type: 'text/csv' }), `${safeName(this.anim.name || `${this.host.characterName}-animation`)}.csv`);
      this.host.messages.info(`Exported the animation as ARKit blendshape weights (Live Link Face CSV): ${note}.`);
    } catch (e) {
      this.host.messages.error(`Export failed: ${(e as Error).message}`);
    }
  }

  /**
   * Renders the animation as the 3D view shows it (its camera, the main character) — or, `cast`,
   * on every character side by side — frame by frame at the animation's rate, with the sound under the keys unless muted, to a video file;
   * returns it and a Blob URL for it. Drawing a stroke meanwhile stops it (the frames would show
   * the stroke); so does `cancelExport`.
   */
  async exportVideo(cast = false, onProgress?: (done: number, total: number) => void): Promise<VideoExportResult> {
    if (!this.anim.keys.length) throw new SketchExpressError('the animation has no keys yet: draw a pose and press "+ Key"');
    if (this.videoAbort) throw new SketchExpressError('a video is being exported already');
    this.pause();
    const fps = this.fps;
    // Every frame from 0 to the end, the end included (as the GLB clip has it).
    const frames = Math.round(this.endSec * fps) + 1;
    const was = this.timeSec;
    const abort = new AbortController();
    this.videoAbort = abort;
    // The face as it is (a drawing not keyed too) comes back afterwards, the playhead where it was.
    const putBack = this.host.holdFace();
    let view: ReturnType<TimelineHost['videoRenderer']> | null = null;
    try {
      view = this.host.videoRenderer(cast);
      const audio = await this.audio.mixdown(frames / fps);
      const v = view;
      return await exportVideo({
        canvas: v.canvas, fps, frames, audio, signal: abort.signal, onProgress,
        drawFrame: (i) => {
          if (!this.setTime(i / fps, false, false)) abort.abort(new SketchExpressError(`stopped at ${formatTime(i / fps)} s: the pose there could not be shown (a stroke being drawn, or keys that no longer fit)`));
          else v.draw();
        },
      });
    } finally {
      this.videoAbort = null;
      view?.dispose();
      this.timeSec = was;
      putBack();
      this.render();
    }
  }

  /** Whether a video is being exported (the timeline's edits and playback wait for it). */
  get exportingVideo(): boolean { return this.videoAbort !== null; }

  /** True, with a message, while a video export runs: what would change the animation under it (keys, playback, undo) waits. */
  busyExporting(): boolean {
    if (!this.videoAbort) return false;
    this.host.messages.info('A video is being exported: wait for it, or press Cancel.');
    return true;
  }

  /** Stops a video export under way (its promise rejects with an AbortError). */
  cancelExport(): void {
    this.videoAbort?.abort(new DOMException('The video export was cancelled', 'AbortError'));
  }

  private async exportVideoAndDownload(cast: boolean): Promise<void> {
    const b = this.el.export as HTMLButtonElement;
    this.exporting = true;
    b.textContent = 'Cancel';
    b.title = 'Stop rendering the video';
    try {
      // The progress fills the button (a wider label would wrap the timeline's row and shift the views).
      const r = await this.exportVideo(cast, (done, total) => {
        const pc = Math.floor((100 * done) / total);
        b.style.setProperty('--progress', `${pc}%`);
        b.classList.add('progress');
        b.setAttribute('aria-label', `Cancel the video export (${pc}% done)`);
        b.title = `Stop rendering the video: ${pc}% done`;
      });
      saveBlob(new Blob([r.bytes as BlobPart], { type: r.mimeType }), `${safeName(`${cast ? 'cast' : this.host.characterName}-${this.anim.name || 'animation'}`)}.${r.extension}`);
      const codec = { avc: 'H.264', vp9: 'VP9', vp8: 'VP8', av1: 'AV1' }[r.videoCodec] ?? r.videoCodec;
      const sound = r.audioCodec ? ` with the sound ${this.audio.name}` : this.audio.loaded ? ' (sound muted)' : '';
      this.host.messages.info(`Exported a video of ${cast ? 'the cast' : this.host.characterName}: ${r.durationSec.toFixed(2)} s, ${r.frames} frames at ${r.fps} fps, ${r.width} × ${r.height} px, ${codec} in ${r.extension.toUpperCase()}${sound} (${formatBytes(r.bytes.byteLength)}).`);
    } catch (e) {
      const err = e as Error;
      if (err.name === 'AbortError') this.host.messages.info('Video export cancelled: nothing was written.');
      else this.host.messages.error(`Video export failed: ${err.message}`);
    } finally {
      this.exporting = false;
      b.classList.remove('progress');
      b.style.removeProperty('--progress');
      b.removeAttribute('aria-label');
      this.render();
    }
  }

  private async exportAndDownload(): Promise<void> {
    if (this.videoAbort) { this.cancelExport(); return; }
    if (this.exporting) return;
    if (this.exportAs === 'arkit') {
      this.exportCsv();
      return;
    }
    if (this.exportAs === 'video' || this.exportAs === 'videoCast') {
      await this.exportVideoAndDownload(this.exportAs === 'videoCast');
      return;
    }
    const b = this.el.export as HTMLButtonElement;
    b.disabled = true;
    this.exporting = true;
    b.textContent = 'Exporting…';
    try {
      const r = await this.exportGlb();
      const a = document.createElement('a');
      a.href = r.url;
      a.download = `${safeName(`${this.host.characterName}-${r.still ? 'pose' : r.clip}`)}.glb`;
      document.body.append(a);
      a.click();
      a.remove();
      const shapes = (n: number) => `${n} blendshape${n === 1 ? '' : 's'}`;
      const morph = r.morphTargets.length ? `, ${shapes(r.morphTargets.length)}` : '';
      const mb = `${(r.bytes.byteLength / 1048576).toFixed(1)} MB`;
      if (r.still) {
        const set = { library: 'the poses of your library', starters: 'the starter poses', arkitShapes: 'the ARKit shapes' }[this.blendshapes as string] ?? '';
        this.host.messages.info(r.morphTargets.length
          ? set
            ? `Exported ${this.host.characterName} at rest with ${set} as ${shapes(r.morphTargets.length)}: ${r.morphTargets.length > 12 ? `${r.morphTargets.slice(0, 8).join(', ')}, …` : r.morphTargets.join(', ')} (${mb}).`
            : `Exported ${this.host.characterName} at rest with the current pose as the blendshape "${r.morphTargets[0]}" (no keys yet; ${mb}).`
          : `Exported ${this.host.characterName} posed as now: no keys yet, so a still pose, ${r.channels.length} joints moved (${mb}); + Key (K) makes an animation.`);
      } else {
        this.host.messages.info(`Exported ${this.host.characterName}: clip "${r.clip}", ${r.durationSec.toFixed(2)} s at ${r.fps} fps, ${r.channels.length} joint channels${morph} (${mb}).`);
      }
    } catch (e) {
      this.host.messages.error(`Export failed: ${(e as Error).message}`);
    } finally {
      b.disabled = false;
      this.exporting = false;
      this.render();
    }
  }

  // ---- DOM -------------------------------------------------------------------------------------

  private build(): void {
    const r = this.root;
    r.replaceChildren();
    const bar = div('timeline-bar');
    const mkButton = (id: string, label: string, title: string, fn: () => void, keys?: string) => {
      const b = document.createElement('button');
      b.type = 'button';
      b.id = `tl-${id}`;
      b.textContent = label;
      b.title = title;
      if (keys) b.setAttribute('aria-keyshortcuts', keys);
      b.addEventListener('click', fn);
      this.el[id] = b;
      return b;
    };
    const play = mkButton('play', '▶ Play', 'Play / pause (Space)', () => this.toggle(), 'Space');
    play.classList.add('primary');
    const loop = check('tl-loop', 'Loop', this.loop, (v) => { this.loop = v; this.savePrefs(); });
    const time = document.createElement('output');
    time.id = 'tl-time';
    time.className = 'tl-time';
    time.setAttribute('aria-live', 'off');
    this.el.time = time;
    const g1 = group(play, loop.label, time);

    const g2 = group(
      mkButton('add', '+ Key', 'Add the current pose as a key at the playhead (K)', () => this.addKey(), 'K'),
      mkButton('copy', 'Copy', 'Copy the selected key', () => this.copySelected()),
      mkButton('paste', 'Paste', 'Paste the copied key at the playhead', () => this.paste()),
      mkButton('delete', 'Delete', 'Delete the selected key (Delete on a focused key)', () => this.deleteSelected()),
    );

    const fps = document.createElement('select');
    fps.id = 'tl-fps';
    fps.setAttribute('aria-label', 'Frame rate');
    for (const f of FPS_CHOICES) fps.append(new Option(`${f} fps`, String(f)));
    fps.addEventListener('change', () => this.setFps(Number(fps.value)));
    this.el.fps = fps;
    const interp = document.createElement('select');
    interp.id = 'tl-interpolation';
    interp.setAttribute('aria-label', 'Interpolation between keys');
    interp.append(new Option('Linear', 'linear'), new Option('Smooth', 'smooth'), new Option('Stepped', 'step'));
    interp.title = 'Between keys: Linear blends, Smooth eases through every key (Catmull–Rom), Stepped holds each key until the next (blocking)';
    interp.addEventListener('change', () => this.setInterpolation(interp.value as Interpolation));
    this.el.interpolation = interp;
    const length = document.createElement('input');
    length.type = 'number';
    length.id = 'tl-length';
    length.min = String(MIN_LENGTH_SEC);
    length.max = String(MAX_ANIMATION_SECONDS);
    length.step = '0.1';
    length.setAttribute('aria-label', 'Timeline length in seconds');
    length.addEventListener('change', () => {
      const v = Number(length.value);
      // (a value out of range is brought into it, and the field shows the value kept: never
      // shorter than the last key or the sound, which playback runs to)
      if (Number.isFinite(v) && v > 0 && length.value.trim() !== '') {
        const keys = this.anim.keys;
        const least = Math.max(MIN_LENGTH_SEC, keys.length ? keys[keys.length - 1].timeSec : 0, this.audio.endSec);
        this.lengthSec = Math.min(MAX_ANIMATION_SECONDS, Math.max(least, v));
        if (v < least - 1e-9) this.host.messages.info(`The timeline runs to ${formatTime(least)} s, its ${keys.length && keys[keys.length - 1].timeSec >= this.audio.endSec ? 'last key' : 'sound\'s end'}: it cannot be shorter.`);
        this.render();
      }
      length.value = String(Math.round(this.lengthSec * 100) / 100);
    });
    this.el.length = length;
    const lengthLabel = document.createElement('label');
    lengthLabel.className = 'field';
    lengthLabel.append(length, ' s');
    const onion = check('tl-onion', 'Onion', this.onion, (v) => { this.onion = v; this.render(); });
    onion.label.title = 'Onion skin: the previous (red) and next (green) keys as ghost curves';
    const g3 = group(fps, interp, lengthLabel, onion.label);

    const upload = document.createElement('input');
    upload.type = 'file';
    upload.accept = '.json,application/json,.csv,text/csv,audio/*,.wav,.mp3,.ogg,.m4a,.flac,.opus';
    upload.id = 'tl-upload';
    upload.className = 'visually-hidden';
    upload.tabIndex = -1; // its label is the Tab stop
    upload.addEventListener('change', () => { const f = upload.files?.[0]; upload.value = ''; if (f) void this.upload(f); });
    const uploadLabel = document.createElement('label');
    uploadLabel.className = 'button';
    uploadLabel.htmlFor = 'tl-upload';
    uploadLabel.tabIndex = 0;
    uploadLabel.setAttribute('role', 'button');
    uploadLabel.textContent = 'Load…';
    uploadLabel.title = 'Load an animation file (JSON), a face capture (CSV of ARKit blendshapes, e.g. from Live Link Face), or a sound to animate to (WAV, MP3, Ogg)';
    uploadLabel.addEventListener('keydown', (e) => { if (e.key === 'Enter' || e.key === ' ') { e.preventDefault(); e.stopPropagation(); upload.click(); } });
    const blend = document.createElement('select');
    blend.id = 'tl-blendshapes';
    blend.setAttribute('aria-label', 'What Export writes: the GLB with or without blendshapes, ARKit weights or a video');
    blend.append(
      new Option('No shapes', 'none'), new Option('+ pose shape', 'current'), new Option('+ key shapes', 'keys'),
      // (short labels: the timeline bar stays one row at 1280 px; the title says what each is)
      new Option('+ my poses', 'library'), new Option('+ starters', 'starters'), new Option('+ ARKit 52', 'arkitShapes'), new Option('ARKit CSV', 'arkit'),
      new Option('Video', 'video'), new Option('Video, cast', 'videoCast'),
    );
    blend.title = 'Morph targets (blendshapes) on the skin in the exported GLB: + pose shape: the current pose; + key shapes: one per key; + my poses: one per pose of your library; + starters: one per starter pose (17 expressions and mouth shapes); + ARKit 52: the 52 ARKit face-tracking shapes, for a rig that has none — or, ARKit CSV: the animation as ARKit blendshape weights per frame (Live Link Face CSV) instead of a GLB — or, Video: the animation as the 3D view shows it, with the sound (MP4, or WebM where the browser cannot write MP4) — or, Video, cast: the same on every character side by side';
    blend.addEventListener('change', () => {
      this.exportAs = EXPORT_FORMATS.includes(blend.value as ExportFormat) ? blend.value as ExportFormat : 'glb';
      if (this.exportAs === 'glb') this.blendshapes = blend.value as BlendshapeChoice;
      this.savePrefs();
      this.render();
    });
    const name = document.createElement('input');
    name.type = 'text';
    name.id = 'tl-name';
    name.className = 'tl-name';
    name.placeholder = 'Clip name';
    name.maxLength = 60;
    name.setAttribute('aria-label', 'Animation name (names the glTF clip and the file)');
    name.addEventListener('change', () => {
      const v = name.value.trim();
      if (v !== this.anim.name) this.host.editAnimation((a) => { a.name = v; });
    });
    name.addEventListener('keydown', (e) => { if (e.key === 'Enter') name.blur(); });
    this.el.name = name;
    const g4 = group(
      name,
      mkButton('save', 'Save', 'Download the animation file (JSON)', () => this.download()),
      uploadLabel, upload,
      mkButton('export', 'Export GLB', EXPORT_TITLES.glb, () => { void this.exportAndDownload(); }),
      blend,
    );
    g4.classList.add('tl-files');
    bar.append(g1, g2, g3, g4);

    const track = div('timeline-track');
    track.id = 'tl-track';
    track.tabIndex = 0;
    track.setAttribute('role', 'slider');
    track.setAttribute('aria-label', 'Playhead: drag to scrub; arrow keys step one frame; with a sound, drag its waveform or press Alt+arrows to move it');
    track.setAttribute('aria-valuemin', '0');
    const ruler = div('tl-ruler');
    const keys = div('tl-keys');
    const head = div('tl-playhead');
    head.setAttribute('aria-hidden', 'true');
    const wave = document.createElement('canvas');
    wave.className = 'tl-wave';
    wave.id = 'tl-wave';
    wave.setAttribute('aria-hidden', 'true');
    const audioBar = div('tl-audio');
    audioBar.id = 'tl-audio';
    audioBar.hidden = true;
    const audioName = document.createElement('span');
    audioName.className = 'tl-audio-name';
    const lipSync = document.createElement('button');
    lipSync.type = 'button';
    lipSync.id = 'tl-audio-lipsync';
    lipSync.textContent = 'Lip sync';
    lipSync.title = 'Key the jaw and lips from the sound: the mouth takes the shape of each vowel (A, E, O, U; F·V on a hiss), opens with its loudness and closes in silence (a rough first pass to refine; the brows and eyes keep their motion; Undo takes it back)';
    lipSync.addEventListener('click', () => { this.lipSync(); });
    const mute = document.createElement('button');
    mute.type = 'button';
    mute.id = 'tl-audio-mute';
    // (kept with where the sound starts: a reload keeps it muted)
    mute.addEventListener('click', () => { this.audio.setMuted(!this.audio.muted); void this.audio.saveStart().catch(() => {}); this.render(); });
    const removeSound = document.createElement('button');
    removeSound.type = 'button';
    removeSound.id = 'tl-audio-remove';
    removeSound.textContent = '✕';
    removeSound.addEventListener('click', () => { void this.removeAudio(); });
    for (const b of [lipSync, mute, removeSound]) b.addEventListener('pointerdown', (e) => e.stopPropagation()); // not a scrub
    audioBar.append(audioName, lipSync, mute, removeSound);
    this.el.audioName = audioName;
    this.el.mute = mute;
    this.el.removeSound = removeSound;
    this.el.audioBar = audioBar;
    this.el.wave = wave;
    track.append(ruler, wave, keys, head, audioBar);
    this.el.track = track;
    this.el.ruler = ruler;
    this.el.keys = keys;
    this.el.head = head;
    track.addEventListener('pointerdown', (e) => this.scrubDown(e));
    track.addEventListener('pointermove', (e) => this.scrubMove(e));
    track.addEventListener('pointerup', (e) => this.scrubUp(e));
    track.addEventListener('pointercancel', (e) => this.scrubUp(e));
    track.addEventListener('keydown', (e) => this.trackKey(e));
    r.append(bar, track);
    new ResizeObserver(() => this.render()).observe(track);
  }

  /** Global keys: Space plays/pauses and K adds a key unless typing in a text field. */
  private bindKeys(): void {
    watchFocusOrigin();
    window.addEventListener('keydown', (e) => {
      // (a list chosen from with the pointer, the frame rate or the interpolation, leaves Space and K to the timeline)
      const list = e.target instanceof HTMLSelectElement;
      if (e.defaultPrevented || e.ctrlKey || e.metaKey || e.altKey || (typesText(e.target) && !list)) return;
      if (list && takesSpace(e.target)) return;
      if (document.querySelector('dialog[open]')) return;
      if (e.key === ' ' && takesSpace(e.target)) return; // a box or button reached with Tab: Space ticks or presses it
      if (e.key === ' ') { e.preventDefault(); if (!e.repeat) this.toggle(); }
      else if (e.key === 'k' || e.key === 'K') { e.preventDefault(); this.addKey(); }
    });
    // Space on a focused button would also click it on key-up: that is not what the user meant.
    window.addEventListener('keyup', (e) => { if (e.key === ' ' && !typesText(e.target) && !takesSpace(e.target) && !document.querySelector('dialog[open]')) e.preventDefault(); });
  }

  private trackKey(e: KeyboardEvent): void {
    const frame = 1 / this.fps;
    const step = e.shiftKey ? 10 * frame : frame;
    if (e.altKey && this.audio.loaded && (e.key === 'ArrowLeft' || e.key === 'ArrowRight')) {
      e.preventDefault();
      this.moveAudio(this.audio.startSec + (e.key === 'ArrowLeft' ? -step : step));
      return;
    }
    let t: number | null = null;
    if (e.key === 'ArrowLeft' || e.key === 'ArrowDown') t = this.timeSec - step;
    else if (e.key === 'ArrowRight' || e.key === 'ArrowUp') t = this.timeSec + step;
    else if (e.key === 'Home') t = 0;
    else if (e.key === 'End') t = this.endSec;
    else if (e.key === 'PageUp' || e.key === 'PageDown') {
      const { prev, next } = neighbourKeys(this.anim, this.timeSec);
      const k = e.key === 'PageUp' ? prev : next;
      if (k) t = k.timeSec;
    }
    if (t === null) return;
    e.preventDefault();
    this.pause();
    this.setTime(t);
    this.audio.scrub(this.timeSec, 1 / this.fps);
  }

  private timeAt(clientX: number): number {
    const r = this.el.track.getBoundingClientRect();
    const pad = 12;
    const f = (clientX - r.left - pad) / Math.max(1, r.width - 2 * pad);
    return Math.min(1, Math.max(0, f)) * this.spanSec;
  }

  /** Track x of a time; pass the track's width when placing many things (reading it forces a layout). */
  private xOf(timeSec: number, w = this.el.track.clientWidth): number {
    const pad = 12;
    return pad + (timeSec / this.spanSec) * Math.max(1, w - 2 * pad);
  }

  private scrubDown(e: PointerEvent): void {
    if (e.target instanceof HTMLElement && e.target.closest('.tl-key')) return;
    if (e.pointerType === 'mouse' && e.button !== 0) return;
    this.pause();
    if (this.audio.loaded && e.clientY >= this.el.wave.getBoundingClientRect().top) {
      // On the waveform: drag the sound along the timeline (a line that starts after a beat).
      this.soundDrag = { pointerId: e.pointerId, x0: e.clientX, start0: this.audio.startSec, spanSec: this.spanSec };
      try { this.el.track.setPointerCapture(e.pointerId); } catch { /* synthetic pointer */ }
      e.preventDefault();
      return;
    }
    this.scrubbing = e.pointerId;
    try { this.el.track.setPointerCapture(e.pointerId); } catch { /* synthetic pointer */ }
    this.setTime(this.timeAt(e.clientX));
    this.audio.scrub(this.timeSec, 1 / this.fps);
    e.preventDefault();
    this.el.track.focus({ preventScroll: true }); // the arrow keys go on from here
  }

  private scrubMove(e: PointerEvent): void {
    const d = this.soundDrag;
    if (d && d.pointerId === e.pointerId) {
      this.moveAudio(d.start0 + this.timeAt(e.clientX) - this.timeAt(d.x0), false);
      return;
    }
    if (this.scrubbing !== e.pointerId) return;
    const before = this.timeSec;
    this.setTime(this.timeAt(e.clientX));
    if (this.timeSec !== before) this.audio.scrub(this.timeSec, 1 / this.fps);
  }

  private scrubUp(e: PointerEvent): void {
    if (this.soundDrag?.pointerId === e.pointerId) {
      this.soundDrag = null;
      this.moveAudio(this.audio.startSec); // and keep it
    }
    if (this.scrubbing === e.pointerId) this.scrubbing = null;
  }

  private keyHandle(index: number): HTMLButtonElement {
    const k = this.anim.keys[index];
    const b = document.createElement('button');
    b.type = 'button';
    b.className = 'tl-key';
    b.dataset.time = String(k.timeSec);
    b.dataset.space = 'play'; // (Space on a key plays, as before: dom.ts takesSpace)
    b.setAttribute('aria-label', `Key at ${formatTime(k.timeSec)} s${k.pose.name ? ` (${k.pose.name})` : ''}: Enter goes there, arrows move it, Delete removes it, Page Up and Page Down go to the other keys`);
    b.title = `Key at ${formatTime(k.timeSec)} s: drag to move, tap to go there`;
    b.addEventListener('pointerdown', (e) => {
      if (e.pointerType === 'mouse' && e.button !== 0) return;
      e.stopPropagation();
      e.preventDefault();
      this.pause();
      this.selectedSec = k.timeSec;
      this.drag = { pointerId: e.pointerId, index, fromSec: k.timeSec, toSec: k.timeSec, handle: b, moved: false, fromX: e.clientX };
      try { b.setPointerCapture(e.pointerId); } catch { /* synthetic pointer */ }
      b.focus();
      this.render();
    });
    b.addEventListener('pointermove', (e) => {
      const d = this.drag;
      if (!d || d.pointerId !== e.pointerId) return;
      // (a press that wobbles by a few pixels is a tap: the key stays)
      if (!d.moved && Math.abs(e.clientX - d.fromX) < KEY_DRAG_SLOP_PX) return;
      const t = snapToFrame(this.timeAt(e.clientX), this.fps);
      if (Math.abs(t - d.fromSec) > 1e-9) d.moved = true;
      d.toSec = t;
      b.style.left = `${this.xOf(t)}px`;
      this.el.time.textContent = `${formatTime(t)} s`;
    });
    const end = (e: PointerEvent, cancel: boolean) => {
      const d = this.drag;
      if (!d || d.pointerId !== e.pointerId) return;
      this.drag = null;
      if (!cancel && d.moved) this.moveKeyTo(d.index, d.toSec);
      else this.setTime(d.fromSec); // a tap: go to the key
    };
    b.addEventListener('pointerup', (e) => end(e, false));
    b.addEventListener('pointercancel', (e) => end(e, true));
    b.addEventListener('click', (e) => e.stopPropagation());
    b.addEventListener('focus', () => { this.focusSec = k.timeSec; this.rove(); });
    b.addEventListener('keydown', (e) => {
      const frame = 1 / this.fps;
      if (e.key === 'PageUp' || e.key === 'PageDown') {
        // The keys are one tab stop: PageUp/PageDown go to the previous/next key.
        e.preventDefault();
        e.stopPropagation();
        const i = keyIndexAt(this.anim, k.timeSec);
        const next = this.anim.keys[Math.max(0, Math.min(this.anim.keys.length - 1, i + (e.key === 'PageUp' ? -1 : 1)))];
        if (next) this.focusKey(next.timeSec);
      } else if (e.key === 'ArrowLeft' || e.key === 'ArrowRight') {
        e.preventDefault();
        e.stopPropagation();
        const dt = (e.key === 'ArrowLeft' ? -1 : 1) * (e.shiftKey ? 10 : 1) * frame;
        this.selectedSec = k.timeSec;
        // A nudge stops a frame short of the next key (it replaced it: a drag onto a key still does).
        const i = keyIndexAt(this.anim, k.timeSec);
        const other = this.anim.keys[i + Math.sign(dt)];
        let to = snapToFrame(Math.max(0, k.timeSec + dt), this.fps);
        if (other && (dt > 0 ? to >= other.timeSec : to <= other.timeSec)) to = snapToFrame(other.timeSec - Math.sign(dt) * frame, this.fps);
        if (other && (dt > 0 ? to >= other.timeSec || to <= k.timeSec : to <= other.timeSec || to >= k.timeSec)) {
          this.host.messages.info(`The key at ${formatTime(other.timeSec)} s is the next frame: the arrows stop there (drag this key onto it to replace it).`);
        } else if (to !== k.timeSec) {
          this.moveKeyTo(index, to);
        }
        this.focusKey(this.selectedSec);
      } else if (e.key === 'Delete' || e.key === 'Backspace') {
        e.preventDefault();
        e.stopPropagation(); // the app's Delete clears a canvas; here it deletes the key
        this.selectedSec = k.timeSec;
        this.deleteSelected();
        (this.el.track as HTMLElement).focus();
      } else if (e.key === 'Enter') {
        e.preventDefault();
        e.stopPropagation();
        this.selectedSec = k.timeSec;
        this.setTime(k.timeSec);
        this.focusKey(k.timeSec);
      }
    });
    return b;
  }

  /**
   * Roving tab stop: only one key handle is in the tab order — the last focused, else the
   * selected, else the one at the playhead, else the first — so a capture's thousand keys are
   * one Tab, not a thousand.
   */
  private rove(): void {
    const handles = this.el.keys.children;
    const a = this.anim;
    let at = Number.isNaN(this.focusSec) ? -1 : keyIndexAt(a, this.focusSec);
    if (at < 0) at = this.selectedIndex();
    if (at < 0) at = keyIndexAt(a, this.timeSec);
    if (at < 0) at = 0;
    for (let i = 0; i < handles.length; i++) (handles[i] as HTMLElement).tabIndex = i === at ? 0 : -1;
  }

  private focusKey(timeSec: number): void {
    const el = [...this.el.keys.querySelectorAll<HTMLElement>('.tl-key')].find((b) => Math.abs(Number(b.dataset.time) - timeSec) < 1e-9);
    el?.focus();
  }

  /** The sound's strip: its waveform, name, mute and remove buttons (only while there is a sound). */
  private renderAudio(span: number): void {
    const a = this.audio;
    if (!a) return;
    const bar = this.el.audioBar;
    this.el.track.classList.toggle('has-audio', a.loaded);
    bar.hidden = !a.loaded;
    if (a.loaded) {
      const from = a.startSec > 0 ? ` from ${formatTime(a.startSec)} s` : '';
      this.el.audioName.textContent = `♪ ${a.name} · ${formatTime(a.durationSec)} s${from}`;
      this.el.audioName.title = `The sound under the keys: ${a.name}, ${formatTime(a.durationSec)} s${from} (drag the waveform, or Alt+←/→ on the timeline, to move it; the file only names it)`;
      const mute = this.el.mute;
      mute.textContent = 'Mute';
      mute.setAttribute('aria-label', `Mute the sound ${a.name}`);
      mute.setAttribute('aria-pressed', String(a.muted));
      mute.title = a.muted ? 'Muted: the animation plays silent (click to hear the sound)' : 'Play the animation without the sound';
      this.el.removeSound.setAttribute('aria-label', `Remove the sound ${a.name}`);
      this.el.removeSound.title = 'Remove the sound (the keys stay)';
    }
    a.draw(span, (t, w) => this.xOf(t, w));
  }

  /** Redraws the track, the keys, the playhead and the buttons' states; cheap enough per frame. */
  render(): void {
    const a = this.anim;
    const span = this.spanSec;
    const track = this.el.track;
    if (!track) return;
    // Ruler: a tick per second (per 0.5 s on short spans), frame ticks when they are far enough apart.
    const width = track.clientWidth;
    const rulerKey = `${width}|${span}|${a.fps}`;
    if (this.el.ruler.dataset.key !== rulerKey) {
      this.el.ruler.dataset.key = rulerKey;
      const ruler = this.el.ruler;
      ruler.replaceChildren();
      const major = rulerStep((width - 24) / span);
      const pxPerFrame = (width - 24) / (span * a.fps);
      if (pxPerFrame >= 5) {
        for (let f = 0; f <= span * a.fps + 1e-6; f++) {
          const t = div('tl-tick minor');
          t.style.left = `${this.xOf(f / a.fps, width)}px`;
          ruler.append(t);
        }
      }
      for (let s = 0; s <= span + 1e-9; s += major) {
        const x = this.xOf(s, width);
        // a label near the right end reads leftward from its tick (it was cut: "2" for "2 s")
        const t = div(x > width - 32 ? 'tl-tick major end' : 'tl-tick major');
        t.style.left = `${x}px`;
        const label = document.createElement('span');
        label.textContent = rulerLabel(s);
        t.append(label);
        ruler.append(t);
      }
    }
    const sel = this.selectedIndex();
    const keys = this.el.keys;
    // Rebuilt only when the keys change, so a focused key handle keeps the focus.
    const signature = a.keys.map((k) => `${k.timeSec}:${k.pose.name}`).join('|');
    if (!this.drag && keys.dataset.signature !== signature) {
      keys.dataset.signature = signature;
      keys.replaceChildren(...a.keys.map((_, i) => this.keyHandle(i)));
    }
    [...keys.children].forEach((el, i) => {
      const b = el as HTMLElement;
      if (this.drag && this.drag.handle === b) return;
      const k = a.keys[i];
      if (!k) return;
      b.style.left = `${this.xOf(k.timeSec, width)}px`;
      b.classList.toggle('selected', i === sel);
      b.classList.toggle('current', Math.abs(k.timeSec - this.timeSec) < 1e-6);
      b.setAttribute('aria-pressed', String(i === sel));
    });
    this.rove();
    this.el.head.style.left = `${this.xOf(Math.min(this.timeSec, span), width)}px`;
    this.renderAudio(span);
    track.setAttribute('aria-valuemax', String(span));
    track.setAttribute('aria-valuenow', String(this.timeSec));
    track.setAttribute('aria-valuetext', `${formatTime(this.timeSec)} seconds, frame ${Math.round(this.timeSec * a.fps)}`);
    if (!this.drag) this.el.time.textContent = `${formatTime(this.timeSec)} s · f ${Math.round(this.timeSec * a.fps)}`;
    this.el.play.textContent = this.playing ? '❚❚ Pause' : '▶ Play';
    this.el.play.setAttribute('aria-pressed', String(this.playing));
    (this.el.play as HTMLButtonElement).disabled = a.keys.length === 0 && !this.audio?.loaded;
    (this.el.copy as HTMLButtonElement).disabled = sel < 0;
    (this.el.delete as HTMLButtonElement).disabled = sel < 0;
    (this.el.paste as HTMLButtonElement).disabled = !this.clipboard;
    (this.el.save as HTMLButtonElement).disabled = a.keys.length === 0;
    if (!this.exporting) {
      const b = this.el.export as HTMLButtonElement;
      b.textContent = { glb: 'Export GLB', arkit: 'Export CSV', video: 'Export video', videoCast: 'Export video' }[this.exportAs];
      // a GLB exports the pose as it is without keys; a capture CSV, a video and key shapes need keys
      const why = a.keys.length === 0 && (this.exportAs !== 'glb' || this.blendshapes === 'keys')
        ? 'No keys yet: draw a pose and press + Key (K)'
        : this.exportAs === 'glb' && this.blendshapes === 'library' && this.host.librarySize() === 0 ? 'Your pose library is empty: save a pose first (Poses, Save pose)' : '';
      b.disabled = why !== '';
      b.title = why || EXPORT_TITLES[this.exportAs];
    }
    this.root.classList.toggle('empty', a.keys.length === 0);
    this.savePrefs();
    if (this.onionSkin) {
      const { prev, next } = this.onion ? neighbourKeys(a, this.timeSec) : { prev: null, next: null };
      this.onionSkin.draw(this.host.setup, prev?.pose ?? null, next?.pose ?? null);
      this.host.showOnionGaze?.(prev?.pose.gaze ?? null, next?.pose.gaze ?? null);
    }
  }

  /** The drawing window zoomed or panned: the onion skin follows. */
  redrawOnion(): void {
    this.onionSkin?.redraw();
  }
}

function div(className: string): HTMLDivElement {
  const d = document.createElement('div');
  d.className = className;
  return d;
}

function group(...children: HTMLElement[]): HTMLDivElement {
  const g = div('group');
  g.append(...children);
  return g;
}

function check(id: string, text: string, value: boolean, fn: (v: boolean) => void): { label: HTMLLabelElement; input: HTMLInputElement } {
  const label = document.createElement('label');
  label.className = 'check';
  const input = document.createElement('input');
  input.type = 'checkbox';
  input.id = id;
  input.checked = value;
  input.addEventListener('change', () => fn(input.checked));
  label.append(input, ` ${text}`);
  return { label, input };
}

/** How far (CSS px) a key must be dragged before it moves: less is a tap (go to the key). */
const KEY_DRAG_SLOP_PX = 5;
/** The shortest timeline length (s) the length field takes. */
const MIN_LENGTH_SEC = 0.1;
/** Seconds between labelled ruler ticks: the shortest of these that leaves `RULER_LABEL_PX` between labels. */
const RULER_STEPS = [0.5, 1, 2, 5, 10, 15, 30, 60, 120, 300, 600, 900, 1800, 3600];
const RULER_LABEL_PX = 56;

/** Seconds between the ruler's labelled ticks at `pxPerSec` pixels per second. */
export function rulerStep(pxPerSec: number): number {
  return RULER_STEPS.find((s) => s * pxPerSec >= RULER_LABEL_PX) ?? RULER_STEPS[RULER_STEPS.length - 1];
}

/** A ruler label: seconds under a minute ("1.5 s"), minutes and seconds from one minute on ("2:30"). */
export function rulerLabel(sec: number): string {
  if (sec < 60) return `${Number(sec.toFixed(2))} s`;
  const m = Math.floor(sec / 60);
  const rest = Math.round(sec - 60 * m);
  return `${m}:${String(rest).padStart(2, '0')}`;
}

/** "1 key", "3 keys". */
function plural(n: number, word: string): string {
  return `${n} ${word}${n === 1 ? '' : 's'}`;
}

export function formatTime(t: number): string {
  return t.toFixed(t < 10 ? 2 : 1);
}

function safeName(name: string): string {
  return safeFileName(name, 'animation');
}

/**
 * Whether two poses show the same face: the same edit points and d on every canvas (a canvas
 * one of them leaves out is at its neutral curve), the same gaze; within 1e-6 (canvas units).
 */
export function isSamePose(a: Pose, b: Pose, neutral: NeutralCanvas): boolean {
  const eps = 1e-6;
  const near = (x: readonly (readonly number[])[], y: readonly (readonly number[])[]) =>
    x.length === y.length && x.every((p, i) => p.every((v, k) => Math.abs(v - y[i][k]) <= eps));
  for (const id of new Set([...Object.keys(a.canvases), ...Object.keys(b.canvases)])) {
    const ca = a.canvases[id] ?? neutral(id);
    const cb = b.canvases[id] ?? neutral(id);
    if (!ca || !cb) return false;
    if (!near(ca.editPoints, cb.editPoints) || !near([ca.d], [cb.d])) return false;
  }
  const ga = a.gaze ?? [0, 0];
  const gb = b.gaze ?? [0, 0];
  return near([ga], [gb]);
}

/** A file size for a message: kB under a megabyte, else MB with one decimal. */
export function formatBytes(n: number): string {
  return n < 1048576 ? `${Math.max(1, Math.round(n / 1024))} kB` : `${(n / 1048576).toFixed(1)} MB`;
}
