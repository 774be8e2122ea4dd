import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import {
  animationToCapture,
  captureToAnimation,
  parseFaceCapture,
  parsePose,
  acrossSource,
  arkitShapePoses,
  joinAcross,
  splitAcross,
  parseSetup,
  serializeFaceCapture,
  serializePose,
  shapePeaks,
  SketchExpressError,
  transferEditPoints,
  transferPose,
  LIP_SYNC,
  type MouthShapes,
  type Animation,
  type BlendshapeTemplate,
  type Canvas,
  GAZE_SHAPES,
  mirrorPose,
  mapFromWindow,
  limitScale,
  poseD,
  type Gaze,
  type NeutralCanvas,
  type Pose,
  type Setup,
} from '@sketch-express/core';
import { gltfName } from '@sketch-express/three';
import { applyGaze, applyPositions, applyRest, buildCharacter, loadCharacter, type Character, type CharacterEntry } from './three/character.ts';
import { GazePad } from './ui/gaze-pad.ts';
import { characterCaptureRig, hasCaptureShapes } from './three/capture-rig.ts';
import { arkitShapeCount, characterTemplate, morphsOf } from './three/mesh-blendshape-head.ts';
import { frameFace, Stage, type GrabTile } from './three/stage.ts';
import { fitFrontCamera } from './three/front-camera.ts';
import { DrawingWindow, type HeldPoint } from './ui/drawing-window.ts';
import type { DrawingView } from './ui/drawing-view.ts';
import { checkDoc, cloneDoc, completeDoc, emptyDoc, History, rebaseDoc, sameDoc, type Doc } from './state/doc.ts';

/** One undo step: the doc and the main character's setup at that time. */
interface HistoryState {
  doc: Doc;
  character: string;
  setup: Setup;
  /** Whether the doc's strokes then were the user's own (App.poseDrawn), not a pose the timeline showed. */
  poseDrawn?: boolean;
  /** A drawing kept before the playhead moved off it: where the playhead was (undo goes back there). */
  playheadSec?: number;
}
import { KeptCopies } from './ui/kept-copies.ts';
import { deleteValue, readRevision, readWithRevision, writeIfRevision, writeValue } from './state/storage.ts';
import { clearUnloadBackup, readUnloadBackups, unloadKey, writeUnloadBackup } from './state/unload-backup.ts';
import { listImported } from './state/imported-models.ts';
import { Messages } from './ui/messages.ts';
import { $, button, safeFileName, saveBlob, typesText } from './ui/dom.ts';
import { Timeline, type CaptureChoice, type TimelineHost } from './ui/timeline.ts';
import { readStarterPoses, StarterPoseList, type StarterPose } from './ui/starter-poses.ts';
import { applyPoseToDoc, emptyAnimation, neutralOf, type NeutralTable } from './state/animation.ts';
import { setAsideBadAnimation } from './state/saved-animation.ts';
import { exportAnimatedGlb, exportPosedGlb, solvePoseSet, type ShapePose } from './three/export-glb.ts';
import { layoutCast, fitVideoSize } from './media/export-video.ts';

export interface LibraryEntry {
  id: string;
  name: string;
  pose: Pose;
  thumbnail: string;
  created: number;
}

/** What autosave writes to IndexedDB. */
interface Session {
  version: 1;
  savedAt: number;
  character: string;
  doc: Doc;
  mirror: boolean;
  showJoints: boolean;
  selected: string;
  library: LibraryEntry[];
  /** The drawing window's zoom (absent: all of it). */
  view?: DrawingView & { following: boolean };
}

const SESSION_KEY = 'session';
const SAVE_DELAY_MS = 300;
/** Arrow-key nudges of a slider closer together than this are one undo step (App.nudgeable). */
const NUDGE_MS = 700;

interface Tile {
  character: Character;
  element: HTMLElement;
  view: HTMLElement;
  camera: THREE.PerspectiveCamera;
}

/** The app: the session model, the three views and the controls, wired together. */
export class App {
  readonly messages = new Messages($('status'));
  /** Records set aside rather than lost (ui/kept-copies.ts), in a dialog from Help and from the messages that set them aside. */
  readonly keptCopies = new KeptCopies($('kept') as HTMLDialogElement, $('kept-list'), {
    describeSession: (raw) => {
      const dropped: string[] = [];
      const about = describeSession(checkSession(structuredClone(raw), dropped));
      return dropped.length ? `${about} Damaged, opened without: ${dropped.join('; ')}.` : about;
    },
    open: (key, raw) => this.openKept(key, raw),
    error: (text) => this.messages.error(text),
  });
  readonly ready: Promise<void>;
  readyTimeMs = NaN;
  /** When the last bundled character joined the retargeting view (ms since navigation). */
  castTimeMs = NaN;
  /** Pointer-move handler durations (ms): solve + skin update. The benchmark reads these. */
  readonly handlerMs: number[] = [];

  private entries: CharacterEntry[] = [];
  private characters = new Map<string, Character>();
  private main!: Character;
  private targets: Character[] = [];
  private doc: Doc = emptyDoc();
  /** Undo steps: the doc, and the main character's setup (the wizard's edits are undoable too). */
  private readonly history = new History<HistoryState>((s) => ({ doc: cloneDoc(s.doc), character: s.character, setup: structuredClone(s.setup), poseDrawn: s.poseDrawn, playheadSec: s.playheadSec }));
  /** The main setup as it was when a continuous setup edit (a canvas drag in the wizard) began. */
  private pendingSetup: Setup | null = null;
  /** Doc snapshot taken when a continuous edit (slider drag) began. */
  private pending: Doc | null = null;
  /** Live, uncommitted edit points (canvas-normalised) while a stroke or drag is in progress. */
  private readonly live = new Map<string, number[]>();
  /** The gaze while the pad is dragged (undefined: none, the doc's holds). */
  private liveGaze: Gaze | null | undefined = undefined;
  private gazePad!: GazePad;
  private selected = '';
  private mirror = false;
  private showJoints = false;
  private library: LibraryEntry[] = [];
  private saveTimer = 0;
  private saving: Promise<unknown> = Promise.resolve();
  private storageOk = true;
  /** The session's revision this tab read or last wrote (storage.ts writeIfRevision). */
  private sessionRev = 0;
  /** The session as last written or read (serializeSession): an unchanged one is not written again. */
  private savedText = '';
  /** Another tab has saved the session since this one read it: this tab no longer writes it. */
  private stale = false;
  /** Keyboard nudges of a slider not yet committed as their undo step (App.nudgeable). */
  private nudgeTimer: number | undefined;
  /** The key of the copy the session started from (takeUnloadBackup): saved at once, then the copy goes. */
  private unsavedAtStart: string | null = null;
  /** This page's synchronous copy (state/unload-backup.ts): its key, and the session it holds. */
  private readonly unloadKey = unloadKey();
  private unloadText: string | null = null;
  /** Saves queued or being written (a copy made meanwhile counts them: takeUnloadBackup). */
  private savesInFlight = 0;
  /** Where this tab's work is kept once stale (conflict-<time>), after its first change. */
  private conflictKey: string | null = null;

  private stage!: Stage;
  /** The layout moved: clear the shared canvas and redraw every view. */
  private layoutDirty = true;
  private faceCamera = new THREE.PerspectiveCamera(28, 1, 0.01, 100);
  private controls!: OrbitControls;
  private jointsOverlay: THREE.InstancedMesh | null = null;
  private tiles: Tile[] = [];
  private drawing!: DrawingWindow;
  /** The timeline under the views (ui/timeline.ts); its keys live in the doc. */
  timeline!: Timeline;

  private faceDirty = true;
  private retargetDirty = true;
  private lastRetargetMs = 0;
  private targetsDirty = true;

  constructor(private readonly charactersUrl: string) {
    this.ready = this.start();
    this.ready.catch(() => this.resolveCast());
  }

  // ---- start-up -----------------------------------------------------------------------------

  private async start(): Promise<void> {
    this.stage = new Stage($('gl') as HTMLCanvasElement);
    this.controls = new OrbitControls(this.faceCamera, $('face-view'));
    this.controls.addEventListener('change', () => { this.faceDirty = true; });

    mark('stages');
    const sessionRead = this.readSession();
    const baseUrl = new URL(this.charactersUrl, location.href).href;
    const rootUrl = new URL('/', location.href).href; // model and setup paths are relative to the repo root
    const cast = await this.readIndex();
    for (const e of cast) this.bundledNames.add(e.name);
    const load = (e: CharacterEntry) => loadCharacter(e, e.model.startsWith('assets/') || e.model.startsWith('dev/') ? rootUrl : baseUrl);
    const session = await sessionRead;
    mark('session');
    const wanted = session?.character && cast.some((e) => e.name === session.character) ? session.character : cast[0].name;
    // The main character first: the app is ready once it is; the rest of the cast joins the
    // retargeting view right after (joinCast), so the first load does not wait for every model.
    const order = [...cast.filter((e) => e.name === wanted), ...cast.filter((e) => e.name !== wanted)];
    const failed = new Set<string>();
    for (const e of order) {
      try {
        this.characters.set(e.name, await load(e));
        this.entries = [e];
        break;
      } catch (err) {
        failed.add(e.name);
        this.messages.error(`Character "${e.name}" could not be loaded: ${describe(err)}`);
      }
    }
    mark('loaded');
    if (this.characters.size === 0) throw new SketchExpressError('no character could be loaded; see the messages above');

    if (session) {
      this.doc = session.doc;
      this.mirror = session.mirror;
      this.showJoints = session.showJoints;
      this.library = session.library;
      this.selected = session.selected;
    }
    const first = this.characters.get(wanted) ?? this.characters.values().next().value!;
    // The session was on a character that is not loaded yet (an import, restored right after
    // ready): its d are in that character's setup's terms. Carried over to the character the app
    // starts on, and back when the import returns (setCharacter), the pose stays what it was.
    if (session && session.character !== first.entry.name) await this.rebaseFromKept(session.character, first.setup);
    // eslint-disable-next-line @typescript-eslint/no-this-alias -- the drawing model reads live app state
    const app = this;
    this.main = first;
    this.drawing = new DrawingWindow($('drawing-host'), $('drawing-window'), $('ink') as HTMLCanvasElement, $('labels'), {
      get setup() { return app.main.setup; },
      get selected() { return app.selected; },
      editPoints: (id) => this.editPointsPx(id),
      neutral: (id) => this.main.solver.neutralEditPoints(id),
      held: (id) => this.heldPoints(id),
      limitBoxes: (id) => this.drawingLimitBoxes(id),
    }, {
      select: (id) => this.select(id),
      strokeMove: (id, pts, partial) => this.strokeMove(id, pts, partial),
      strokeEnd: (id, pts, partial) => { this.strokeMove(id, pts, partial); this.commitLive(partial ? 'partial stroke' : 'stroke'); },
      dragMove: (id, pts) => this.dragMove(id, pts),
      dragEnd: (id, pts) => { this.dragMove(id, pts); this.commitLive('edit point'); },
      cancel: (_id, why) => { this.live.clear(); this.syncAll(); if (why) this.messages.info(why); },
    });
    this.gazePad = new GazePad($('drawing-window'), { getGaze: () => this.currentGaze(), setGaze: (g, live) => this.setGaze(g, live), undo: () => this.undo() });
    this.drawing.onView = () => this.viewChanged();
    this.bindControls();
    this.timeline = new Timeline(this.timelineHost(), $('timeline'), document.getElementById('onion') as HTMLCanvasElement | null);
    this.useCharacter(first);
    if (session?.view) this.drawing.restoreView(session.view, session.view.following);
    mark('useCharacter');
    const observer = new ResizeObserver(() => this.resize());
    for (const id of ['face-view', 'retarget', 'drawing-host']) observer.observe($(id));
    window.addEventListener('resize', () => this.resize());
    window.addEventListener('scroll', () => { this.layoutDirty = true; }, { passive: true });
    // many characters in the retargeting view: its tiles scroll (never shorter than one tile)
    $('tiles').addEventListener('scroll', () => { this.layoutDirty = true; }, { passive: true });
    this.resize();
    this.loop();
    await new Promise<void>((r) => requestAnimationFrame(() => requestAnimationFrame(() => r())));
    mark('frames');
    // What was read (as this app writes it): not written again until something changes.
    if (session) this.savedText = serializeSession(this.sessionNow());
    // Started from a page's copy (takeUnloadBackup): saved now — unless its main character is an
    // imported one, which comes back only once its model is restored (the wizard reads the stored
    // session for it): saved now, the session would name the bundled character it started on, and
    // the imported one's strokes went with it. Its next save writes it then.
    if (this.unsavedAtStart) {
      this.savedText = '';
      if (!session?.character || this.bundledNames.has(session.character)) void this.saveNow();
    }
    $('app').setAttribute('aria-busy', 'false');
    this.readyTimeMs = performance.now();
    if (this.targets.length === 0 && cast.length > 1) {
      const note = document.createElement('p');
      note.className = 'tiles-loading';
      note.textContent = 'Loading the other characters…';
      $('tiles').append(note);
    }
    void this.joinCast(cast, load, failed).finally(() => {
      this.castTimeMs = performance.now();
      document.querySelector('.tiles-loading')?.remove();
      this.resolveCast();
    });
    this.starterReady = readStarterPoses(new URL('assets/poses/index.json', rootUrl).href)
      .then((poses) => { this.starterPoses.show(poses); })
      .catch((e) => { this.messages.error(`The starter poses could not be loaded (${describe(e)}); your own poses are not affected.`); });
  }

  /** The pose library's starter set (assets/poses), shown once read after `ready`. */
  readonly starterPoses = new StarterPoseList($('starter-host'), (p) => this.applyStarter(p));
  /** The bundled cast's names: their starter thumbnails are files; an imported character's are rendered here. */
  private readonly bundledNames = new Set<string>();
  private starterThumbTimer = 0;

  /**
   * Renders the starter thumbnails on an imported main character (the files show the bundled
   * cast), a while after it became the main one and the wizard is closed. Pose by
   * pose, each posed, snapshot and put back within one task, so nothing in between sees it.
   */
  private scheduleStarterThumbnails(ch: Character): void {
    clearTimeout(this.starterThumbTimer);
    if (this.bundledNames.has(ch.entry.name)) return;
    this.starterThumbTimer = window.setTimeout(() => void this.renderStarterThumbnails(ch), 1200);
  }

  private async renderStarterThumbnails(ch: Character): Promise<void> {
    // not while the wizard is open: it rebuilds the character on each edit (and the list is hidden)
    if (this.drawing.lockedView) { this.scheduleStarterThumbnails(ch); return; }
    await this.starterReady;
    const urls = new Map<string, string>();
    for (const p of this.starterPoses.poses) {
      if (this.main !== ch) return; // another character (or a rebuilt one) took over
      try {
        ch.solver.reset();
        ch.solver.loadPose(p.pose, { transfer: true });
        ch.solver.solve();
        applyPositions(ch, ch.solver.positions);
        applyGaze(ch, p.pose.gaze ?? null);
        urls.set(p.id, this.thumbnail());
      } catch {
        // a pose this rig cannot take at all keeps the default character's picture
      } finally {
        ch.solver.reset();
        this.sync(ch);
      }
      await new Promise((r) => setTimeout(r, 0));
    }
    if (this.main === ch) this.starterPoses.useRendered(ch.entry.name, urls);
  }
  /** Resolves once the starter poses are shown (or reported as missing). */
  starterReady: Promise<void> = Promise.resolve();

  private resolveCast!: () => void;
  /** Resolves once every bundled character has joined the retargeting view (or failed to load: a message says so). */
  readonly castReady = new Promise<void>((r) => { this.resolveCast = r; });

  /** Loads the rest of the cast one by one (each parse and BVH build is a short main-thread task) and adds them to the retargeting view in index order. */
  private async joinCast(cast: CharacterEntry[], load: (e: CharacterEntry) => Promise<Character>, failed: Set<string>): Promise<void> {
    for (const e of cast) {
      if (this.characters.has(e.name) || failed.has(e.name)) continue;
      let ch: Character;
      try {
        ch = await load(e);
      } catch (err) {
        this.messages.error(`Character "${e.name}" could not be loaded: ${describe(err)}`);
        continue;
      }
      this.characters.set(e.name, ch);
      // index order first, imported characters after
      const at = this.entries.findIndex((x) => { const k = cast.findIndex((c) => c.name === x.name); return k < 0 || k > cast.indexOf(e); });
      this.entries.splice(at < 0 ? this.entries.length : at, 0, e);
      const select = $('character') as HTMLSelectElement;
      select.replaceChildren(...this.entries.map((x) => new Option(x.name, x.name)));
      select.value = this.main.entry.name;
      this.targets = this.entries.map((x) => this.characters.get(x.name)!).filter((c) => c !== this.main);
      completeDoc(this.doc, ch.setup);
      this.buildTiles();
      this.sync(ch);
      this.retargetDirty = true;
      this.onChange?.();
      await nextFrame();
    }
  }

  private async readIndex(): Promise<CharacterEntry[]> {
    const res = await fetch(this.charactersUrl);
    if (!res.ok) throw new SketchExpressError(`${this.charactersUrl}: HTTP ${res.status}; the bundled characters are missing (run npm run build:characters)`);
    let list: unknown;
    try { list = await res.json(); } catch (e) { throw new SketchExpressError(`${this.charactersUrl}: not valid JSON (${describe(e)})`); }
    if (!Array.isArray(list) || list.length === 0) throw new SketchExpressError(`${this.charactersUrl}: expected a non-empty array of characters`);
    return list.map((e, i) => {
      if (!e || typeof e.name !== 'string' || typeof e.model !== 'string' || typeof e.setup !== 'string') {
        throw new SketchExpressError(`${this.charactersUrl}: entry ${i} needs "name", "model" and "setup" strings`);
      }
      return e as CharacterEntry;
    });
  }

  // ---- characters ---------------------------------------------------------------------------

  private template: { from: Character; value: BlendshapeTemplate } | null = null;

  /**
   * What a head posed by blendshapes is set up from (an import without facial bones): the first
   * loaded character of the cast with a bone setup and ARKit blendshapes, read once.
   */
  blendshapeTemplate(): BlendshapeTemplate | null {
    if (this.template && this.characters.get(this.template.from.entry.name) === this.template.from) return this.template.value;
    for (const e of this.entries) {
      const ch = this.characters.get(e.name);
      const value = ch && characterTemplate(ch);
      if (value) {
        this.template = { from: ch, value };
        return value;
      }
    }
    return null;
  }

  private useCharacter(ch: Character, carry = false): void {
    this.live.clear();
    // `carry` (the user picks another character): strokes drawn on a rig of another setup (other
    // joints on a canvas, canvases it lacks) come along as the retargeting view showed them on
    // this one, carried by the neutral curves. (Not when a saved session, an undo step or a
    // setup edit brings the doc for this character itself.)
    const prev = this.main;
    const across = carry && prev && prev !== ch && !sameCanvases(prev.setup, ch.setup);
    const carried = across ? this.carryPose(ch) : null;
    // The animation likewise: its keys in this rig's terms, as a loaded file's are (timeline load).
    if (across) this.carryAnimation(ch);
    // the doc's d follow the main character's setup (a head of another scale keeps the same look)
    if (this.main && this.main.entry.name !== ch.entry.name) rebaseDoc(this.doc, this.main.setup, ch.setup);
    this.main = ch;
    if (carried) applyPoseToDoc(this.doc, ch.setup, carried);
    this.starterPoses.useCharacter(ch.entry.name);
    this.scheduleStarterThumbnails(ch);
    this.targets = this.entries.map((e) => this.characters.get(e.name)!).filter((c) => c !== ch);
    completeDoc(this.doc, ch.setup);
    for (const t of this.targets) completeDoc(this.doc, t.setup);
    if (!ch.setup.canvases.some((c) => c.id === this.selected)) this.selected = ch.setup.canvases[0]?.id ?? '';
    ($('character') as HTMLSelectElement).value = ch.entry.name;

    for (const c of this.characters.values()) { c.solver.reset(); c.solver.solve(); applyPositions(c, c.solver.positions); }
    mark('  rest solves');
    this.drawing.layout();
    this.gazePad.place(ch.setup, ch.gaze.length > 0 || ch.eyeBones.length > 0);
    mark('  layout');
    this.renderFacePicture();
    mark('  face picture');

    frameFace(this.faceCamera, ch.faceBox, 2.6);
    this.controls.target.copy(ch.faceBox.getCenter(new THREE.Vector3()));
    this.controls.update();
    this.buildJointsOverlay();
    this.buildTiles();
    mark('  tiles');
    this.fillCanvasSelect();
    this.syncAll();
    this.refreshControls();
    this.timeline?.refresh();
    this.onChange?.();
  }

  /**
   * The drawing window's picture: the main character at rest, seen from the front, scaled so its
   * joints sit under their canvases. Rendered at the size it is shown (a small render is fast on
   * software GL too). Call with the character at rest.
   */
  private pictureScale = 0;
  private pictureTimer = 0;

  private renderFacePicture(): void {
    const { width, height } = this.main.setup.drawingWindow;
    // Zoomed in, only the part shown is rendered, at the resolution it is shown.
    const view = this.drawing.viewRect;
    const k = this.pictureResolution();
    this.pictureScale = k;
    const camera = fitFrontCamera(this.main);
    if (view.width < width - 1e-6) {
      camera.setViewOffset(width, height, view.x, view.y, view.width, view.height);
      camera.updateProjectionMatrix();
    }
    const picture = this.stage.snapshot([this.main.root], camera, Math.max(64, Math.round(view.width * k)), Math.max(64, Math.round(view.height * k)), 0xe9e6e0);
    picture.className = 'face-image';
    picture.id = 'face-image';
    picture.setAttribute('role', 'img');
    picture.setAttribute('aria-label', `Front view of ${this.main.entry.name} at rest`);
    $('face-image').replaceWith(picture);
    this.drawing.setPicture(picture, view);
  }

  /**
   * Picture pixels per drawing-window px: the screen's, but at most 2 per px of the whole window
   * (so a zoomed picture of a part has at most the pixels of the whole one).
   */
  private pictureResolution(): number {
    return Math.min(2 * this.drawing.zoom, this.drawing.pixelScale);
  }

  /**
   * A sharper or another part of the picture is wanted (the window grew, the view zoomed or
   * panned): rendered at rest once the user pauses, never in the middle of a stroke.
   */
  private schedulePicture(delayMs: number): void {
    clearTimeout(this.pictureTimer);
    this.pictureTimer = window.setTimeout(() => {
      if (this.drawing.drawing) { this.schedulePicture(delayMs); return; }
      applyRest(this.main);
      this.renderFacePicture();
      applyPositions(this.main, this.main.solver.positions);
      applyGaze(this.main, this.currentGaze());
      this.faceDirty = true;
    }, delayMs);
  }

  /** The drawing window zoomed or panned. */
  private viewChanged(): void {
    this.schedulePicture(120);
    this.timeline?.redrawOnion();
    this.gazePad.conceal(this.drawing.zoom > 1 + 1e-6);
    const b = $('zoom-canvas');
    const zoomed = this.drawing.zoom > 1 + 1e-6;
    b.setAttribute('aria-pressed', String(zoomed));
    b.textContent = zoomed ? 'Show all' : 'Zoom';
    this.scheduleSave(); // the zoom comes back after a reload
  }

  async setCharacter(name: string, carry = true): Promise<void> {
    if (this.timeline.exportingVideo) throw new SketchExpressError('a video is being exported: wait for it, or press Cancel, then change the character');
    if (!this.characters.has(name)) await this.castReady; // still joining?
    const ch = this.characters.get(name);
    if (!ch) throw new SketchExpressError(`unknown character "${name}"; there are ${[...this.characters.keys()].map((n) => `"${n}"`).join(', ')}`);
    if (ch !== this.main) this.useCharacter(ch, carry);
    this.scheduleSave();
    await nextFrame();
  }

  /**
   * Makes a character the main one again as the saved session has it (an imported model kept from
   * an earlier visit, restored after the start): no save of its own when nothing else waits to be
   * saved — a tab only opened must not count as a save, or the tab being worked in would find its
   * session saved by another and set its work aside.
   */
  async restoreCharacter(name: string): Promise<void> {
    const clean = serializeSession(this.sessionNow()) === this.savedText;
    await this.setCharacter(name, false); // (the saved strokes are this character's own)
    if (clean) this.savedText = serializeSession(this.sessionNow());
  }

  /** Whether `name` is one of the bundled cast (assets/characters/index.json). */
  isBundled(name: string): boolean {
    return this.bundledNames.has(name);
  }

  characterNames(): string[] {
    return this.targets.map((t) => t.entry.name);
  }

  // ---- the doc → solvers ----------------------------------------------------------------------

  /** Edit points to show for a canvas of the main character, canvas px. */
  private editPointsPx(id: string): Float64Array | null {
    const c = this.canvas(this.main, id);
    const n = this.live.get(id) ?? this.doc.canvases[id]?.editPoints ?? null;
    return c && n && n.length === 2 * c.jointNames.length ? denormalise(n, c) : null; // another setup's stroke: at rest here
  }

  /**
   * Edit points of a canvas of the main character whose joint the last solve held back (the
   * setup's limit, a collision), with where the joint is instead, mapped back into canvas px.
   * Z-normal canvases move along the normal, not in the canvas's plane: none.
   */
  private heldPoints(id: string): HeldPoint[] {
    const s = this.main.solver;
    const c = this.canvas(this.main, id);
    if (!c || !this.editPointsPx(id) || s.getCanvasOptions(id).z === 'normal') return [];
    const out: HeldPoint[] = [];
    const w = s.window(id);
    const at = new Float64Array(2);
    c.jointNames.forEach((n, index) => {
      const j = s.jointIndex(n);
      const by = s.limited[j] ? 'limit' : s.collided[j] ? 'collision' : null;
      if (!by) return;
      mapFromWindow([s.positions[3 * j], s.positions[3 * j + 1]], c.width, c.height, w, at);
      out.push({ index, x: at[0], y: at[1], by });
    });
    return out;
  }

  /**
   * Where each joint of a canvas may go under its `<limit>` (scaled by the canvas's d over the
   * setup's, as the solver does; a free axis spans the window), in canvas px: shown while the
   * wizard is open. Null when the canvas has no box limit or moves along normals.
   */
  drawingLimitBoxes(id: string): Float64Array | null {
    if (!this.drawing.lockedView) return null;
    const s = this.main.solver;
    const c = this.canvas(this.main, id);
    const limit = c?.limit;
    const o = c && s.getCanvasOptions(id);
    if (!c || !o || !o.limits || !limit || (!limit.x && !limit.y) || o.z === 'normal') return null;
    const w = s.window(id);
    const sx = limitScale(c.dx, o.dx);
    const sy = limitScale(c.dy, o.dy);
    const corners = new Float64Array(4 * c.jointNames.length);
    c.jointNames.forEach((n, i) => {
      const j = s.jointIndex(n);
      const [rx, ry] = [s.restPositions[3 * j], s.restPositions[3 * j + 1]];
      corners[4 * i] = limit.x ? rx + sx * limit.x[0] : w.min[0];
      corners[4 * i + 1] = limit.y ? ry + sy * limit.y[1] : w.max[1]; // canvas y runs down: the top is the most up
      corners[4 * i + 2] = limit.x ? rx + sx * limit.x[1] : w.max[0];
      corners[4 * i + 3] = limit.y ? ry + sy * limit.y[0] : w.min[1];
    });
    return mapFromWindow(corners, c.width, c.height, w, corners);
  }

  private canvas(ch: Character, id: string): Canvas | undefined {
    return ch.setup.canvases.find((c) => c.id === id);
  }

  /** Pushes the doc (and any live edit) into one character's solver and poses it. */
  private sync(ch: Character): void {
    const isMain = ch === this.main;
    const t = isMain ? { x: 1, y: 1 } : this.doc.targets[ch.entry.name] ?? { x: 1, y: 1 };
    // On the timeline, a retargeting character plays its own sample (its own rest in the blends).
    const sampled = isMain ? null : this.sampleForCharacter(ch);
    for (const c of ch.setup.canvases) {
      // A canvas the main setup has as a pair, or as one across the face (brows ↔ browR + browL), is fed by those.
      const across = isMain || this.canvas(this.main, c.id) ? null : acrossSource(c.id, (id) => !!this.canvas(ch, id), (id) => !!this.canvas(this.main, id));
      const s = this.doc.canvases[across ? across.from[0] : c.id];
      if (!s) continue;
      const cp = sampled?.canvases[c.id];
      const m = isMain ? c : this.canvas(this.main, across ? across.from[0] : c.id) ?? c;
      const pd = cp ? poseD(cp, m) : null; // a sampled key's d, in the main setup's terms
      ch.solver.setCanvasOptions(c.id, {
        dx: (pd ? pd[0] : s.dx * this.doc.dScale.x) * t.x * dRatio(c.dx, m.dx),
        dy: (pd ? pd[1] : s.dy * this.doc.dScale.y) * t.y * dRatio(c.dy, m.dy),
        z: cp ? cp.z : s.z,
        collisions: s.collisions && this.doc.collisions,
        limits: s.limits && this.doc.limits,
      });
      if (sampled) {
        ch.solver.setEditPoints(c.id, cp ? denormalise(cp.editPoints.flat(), c) : null);
        continue;
      }
      if (across) {
        ch.solver.setEditPoints(c.id, this.editPointsAcross(ch, c, across));
        continue;
      }
      const n = this.live.get(c.id) ?? s.editPoints;
      ch.solver.setEditPoints(c.id, n ? this.editPointsFor(ch, c, n) : null);
    }
    ch.solver.solve();
    applyPositions(ch, ch.solver.positions);
    applyGaze(ch, sampled ? sampled.gaze ?? null : this.currentGaze());
  }

  /** Where the eyes look now: the pad while dragged, else the doc's (null: straight ahead). */
  private currentGaze(): Gaze | null {
    return this.liveGaze !== undefined ? this.liveGaze : this.doc.gaze ?? null;
  }

  /** The gaze pad moved: live (the eyes follow, no undo step) or final (one undoable edit). */
  setGaze(gaze: Gaze | null, live: boolean): void {
    const g: Gaze | null = gaze && (gaze[0] !== 0 || gaze[1] !== 0) ? [gaze[0], gaze[1]] : null;
    if (live) {
      this.liveGaze = g;
      applyGaze(this.main, g);
      this.targetsDirty = true;
      this.faceDirty = true;
      this.gazePad.refresh();
      return;
    }
    this.liveGaze = undefined;
    this.edit((d) => { d.gaze = g; });
  }

  /**
   * A canvas's edit points (doc: normalised, laid out for the main setup) for character `ch`,
   * canvas px. The same joints (the same rig) take them as they are, the paper's retargeting;
   * another rig's canvas gets the drawing transferred by the neutral curves (transferEditPoints):
   * the main's neutral and ch's own, at their current d — also at the same joint count, where the
   * joints can sit elsewhere in the window (Rocketbox's cheek and Ava's: their neutral curves are
   * 5–9 mm apart), so a stroke at one rig's rest leaves the other at rest too.
   */
  private editPointsFor(ch: Character, c: Canvas, n: ArrayLike<number>): Float64Array | null {
    const m = ch === this.main ? undefined : this.canvas(this.main, c.id);
    const sameJoints = !m || sameJointNames(m.jointNames, c.jointNames);
    if (n.length === 2 * c.jointNames.length && sameJoints) return denormalise(n, c);
    if (!m || n.length !== 2 * m.jointNames.length) return null; // another setup's stroke: at rest here
    const source = normalise(this.main.solver.neutralEditPoints(m.id), m);
    return denormalise(transferEditPoints(n, source, normalise(ch.solver.neutralEditPoints(c.id), c)), c);
  }

  /**
   * Canvas `c` of another rig's character `ch`, fed by the main setup's canvases across the face
   * (core across-the-face.ts): their edit points (live or drawn; an undrawn one at its neutral)
   * and neutral curves laid out as `c`, then transferred by the neutral curves. Null (at rest)
   * while none of them is drawn.
   */
  private editPointsAcross(ch: Character, c: Canvas, across: NonNullable<ReturnType<typeof acrossSource>>): Float64Array | null {
    const parts = across.from.map((id) => {
      const m = this.canvas(this.main, id)!;
      const neutral = normalise(this.main.solver.neutralEditPoints(id), m);
      const drawn = this.live.get(id) ?? this.doc.canvases[id]?.editPoints;
      return { neutral, points: drawn && drawn.length === neutral.length ? drawn : null };
    });
    if (parts.every((p) => !p.points)) return null;
    const points = parts.map((p) => p.points ?? p.neutral);
    const [ep, neutral] = across.side === 'across'
      ? [joinAcross(points[0], points[1]), joinAcross(parts[0].neutral, parts[1].neutral)]
      : [splitAcross(points[0], across.side), splitAcross(parts[0].neutral, across.side)];
    return denormalise(transferEditPoints(ep, neutral, normalise(ch.solver.neutralEditPoints(c.id), c)), c);
  }

  /**
   * Whether the doc's strokes are the user's own work (a stroke, a pose applied, a reload of a
   * session), not a pose the timeline showed: then moving the playhead first keeps them as an
   * undo step (if the animation does not already have them there). Undo and redo bring back the
   * value each step had.
   */
  private poseDrawn = true;

  private syncAll(): void {
    this.sync(this.main);
    this.targetsDirty = true;
    this.faceDirty = true;
    this.drawing.invalidate();
  }

  private flushTargets(): void {
    if (!this.targetsDirty) return;
    this.targetsDirty = false;
    for (const t of this.targets) {
      // (one character the strokes do not fit stays as it was; the others still follow)
      try {
        this.sync(t);
      } catch (e) {
        if (!this.unfitTargets.has(t.entry.name)) this.messages.error(`${t.entry.name} in the retargeting view could not follow: ${describe(e)}`);
        this.unfitTargets.add(t.entry.name);
      }
    }
    this.retargetDirty = true;
  }

  // ---- gestures -----------------------------------------------------------------------------

  private select(id: string): void {
    if (this.selected === id) return;
    this.endNudge(); // (nudges of the canvas before are its own undo step)
    this.selected = id;
    this.refreshControls();
    this.drawing.invalidate();
    this.onChange?.();
  }

  /** One pointer move while drawing: solve this canvas (and its mirror twin) and pose the face. */
  private strokeMove(id: string, polyline: Float64Array, partial: boolean): void {
    const t0 = performance.now();
    const c = this.canvas(this.main, id)!;
    const solver = this.main.solver;
    try {
      if (partial) {
        // The merged curve mixes old samples with fresh pointer samples; spacing by arc length
        // keeps the unmodified part of the curve where it was.
        solver.setStroke(id, polyline, 'arclength');
      } else {
        solver.setStroke(id, polyline);
      }
    } catch (e) {
      this.messages.error(describe(e));
      return;
    }
    const ep = solver.getEditPoints(id);
    if (ep) {
      const n = normalise(ep, c);
      this.live.set(id, n);
      this.mirrorLive(id, n);
    }
    solver.solve();
    applyPositions(this.main, solver.positions);
    this.handlerMs.push(performance.now() - t0);
    if (this.handlerMs.length > 5000) this.handlerMs.splice(0, 1000);
    this.targetsDirty = true;
    this.faceDirty = true;
    this.drawing.invalidate();
  }

  private dragMove(id: string, points: Float64Array): void {
    const c = this.canvas(this.main, id)!;
    const n = normalise(points, c);
    this.live.set(id, n);
    this.main.solver.setEditPoints(id, points);
    this.mirrorLive(id, n);
    this.main.solver.solve();
    applyPositions(this.main, this.main.solver.positions);
    this.targetsDirty = true;
    this.faceDirty = true;
    this.drawing.invalidate();
  }

  /** Mirror drawing: the twin canvas gets the same curve, flipped left ↔ right. */
  private mirrorLive(id: string, n: number[]): void {
    if (!this.mirror) return;
    const c = this.canvas(this.main, id)!;
    // A setup may name the pair on one side only: look both ways.
    const twin = c.mirror ? this.canvas(this.main, c.mirror) : this.main.setup.canvases.find((k) => k.mirror === c.id);
    if (!twin || twin.jointNames.length !== c.jointNames.length) return;
    const m = mirrorNormalised(n);
    this.live.set(twin.id, m);
    this.main.solver.setEditPoints(twin.id, denormalise(m, twin));
  }

  private commitLive(what: string): void {
    if (this.live.size === 0) return;
    this.endNudge();
    const before = cloneDoc(this.doc);
    for (const [id, n] of this.live) {
      const s = this.doc.canvases[id];
      if (s) s.editPoints = n;
    }
    this.live.clear();
    this.commit(before, what);
    this.syncAll();
  }

  /** Records an undo step from `before` to the current doc, and saves. */
  private commit(before: Doc, _what: string): void {
    if (!sameDoc(before, this.doc)) {
      this.history.push({ doc: before, character: this.main.entry.name, setup: this.main.setup, poseDrawn: this.poseDrawn });
      if (serializeFace(before) !== serializeFace(this.doc)) this.poseDrawn = true;
    }
    this.refreshControls();
    this.scheduleSave();
  }

  /**
   * The current state, to pair with `target` on the other stack: for a setup edit made on a
   * character that is no longer the main one, that character's current setup, so redo after
   * undo puts the edit back on it.
   */
  private historyState(target?: HistoryState): HistoryState {
    const ch = target ? this.characters.get(target.character) : undefined;
    if (ch && ch !== this.main && JSON.stringify(target!.setup) !== JSON.stringify(ch.setup)) {
      return { doc: this.doc, character: ch.entry.name, setup: ch.setup, poseDrawn: this.poseDrawn };
    }
    // (the other side of a kept drawing: redo goes back to where the playhead is now)
    const playheadSec = target?.playheadSec !== undefined ? this.timeline.timeSec : undefined;
    return { doc: this.doc, character: this.main.entry.name, setup: this.main.setup, poseDrawn: this.poseDrawn, playheadSec };
  }

  /**
   * A slider's input and change events as edits: a drag is one undo step (live until released),
   * and so are arrow-key nudges in a row (twenty presses were twenty steps): they stay live until
   * the keys rest NUDGE_MS, the slider loses the focus, or another edit or an undo comes.
   */
  private nudgeable(input: HTMLInputElement, set: (live: boolean) => void): void {
    let keyAt = -Infinity;
    input.addEventListener('keydown', () => { keyAt = performance.now(); });
    input.addEventListener('input', () => set(true));
    input.addEventListener('change', () => {
      if (performance.now() - keyAt > 250) { set(false); return; }
      set(true);
      clearTimeout(this.nudgeTimer);
      this.nudgeTimer = window.setTimeout(() => this.endNudge(), NUDGE_MS);
    });
    input.addEventListener('blur', () => this.endNudge());
  }

  /** Commits keyboard nudges still live (nudgeable) as their one undo step. */
  private endNudge(): void {
    if (this.nudgeTimer === undefined) return;
    clearTimeout(this.nudgeTimer);
    this.nudgeTimer = undefined;
    if (!this.pending) return;
    const before = this.pending;
    this.pending = null;
    this.commit(before, 'edit');
    this.syncAll();
  }

  /** Changes the doc; `live` edits (slider drags) share one undo step until a final call. */
  private edit(fn: (doc: Doc) => void, live = false): void {
    if (!live) this.endNudge();
    this.pending ??= cloneDoc(this.doc);
    fn(this.doc);
    if (!live) {
      const before = this.pending;
      this.pending = null;
      this.commit(before, 'edit');
    }
    this.syncAll();
    if (live) this.refreshOutputs();
  }

  undo(): void {
    // Mid-stroke, the stroke is not a step yet: undoing the one before it would lose that for good once the stroke ends.
    if (this.drawing.drawing || this.timeline.busyExporting()) return;
    this.endNudge();
    const deleted = this.pendingLibraryUndo;
    if (deleted) {
      deleted.run();
      return;
    }
    const prev = this.history.undo((target) => this.historyState(target));
    if (!prev) return;
    this.restore(prev);
    // (a note that Undo would bring something back has been acted on)
    this.messages.dismiss(/Undo (brings|restores|takes)/);
  }

  redo(): void {
    if (this.drawing.drawing || this.timeline.busyExporting()) return;
    this.endNudge();
    const next = this.history.redo((target) => this.historyState(target));
    if (next) this.restore(next);
  }

  /**
   * Back to a recorded state: its setup first when it differs (a wizard edit), then its doc,
   * since a setup change adjusts the doc. A setup edit made on a character that is no longer the
   * main one is undone on that character, which becomes the main one again so the user sees
   * what changed.
   */
  private restore(state: HistoryState): void {
    const ch = this.characters.get(state.character);
    if (ch && JSON.stringify(state.setup) !== JSON.stringify(ch.setup)) {
      if (ch !== this.main) {
        this.useCharacter(ch);
        this.messages.info(`Back on ${ch.entry.name}, where that setup edit was made.`);
      }
      try {
        this.replaceSetup(state.setup, false);
      } catch (e) {
        this.messages.error(`The earlier setup could not be restored: ${(e as Error).message}`);
      }
    }
    this.doc = state.doc;
    this.poseDrawn = state.poseDrawn ?? true;
    if (state.playheadSec !== undefined) this.timeline.placePlayhead(state.playheadSec);
    // a step recorded on another main character: its d in this one's terms
    if (state.character !== this.main.entry.name) rebaseDoc(this.doc, state.setup, this.main.setup);
    this.afterHistory();
  }

  private afterHistory(): void {
    this.live.clear();
    this.pending = null;
    completeDoc(this.doc, this.main.setup);
    this.syncAll();
    this.refreshControls();
    this.buildTilesControls();
    this.timeline.refresh();
    this.scheduleSave();
  }

  clearCanvas(id = this.selected): void {
    this.edit((d) => { if (d.canvases[id]) d.canvases[id].editPoints = null; });
  }

  resetFace(): void {
    this.edit((d) => {
      for (const s of Object.values(d.canvases)) s.editPoints = null;
      if (d.gaze) d.gaze = null; // the eyes look ahead again too (no change, no undo step, when they do)
    });
  }

  /** Flips the face left ↔ right (mirrorPose on the current strokes): one undoable edit. */
  flipFace(): void {
    const { pose, moved, unpaired } = mirrorPose(this.getPose(), this.main.setup);
    this.loadPose(pose, undefined, true);
    const to = moved[this.selected];
    if (to && to !== this.selected) this.select(to); // the selection follows its stroke
    if (unpaired.length) this.messages.info(`Flipped; kept as they were (no mirror canvas): ${unpaired.join(', ')}`);
  }

  /** The main character when it has blendshapes, else the first of the cast that has them. */
  private captureCharacter(none: string): Character {
    const cast = [this.main, ...this.entries.map((e) => this.characters.get(e.name)).filter((c): c is Character => !!c && c !== this.main)];
    const on = cast.find(hasCaptureShapes);
    if (!on) throw new SketchExpressError(`${none}; the bundled cast has the 52 ARKit shapes`);
    return on;
  }

  /**
   * A face capture as an animation: read on the main character when it has the capture's
   * blendshapes (morph targets), else on the first character of the cast that has them (then
   * carried to the main one's canvases like any key). The note says which, and what was left out.
   */
  private readCapture(text: string, fileName: string, fps: number, options: CaptureChoice = { smooth: 0, tolerance: 0 }): { animation: Animation; note: string } {
    const capture = parseFaceCapture(text, { fileName });
    const on = this.captureCharacter(`${fileName}: no character here has blendshapes (morph targets) to read a face capture with`);
    let conversion;
    try {
      conversion = captureToAnimation(capture, characterCaptureRig(on), on.solver, { fps, smooth: options.smooth, tolerance: options.tolerance, name: fileName.replace(/\.[^.]*$/, '') });
    } catch (e) {
      throw new SketchExpressError(`${fileName}: ${(e as Error).message}`);
    } finally {
      this.sync(on); // the conversion solved keys on it and left it at rest
    }
    const parts = [`read on ${on.entry.name}'s blendshapes (${conversion.used.length} of the capture's ${capture.shapes.length})`];
    const widened = Object.keys(conversion.widened);
    if (widened.length) parts.push(`d widened on ${widened.join(', ')} so the motion stays on the canvases`);
    return { animation: conversion.animation, note: parts.join('; ') };
  }

  /**
   * The 52 ARKit shapes as poses (arkitShapePoses), read on the first character of the cast that
   * has them, for a character that has none (`sketch-express shapes --arkit`).
   */
  private arkitPoses(target: Character): Pose[] {
    const own = target.skinMeshes.map((m) => arkitShapeCount(morphsOf(m, target.surfaces.morphs?.get(m)))).reduce((a, b) => Math.max(a, b), 0);
    if (target.blendshapes || own > 0) {
      throw new SketchExpressError(`${target.entry.name} already has ARKit blendshapes (${own || 'posed by them'}); + ARKit 52 adds them to a rig that has none`);
    }
    const on = this.captureCharacter('no character here has the ARKit blendshapes to read them from');
    try {
      on.solver.reset(); // at the setup's d and z, as `shapes --arkit` reads them, whatever the sliders say
      return arkitShapePoses(characterCaptureRig(on), on.solver);
    } finally {
      this.sync(on); // reading them solved on it and left it at rest
    }
  }

  /**
   * The reverse of readCapture: the animation as ARKit blendshape weights (Live Link Face CSV),
   * fitted on the main character's blendshapes, else on the first cast member's that has them
   * (the keys carried to its canvases like any pose).
   */
  private writeCapture(animation: Animation): { text: string; note: string } {
    const on = this.captureCharacter('no character here has blendshapes (morph targets) to fit ARKit weights with');
    let capture;
    try {
      // a head posed by blendshapes writes its own driver's weights: what it shows and exports
      capture = animationToCapture(animation, on.solver, characterCaptureRig(on), { transfer: true }, on.blendshapes?.driver);
    } finally {
      this.sync(on); // sampling solved every frame on it and left it at rest
    }
    const peaks = shapePeaks(capture).slice(0, 4);
    const strongest = peaks.length ? `; strongest ${peaks.map(([n, m]) => `${n} ${m.toFixed(2)}`).join(', ')}` : '';
    return {
      text: serializeFaceCapture(capture),
      note: `${capture.times.length} frames at ${capture.fps} fps, fitted on ${on.entry.name}'s blendshapes${strongest}`,
    };
  }

  // ---- poses --------------------------------------------------------------------------------

  getPose(name = ''): Pose {
    const canvases: Pose['canvases'] = {};
    for (const c of this.main.setup.canvases) {
      const s = this.doc.canvases[c.id];
      const n = this.live.get(c.id) ?? s?.editPoints;
      if (!s || !n || n.length !== 2 * c.jointNames.length) continue; // (another setup's stroke: at rest here)
      const editPoints: [number, number][] = [];
      for (let i = 0; i < n.length; i += 2) editPoints.push([n[i], n[i + 1]]);
      const d: [number, number] = [s.dx * this.doc.dScale.x, s.dy * this.doc.dScale.y];
      // the neutral curve lets the pose transfer to rigs with other joint counts
      const nn = normalise(this.main.solver.neutralEditPoints(c.id, d), c);
      const neutral: [number, number][] = [];
      for (let i = 0; i < nn.length; i += 2) neutral.push([nn[i], nn[i + 1]]);
      canvases[c.id] = { editPoints, d, setupD: [c.dx, c.dy], z: s.z, neutral, joints: [...c.jointNames] };
    }
    const gaze = this.currentGaze();
    return { format: 'sketch-express-pose', version: 1, name, canvases, ...(gaze ? { gaze: [gaze[0], gaze[1]] as Gaze } : {}) };
  }

  /** The main character's pose carried onto `to`'s rig (transferPose); null when it does not go (said). */
  private carryPose(to: Character): Pose | null {
    try {
      return transferPose(this.getPose(), to.solver).pose;
    } catch (e) {
      this.messages.error(`The strokes could not be carried to ${to.entry.name}: ${(e as Error).message}; it starts at rest.`);
      return null;
    }
  }

  /** The animation's keys carried onto `to`'s rig (transferPose), as the retargeting view plays them there; unchanged when one does not go (said). */
  private carryAnimation(to: Character): void {
    const a = this.doc.animation;
    if (!a?.keys.length) return;
    try {
      a.keys = a.keys.map((k, i) => {
        try {
          return Object.keys(k.pose.canvases).length ? { ...k, pose: { ...transferPose(k.pose, to.solver).pose, name: k.pose.name } } : k;
        } catch (e) {
          throw new SketchExpressError(`the key at ${k.timeSec.toFixed(2)} s (keys[${i}]): ${(e as Error).message}`);
        }
      });
    } catch (e) {
      this.messages.error(`The animation could not be carried to ${to.entry.name}: ${(e as Error).message}; its keys stay as they were made.`);
    }
  }

  /**
   * The pose drawn now as a key of the animation (the timeline's K): keys made on another rig
   * (their canvases name other joints: keyed on a character of another setup, or loaded on one)
   * hold that rig's edit-point counts, so the pose is carried into that rig's terms by its
   * neutral curves, as the retargeting view carries it (transferPose) — the file keeps one count
   * per canvas, and every character plays the keys fitted to its own rig.
   */
  private keyPose(pose: Pose): Pose {
    const keys = this.doc.animation?.keys ?? [];
    const made = keys.find((k) => Object.values(k.pose.canvases).some((c) => c.joints))?.pose;
    if (!made) return pose;
    const fits = (ch: Character) => Object.entries(made.canvases).every(([id, c]) => !c.joints || sameJointNames(this.canvas(ch, id)?.jointNames, c.joints));
    if (fits(this.main)) return pose;
    const home = [...this.characters.values()].find(fits);
    if (home) return { ...transferPose(pose, home.solver).pose, name: pose.name };
    for (const [id, c] of Object.entries(pose.canvases)) {
      const other = keys.find((k) => k.pose.canvases[id])?.pose.canvases[id];
      if (other && other.editPoints.length !== c.editPoints.length) {
        throw new SketchExpressError(`the animation's keys were made on a rig that is not loaded (its "${id}" has ${other.editPoints.length} edit points, ${this.main.entry.name}'s ${c.editPoints.length}); import that character again to key on it, or load the animation on this one`);
      }
    }
    return pose;
  }

  /** Retargeting characters that failed to follow once (said once). */
  private readonly unfitTargets = new Set<string>();

  /** The starter or library pose applied last, with the face it gave: a key of that face is named after it. */
  private applied: { name: string; face: string } | null = null;

  /** The name of the starter or library pose the face still is (nothing drawn since it was applied), else ''. */
  appliedPoseName(): string {
    return this.applied && this.live.size === 0 && this.applied.face === serializeFace(this.doc) ? this.applied.name : '';
  }

  /**
   * Applies a pose (one undo step), fitted to this rig by canvas id; throws, changing nothing,
   * when it does not fit. `layer`: only the pose's canvases change (and the gaze if it has one):
   * a mouth shape over the brows and eyes drawn.
   */
  loadPose(input: unknown, fileName?: string, quiet = false, layer = false): string[] {
    const parsed = parsePose(input, fileName);
    const setup = this.main.setup;
    // A pose made on another rig fits by canvas id; other joint counts go by the neutral curves.
    let fitted;
    try {
      fitted = transferPose(parsed, this.main.solver);
    } catch (e) {
      throw new SketchExpressError(`${fileName ? `${fileName}: ` : ''}${(e as Error).message}`);
    }
    const { pose, skipped: unknown, transferred } = fitted;
    this.live.clear();
    this.edit((d) => {
      if (pose.gaze || !layer) d.gaze = pose.gaze ? [pose.gaze[0], pose.gaze[1]] : null;
      for (const c of setup.canvases) {
        const s = d.canvases[c.id];
        const cp = pose.canvases[c.id];
        if (!cp) { if (!layer) s.editPoints = null; continue; }
        s.editPoints = cp.editPoints.flat();
        s.dx = d.dScale.x > 0 ? cp.d[0] / d.dScale.x : cp.d[0];
        s.dy = d.dScale.y > 0 ? cp.d[1] / d.dScale.y : cp.d[1];
        s.z = cp.z;
      }
    });
    const notes = [
      transferred.length ? `carried to this rig's joints by the neutral curves: ${transferred.join(', ')}` : '',
      unknown.length ? `canvases this setup lacks were skipped: ${unknown.join(', ')}` : '',
    ].filter(Boolean);
    if (notes.length && !quiet) this.messages.info(`Pose applied; ${notes.join('; ')}`);
    return notes;
  }

  private thumbnail(): string {
    const cam = new THREE.PerspectiveCamera(28, 1, 0.01, 100);
    frameFace(cam, this.main.faceBox, 1.8);
    return this.stage.snapshot([this.main.root], cam, 112, 112).toDataURL('image/jpeg', 0.85);
  }

  /**
   * A library name not taken yet (by another entry than `self`): "Smile" saved twice is
   * "Smile (2)", so each pose in the list, and each downloaded file, can be told apart.
   */
  private freeName(name: string, self?: LibraryEntry): string {
    const taken = new Set(this.library.filter((e) => e !== self).map((e) => e.name.toLowerCase()));
    if (!taken.has(name.toLowerCase())) return name;
    for (let i = 2; ; i++) {
      const suffix = ` (${i})`;
      const next = [...name].slice(0, POSE_NAME_MAX - suffix.length).join('') + suffix;
      if (!taken.has(next.toLowerCase())) return next;
    }
  }

  savePose(name: string): LibraryEntry {
    const clean = this.freeName(poseName(name) || `Pose ${this.library.length + 1}`);
    const entry: LibraryEntry = { id: `${Date.now().toString(36)}-${Math.random().toString(36).slice(2, 7)}`, name: clean, pose: this.getPose(clean), thumbnail: this.thumbnail(), created: Date.now() };
    this.library.unshift(entry);
    this.renderLibrary();
    this.scheduleSave();
    this.messages.info(`Saved pose "${clean}".`);
    return entry;
  }

  /**
   * The starter mouth shapes fitted to this setup: M·B·P (closed) and A (open), lip sync's two
   * ends, and E, O, U and F·V where this setup takes them with the lip canvases those two have (a
   * shape it cannot take is played by a stand-in: visemeKeys).
   */
  private mouthShapes(): { shapes: MouthShapes } | { error: string } {
    const find = (id: string) => this.starterPoses.poses.find((p) => p.id === id)?.pose;
    const closed = find('mouthMBP');
    const opened = find('mouthA');
    if (!closed || !opened) return { error: 'the starter poses are not loaded (see the messages)' };
    try {
      const a = transferPose(closed, this.main.solver);
      const b = transferPose(opened, this.main.solver);
      const lips = LIP_SYNC.canvases.filter((id) => a.pose.canvases[id] && b.pose.canvases[id]);
      if (!lips.length) return { error: `this setup has none of the canvases ${LIP_SYNC.canvases.join(', ')}` };
      const shapes: MouthShapes = { MBP: a.pose, A: b.pose };
      for (const [v, id] of [['E', 'mouthE'], ['O', 'mouthO'], ['U', 'mouthU'], ['FV', 'mouthFV']] as const) {
        const pose = find(id);
        if (!pose) continue;
        try {
          const fitted = transferPose(pose, this.main.solver).pose;
          if (lips.every((c) => fitted.canvases[c])) shapes[v] = fitted;
        } catch { /* not on this setup: its stand-in plays it */ }
      }
      return { shapes };
    } catch (e) {
      return { error: describe(e) };
    }
  }

  /** A starter pose (ui/starter-poses.ts): the whole face, or a mouth shape over it. */
  applyStarter(p: StarterPose): void {
    try {
      const notes = this.loadPose(p.pose, undefined, true, p.layer);
      if (!p.layer) this.applied = { name: p.name, face: serializeFace(this.doc) };
      this.messages.info(`Applied the starter pose "${p.name}"${p.layer ? ' to the lips and jaw' : ''}${notes.length ? `; ${notes.join('; ')}` : ''} (K keys it).`);
    } catch (e) {
      this.messages.error(describe(e));
    }
  }

  private applyEntry(entry: LibraryEntry): void {
    try {
      const notes = this.loadPose(entry.pose, undefined, true);
      this.applied = { name: entry.name, face: serializeFace(this.doc) };
      this.messages.info(`Applied pose "${entry.name}"${notes.length ? `; ${notes.join('; ')}` : ''}.`);
    } catch (e) {
      this.messages.error(describe(e));
    }
  }

  private deleteEntry(entry: LibraryEntry): void {
    const at = this.library.indexOf(entry);
    if (at < 0) return;
    this.library.splice(at, 1);
    const fromKeyboard = document.activeElement instanceof HTMLElement && document.activeElement.closest('#library') !== null;
    this.renderLibrary();
    // the focus goes on to the next pose (the one before at the end; the name field when none is left)
    // (its Apply, not its ✕: a second Enter must not delete another pose)
    if (fromKeyboard) (this.library.length ? this.libraryButton(this.library[Math.min(at, this.library.length - 1)], 'Apply') : $('pose-name'))?.focus();
    this.scheduleSave();
    const bringBack = () => {
      this.libraryUndo = null;
      this.library.splice(Math.min(at, this.library.length), 0, entry);
      this.renderLibrary();
      this.scheduleSave();
      this.refreshControls();
    };
    const close = this.messages.info(`Deleted pose "${entry.name}".`, { label: 'Undo', run: bringBack });
    // Ctrl+Z (and the Undo button) bring it back too, until the next edit is undone or made
    this.libraryUndo = { version: this.history.version, run: () => { close(); bringBack(); } };
    this.refreshControls();
  }

  /** The pose just deleted from the library, brought back by the next Undo while nothing else was done or undone since (history.version). */
  private libraryUndo: { version: number; run: () => void } | null = null;

  /** The deleted library pose the next Undo brings back, if nothing was edited or undone since. */
  private get pendingLibraryUndo(): { version: number; run: () => void } | null {
    return this.libraryUndo && this.libraryUndo.version === this.history.version ? this.libraryUndo : null;
  }

  private download(pose: Pose, name: string): void {
    saveBlob(new Blob([serializePose(pose)], { type: 'application/json' }), `${safeFileName(name, 'pose')}.json`);
  }

  /** Reads an uploaded pose file: on success it joins the library and is applied; on failure nothing changes. */
  async upload(file: File): Promise<void> {
    try {
      if (file.size > 16 * 1024 * 1024) throw new SketchExpressError(`${file.name}: ${Math.round(file.size / 1048576)} MB is too large for a pose file`);
      const text = await file.text();
      const pose = parsePose(text, file.name);
      this.loadPose(pose, file.name);
      // (a file's name, as another tool wrote it: trimmed, on one line, as long as a typed one at most)
      const name = this.freeName(poseName(pose.name ?? '') || poseName(file.name.replace(/\.json$/i, '')) || `Pose ${this.library.length + 1}`);
      this.library.unshift({ id: `${Date.now().toString(36)}-up`, name, pose: { ...pose, name }, thumbnail: this.thumbnail(), created: Date.now() });
      this.renderLibrary();
      this.scheduleSave();
      this.messages.info(`Loaded pose "${name}" from ${file.name}.`, undefined, 'pose-file');
    } catch (e) {
      const why = describe(e).replace(`${file.name}: `, '');
      const hint = /this is a setup \(XML\)/.test(why) ? ' Load a setup with Setup → Load XML….' : '';
      this.messages.error(`Could not load ${file.name}: ${why}. Nothing was changed.${hint}`, undefined, 'pose-file');
    }
  }

  // ---- autosave -----------------------------------------------------------------------------

  private async readSession(): Promise<Session | null> {
    let raw: unknown;
    try {
      ({ value: raw, rev: this.sessionRev } = await readWithRevision(SESSION_KEY));
    } catch (e) {
      this.storageOk = false;
      this.messages.error(`Autosave is unavailable in this browser (${describe(e)}); your work will not survive a reload.`);
      return null;
    }
    raw = await this.takeUnloadBackup(raw);
    if (raw === undefined) return null;
    await setAsideBadAnimation(raw, this.messages);
    try {
      // A session with a damaged part: the rest is used, the whole record kept as it was.
      const asRead = structuredClone(raw);
      const dropped: string[] = [];
      const session = checkSession(raw, dropped);
      if (dropped.length) {
        const aside = `corrupt-${new Date().toISOString()}`;
        try { await writeValue(aside, asRead); } catch { /* the rest is used all the same */ }
        const list = dropped.length > 3 ? `${dropped.slice(0, 3).join('; ')}; and ${dropped.length - 3} more` : dropped.join('; ');
        this.messages.error(`Part of the saved session could not be read (${list}); the rest is restored. The session as it was saved is kept as "${aside}" (Help → Kept copies).`, this.keptAction());
      }
      return session;
    } catch (e) {
      const aside = `corrupt-${new Date().toISOString()}`;
      try { await writeValue(aside, raw); await deleteValue(SESSION_KEY); } catch { /* keep going: the app must start */ }
      this.messages.error(`The saved session could not be read (${describe(e)}). It was set aside in IndexedDB as "${aside}" (Help → Kept copies); starting fresh.`, this.keptAction());
      return null;
    }
  }

  /** Rebases the doc from an imported character's kept setup (state/imported-models.ts) to `to`; nothing when it is not kept. */
  private async rebaseFromKept(name: string, to: Setup): Promise<void> {
    try {
      const kept = (await listImported()).find((r) => r.name === name);
      if (kept) rebaseDoc(this.doc, parseSetup(kept.setup, { fileName: `${name} setup` }), to);
    } catch { /* not kept, or unreadable: the wizard's restore reports it */ }
  }

  /**
   * The copy the last page wrote as it was left (state/unload-backup.ts), against `raw`, the
   * session IndexedDB holds: the session to start from. When the copy is the newer work it is
   * returned and saved once the app runs; when it cannot be told apart from another tab's later
   * save, it is kept aside (Help → Kept copies).
   */
  private async takeUnloadBackup(raw: unknown): Promise<unknown> {
    let taken: { key: string; session: unknown } | null = null;
    for (const left of readUnloadBackups()) {
      try {
        if ('unreadable' in left) {
          await this.setAsideUnload(left.unreadable);
        } else if (raw !== undefined && sameSession(left.backup.session, raw)) {
          // it landed
        } else if (!readable(left.backup.session)) {
          await this.setAsideUnload(left.backup.session);
        } else if (!left.backup.stale && this.sessionRev >= left.backup.rev && this.sessionRev <= left.backup.rev + left.backup.inFlight) {
          // The newer work: IndexedDB holds the revision it was made over, or the page's own saves
          // that were being written then. Of two such copies (two tabs), the later wins, the
          // other is kept.
          if (taken) await this.keepUnloadCopy(taken.session);
          if (taken) clearUnloadBackup(taken.key);
          taken = { key: left.key, session: left.backup.session };
          continue;
        } else {
          await this.keepUnloadCopy(left.backup.session);
        }
        clearUnloadBackup(left.key);
      } catch { /* IndexedDB refused the copy: it stays in localStorage for the next start */ }
    }
    if (!taken) return raw;
    // (a stored session that cannot be read is set aside and said, even with a copy to use)
    const why = raw === undefined ? null : unreadable(raw);
    if (why) {
      const aside = `corrupt-${new Date().toISOString()}`;
      try { await writeValue(aside, raw); } catch { /* the copy is used all the same */ }
      this.messages.error(`The saved session could not be read (${why}). It was set aside as "${aside}" (Help → Kept copies); the copy of the last changes made before the page was left is used instead.`, this.keptAction());
    }
    this.unsavedAtStart = taken.key; // the copy stays until this session is saved (saveNow)
    return taken.session;
  }

  /** A copy left by a page that another tab's save came after: kept, and said. */
  private async keepUnloadCopy(session: unknown): Promise<void> {
    await writeValue(`conflict-${new Date().toISOString()}`, session);
    this.messages.info('The last changes made before a page was left came after another tab\'s save; they are kept as a copy (Help → Kept copies).', this.keptAction());
  }

  private async setAsideUnload(value: unknown): Promise<void> {
    const aside = `corrupt-unload-${new Date().toISOString()}`;
    await writeValue(aside, value);
    this.messages.error(`The copy of the last changes made before this page was left could not be read; it was set aside as "${aside}" (Help → Kept copies).`, this.keptAction());
  }

  /** The session, when it has changed since it was saved, copied synchronously (state/unload-backup.ts). */
  private copyForUnload(): void {
    if (!this.storageOk || !this.main) return;
    const session = this.sessionNow();
    const text = serializeSession(session);
    if (text === this.savedText) return;
    this.unloadText = writeUnloadBackup(this.unloadKey, { rev: this.sessionRev, inFlight: this.savesInFlight, stale: this.stale, session }) ? text : null;
  }

  /** A save of `text` landed (or was kept aside): this page's copy goes when it holds that very session. */
  private saved(text: string): void {
    this.savedText = text;
    if (text === this.unloadText) {
      clearUnloadBackup(this.unloadKey);
      this.unloadText = null;
    }
    if (this.unsavedAtStart) {
      clearUnloadBackup(this.unsavedAtStart);
      this.unsavedAtStart = null;
    }
  }

  private scheduleSave(): void {
    if (!this.storageOk) return;
    clearTimeout(this.saveTimer);
    this.saveTimer = window.setTimeout(() => { void this.saveNow(); }, SAVE_DELAY_MS);
  }

  /**
   * Writes the session now if it changed since it was last written or read (an unchanged
   * session is not written, so a tab that was only looked at never counts as a save); resolves
   * when it is stored. Only over the revision this tab read or last wrote: once another tab has
   * saved since, this tab's work goes to its own `conflict-<time>` record instead (every later
   * save too), and the user is told, with Reload.
   */
  saveNow(): Promise<unknown> {
    clearTimeout(this.saveTimer);
    if (!this.storageOk || !this.main) return this.saving;
    const session = this.sessionNow();
    const text = serializeSession(session);
    if (text === this.savedText) return this.saving;
    this.savesInFlight++;
    this.saving = this.saving.then(async () => {
      if (!this.stale) {
        const rev = await writeIfRevision(SESSION_KEY, session, this.sessionRev);
        if (rev !== null) { this.sessionRev = rev; this.saved(text); return; }
        this.stale = true;
      }
      await this.keepAside(session);
      this.saved(text);
    }).catch((e) => {
      this.messages.error(`Autosave failed (${describe(e)}); download your poses to keep them.`);
    }).finally(() => { this.savesInFlight--; });
    return this.saving;
  }

  /** Another tab saved the session since this one read it: this tab's work goes to its own record; the first time, the user is told. */
  private async keepAside(session: Session): Promise<void> {
    const first = !this.conflictKey;
    this.conflictKey ??= `conflict-${new Date().toISOString()}`;
    await writeValue(this.conflictKey, session);
    if (first) {
      this.messages.error(
        `This session was saved from another tab after this tab opened it, so this tab no longer saves over it. What you do here is kept as a separate copy, "${this.conflictKey}" (Help → Kept copies). Reload to continue with the newer session.`,
        { label: 'Reload', run: () => location.reload() },
      );
    }
  }

  private keptAction(): { label: string; run: () => void } {
    return { label: 'Kept copies', run: () => { void this.keptCopies.show(); } };
  }

  /**
   * Opens a kept session (ui/kept-copies.ts) in place of the current one: the current one is
   * kept as `replaced-<time>` first, the copy becomes the session (over the revision this tab
   * holds: not over another tab's newer save) and leaves the kept copies, and the page reloads
   * with it. Nothing is written when another tab saved since; the user is told to reload first.
   */
  private async openKept(key: string, raw: unknown): Promise<void> {
    if (!this.storageOk) { this.messages.error('Autosave is unavailable in this browser: a kept copy cannot be opened.'); return; }
    const aside = `replaced-${new Date().toISOString()}`;
    try {
      await this.saveNow();
      if (this.stale) throw new Error('another tab saved the session since this tab opened it: reload this tab, then open the copy');
      const rev = await readRevision(SESSION_KEY);
      if (rev !== this.sessionRev) throw new Error('another tab saved the session just now: reload this tab, then open the copy');
      // From here this page's state is on its way out: no autosave may write it meanwhile.
      this.storageOk = false;
      clearTimeout(this.saveTimer);
      await writeValue(aside, this.sessionNow());
      const written = await writeIfRevision(SESSION_KEY, raw, this.sessionRev);
      if (written === null) {
        await deleteValue(aside).catch(() => {});
        throw new Error('another tab saved the session just now: reload this tab, then open the copy');
      }
      this.sessionRev = written;
    } catch (e) {
      this.storageOk = true;
      this.messages.error(`The kept copy was not opened (${describe(e)}); nothing changed.`);
      return;
    }
    // (the copy is the session now; should it fail to leave the kept copies, it is only listed twice)
    await deleteValue(key).catch(() => {});
    location.reload();
  }

  /** Back on this tab: has another tab saved the session meanwhile? Then say so before any work is done here. */
  private async checkOtherTabs(): Promise<void> {
    if (!this.storageOk || this.stale || !this.main) return;
    await this.saving; // (this tab's own save in flight is not another tab's)
    let rev: number;
    try { rev = await readRevision(SESSION_KEY); } catch { return; }
    if (rev === this.sessionRev || this.stale) return;
    this.stale = true;
    const session = this.sessionNow();
    if (serializeSession(session) !== this.savedText) {
      await this.keepAside(session);
      this.savedText = serializeSession(session);
    } else {
      this.messages.error(
        'This session was changed in another tab after this tab opened it. Reload to continue with it here; a change you make in this tab is kept apart (in IndexedDB, "conflict-<time>"), never saved over it.',
        { label: 'Reload', run: () => location.reload() },
      );
    }
  }

  /** The session as it is now (what the autosave writes). */
  private sessionNow(): Session {
    return {
      version: 1, savedAt: Date.now(), character: this.main.entry.name, doc: cloneDoc(this.doc),
      mirror: this.mirror, showJoints: this.showJoints, selected: this.selected, library: this.library,
      ...(this.drawing.zoom > 1 + 1e-6 || this.drawing.focused ? { view: { ...this.drawing.viewRect, following: this.drawing.focused } } : {}),
    };
  }

  // ---- views --------------------------------------------------------------------------------

  private resize(): void {
    // The drawing window grew well past the picture's resolution: render a sharper one at rest.
    if (this.drawing && this.pictureScale && this.pictureResolution() > this.pictureScale * 1.25) this.schedulePicture(300);
    // (sized as the canvas shows, not as the window: a page wider than a phone's screen would
    // stretch the drawing buffer and misplace every view)
    const gl = this.stage.renderer.domElement;
    this.stage.renderer.setSize(Math.max(1, gl.clientWidth), Math.max(1, gl.clientHeight), false);
    const fv = $('face-view').getBoundingClientRect();
    this.faceCamera.aspect = Math.max(1, fv.width) / Math.max(1, fv.height);
    this.faceCamera.updateProjectionMatrix();
    this.layoutDirty = true;
  }

  /** Duration of the last frames' work (ms), for ?debug. */
  readonly frameMs: number[] = [];

  private loop = (): void => {
    requestAnimationFrame(this.loop);
    const start = performance.now();
    this.frame();
    if (debug) { this.frameMs.push(performance.now() - start); if (this.frameMs.length > 600) this.frameMs.shift(); }
  };

  private frame(): void {
    this.flushTargets();
    this.drawing.draw();
    if (this.layoutDirty) {
      this.layoutDirty = false;
      this.stage.clearAll();
      this.faceDirty = true;
      this.retargetDirty = true;
      this.lastRetargetMs = 0;
    }
    if (this.faceDirty) {
      this.faceDirty = false;
      this.updateJointsOverlay();
      const objects = this.jointsOverlay && this.showJoints ? [this.main.root, this.jointsOverlay] : [this.main.root];
      if (this.faceExtras) objects.push(...this.faceExtras());
      this.stage.renderRegion(objects, this.faceCamera, $('face-view').getBoundingClientRect(), 0xf1efea);
    }
    // While a stroke is drawn the main face gets every frame; the side views follow at ~20 fps.
    const now = performance.now();
    if (this.retargetDirty && (!this.drawing.drawing || now - this.lastRetargetMs > 50)) {
      this.retargetDirty = false;
      this.lastRetargetMs = now;
      this.renderTiles();
    }
  }

  private buildJointsOverlay(): void {
    this.jointsOverlay?.dispose();
    const n = this.main.solver.jointNames.length;
    const size = this.main.faceBox.getSize(new THREE.Vector3());
    const r = Math.max(size.x, size.y) * 0.012;
    const mesh = new THREE.InstancedMesh(new THREE.SphereGeometry(r, 12, 8), new THREE.MeshBasicMaterial({ depthTest: false, transparent: true, opacity: 0.9 }), n);
    mesh.renderOrder = 10;
    mesh.frustumCulled = false;
    this.jointsOverlay = mesh;
  }

  private updateJointsOverlay(): void {
    const mesh = this.jointsOverlay;
    if (!mesh || !this.showJoints) return;
    const p = this.main.solver.positions;
    const m = new THREE.Matrix4();
    const color = new THREE.Color();
    for (let i = 0; i < mesh.count; i++) {
      m.makeTranslation(p[3 * i], p[3 * i + 1], p[3 * i + 2]);
      mesh.setMatrixAt(i, m);
      const { collided, limited } = this.main.solver;
      mesh.setColorAt(i, color.set(collided[i] ? 0xdc2626 : limited[i] ? 0xd97706 : 0xfacc15));
    }
    mesh.instanceMatrix.needsUpdate = true;
    if (mesh.instanceColor) mesh.instanceColor.needsUpdate = true;
  }

  private buildTiles(): void {
    const host = $('tiles');
    host.replaceChildren();
    this.tiles = this.targets.map((ch) => {
      const element = document.createElement('div');
      element.className = 'tile';
      element.dataset.character = ch.entry.name;
      const name = document.createElement('div');
      name.className = 'name';
      name.textContent = ch.entry.name;
      if (ch.entry.description) name.title = ch.entry.description;
      const view = document.createElement('div');
      view.className = 'tile-view';
      const d = document.createElement('div');
      d.className = 'd';
      element.append(name, view, d);
      host.append(element);
      const camera = new THREE.PerspectiveCamera(26, 1, 0.01, 100);
      frameFace(camera, ch.faceBox, 1.8, 0.3);
      return { character: ch, element, view, camera };
    });
    this.buildTilesControls();
    host.onscroll = () => { this.layoutDirty = true; };
    this.layoutDirty = true;
  }

  /** Per-target d sliders (multipliers of every canvas's d on that character). */
  private buildTilesControls(): void {
    for (const tile of this.tiles) {
      const d = tile.element.querySelector('.d')!;
      d.replaceChildren();
      const name = tile.character.entry.name;
      for (const axis of ['x', 'y'] as const) {
        const label = document.createElement('label');
        label.textContent = `d${axis}`;
        const input = document.createElement('input');
        input.type = 'range';
        input.min = '0';
        input.max = '3';
        input.step = '0.05';
        input.value = String(this.doc.targets[name]?.[axis] ?? 1);
        input.setAttribute('aria-label', `d ${axis} scale for ${name}`);
        input.title = `d ${axis} × ${input.value} on ${name}`;
        const set = (live: boolean) => this.edit((doc) => {
          doc.targets[name] ??= { x: 1, y: 1 };
          doc.targets[name][axis] = Number(input.value);
          input.title = `d ${axis} × ${input.value} on ${name}`;
        }, live);
        input.addEventListener('input', () => set(true));
        input.addEventListener('change', () => set(false));
        label.append(input);
        d.append(label);
      }
    }
  }

  private renderTiles(): void {
    const clip = $('retarget').getBoundingClientRect();
    for (const tile of this.tiles) {
      const v = tile.view.getBoundingClientRect();
      if (v.width < 2 || v.height < 2) continue;
      tile.camera.aspect = v.width / v.height;
      tile.camera.updateProjectionMatrix();
      this.stage.renderRegion([tile.character.root], tile.camera, v, 0xf7f6f3, clip);
    }
  }

  // ---- controls -----------------------------------------------------------------------------

  private bindControls(): void {
    const characterSelect = $('character') as HTMLSelectElement;
    characterSelect.replaceChildren(...this.entries.map((e) => new Option(e.name, e.name)));
    characterSelect.addEventListener('change', () => {
      void this.setCharacter(characterSelect.value).catch((e) => { this.messages.error(describe(e)); characterSelect.value = this.main.entry.name; });
    });
    button('undo', () => this.undo());
    button('redo', () => this.redo());
    button('reset-face', () => this.resetFace());
    button('flip-face', () => this.flipFace());
    button('clear-canvas', () => this.clearCanvas());
    const mirror = $('mirror') as HTMLInputElement;
    mirror.checked = this.mirror;
    mirror.addEventListener('change', () => { this.mirror = mirror.checked; this.scheduleSave(); });
    const joints = $('show-joints') as HTMLInputElement;
    joints.checked = this.showJoints;
    joints.addEventListener('change', () => { this.showJoints = joints.checked; this.faceDirty = true; this.scheduleSave(); });
    const collisionsAll = $('collisions-all') as HTMLInputElement;
    collisionsAll.addEventListener('change', () => this.edit((d) => { d.collisions = collisionsAll.checked; }));
    const limitsAll = $('limits-all') as HTMLInputElement;
    limitsAll.addEventListener('change', () => this.edit((d) => { d.limits = limitsAll.checked; }));

    const canvasSelect = $('canvas-select') as HTMLSelectElement;
    canvasSelect.addEventListener('change', () => this.select(canvasSelect.value));
    for (const axis of ['dx', 'dy'] as const) {
      const input = $(axis) as HTMLInputElement;
      const set = (live: boolean) => this.edit((d) => { const s = d.canvases[this.selected]; if (s) s[axis] = Number(input.value); }, live);
      this.nudgeable(input, set);
      const all = $(`${axis}-all`) as HTMLInputElement;
      const k = axis === 'dx' ? 'x' : 'y';
      const setAll = (live: boolean) => this.edit((d) => { d.dScale[k] = Number(all.value); }, live);
      this.nudgeable(all, setAll);
    }
    const z = $('z-mode') as HTMLSelectElement;
    z.addEventListener('change', () => this.edit((d) => { const s = d.canvases[this.selected]; if (s) s.z = z.value as Doc['canvases'][string]['z']; }));
    const col = $('collisions') as HTMLInputElement;
    col.addEventListener('change', () => this.edit((d) => { const s = d.canvases[this.selected]; if (s) s.collisions = col.checked; }));
    const lim = $('limits') as HTMLInputElement;
    lim.addEventListener('change', () => this.edit((d) => { const s = d.canvases[this.selected]; if (s) s.limits = lim.checked; }));

    $('save-pose-form').addEventListener('submit', (e) => {
      e.preventDefault();
      const input = $('pose-name') as HTMLInputElement;
      this.savePose(input.value);
      input.value = '';
    });
    button('download-pose', () => this.download(this.getPose('pose'), `sketch-express-pose-${new Date().toISOString().slice(0, 19).replace(/[:T]/g, '-')}`));
    const upload = $('upload-pose') as HTMLInputElement;
    upload.addEventListener('change', () => {
      const file = upload.files?.[0];
      upload.value = '';
      if (file) void this.upload(file);
    });
    $('upload-label').addEventListener('keydown', (e) => { if (e.key === 'Enter' || e.key === ' ') { e.preventDefault(); upload.click(); } });

    const help = $('help') as HTMLDialogElement;
    // A tap beside a dialog closes it, as Escape does (a tablet has no Escape key).
    for (const d of [help, $('kept') as HTMLDialogElement]) {
      d.addEventListener('click', (e) => {
        const r = d.getBoundingClientRect();
        if (e.target === d && (e.clientX < r.left || e.clientX > r.right || e.clientY < r.top || e.clientY > r.bottom)) d.close();
      });
    }
    const keptButton = button('kept-button', () => { help.close(); void this.keptCopies.show(); });
    const showHelp = () => {
      help.showModal();
      void this.keptCopies.count().then((n) => { keptButton.textContent = n ? `Kept copies (${n})…` : 'Kept copies…'; });
    };
    button('help-button', showHelp);
    button('zoom-canvas', () => this.drawing.toggleZoom());
    window.addEventListener('keydown', (e) => {
      // A modal dialog open (Help, Kept copies): the page behind it takes no shortcuts.
      if (document.querySelector('dialog[open]')) return;
      // (a text, search or number field keeps its own keys: its text undo, a typed "?")
      const typing = typesText(e.target) && !(e.target instanceof HTMLSelectElement);
      // Delete clears the canvas from the page or the drawing window; any other focused element
      // (a button, a "button" label, a summary, the timeline's track, the gaze pad, the library's
      // list) keeps it.
      const t = e.target instanceof Element ? e.target : null;
      const onFace = !t || t === document.body || t === document.documentElement || t.id === 'ink';
      const mod = e.ctrlKey || e.metaKey;
      if (mod && !typing && (e.key === 'z' || e.key === 'Z')) { e.preventDefault(); if (e.shiftKey) this.redo(); else this.undo(); }
      else if (mod && !typing && (e.key === 'y' || e.key === 'Y')) { e.preventDefault(); this.redo(); }
      else if (!mod && onFace && (e.key === 'Delete' || e.key === 'Backspace')) { e.preventDefault(); this.clearCanvas(); }
      else if (!mod && !typing && e.key === '?') { e.preventDefault(); showHelp(); }
      else if (!mod && !typing && e.shiftKey && (e.key === 'F' || e.key === 'f')) { e.preventDefault(); this.flipFace(); }
      else if (!mod && !e.altKey && !e.shiftKey && (e.key === 'z' || e.key === 'Z') && !typesText(e.target)) { e.preventDefault(); this.drawing.toggleZoom(); }
      else if (!mod && !e.altKey && /^[1-9]$/.test(e.key) && !typesText(e.target)) {
        const p = this.starterPoses.byDigit(Number(e.key));
        if (p) { e.preventDefault(); this.applyStarter(p); }
      }
    });
    // Leaving or hiding the page saves at once: a crashed tab loses at most the last few hundred ms.
    // IndexedDB writes land asynchronously, so a synchronous copy goes to localStorage first
    // (state/unload-backup.ts): a reload right after a stroke no longer loses it.
    document.addEventListener('visibilitychange', () => {
      if (document.visibilityState === 'hidden') { this.copyForUnload(); void this.saveNow(); }
      else void this.checkOtherTabs();
    });
    window.addEventListener('pagehide', () => { this.copyForUnload(); void this.saveNow(); void this.timeline.flushPrefs(); });
    this.renderLibrary();
  }

  private fillCanvasSelect(): void {
    const select = $('canvas-select') as HTMLSelectElement;
    select.replaceChildren(...this.main.setup.canvases.map((c) => new Option(c.label || c.id, c.id)));
  }

  private refreshControls(): void {
    this.gazePad?.refresh();
    ($('undo') as HTMLButtonElement).disabled = !this.history.canUndo && !this.pendingLibraryUndo;
    ($('redo') as HTMLButtonElement).disabled = !this.history.canRedo;
    ($('canvas-select') as HTMLSelectElement).value = this.selected;
    ($('collisions-all') as HTMLInputElement).checked = this.doc.collisions;
    ($('limits-all') as HTMLInputElement).checked = this.doc.limits;
    const s = this.doc.canvases[this.selected];
    const c = this.canvas(this.main, this.selected);
    if (s && c) {
      for (const axis of ['dx', 'dy'] as const) {
        // each axis up to four times its setup's d (or the d it has, when larger: a loaded pose)
        const max = Math.max(4 * c[axis], s[axis]) || 0.02;
        const input = $(axis) as HTMLInputElement;
        input.max = String(max);
        input.step = String(max / 400);
        input.value = String(s[axis]);
      }
      ($('z-mode') as HTMLSelectElement).value = s.z;
      // Off for all canvases, a canvas's own box has no effect: shown unavailable, and why.
      const col = $('collisions') as HTMLInputElement;
      col.checked = s.collisions;
      col.disabled = !this.doc.collisions;
      col.parentElement!.title = this.doc.collisions ? 'Stop this canvas\'s joints at the eyes, the teeth and the skin (its colliders)' : 'Collisions are off for all canvases (All canvases: Collisions)';
      const lim = $('limits') as HTMLInputElement;
      lim.checked = s.limits;
      // A canvas whose setup has no <limit> has nothing to switch.
      lim.disabled = !c.limit || !this.doc.limits;
      lim.parentElement!.title = !c.limit ? 'This canvas\'s setup has no limit (set one in Setup)' : !this.doc.limits ? 'Limits are off for all canvases (All canvases: Limits)' : 'Hold this canvas\'s joints within its setup\'s limit (how far each may move from rest)';
      ($('clear-canvas') as HTMLButtonElement).disabled = !s.editPoints;
    }
    ($('dx-all') as HTMLInputElement).value = String(this.doc.dScale.x);
    ($('dy-all') as HTMLInputElement).value = String(this.doc.dScale.y);
    this.refreshOutputs();
    this.drawing.invalidate();
  }

  private refreshOutputs(): void {
    const s = this.doc.canvases[this.selected];
    if (s) {
      $('dx-out').textContent = formatLength(s.dx);
      $('dy-out').textContent = formatLength(s.dy);
    }
    $('dx-all-out').textContent = `× ${this.doc.dScale.x.toFixed(2)}`;
    $('dy-all-out').textContent = `× ${this.doc.dScale.y.toFixed(2)}`;
  }

  private renderLibrary(): void {
    const list = $('library');
    list.replaceChildren();
    this.timeline?.render(); // (+ my poses exports only with a pose in the library)
    if (this.library.length === 0) {
      const li = document.createElement('li');
      li.className = 'empty';
      li.textContent = 'No saved poses yet.';
      list.append(li);
      return;
    }
    for (const entry of this.library) {
      const li = document.createElement('li');
      li.dataset.pose = entry.name;
      li.dataset.id = entry.id;
      const img = document.createElement('img');
      img.src = entry.thumbnail;
      img.alt = '';
      const name = document.createElement('span');
      name.className = 'pose-name';
      name.textContent = entry.name;
      name.title = entry.name;
      const mk = (label: string, title: string, fn: () => void) => {
        const b = document.createElement('button');
        b.type = 'button';
        b.textContent = label;
        b.title = title;
        b.setAttribute('aria-label', `${title}: ${entry.name}`);
        b.addEventListener('click', fn);
        return b;
      };
      li.append(img, name,
        mk('Apply', 'Apply pose', () => this.applyEntry(entry)),
        mk('Rename', 'Rename pose', () => this.renameInline(entry, li, name)),
        mk('⤓', 'Download pose', () => this.download(entry.pose, entry.name)),
        mk('✕', 'Delete pose', () => this.deleteEntry(entry)));
      list.append(li);
    }
  }

  /** A pose's button in the library list, by its title's first word (Apply, Rename, Download, Delete). */
  private libraryButton(entry: LibraryEntry, action: string): HTMLButtonElement | null {
    const li = [...$('library').children].find((el) => (el as HTMLElement).dataset.id === entry.id);
    return li ? [...li.querySelectorAll('button')].find((b) => b.title.startsWith(action)) ?? null : null;
  }

  private renameInline(entry: LibraryEntry, li: HTMLElement, name: HTMLElement): void {
    const input = document.createElement('input');
    input.type = 'text';
    input.value = entry.name;
    input.maxLength = POSE_NAME_MAX;
    input.setAttribute('aria-label', `New name for ${entry.name}`);
    let done = false;
    const finish = (keep: boolean) => {
      if (done) return;
      done = true;
      const typedName = poseName(input.value);
      const v = typedName && this.freeName(typedName, entry);
      if (keep && v) { entry.name = v; entry.pose = { ...entry.pose, name: v }; this.scheduleSave(); }
      const typed = document.activeElement === input; // (a blur elsewhere keeps that focus)
      this.renderLibrary();
      if (typed) this.libraryButton(entry, 'Rename')?.focus();
    };
    // (preventDefault: the Enter must not go on to press the Rename button the focus returns to)
    input.addEventListener('keydown', (e) => { if (e.key === 'Enter') { e.preventDefault(); finish(true); } else if (e.key === 'Escape') { e.preventDefault(); finish(false); } });
    input.addEventListener('blur', () => finish(true));
    li.replaceChild(input, name);
    input.focus();
    input.select();
  }

  // ---- setup wizard hooks (ui/setup-wizard.ts) --------------------------------------------------

  /** Called after the main character or the selected canvas changed. */
  onChange: (() => void) | null = null;
  /** Extra objects drawn in the 3D face view (joint markers); called on each redraw of it. */
  faceExtras: (() => THREE.Object3D[]) | null = null;

  get mainCharacter(): Character { return this.main; }
  get selectedCanvas(): string { return this.selected; }
  get faceViewCamera(): THREE.PerspectiveCamera { return this.faceCamera; }
  invalidateFace(): void { this.faceDirty = true; }
  invalidateDrawing(): void { this.drawing.invalidate(); }
  drawingView(): { x: number; y: number; width: number; height: number; zoom: number; following: boolean } {
    return { ...this.drawing.viewRect, zoom: this.drawing.zoom, following: this.drawing.focused };
  }

  /** The wizard places canvases on the whole drawing window: zoom is off while it is open. */
  lockDrawingView(locked: boolean): void {
    this.drawing.lockedView = locked;
    ($('zoom-canvas') as HTMLButtonElement).disabled = locked;
  }
  selectCanvas(id: string): void { this.select(id); }

  /** Adds an imported character, by default as the main one; the strokes stay (they are normalised). */
  addCharacter(ch: Character, makeMain = true): void {
    if (makeMain) {
      // Canvas settings are kept per canvas id (d in proportion to the setups', see useCharacter);
      // a canvas with no stroke yet takes the imported setup's own z and collisions.
      for (const c of ch.setup.canvases) {
        const s = this.doc.canvases[c.id];
        if (s && !s.editPoints) Object.assign(s, { z: c.z, collisions: c.collisions });
      }
    }
    this.entries.push(ch.entry);
    this.characters.set(ch.entry.name, ch);
    ($('character') as HTMLSelectElement).append(new Option(ch.entry.name, ch.entry.name));
    this.useCharacter(makeMain ? ch : this.main); // rebuilds the retargeting tiles either way
    if (makeMain) this.scheduleSave();
  }

  /**
   * The wizard is about to change the main setup in place while a canvas is dragged: the undo
   * step made on release must go back to the setup from before the drag.
   */
  beginSetupEdit(): void {
    this.pendingSetup ??= structuredClone(this.main.setup);
  }

  /**
   * Gives the main character another setup (wizard edits, a loaded XML). The face camera stays
   * where the user put it; canvases whose defaults changed take the new d, z and collisions, and
   * canvases whose joint count changed lose their stroke. Throws, changing nothing, when the
   * character lacks joints the setup names. Records one undo step unless `record` is false (undo
   * and redo restoring a setup).
   */
  replaceSetup(setup: Setup, record = true): Character {
    const old = this.main;
    const before: HistoryState = { doc: cloneDoc(this.doc), character: old.entry.name, setup: this.pendingSetup ?? structuredClone(old.setup) };
    applyRest(old);
    let ch: Character;
    try {
      ch = buildCharacter(old.entry, old.root, setup, old.surfaces);
    } catch (e) {
      applyPositions(old, old.solver.positions);
      throw e;
    }
    this.pendingSetup = null;
    const prevCanvases = new Map(old.setup.canvases.map((c) => [c.id, c]));
    for (const c of setup.canvases) {
      const s = this.doc.canvases[c.id];
      const prev = prevCanvases.get(c.id);
      if (!s || !prev) continue;
      if (prev.dx !== c.dx || prev.dy !== c.dy) { s.dx = c.dx; s.dy = c.dy; }
      if (prev.z !== c.z) s.z = c.z;
      if (prev.collisions !== c.collisions) s.collisions = c.collisions;
      if (prev.jointNames.length !== c.jointNames.length && s.editPoints) s.editPoints = null;
    }
    this.characters.set(ch.entry.name, ch);
    const position = this.faceCamera.position.clone();
    const target = this.controls.target.clone();
    this.useCharacter(ch);
    this.faceCamera.position.copy(position);
    this.controls.target.copy(target);
    this.controls.update();
    if (record && JSON.stringify(before.setup) !== JSON.stringify(ch.setup)) this.history.push({ ...before, poseDrawn: this.poseDrawn });
    this.refreshControls();
    this.scheduleSave();
    return ch;
  }

  // ---- timeline (ui/timeline.ts) ----------------------------------------------------------------

  /** The timeline's sample on show, while the doc still holds it: re-sampled per character. */
  private shownSample: { doc: string; sampleFor: (neutral: NeutralCanvas) => Pose | null; poses: Map<string, Pose | null> } | null = null;
  private readonly neutralTables = new WeakMap<Character, NeutralTable>();

  private docKey(): string {
    return JSON.stringify([this.doc.canvases, this.doc.dScale, this.doc.gaze ?? null]);
  }

  /** A character's neutral canvases at its setup's d: what a key without that canvas means for it. */
  private neutralOfCharacter(ch: Character): NeutralCanvas {
    let table = this.neutralTables.get(ch);
    if (!table) {
      table = new Map();
      for (const c of ch.setup.canvases) {
        const ep = ch.solver.neutralEditPoints(c.id, [c.dx, c.dy]);
        const editPoints: [number, number][] = [];
        for (let i = 0; i < ep.length; i += 2) editPoints.push([ep[i] / c.width, ep[i + 1] / c.height]);
        table.set(c.id, { editPoints, d: [c.dx, c.dy], setupD: [c.dx, c.dy], z: c.z, neutral: editPoints.map(([u, v]) => [u, v] as [number, number]) });
      }
      this.neutralTables.set(ch, table);
    }
    return neutralOf(table);
  }

  /**
   * The timeline's pose at the shown time sampled for a retargeting character of the same rig
   * (its own neutral canvases), or null: nothing shown, the doc edited since, or another rig.
   */
  private sampleForCharacter(ch: Character): Pose | null {
    const shown = this.shownSample;
    if (!shown || this.live.size || shown.doc !== this.docKey()) return null;
    if (!shown.poses.has(ch.entry.name)) {
      let pose: Pose | null = null;
      const sameRig = ch.setup.canvases.every((c) => { const m = this.canvas(this.main, c.id); return !m || sameJointNames(m.jointNames, c.jointNames); });
      if (sameRig) {
        try { pose = shown.sampleFor(this.neutralOfCharacter(ch)); } catch { pose = null; /* keys that do not fit this character: the doc's strokes */ }
      }
      shown.poses.set(ch.entry.name, pose);
    }
    return shown.poses.get(ch.entry.name) ?? null;
  }

  /** GLB bytes of characters imported from a file, by name (they have no URL to re-read for export). */
  readonly modelBytes = new Map<string, Uint8Array>();

  private timelineHost(): TimelineHost {
    // eslint-disable-next-line @typescript-eslint/no-this-alias -- the host reads live app state
    const app = this;
    return {
      get setup() { return app.main.setup; },
      get characterName() { return app.main.entry.name; },
      messages: this.messages,
      animation: () => (this.doc.animation ??= emptyAnimation()),
      editAnimation: (fn) => this.edit((d) => fn(d.animation ??= emptyAnimation())),
      currentPose: (name) => this.getPose(name),
      appliedPoseName: () => this.appliedPoseName(),
      showOnionGaze: (prev, next) => this.gazePad.showGhosts(prev, next),
      drawingView: () => this.drawing.viewRect,
      mouthShapes: () => this.mouthShapes(),
      showPose: (pose, sampleFor) => {
        this.endNudge(); // (keyboard nudges waiting to be one undo step are one now: the playhead may show its pose)
        if (this.live.size || this.drawing.drawing || this.pending) return false;
        applyPoseToDoc(this.doc, this.main.setup, pose);
        this.poseDrawn = false;
        this.shownSample = sampleFor ? { doc: this.docKey(), sampleFor, poses: new Map() } : null;
        this.syncAll();
        this.refreshControls();
        // What the playhead shows is what a reload shows (a drawing it replaced must not come back
        // then, without its undo step); while playing, the save waits for the last frame. A video
        // export shows frames and puts the face back after (holdFace), which saves.
        if (!this.timeline.exportingVideo) this.scheduleSave();
        return true;
      },
      poseEditedSinceShown: () => this.poseDrawn,
      librarySize: () => this.library.length,
      undo: () => this.undo(),
      keepUndoable: (playheadSec) => this.history.push({ doc: this.doc, character: this.main.entry.name, setup: this.main.setup, poseDrawn: true, playheadSec }),
      canShowPose: () => { this.endNudge(); return !(this.live.size || this.drawing.drawing || this.pending); },
      holdFace: () => {
        const { canvases, gaze, dScale } = cloneDoc(this.doc);
        const drawn = this.poseDrawn;
        return () => {
          Object.assign(this.doc, { canvases, gaze, dScale });
          this.poseDrawn = drawn;
          this.syncAll();
          this.refreshControls();
          this.scheduleSave();
        };
      },
      neutral: () => this.neutralOfCharacter(this.main),
      fitPose: (pose) => transferPose(pose, this.main.solver),
      keyPose: (pose) => this.keyPose(pose),
      readCapture: (text, fileName, fps, options) => this.readCapture(text, fileName, fps, options),
      writeCapture: (animation) => this.writeCapture(animation),
      videoRenderer: (cast) => {
        // The 3D view as the user framed it (orbit, zoom), without the wizard's joint markers, at a
        // video's size; or the whole cast side by side, each seen from the 3D view's direction.
        if (!cast) {
          const view = $('face-view').getBoundingClientRect();
          const { width, height } = fitVideoSize(view.width, view.height);
          const grabber = this.stage.grabber(width, height, 0xf1efea);
          const camera = this.faceCamera.clone();
          camera.aspect = width / height;
          camera.updateProjectionMatrix();
          const ch = this.main;
          return { canvas: grabber.canvas, draw: () => { grabber.grab([ch.root], camera); }, dispose: () => grabber.dispose() };
        }
        const characters = [this.main, ...this.targets];
        const layout = layoutCast(characters.length);
        const grabber = this.stage.grabber(layout.width, layout.height, 0xf1efea);
        const from = this.faceCamera.position.clone().sub(this.controls.target).normalize();
        const tiles: GrabTile[] = characters.map((ch, i) => {
          const camera = new THREE.PerspectiveCamera(26, layout.tiles[i].width / layout.tiles[i].height, 0.01, 100);
          const center = frameFace(camera, ch.faceBox, 2.4);
          const dist = camera.position.distanceTo(center);
          camera.position.copy(center).addScaledVector(from, dist);
          camera.up.copy(this.faceCamera.up);
          camera.lookAt(center);
          return { ...layout.tiles[i], objects: [ch.root], camera, label: ch.entry.name };
        });
        return {
          canvas: grabber.canvas,
          draw: () => { this.flushTargets(); grabber.grabTiles(tiles); },
          dispose: () => grabber.dispose(),
        };
      },
      exportGlb: async (animation, blendshapes) => {
        const ch = this.main;
        const s = ch.solver;
        const doc = this.doc;
        // Sampled on the main solver with the doc's collision and limit switches, so the clip shows what the app shows.
        const solver = {
          setup: s.setup, jointNames: s.jointNames, positions: s.positions, restPositions: s.restPositions, faceSize: s.faceSize,
          loadPose: s.loadPose, solve: s.solve, neutralEditPoints: s.neutralEditPoints, getCanvasOptions: s.getCanvasOptions,
          reset: () => {
            s.reset();
            for (const c of ch.setup.canvases) {
              const st = doc.canvases[c.id];
              if (st) s.setCanvasOptions(c.id, { collisions: st.collisions && doc.collisions, limits: st.limits && doc.limits });
            }
          },
        };
        const m = ch.entry.model;
        const base = /^[a-z]+:/i.test(m) ? location.href : m.startsWith('assets/') || m.startsWith('dev/') ? new URL('/', location.href).href : new URL(this.charactersUrl, location.href).href;
        const source = { url: new URL(m, base).href, bytes: this.modelBytes.get(ch.entry.name) };
        const current = this.getPose('current');
        try {
          // The pose library's or the starter poses as morph targets: each fitted to this rig as
          // applying it would, and solved alone (a mouth shape: the lips and jaw only).
          let shapes: ShapePose[] | undefined;
          if ((blendshapes === 'library' || blendshapes === 'starters' || blendshapes === 'arkitShapes') && !ch.setup.skinPoints) { // (a blendshape head: refused by the export)
            const named = blendshapes === 'library'
              ? this.library.map((e) => ({ ...e.pose, name: e.name }))
              : blendshapes === 'starters' ? this.starterPoses.poses.map((p) => ({ ...p.pose, name: p.id })) : this.arkitPoses(ch);
            shapes = solvePoseSet(solver, named, (p) => transferPose(p, s).pose);
          }
          // No keys: the character as posed now (what `solve --out` writes for this pose), or at rest with the shapes.
          if (animation.keys.length === 0) return await exportPosedGlb(source, ch.setup, s, current, blendshapes, shapes);
          return await exportAnimatedGlb(source, ch.setup, solver, { ...animation, keys: animation.keys }, current, { blendshapes, shapes });
        } finally {
          // The samples went through the main solver: put the doc's pose back on it.
          for (const c of ch.setup.canvases) s.setCanvasOptions(c.id, { dx: c.dx, dy: c.dy });
          this.syncAll();
        }
      },
    };
  }

  // ---- test API helpers -----------------------------------------------------------------------

  canvasesInfo(): { id: string; label: string; rect: { x: number; y: number; width: number; height: number }; jointNames: string[] }[] {
    return this.main.setup.canvases.map((c) => ({ id: c.id, label: c.label, rect: this.drawing.pageRect(c), jointNames: [...c.jointNames] }));
  }

  private shown(name?: string): Character {
    if (name === undefined || name === this.main.entry.name) return this.main;
    const t = this.targets.find((c) => c.entry.name === name);
    if (!t) throw new SketchExpressError(`unknown character "${name}"; shown are ${[this.main, ...this.targets].map((c) => `"${c.entry.name}"`).join(', ')}`);
    return t;
  }

  /** Morph weights a head posed by blendshapes has now, by shape name (only the fitted shapes); {} for a bone rig. */
  blendshapeWeights(name?: string): Record<string, number> {
    const ch = this.shown(name);
    this.flushTargets();
    const out: Record<string, number> = {};
    const d = ch.blendshapes?.driver;
    if (!d) return out;
    applyPositions(ch, ch.solver.positions); // the weights of the latest solve, even before the next frame
    for (const n of d.fitted) out[n] = d.weights[d.shapes.indexOf(n)];
    return out;
  }

  /** How far each eye joint of a character without eye shapes is turned from rest now, in degrees ({} without). */
  eyeTurns(name?: string): Record<string, number> {
    const ch = this.shown(name);
    this.flushTargets();
    const out: Record<string, number> = {};
    for (const { bone, rest } of ch.eyeBones) out[gltfName(bone)] = (bone.quaternion.angleTo(rest) * 180) / Math.PI;
    return out;
  }

  /** The eye blendshape weights a character shows now, by shape (the highest over its meshes); {} when it has none. */
  gazeWeights(name?: string): Record<string, number> {
    const ch = this.shown(name);
    this.flushTargets();
    const out: Record<string, number> = {};
    for (const { mesh, map, attach } of ch.gaze) {
      if (attach) { for (const i of map) out[GAZE_SHAPES[i]] ??= 0; continue; } // never looked away yet
      const dict = Object.entries(mesh.morphTargetDictionary ?? {});
      for (const [n, t] of dict) if (map[t] >= 0) out[n] = Math.max(out[n] ?? 0, mesh.morphTargetInfluences![t]);
    }
    return out;
  }

  jointPositions(name?: string): Record<string, [number, number, number]> {
    const ch = this.shown(name);
    this.flushTargets();
    const out: Record<string, [number, number, number]> = {};
    const p = ch.solver.positions;
    ch.solver.jointNames.forEach((j, i) => { out[j] = [p[3 * i], p[3 * i + 1], p[3 * i + 2]]; });
    return out;
  }

  get mainName(): string { return this.main.entry.name; }

  /** Which joints the last solve stopped at a collision, and the solver's warnings. */
  diagnostics(): { collided: string[]; limited: string[]; held: Record<string, HeldPoint[]>; warnings: string[] } {
    const s = this.main.solver;
    const held: Record<string, HeldPoint[]> = {};
    for (const c of this.main.setup.canvases) {
      const h = this.heldPoints(c.id);
      if (h.length) held[c.id] = h;
    }
    return { collided: s.jointNames.filter((_, i) => s.collided[i]), limited: s.jointNames.filter((_, i) => s.limited[i]), held, warnings: [...s.warnings] };
  }
}

/** One line about a session: its character, poses, keys and when it was saved. */
function describeSession(s: Session): string {
  const poses = s.library.length;
  const keys = s.doc.animation?.keys.length ?? 0;
  const drawn = Object.values(s.doc.canvases).filter((c) => c.editPoints).length;
  const saved = Number.isFinite(s.savedAt) ? `, saved ${new Date(s.savedAt).toLocaleString()}` : '';
  return `${s.character}: ${drawn} canvas${drawn === 1 ? '' : 'es'} drawn, ${poses} pose${poses === 1 ? '' : 's'} in the library, ${keys} key${keys === 1 ? '' : 's'}${saved}.`;
}

/**
 * Reads a stored session (in place); throws a readable message when it is not one. With
 * `dropped`, a damaged part (a canvas, a library pose, …) is left out or reset instead and said
 * there, so one bad value does not cost the rest of the work; what cannot be repaired (not an
 * object, another version, no strokes) still throws.
 */
function checkSession(raw: unknown, dropped?: string[]): Session {
  if (!raw || typeof raw !== 'object') throw new Error('not an object');
  const s = raw as Session;
  if (s.version !== 1) throw new Error(`unknown version ${JSON.stringify(s.version)}`);
  s.doc = checkDoc(s.doc, dropped);
  if (!Array.isArray(s.library)) {
    if (!dropped) throw new Error('the pose library is not a list');
    s.library = [];
    dropped.push('the pose library is not a list');
  }
  const library: LibraryEntry[] = [];
  s.library.forEach((e, i) => {
    try {
      if (!e || typeof e.name !== 'string' || typeof e.id !== 'string') throw new Error(`pose library entry ${i} is damaged`);
      library.push({ ...e, pose: parsePose(e.pose, `library pose "${e.name}"`), thumbnail: typeof e.thumbnail === 'string' ? e.thumbnail : '' });
    } catch (err) {
      if (!dropped) throw err;
      dropped.push(describe(err));
    }
  });
  s.library = library;
  s.mirror = !!s.mirror;
  s.showJoints = !!s.showJoints;
  s.selected = typeof s.selected === 'string' ? s.selected : '';
  // A damaged view is dropped (the whole drawing window shows), never an error.
  const v = s.view;
  if (v !== undefined) {
    const ok = !!v && typeof v === 'object' && (['x', 'y', 'width', 'height'] as const).every((k) => Number.isFinite(v[k])) && v.width > 0;
    if (ok) v.following = !!v.following; else delete s.view;
  }
  return s;
}

export /**
 * The doc's d is the main character's (model units). Another character gets it in proportion to
 * its own setup's d for the canvas (`own` / `main`): the same for the cast (one setup), and the
 * right size for a head of another scale or rig (an imported head in decimetres, another d).
 */
function dRatio(own: number, main: number): number {
  return main > 0 ? own / main : 1;
}

function normalise(px: ArrayLike<number>, c: Canvas): number[] {
  const out = new Array<number>(px.length);
  for (let i = 0; i < px.length; i += 2) { out[i] = px[i] / c.width; out[i + 1] = px[i + 1] / c.height; }
  return out;
}

export function denormalise(n: ArrayLike<number>, c: Canvas): Float64Array {
  const out = new Float64Array(n.length);
  for (let i = 0; i < n.length; i += 2) { out[i] = n[i] * c.width; out[i + 1] = n[i + 1] * c.height; }
  return out;
}

/** Left ↔ right: u → 1 − u, and the order reversed so edit point 0 stays leftmost. */
export function mirrorNormalised(n: ArrayLike<number>): number[] {
  const k = n.length / 2;
  const out = new Array<number>(n.length);
  for (let i = 0; i < k; i++) { out[2 * i] = 1 - n[2 * (k - 1 - i)]; out[2 * i + 1] = n[2 * (k - 1 - i) + 1]; }
  return out;
}

/** The most characters of a pose name (the name fields' maxlength). */
const POSE_NAME_MAX = 60;

/** A pose name as the library keeps it: on one line (control characters and runs of spaces become one space), trimmed, at most POSE_NAME_MAX characters. */
function poseName(raw: string): string {
  // eslint-disable-next-line no-control-regex
  return [...raw.replace(/[\u0000-\u001f\u007f\s]+/g, ' ').trim()].slice(0, POSE_NAME_MAX).join('').trim();
}

function formatLength(m: number): string {
  return `${(m * 1000).toFixed(1)} mm`;
}

export function describe(e: unknown): string {
  return e instanceof Error ? e.message : String(e);
}

const debug = new URLSearchParams(location.search).has('debug');
function mark(what: string): void {
  if (debug) console.log(`${what}: ${performance.now().toFixed(0)} ms`);
}

function nextFrame(): Promise<void> {
  return new Promise((r) => requestAnimationFrame(() => r()));
}

/** What a doc poses the face with (strokes, their settings, gaze, d scale), as a string to compare. */
function serializeFace(doc: Doc): string {
  return JSON.stringify([doc.canvases, doc.gaze ?? null, doc.dScale]);
}

/** A session as text to compare (its time left out: the same work saved later is the same). */
function serializeSession(s: Session): string {
  return JSON.stringify({ ...s, savedAt: 0 });
}

/** Whether checkSession reads a stored session. */
function readable(raw: unknown): boolean {
  return unreadable(raw) === null;
}

/** Why checkSession refuses a stored session, or null when it reads it. */
function unreadable(raw: unknown): string | null {
  try { checkSession(raw); return null; } catch (e) { return describe(e); }
}

/** Two stored sessions (as read, unchecked) are the same work: equal but for when they were saved. */
function sameSession(a: unknown, b: unknown): boolean {
  const text = (v: unknown) => JSON.stringify(v && typeof v === 'object' ? { ...v, savedAt: 0 } : v);
  return text(a) === text(b);
}

/** Whether two setups have the same canvases with the same joints (the bundled cast's do): strokes mean the same on both. */
function sameCanvases(a: Setup, b: Setup): boolean {
  if (a === b) return true;
  if (a.canvases.length !== b.canvases.length) return false;
  return a.canvases.every((c) => sameJointNames(b.canvases.find((k) => k.id === c.id)?.jointNames, c.jointNames));
}

/** Whether two canvases list the same joints in the same order (`a` absent: no). */
function sameJointNames(a: readonly string[] | undefined, b: readonly string[]): boolean {
  return !!a && a.length === b.length && a.every((n, i) => n === b[i]);
}
