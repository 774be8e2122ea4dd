import * as THREE from 'three';
import {
  CANVAS_DEFAULTS, faceBox, findMissingJoints, MIN_SHARED_SHAPES, mirrorCanvas, mirrorJointName, parseSetup, serializeSetup, SketchExpressError, suggestSetup, Z_MODES,
  type Canvas, type JointLimit, type RigJoint, type Setup, type ZMode,
} from '@sketch-express/core';
import { describeRig, gltfName, MAX_IMPORT_BYTES, meshName, PART_SEPARATOR } from '@sketch-express/three';
import type { App } from '../app.ts';
import { applyPositions, applyRest, buildCharacter, type Character } from '../three/character.ts';
import { packGltf } from '../three/pack-gltf.ts';
import { importModel, suggestFromBlendshapes } from '../three/import-model.ts';
import { arkitShapeCount, morphsOf } from '../three/mesh-blendshape-head.ts';
import { facialJointNames, JointMarkers } from '../three/joint-markers.ts';
import { CanvasFrames } from './canvas-frames.ts';
import { isAudioFile } from './audio-track.ts';
import { forgetImported, keepImported, listImported, readImportedBytes, type ImportedRecord } from '../state/imported-models.ts';
import { readValue } from '../state/storage.ts';
import { $, safeFileName, saveBlob } from './dom.ts';

/** How many missing joints a message names (the wizard's panel lists every one). */
const SHOWN_MISSING = 6;

interface Rig { joints: RigJoint[]; meshes: string[] }

const COLOR_SELECTED = 0xe0552b;
const COLOR_ASSIGNED = 0x2563eb;
const COLOR_FREE = 0x94a3b8;
/** A click on the face view shorter than this (CSS px of travel) picks a joint; longer is an orbit. */
const CLICK_SLOP_CSS = 5;
/** The largest d the wizard takes, mm (a face is ~100–250 mm across; 10× a canvas's usual d). */
const MAX_D_MM = 200;

/**
 * The setup wizard (paper §5): import a rigged face, review the auto-setup, create / rename /
 * delete / mirror canvases, place and size them on the drawing window, pick each canvas's joints
 * in 3D or from a searchable list and order them, set d, z mode and colliders, and save or load
 * the setup XML. Every edit is applied to the main character at once, so drawing previews it.
 */
export class SetupWizard {
  private open = false;
  private draft!: Setup;
  /** The character the draft was made for. */
  private owner: Character | null = null;
  private selected = '';
  private picking = true;
  private applying = false;
  private markers: JointMarkers | null = null;
  private readonly frames: CanvasFrames;
  private readonly rigs = new WeakMap<THREE.Object3D, Rig>();
  private readonly panel: HTMLElement;
  private readonly el: Record<string, HTMLElement> = {};
  private summary = '';
  private problems: string[] = [];
  /** Imported characters kept in IndexedDB, by name. */
  private readonly kept = new Map<string, ImportedRecord>();

  constructor(private readonly app: App) {
    this.panel = $('setup-panel');
    this.build();
    this.frames = new CanvasFrames($('drawing-window'), {
      setup: () => this.draft,
      selected: () => this.selected,
      select: (id) => this.select(id),
      changed: (c, live) => this.placed(c, live),
    });
    app.onChange = () => this.appChanged();
    app.faceExtras = () => {
      if (!this.open || !this.markers) return [];
      this.markers.update((n) => this.colorOf(n));
      return [this.markers.mesh];
    };
    this.bindFaceView();
    this.bindImport();
    void app.ready.then(() => this.restoreImported(), () => { /* start-up failed: reported */ });
  }

  get isOpen(): boolean { return this.open; }

  // ---- open / close -----------------------------------------------------------------------------

  show(summary = ''): void {
    if (!this.app.mainCharacter) return; // still starting
    this.open = true;
    this.summary = summary;
    this.panel.hidden = false;
    this.app.messages.dockIn(this.el.messages);
    $('app').classList.add('setup-mode');
    $('setup-button').setAttribute('aria-pressed', 'true');
    this.adopt(this.app.mainCharacter);
    this.app.lockDrawingView(true);
    this.frames.show(true);
    this.render();
    this.app.invalidateFace();
    window.dispatchEvent(new Event('resize')); // the side column changed: views re-layout
  }

  hide(): void {
    this.open = false;
    this.panel.hidden = true;
    this.app.messages.dockIn(null);
    $('app').classList.remove('setup-mode');
    $('setup-button').setAttribute('aria-pressed', 'false');
    this.frames.show(false);
    this.app.lockDrawingView(false);
    this.app.invalidateFace();
    window.dispatchEvent(new Event('resize'));
  }

  /** Takes the main character's setup as the draft and its joints as markers. */
  private adopt(ch: Character): void {
    this.owner = ch;
    this.draft = structuredClone(ch.setup);
    this.problems = [];
    if (!this.draft.canvases.some((c) => c.id === this.selected)) this.selected = this.app.selectedCanvas || this.draft.canvases[0]?.id || '';
    this.markers?.dispose();
    this.markers = ch.blendshapes ? this.skinPointMarkers(ch) : new JointMarkers(ch.root, facialJointNames(this.rigOf(ch).joints));
  }

  // ---- skin points (a head posed by blendshapes has no joints to pick: points of its skin) -----

  /** Markers at the draft's skin points, at rest. */
  private skinPointMarkers(ch: Character): JointMarkers {
    const points = new Map<string, THREE.Vector3>();
    const P = ch.blendshapes!.head.positions;
    for (const [name, v] of Object.entries(this.draft.skinPoints ?? {})) {
      if (3 * v + 2 < P.length) points.set(name, new THREE.Vector3(P[3 * v], P[3 * v + 1], P[3 * v + 2]));
    }
    return new JointMarkers(ch.root, [...points.keys()], points);
  }

  /**
   * The twin of a skin point: by its name's side marker when it has one and the twin exists
   * (lips.L → lips.R), else the vertex nearest its mirror image across the face's centre line,
   * as an existing skin point or a new `skin.<vertex>` (null: on the centre line itself).
   */
  private mirrorSkinPoint(name: string): string | null {
    const points = (this.draft.skinPoints ??= {});
    const byName = mirrorJointName(name);
    if (byName && byName in points) return byName;
    const head = this.owner!.blendshapes!.head;
    const P = head.positions;
    const box = faceBox(head);
    const cx = (box.min[0] + box.max[0]) / 2;
    const v = points[name];
    const x = 2 * cx - P[3 * v], y = P[3 * v + 1], z = P[3 * v + 2];
    let best = v;
    let bestD = Infinity;
    for (let i = 0; i < P.length / 3; i++) {
      const d = (P[3 * i] - x) ** 2 + (P[3 * i + 1] - y) ** 2 + (P[3 * i + 2] - z) ** 2;
      if (d < bestD) [bestD, best] = [d, i];
    }
    if (best === v) return null;
    const twin = Object.keys(points).find((n) => points[n] === best) ?? `skin.${best}`;
    points[twin] = best;
    return twin;
  }

  /**
   * A click on the skin of a head posed by blendshapes: the nearest vertex of the hit triangle
   * becomes a skin point (`skin.<vertex>`) of the selected canvas, or leaves it if it is one.
   */
  private pickSkinPoint(clientX: number, clientY: number, rect: DOMRect): boolean {
    const ch = this.owner;
    if (!ch?.blendshapes) return false;
    const ndc = new THREE.Vector2(((clientX - rect.left) / rect.width) * 2 - 1, -((clientY - rect.top) / rect.height) * 2 + 1);
    const ray = new THREE.Raycaster();
    ray.setFromCamera(ndc, this.app.faceViewCamera);
    const hit = ray.intersectObjects(ch.skinMeshes, false)[0];
    if (!hit?.face) return false;
    const mesh = hit.object as THREE.Mesh;
    let offset = 0;
    for (const m of ch.skinMeshes) {
      if (m === mesh) break;
      offset += m.geometry.getAttribute('position').count;
    }
    const P = ch.blendshapes.head.positions;
    const d = (i: number) => Math.hypot(P[3 * (offset + i)] - hit.point.x, P[3 * (offset + i) + 1] - hit.point.y, P[3 * (offset + i) + 2] - hit.point.z);
    const local = [hit.face.a, hit.face.b, hit.face.c].reduce((a, b) => (d(b) < d(a) ? b : a));
    const vertex = offset + local;
    const points = (this.draft.skinPoints ??= {});
    const name = Object.keys(points).find((n) => points[n] === vertex) ?? `skin.${vertex}`;
    points[name] = vertex;
    this.toggleJoint(name);
    return true;
  }

  private appChanged(): void {
    if (this.applying) return;
    const ch = this.app.mainCharacter;
    if (ch !== this.owner) {
      // The same character rebuilt outside the wizard (undo or redo of a setup edit): an
      // imported model keeps that setup for the next visit too.
      if (this.owner && ch.entry.name === this.owner.entry.name) this.keepSetup(ch);
      if (this.open) this.adopt(ch);
    }
    const id = this.app.selectedCanvas;
    if (id && id !== this.selected && this.draft?.canvases.some((c) => c.id === id)) this.selected = id;
    if (this.open) this.render();
  }

  /** The rig as the auto-setup sees it, read once per model at rest. */
  private rigOf(ch: Character): Rig {
    let rig = this.rigs.get(ch.root);
    if (!rig) {
      applyRest(ch);
      const d = describeRig(ch.root);
      applyPositions(ch, ch.solver.positions);
      rig = { joints: d.joints, meshes: [...new Set(d.meshes)] };
      this.rigs.set(ch.root, rig);
    }
    return rig;
  }

  // ---- edits ------------------------------------------------------------------------------------

  private canvas(id = this.selected): Canvas | undefined {
    return this.draft.canvases.find((c) => c.id === id);
  }

  private select(id: string): void {
    this.selected = id;
    if (this.owner?.setup.canvases.some((c) => c.id === id)) this.app.selectCanvas(id);
    this.render();
    this.app.invalidateFace();
  }

  /** Applies the draft to the main character (canvases without joints wait in the draft). */
  apply(): boolean {
    const setup = structuredClone(this.draft);
    setup.canvases = setup.canvases.filter((c) => c.jointNames.length > 0);
    if (setup.skinPoints) {
      // Only the skin points some canvas uses go into the setup (a removed one stays pickable in the draft).
      const used = new Set(setup.canvases.flatMap((c) => c.jointNames));
      setup.skinPoints = Object.fromEntries(Object.entries(setup.skinPoints).filter(([n]) => used.has(n)));
    }
    const ids = new Set(setup.canvases.map((c) => c.id));
    for (const c of setup.canvases) {
      if (c.mirror && !ids.has(c.mirror)) c.mirror = null;
      // (the draft keeps a reference to a canvas still without joints: it holds once that one has some)
      if (c.stopAt && !ids.has(c.stopAt)) c.stopAt = null;
    }
    if (setup.canvases.length === 0) {
      this.problems = ['A setup needs at least one canvas with a joint; pick some joints.'];
      this.render();
      return false;
    }
    this.applying = true;
    try {
      this.owner = this.app.replaceSetup(setup);
      this.keepSetup(this.owner);
      this.problems = [];
      if (ids.has(this.selected)) this.app.selectCanvas(this.selected);
      if (this.owner.blendshapes) {
        // skin points come and go with the draft: their markers too
        this.markers?.dispose();
        this.markers = this.skinPointMarkers(this.owner);
      }
      return true;
    } catch (e) {
      this.problems = [describe(e)];
      this.app.messages.error(`The setup could not be applied: ${describe(e)}`);
      return false;
    } finally {
      this.applying = false;
      this.render();
      this.app.invalidateFace();
    }
  }

  private newCanvas(): void {
    let n = this.draft.canvases.length + 1;
    while (this.canvas(`canvas${n}`)) n++;
    const { width: W, height: H } = this.draft.drawingWindow;
    const c: Canvas = {
      ...CANVAS_DEFAULTS, id: `canvas${n}`, label: `Canvas ${n}`,
      x: Math.round(W / 2 - 80), y: Math.round(H / 2 - 45), width: 160, height: 90,
      dx: this.defaultD(), dy: this.defaultD(), jointNames: [], colliders: [],
    };
    this.draft.canvases.push(c);
    this.select(c.id);
    this.frames.render();
    this.app.messages.info(`Added "${c.label}": pick its joints in 3D or from the list.`);
    (this.el.name as HTMLInputElement).focus();
  }

  private defaultD(): number {
    const ds = this.draft.canvases.map((c) => c.dx).filter((d) => d > 0).sort((a, b) => a - b);
    return ds.length ? ds[ds.length >> 1] : 0.005;
  }

  private deleteCanvas(): void {
    const c = this.canvas();
    if (!c || this.draft.canvases.length <= 1) return;
    const at = this.draft.canvases.indexOf(c);
    this.draft.canvases.splice(at, 1);
    for (const k of this.draft.canvases) {
      if (k.mirror === c.id) k.mirror = null;
      if (k.stopAt === c.id) k.stopAt = null;
    }
    this.selected = this.draft.canvases[Math.min(at, this.draft.canvases.length - 1)]?.id ?? '';
    if (this.apply()) this.app.messages.info(`Deleted canvas "${c.label || c.id}".`);
  }

  private mirror(): void {
    const c = this.canvas();
    if (!c || !this.owner) return;
    let twin: Canvas;
    try {
      if (this.owner.blendshapes) {
        const twins = new Map(c.jointNames.map((j) => [j, this.mirrorSkinPoint(j)])); // adds the new skin points
        twin = mirrorCanvas(c, this.draft, Object.keys(this.draft.skinPoints ?? {}), (j) => twins.get(j) ?? null);
      } else {
        twin = mirrorCanvas(c, this.draft, nodeNames(this.owner.root));
      }
    } catch (e) {
      this.app.messages.error(describe(e));
      return;
    }
    if (twin.id === c.id) twin.id = `${c.id}Mirror`;
    const existing = this.draft.canvases.findIndex((k) => k.id === twin.id || (c.mirror && k.id === c.mirror));
    if (existing >= 0) twin.id = this.draft.canvases[existing].id;
    const shared = twin.jointNames.filter((j) => c.jointNames.includes(j));
    if (shared.length) {
      this.app.messages.error(`Canvas "${c.label || c.id}" spans both sides or the centre (${shared.join(', ')} would be in both), so it has no mirror twin.`);
      return;
    }
    // A joint belongs to one canvas: the twin's joints leave wherever else they were.
    const taken = new Set(twin.jointNames);
    for (const k of this.draft.canvases) if (k !== c && k.id !== twin.id) k.jointNames = k.jointNames.filter((j) => !taken.has(j));
    c.mirror = twin.id;
    if (existing >= 0) this.draft.canvases[existing] = twin; else this.draft.canvases.splice(this.draft.canvases.indexOf(c) + 1, 0, twin);
    this.selected = twin.id;
    if (this.apply()) this.app.messages.info(`Mirrored "${c.label || c.id}" to "${twin.label || twin.id}"; "${twin.label || twin.id}" is now the canvas selected.`);
  }

  /** Adds a joint to the selected canvas (last), or removes it when it is there already. */
  toggleJoint(name: string): void {
    const c = this.canvas();
    if (!c) { this.app.messages.error('Select or create a canvas first.'); return; }
    if (c.jointNames.includes(name)) {
      c.jointNames = c.jointNames.filter((j) => j !== name);
    } else {
      const other = this.draft.canvases.find((k) => k.jointNames.includes(name));
      if (other) {
        other.jointNames = other.jointNames.filter((j) => j !== name);
        this.app.messages.info(`Moved "${name}" from "${other.label || other.id}" to "${c.label || c.id}".`);
      }
      c.jointNames.push(name);
    }
    this.apply();
  }

  private moveJoint(i: number, by: number): void {
    const c = this.canvas();
    if (!c || i + by < 0 || i + by >= c.jointNames.length) return;
    const j = c.jointNames;
    [j[i], j[i + by]] = [j[i + by], j[i]];
    this.apply();
    (this.el.joints.querySelectorAll<HTMLButtonElement>(by < 0 ? 'button.up' : 'button.down')[i + by])?.focus();
  }

  /** Edit points run left to right on the drawing window: from the character's right (−X) to its left. */
  private sortJoints(): void {
    const c = this.canvas();
    if (!c || !this.owner) return;
    const P = this.owner.blendshapes?.head.positions;
    const x = P
      ? new Map(Object.entries(this.draft.skinPoints ?? {}).map(([n, v]) => [n, P[3 * v]]))
      : new Map(this.rigOf(this.owner).joints.map((j) => [j.name, j.position[0]]));
    c.jointNames.sort((a, b) => (x.get(a) ?? 0) - (x.get(b) ?? 0));
    this.apply();
  }

  private placed(c: Canvas, live: boolean): void {
    // While dragging, move the live canvas too so the drawing window follows; the solver and the
    // picture are rebuilt on release.
    const shown = this.owner?.setup.canvases.find((k) => k.id === c.id);
    if (shown) {
      this.app.beginSetupEdit(); // the undo step on release goes back to before the drag
      Object.assign(shown, { x: c.x, y: c.y, width: c.width, height: c.height });
    }
    this.app.invalidateDrawing();
    this.renderFields();
    if (!live) this.apply();
  }

  /** Auto-setup again: from the facial joints when the model has them, else from its blendshapes. */
  proposeAgain(): void {
    if (!this.owner) return;
    try {
      const s = suggestSetup({ ...this.rigOf(this.owner), name: this.draft.name || `Auto-setup for ${this.owner.entry.name}` });
      this.draft = s.setup;
      this.selected = this.draft.canvases[0]?.id ?? '';
      this.summary = summarise(s.setup, s.skipped.length);
      this.apply();
    } catch (e) {
      if (this.owner.blendshapes) return this.proposeByBlendshapes();
      this.app.messages.error(`Auto-setup: ${describe(e)}`);
    }
  }

  /** Whether the character's skin has ARKit blendshapes to pose it with (a setup of skin points). */
  private canPoseByBlendshapes(ch: Character | null): boolean {
    return !!ch && (!!ch.blendshapes || ch.skinMeshes.every((m) => arkitShapeCount(morphsOf(m, ch.surfaces.morphs?.get(m))) >= MIN_SHARED_SHAPES));
  }

  /**
   * The bundled setup carried over to points of the character's skin (replacing the canvases): the
   * face then follows the strokes through its ARKit blendshapes — for a head without facial
   * bones, or by choice on one that has both (the cast: its eyes then close all the way).
   */
  proposeByBlendshapes(): void {
    const ch = this.owner;
    if (!ch) return;
    applyRest(ch);
    try {
      const b = suggestFromBlendshapes(ch.skinMeshes, this.app.blendshapeTemplate(), ch.entry.model, ch.skinMeshes.map((m) => (ch.blendshapes ? undefined : ch.surfaces.morphs?.get(m))));
      this.draft = b.setup;
      this.selected = this.draft.canvases[0]?.id ?? '';
      this.summary = `${b.setup.canvases.length} canvases on ${Object.keys(b.setup.skinPoints ?? {}).length} skin points: the face follows the strokes through its blendshapes.`;
    } catch (e) {
      this.app.messages.error(`Auto-setup by blendshapes: ${describe(e)}`);
      return;
    } finally {
      applyPositions(ch, ch.solver.positions);
    }
    this.apply();
  }

  // ---- import, save, load ----------------------------------------------------------------------

  async importFile(file: File): Promise<string> {
    if (file.size > MAX_IMPORT_BYTES) {
      // Refused before reading: a huge file must not stall the tab.
      const e = new SketchExpressError(`${file.name}: ${(file.size / 2 ** 20).toFixed(1)} MiB is over the ${MAX_IMPORT_BYTES / 2 ** 20} MiB limit for imported models`);
      this.importFailed(file.name, e);
      throw e;
    }
    return this.importBytes(new Uint8Array(await file.arrayBuffer()), file.name);
  }

  /**
   * Imports a model given as several files (a .gltf with its .bin and textures, picked or dropped
   * together; a folder's files): packed into one GLB first (three/pack-gltf.ts), then as one file.
   */
  async importFiles(files: File[]): Promise<string> {
    if (files.length === 1) return this.importFile(files[0]);
    const label = files.find((f) => /\.(gltf|glb)$/i.test(f.name))?.name ?? files.map((f) => f.name).join(', ');
    const total = files.reduce((n, f) => n + f.size, 0);
    if (total > MAX_IMPORT_BYTES) {
      const e = new SketchExpressError(`${label}: its ${files.length} files are ${(total / 2 ** 20).toFixed(1)} MiB, over the ${MAX_IMPORT_BYTES / 2 ** 20} MiB limit for imported models`);
      this.importFailed(label, e);
      throw e;
    }
    let packed;
    try {
      const given = await Promise.all(files.map(async (f) => ({ name: f.name, path: f.webkitRelativePath, bytes: new Uint8Array(await f.arrayBuffer()) })));
      packed = await packGltf(given);
    } catch (e) {
      this.importFailed(label, e);
      throw e;
    }
    return this.importBytes(packed.bytes, packed.fileName, packed.notes);
  }

  /** Imports a model; on failure shows why and leaves the session exactly as it was. */
  async importBytes(bytes: Uint8Array, fileName: string, notesBefore: string[] = []): Promise<string> {
    const reading = this.app.messages.info(`Reading ${fileName}…`);
    try {
      await this.app.ready; // a file dropped while the cast loads waits for it
      const model = await importModel(bytes, fileName, this.app.blendshapeTemplate());
      const taken = new Set([this.app.mainName, ...this.app.characterNames()]);
      const base = fileName.replace(/\.(glb|gltf)$/i, '') || 'Imported';
      let name = base;
      for (let i = 2; taken.has(name); i++) name = `${base} ${i}`;
      const ch = buildCharacter({ name, model: fileName, setup: '(auto-setup)', description: `Imported from ${fileName}` }, model.root, model.suggestion.setup);
      model.root.name = name;
      this.rigs.set(model.root, { joints: model.rig.joints, meshes: [...new Set(model.rig.meshes)] });
      // The timeline's GLB export re-reads a character's model; an imported one has no URL.
      (this.app as { modelBytes?: Map<string, Uint8Array> }).modelBytes?.set(name, bytes);
      this.app.addCharacter(ch);
      this.keep({ name, fileName, setup: serializeSetup(ch.setup), savedAt: Date.now() }, bytes);
      const summary = model.suggestion.kind === 'blendshapes'
        ? `${model.suggestion.setup.canvases.length} canvases of the bundled setup, on ${Object.keys(model.suggestion.setup.skinPoints ?? {}).length} skin points: no facial bones, so the face follows your strokes through its ARKit blendshapes.` +
          (model.suggestion.weak.length ? ` Weakest matches: ${model.suggestion.weak.slice(0, 4).join(', ')}${model.suggestion.weak.length > 4 ? ', …' : ''}.` : '')
        : summarise(model.suggestion.setup, model.suggestion.skipped.length);
      this.show(summary);
      const noted = [...notesBefore, ...model.notes];
      const notes = noted.length ? ` Note: ${noted.join('; ')}.` : '';
      reading();
      // (the failed imports before this one are over: their errors would push the new setup down)
      this.app.messages.dismiss(/^Could not import /);
      this.app.messages.info(`Imported ${fileName} as "${name}". ${summary} Review it, then press Done.${notes}`, undefined, 'model-file');
      return name;
    } catch (e) {
      reading();
      this.importFailed(fileName, e);
      throw e;
    }
  }

  // ---- imported models survive a reload (state/imported-models.ts) -----------------------------

  private storing: Promise<unknown> = Promise.resolve();

  private keep(record: ImportedRecord, bytes?: Uint8Array): void {
    this.kept.set(record.name, record);
    // One write at a time: each rewrites the index.
    this.storing = this.storing.then(() => keepImported(record, bytes)).then(
      (dropped) => { for (const n of dropped) this.kept.delete(n); },
      (e) => this.app.messages.error(`${record.fileName} could not be kept in this browser (${describe(e)}); import it again after a reload.`),
    );
  }

  /**
   * The largest d the fields take (mm of glTF's metres): MAX_D_MM, or twice the face's size when
   * that is larger — a rig built in centimetres reads a hundred times too large in metres, and its
   * right d must still be enterable.
   */
  private maxDmm(): number {
    const size = this.app.mainCharacter.solver.faceSize;
    return Math.max(MAX_D_MM, Math.ceil(2 * 1000 * (Number.isFinite(size) ? size : 0)));
  }

  private keepSetup(ch: Character): void {
    const r = this.kept.get(ch.entry.name);
    if (r) this.keep({ ...r, setup: serializeSetup(ch.setup) });
  }

  /** Re-imports the models kept from earlier visits, each with its last setup; the last main character comes back too. */
  private async restoreImported(): Promise<void> {
    let list: ImportedRecord[];
    try { list = await listImported(); } catch { return; /* no IndexedDB: the app said so at start */ }
    const taken = new Set([this.app.mainName, ...this.app.characterNames()]);
    const failed = new Set<string>();
    for (const r of list) {
      if (taken.has(r.name)) continue;
      try {
        const bytes = await readImportedBytes(r.name);
        if (!bytes) throw new SketchExpressError('its bytes are gone');
        const model = await importModel(bytes, r.fileName, this.app.blendshapeTemplate());
        const setup = parseSetup(r.setup, { fileName: `${r.name} setup` });
        const ch = buildCharacter({ name: r.name, model: r.fileName, setup: '(wizard)', description: `Imported from ${r.fileName}` }, model.root, setup);
        model.root.name = r.name;
        this.rigs.set(model.root, { joints: model.rig.joints, meshes: [...new Set(model.rig.meshes)] });
        (this.app as { modelBytes?: Map<string, Uint8Array> }).modelBytes?.set(r.name, bytes);
        this.app.addCharacter(ch, false);
        this.kept.set(r.name, r);
      } catch (e) {
        failed.add(r.name);
        this.app.messages.error(`The imported model "${r.name}" could not be restored (${describe(e)}); it was removed from this browser.`);
        void forgetImported(r.name).catch(() => {});
      }
    }
    try {
      const session = await readValue('session') as { character?: unknown } | undefined;
      const name = typeof session?.character === 'string' ? session.character : '';
      if (this.kept.has(name) && this.app.mainName !== name) await this.app.restoreCharacter(name);
      // a character neither bundled nor kept (its import was cleared with the site's data, or the
      // cast changed): the strokes are on the one the app started with, and that is said
      else if (name && name !== this.app.mainName && !failed.has(name) && !this.app.isBundled(name)) {
        this.app.messages.info(`The saved session was on "${name}", a character this browser no longer has (import its model again to get it back); its strokes are shown on ${this.app.mainName}.`);
      }
    } catch { /* the session stays on the character it started with */ }
  }

  /** A setup XML file read (Load XML… or dropped on the window): loaded and said, replacing earlier messages about setup files. */
  private loadSetupXmlFile(text: string, fileName: string): void {
    this.loadSetupXml(text, fileName);
    // (a setup in other units than the model's: d 100 times too large or small; a collider it names that the model lacks)
    const warnings = this.app.diagnostics().warnings;
    if (warnings.length) this.app.messages.error(`Loaded setup ${fileName}, but ${warnings.join('; ')}.`, undefined, 'setup-file');
    else this.app.messages.info(`Loaded setup ${fileName}.`, undefined, 'setup-file');
  }

  private setupFileFailed(fileName: string, e: unknown): void {
    this.app.messages.error(`Could not load ${fileName}: ${describe(e).replace(`${fileName}: `, '')}. Nothing was changed.`, undefined, 'setup-file');
  }

  private importFailed(fileName: string, e: unknown): void {
    const text = describe(e).replace(`${fileName}: `, '');
    this.app.messages.error(`Could not import ${fileName}: ${text}. Your session is unchanged.`, undefined, 'model-file');
  }

  /** The main character's setup as XML (what Save writes). */
  setupXml(): string {
    return serializeSetup(this.open ? this.appliedDraft() : this.app.mainCharacter.setup);
  }

  private appliedDraft(): Setup {
    const s = structuredClone(this.draft);
    s.canvases = s.canvases.filter((c) => c.jointNames.length > 0);
    return s;
  }

  /** Applies a setup XML to the main character; throws with the list of missing joints when it does not fit. */
  loadSetupXml(text: string, fileName = 'setup.xml'): void {
    const ch = this.app.mainCharacter;
    const setup = parseSetup(text, { fileName });
    // Skin points are vertices, not nodes: buildCharacter checks them against the skin.
    const missing = setup.skinPoints ? [] : findMissingJoints(setup, nodeNames(ch.root));
    if (missing.length) {
      const n = missing.reduce((k, m) => k + m.joints.length, 0);
      const list = missing.map((m) => `${m.canvas}: ${m.joints.map((j) => `"${j}"`).join(', ')}`);
      this.problems = [`${fileName} does not fit ${ch.entry.name}; missing joints:`, ...list];
      if (this.open) this.render();
      // (the message names the first few; the wizard's panel lists them all)
      const all = missing.flatMap((m) => m.joints.map((j) => `"${j}"`));
      const named = all.length > SHOWN_MISSING ? `${all.slice(0, SHOWN_MISSING).join(', ')} and ${all.length - SHOWN_MISSING} more, listed in Setup` : list.join('; ');
      throw new SketchExpressError(`${fileName}: setup "${setup.name}" does not fit ${ch.entry.name}: ${n} joint${n > 1 ? 's are' : ' is'} missing (${named})`, { file: fileName });
    }
    this.applying = true;
    try {
      this.owner = this.app.replaceSetup(setup);
      this.keepSetup(this.owner);
    } finally {
      this.applying = false;
    }
    this.draft = structuredClone(this.owner.setup);
    this.selected = this.app.selectedCanvas;
    this.problems = [];
    this.summary = `Loaded ${fileName}: ${summarise(setup, 0)}`;
    if (this.open) this.render();
  }

  private saveXml(): void {
    // ("Auto-setup for rig.glb" → Auto-setup_for_rig.xml, not …rig.glb.xml)
    saveBlob(new Blob([this.setupXml()], { type: 'application/xml' }), `${safeFileName(this.draft.name.replace(/\.(glb|gltf)\b/gi, ''), 'setup')}.xml`);
  }

  private bindImport(): void {
    const input = $('import-model') as HTMLInputElement;
    input.addEventListener('change', () => {
      const files = [...(input.files ?? [])];
      input.value = '';
      if (files.length) void this.importFiles(files).catch(() => { /* reported */ });
    });
    $('import-label').addEventListener('keydown', (e) => { if (e.key === 'Enter' || e.key === ' ') { e.preventDefault(); input.click(); } });
    $('setup-button').addEventListener('click', () => { if (this.open) this.hide(); else this.show(); });
    let depth = 0;
    const hasFiles = (e: DragEvent) => !!e.dataTransfer && [...e.dataTransfer.types].includes('Files');
    window.addEventListener('dragenter', (e) => { if (hasFiles(e)) { depth++; $('app').classList.add('dropping'); } });
    window.addEventListener('dragleave', () => { if (--depth <= 0) { depth = 0; $('app').classList.remove('dropping'); } });
    window.addEventListener('dragover', (e) => { if (hasFiles(e)) { e.preventDefault(); e.dataTransfer!.dropEffect = 'copy'; } });
    window.addEventListener('drop', (e) => {
      depth = 0;
      $('app').classList.remove('dropping');
      if (!hasFiles(e)) return;
      e.preventDefault();
      const all = [...e.dataTransfer!.files];
      const file = all[0];
      if (!file) return;
      // a .gltf with its .bin and textures, dropped together
      if (all.length > 1 && all.some((f) => /\.gltf$/i.test(f.name))) { void this.importFiles(all).catch(() => { /* reported */ }); return; }
      if (isAudioFile(file)) void this.app.timeline.loadAudioFile(file); // a sound to animate to
      else if (/\.xml$/i.test(file.name)) void file.text().then((t) => this.loadSetupXmlFile(t, file.name)).catch((err) => this.setupFileFailed(file.name, err));
      else void this.importFile(file).catch(() => { /* reported */ });
    });
  }

  // ---- 3D picking ------------------------------------------------------------------------------

  private bindFaceView(): void {
    const view = $('face-view');
    const tip = document.createElement('div');
    tip.className = 'joint-tip';
    tip.hidden = true;
    view.parentElement!.append(tip);
    let down: { x: number; y: number; id: number } | null = null;
    view.addEventListener('pointerdown', (e) => { down = { x: e.clientX, y: e.clientY, id: e.pointerId }; });
    view.addEventListener('pointerup', (e) => {
      const d = down;
      down = null;
      if (!d || d.id !== e.pointerId || !this.open || !this.picking || !this.markers) return;
      if (Math.hypot(e.clientX - d.x, e.clientY - d.y) > CLICK_SLOP_CSS) return;
      const name = this.markers.pick(e.clientX, e.clientY, this.app.faceViewCamera, view.getBoundingClientRect());
      if (name) this.toggleJoint(name);
      else this.pickSkinPoint(e.clientX, e.clientY, view.getBoundingClientRect());
    });
    view.addEventListener('pointermove', (e) => {
      if (!this.open || !this.markers || e.buttons) { tip.hidden = true; return; }
      const r = view.getBoundingClientRect();
      const name = this.markers.pick(e.clientX, e.clientY, this.app.faceViewCamera, r);
      tip.hidden = !name;
      if (name) {
        const owner = this.draft.canvases.find((c) => c.jointNames.includes(name));
        tip.textContent = owner ? `${name} · ${owner.label || owner.id}` : name;
        tip.style.left = `${e.clientX - r.left + 12}px`;
        tip.style.top = `${e.clientY - r.top + 12}px`;
      }
    });
    view.addEventListener('pointerleave', () => { tip.hidden = true; });
  }

  private colorOf(name: string): number {
    const c = this.canvas();
    if (c?.jointNames.includes(name)) return COLOR_SELECTED;
    return this.draft.canvases.some((k) => k.jointNames.includes(name)) ? COLOR_ASSIGNED : COLOR_FREE;
  }

  /** Client CSS px of a joint's marker in the face view (automation clicks it), or null. */
  jointScreenPoint(name: string): { x: number; y: number } | null {
    if (!this.markers) return null;
    return this.markers.screenPoint(name, this.app.faceViewCamera, $('face-view').getBoundingClientRect());
  }

  pickableJoints(): string[] {
    return this.markers ? [...this.markers.names] : [];
  }

  // ---- the panel -------------------------------------------------------------------------------

  private build(): void {
    const p = this.panel;
    p.replaceChildren();
    const h = (tag: string, props: Record<string, string> = {}, text = ''): HTMLElement => {
      const e = document.createElement(tag);
      for (const [k, v] of Object.entries(props)) e.setAttribute(k, v);
      if (text) e.textContent = text;
      return e;
    };
    const btn = (id: string, text: string, title: string, fn: () => void): HTMLButtonElement => {
      const b = h('button', { id, type: 'button', title }, text) as HTMLButtonElement;
      b.addEventListener('click', fn);
      this.el[id] = b;
      return b;
    };
    const head = h('div', { class: 'wiz-head' });
    head.append(h('h2', { id: 'wiz-title' }, 'Setup'), btn('wiz-done', 'Done', 'Close the setup wizard (the setup stays applied)', () => this.hide()));
    this.el.summary = h('p', { class: 'wiz-note', id: 'wiz-summary', 'aria-live': 'polite' });
    this.el.problems = h('ul', { class: 'wiz-problems', id: 'wiz-problems', role: 'alert' });
    this.el.messages = h('div', { class: 'wiz-messages', id: 'wiz-messages' });

    // Canvases
    const canvases = h('fieldset', { class: 'wiz-section' });
    canvases.append(h('legend', {}, 'Canvases'));
    const list = h('select', { id: 'wiz-canvas-list', size: '5', 'aria-label': 'Canvases of the setup' }) as HTMLSelectElement;
    list.addEventListener('change', () => this.select(list.value));
    this.el.list = list;
    const row = h('div', { class: 'row' });
    row.append(
      btn('wiz-new', '+ New', 'Create a canvas', () => this.newCanvas()),
      btn('wiz-delete', 'Delete', 'Delete the selected canvas', () => this.deleteCanvas()),
      btn('wiz-mirror', 'Mirror ⇄', 'Create or update the left ↔ right twin of the selected canvas (by joint names)', () => this.mirror()),
    );
    const name = h('input', { id: 'wiz-canvas-name', type: 'text', maxlength: '40', 'aria-label': 'Name of the selected canvas' }) as HTMLInputElement;
    name.addEventListener('change', () => {
      const c = this.canvas();
      if (!c) return;
      if (!name.value.trim()) {
        this.app.messages.info(`A canvas needs a name: "${c.label || c.id}" kept.`);
        this.renderFields(true);
        return;
      }
      c.label = name.value.trim();
      this.apply();
    });
    const nameLabel = h('label', { class: 'field wiz-wide' }, 'Name ');
    nameLabel.append(name);
    this.el.name = name;
    canvases.append(list, row, nameLabel);

    // Joints
    const joints = h('fieldset', { class: 'wiz-section' });
    this.el.jointsLegend = h('legend', {}, 'Joints');
    const ol = h('ol', { class: 'wiz-joints', id: 'wiz-joints', 'aria-label': 'Joints of the selected canvas, left to right' });
    this.el.joints = ol;
    const pickRow = h('div', { class: 'row' });
    const pick = h('input', { type: 'checkbox', id: 'wiz-pick' }) as HTMLInputElement;
    pick.checked = true;
    pick.addEventListener('change', () => { this.picking = pick.checked; });
    const pickLabel = h('label', { class: 'check' });
    pickLabel.append(pick, ' Click joints in 3D');
    pickRow.append(pickLabel, btn('wiz-sort', 'Sort ←→', 'Order the joints left to right as seen from the front', () => this.sortJoints()));
    const search = h('input', { type: 'search', id: 'wiz-joint-search', placeholder: 'Search joints…', 'aria-label': 'Search the rig\'s joints', 'aria-controls': 'wiz-joint-list' }) as HTMLInputElement;
    search.addEventListener('input', () => this.renderJointList());
    this.el.search = search;
    const jl = h('ul', { class: 'wiz-joint-list', id: 'wiz-joint-list', 'aria-label': 'Joints of the rig: press one to add it to (or remove it from) the selected canvas' });
    this.el.jointList = jl;
    joints.append(this.el.jointsLegend, ol, pickRow, search, jl);

    // Settings
    const settings = h('fieldset', { class: 'wiz-section wiz-grid wiz-settings' });
    settings.append(h('legend', {}, 'Selected canvas settings'));
    /** A number field; a value outside `range(canvas)` is brought into it (and said so), a non-number refused. */
    const num = (id: string, label: string, step: string, set: (c: Canvas, v: number) => void, range: (c: Canvas) => [number, number]) => {
      const l = h('label', { class: 'field' }, `${label} `);
      const i = h('input', { type: 'number', id, step, min: '0', 'aria-label': label }) as HTMLInputElement;
      i.addEventListener('change', () => {
        const c = this.canvas();
        if (!c) return;
        const v = Number(i.value);
        const [lo, hi] = range(c);
        if (i.value.trim() === '' || !Number.isFinite(v)) {
          this.app.messages.error(`${label}: ${i.validity.badInput ? 'not a number' : 'empty'}; kept what it was.`);
          this.renderFields(true);
          return;
        }
        const fit = Math.min(hi, Math.max(lo, v));
        if (fit !== v) this.app.messages.info(`${label} ${v} is outside ${lo}…${Number(hi.toFixed(2))}${id === 'wiz-dx' || id === 'wiz-dy' ? '' : ' (the drawing window)'}: set to ${Number(fit.toFixed(2))}.`);
        set(c, fit);
        this.apply();
        this.renderFields(true);
      });
      l.append(i);
      this.el[id] = i;
      return l;
    };
    const z = h('select', { id: 'wiz-z', 'aria-label': 'Z mode' }) as HTMLSelectElement;
    for (const m of Z_MODES) z.append(new Option(m, m));
    z.addEventListener('change', () => { const c = this.canvas(); if (c) { c.z = z.value as ZMode; this.apply(); } });
    this.el.z = z;
    const zl = h('label', { class: 'field' }, 'z ');
    zl.append(z);
    const check = (id: string, label: string, set: (c: Canvas, v: boolean) => void) => {
      const l = h('label', { class: 'check' });
      const i = h('input', { type: 'checkbox', id }) as HTMLInputElement;
      i.addEventListener('change', () => { const c = this.canvas(); if (c) { set(c, i.checked); this.apply(); } });
      l.append(i, ` ${label}`);
      this.el[id] = i;
      return l;
    };
    const colliders = h('div', { class: 'wiz-colliders', id: 'wiz-colliders', role: 'group', 'aria-label': 'Colliders: meshes the joints must not enter' });
    this.el.colliders = colliders;
    // Optional lengths: empty is the engine's automatic value.
    const optMm = (id: string, label: string, title: string, set: (c: Canvas, v: number | null) => void) => {
      const l = h('label', { class: 'field', title }, `${label} `);
      const i = h('input', { type: 'number', id, step: '0.1', min: '0', placeholder: 'auto', 'aria-label': `${label} (empty: automatic)` }) as HTMLInputElement;
      i.addEventListener('change', () => {
        const c = this.canvas();
        if (!c) return;
        const t = i.value.trim();
        const v = Number(t);
        if (t === '') set(c, null);
        else if (Number.isFinite(v) && v >= 0) set(c, v / 1000);
        else {
          this.app.messages.error(`${label}: ${i.validity.badInput ? 'not a number' : `"${t}" is not a length of 0 mm or more`} (empty: automatic); kept what it was.`);
          this.renderFields(true);
          return;
        }
        this.apply();
      });
      l.append(i);
      this.el[id] = i;
      return l;
    };
    const stop = h('select', { id: 'wiz-stop-at', 'aria-label': 'Stops at: the canvas whose curve this one may touch but never cross' }) as HTMLSelectElement;
    stop.addEventListener('change', () => { const c = this.canvas(); if (c) { c.stopAt = stop.value || null; this.apply(); } });
    this.el['wiz-stop-at'] = stop;
    const stopLabel = h('label', { class: 'field wide', title: 'A lower lip stops at the upper lip, an upper lid at the lower lid: its joints may touch that canvas\'s posed curve but never cross it' }, 'Stops at ');
    stopLabel.append(stop);
    settings.append(
      num('wiz-dx', 'd x, mm', '0.1', (c, v) => { c.dx = v / 1000; }, () => [0, this.maxDmm()]),
      num('wiz-dy', 'd y, mm', '0.1', (c, v) => { c.dy = v / 1000; }, () => [0, this.maxDmm()]),
      zl,
      check('wiz-collisions', 'Collisions', (c, v) => { c.collisions = v; }),
      check('wiz-self', 'Self-collision', (c, v) => { c.selfCollision = v; }),
      colliders,
      stopLabel,
      optMm('wiz-gap', 'Gap, mm', 'Gap kept between a joint and what it collides with (empty: 1 % of the face size)', (c, v) => { c.collisionDistance = v; }),
      optMm('wiz-slide-gap', 'Slide gap, mm', 'The most a joint rises above a collider it slides over, like a lid closing over the eyeball (empty: the collision gap)', (c, v) => { c.slideGap = v; }),
      // placed and sized within the drawing window
      num('wiz-x', 'x', '1', (c, v) => { c.x = Math.round(v); }, (c) => [0, Math.max(0, this.draft.drawingWindow.width - c.width)]),
      num('wiz-y', 'y', '1', (c, v) => { c.y = Math.round(v); }, (c) => [0, Math.max(0, this.draft.drawingWindow.height - c.height)]),
      num('wiz-w', 'width', '1', (c, v) => { c.width = Math.round(v); }, (c) => [30, Math.max(30, this.draft.drawingWindow.width - c.x)]),
      num('wiz-h', 'height', '1', (c, v) => { c.height = Math.round(v); }, (c) => [20, Math.max(20, this.draft.drawingWindow.height - c.y)]),
    );

    // Limit: how far the canvas's joints may move from rest (the setup's <limit>)
    const limits = h('fieldset', { class: 'wiz-section wiz-grid', id: 'wiz-limit' });
    limits.append(h('legend', {}, 'Limit: how far each joint may move from rest (empty: the window alone)'));
    // Each field edits a copy of the canvas's limit; with nothing left to limit, the canvas has none.
    const limitField = (id: string, label: string, title: string, attrs: Record<string, string>, write: (limit: JointLimit, text: string) => boolean) => {
      const l = h('label', { class: 'field', title }, `${label} `);
      const i = h('input', { type: 'number', id, ...attrs }) as HTMLInputElement;
      i.addEventListener('change', () => {
        const c = this.canvas();
        if (!c) return;
        const limit: JointLimit = structuredClone(c.limit) ?? { x: null, y: null, soft: 0.25, spacing: 0 };
        if (!write(limit, i.value.trim())) {
          this.app.messages.error(`${label}: "${i.value.trim()}" is not a value it takes (${i.min && i.max ? `${i.min} to ${i.max}` : 'a number of mm, or empty'}); kept what it was.`);
          this.renderFields(true);
          return;
        }
        c.limit = limit.x || limit.y || limit.spacing ? limit : null;
        this.apply();
      });
      l.append(i);
      this.el[id] = i;
      return l;
    };
    const limitMm = (id: string, label: string, axis: 'x' | 'y', side: 0 | 1) => limitField(
      id, label,
      `${side ? 'Most' : 'Least'} ${axis} offset from rest, mm (${axis === 'x' ? 'right +' : 'up +'}); the sign is implied, and an empty other side mirrors this one`,
      { step: '0.5', placeholder: 'free', 'aria-label': `Limit ${label} in mm (empty: free)` },
      (limit, t) => {
        if (t === '') { limit[axis] = null; return true; }
        const v = Math.abs(Number(t)) / 1000;
        if (!Number.isFinite(v)) return false;
        const pair: [number, number] = limit[axis] ?? [-v, v];
        pair[side] = side ? v : -v;
        limit[axis] = pair;
        return true;
      },
    );
    const limitPct = (id: string, label: string, title: string, key: 'soft' | 'spacing') => limitField(
      id, label, title,
      { step: '5', min: '0', max: '100', placeholder: '0', 'aria-label': `${label} (0 to 100)` },
      (limit, t) => {
        const v = t === '' ? 0 : Number(t) / 100;
        if (!(v >= 0 && v <= 1)) return false;
        limit[key] = v;
        return true;
      },
    );
    limits.append(
      limitMm('wiz-limit-x0', 'x left, mm', 'x', 0),
      limitMm('wiz-limit-x1', 'x right, mm', 'x', 1),
      limitMm('wiz-limit-y0', 'y down, mm', 'y', 0),
      limitMm('wiz-limit-y1', 'y up, mm', 'y', 1),
      limitPct('wiz-limit-soft', 'Soft, %', 'The last part of each side over which a joint eases into its limit instead of stopping dead (0: a hard stop)', 'soft'),
      limitPct('wiz-limit-spacing', 'Spacing, %', 'Neighbouring joints keep at least this share of their rest gap, so a stroke bunched at one end cannot pile them onto each other (0: off)', 'spacing'),
    );

    // Eyes: the joints the gaze turns on a model without eye blendshapes (the auto-setup finds them by name)
    const eyes = h('fieldset', { class: 'wiz-section wiz-grid', id: 'wiz-eyes' });
    eyes.append(h('legend', {}, 'Eye joints (the gaze turns them when the model has no eye blendshapes)'));
    for (const side of ['left', 'right'] as const) {
      const l = h('label', { class: 'field wide' }, `${side === 'left' ? 'Left' : 'Right'} eye `);
      const sel = h('select', { id: `wiz-eye-${side}`, 'aria-label': `${side === 'left' ? 'Left' : 'Right'} eye joint (the character's ${side})` }) as HTMLSelectElement;
      sel.addEventListener('change', () => this.setEyes());
      l.append(sel);
      this.el[`wiz-eye-${side}`] = sel;
      eyes.append(l);
    }
    this.el.eyes = eyes;

    // File
    const file = h('div', { class: 'row wiz-files' });
    const load = h('input', { type: 'file', id: 'wiz-load-input', accept: '.xml,application/xml,text/xml', class: 'visually-hidden' }) as HTMLInputElement;
    load.addEventListener('change', () => {
      const f = load.files?.[0];
      load.value = '';
      if (f) void f.text().then((t) => this.loadSetupXmlFile(t, f.name)).catch((e) => this.setupFileFailed(f.name, e));
    });
    const loadLabel = h('label', { class: 'button', for: 'wiz-load-input', tabindex: '0', role: 'button', id: 'wiz-load' }, 'Load XML…');
    loadLabel.addEventListener('keydown', (e) => { if (e.key === 'Enter' || e.key === ' ') { e.preventDefault(); load.click(); } });
    file.append(
      btn('wiz-auto', 'Auto-setup', 'Propose a complete setup from the joint names and positions (replaces the canvases)', () => this.proposeAgain()),
      btn('wiz-auto-bs', 'By blendshapes', 'Carry the bundled setup over to points of the skin: the face follows the strokes through its ARKit blendshapes (replaces the canvases)', () => this.proposeByBlendshapes()),
      btn('wiz-save', 'Save XML', 'Download the setup as an XML file', () => this.saveXml()),
      loadLabel, load,
    );
    p.append(head, this.el.messages, this.el.summary, this.el.problems, canvases, joints, settings, limits, eyes, file);
  }

  private render(): void {
    if (!this.open || !this.draft) return;
    ($('wiz-title')).textContent = `Setup · ${this.owner?.entry.name ?? ''}`;
    ($('wiz-auto-bs')).hidden = !this.canPoseByBlendshapes(this.owner);
    const overlapping = overlaps(this.draft);
    // What the solver adapted (a lid bone inside the eyeball it turns does not collide with it).
    const notes = this.owner?.solver.notes ?? [];
    this.el.summary.textContent = (this.summary || summarise(this.draft, 0)) +
      (overlapping.length ? ` Overlapping boxes: ${overlapping.join(', ')}; a press where boxes overlap draws on the one whose centre is nearer.` : '') +
      (notes.length ? ` Note: ${notes.map((n) => n.replace(/^canvas "([^"]+)": /, '$1: ')).join('; ')}.` : '');
    this.el.problems.replaceChildren(...this.problems.map((t) => { const li = document.createElement('li'); li.textContent = t; return li; }));
    const list = this.el.list as HTMLSelectElement;
    list.replaceChildren(...this.draft.canvases.map((c) => new Option(`${c.label || c.id} (${c.jointNames.length})`, c.id)));
    list.value = this.selected;
    this.renderJoints();
    this.renderJointList();
    this.renderFields();
    this.renderEyes();
    this.frames.render();
  }

  private renderJoints(): void {
    const c = this.canvas();
    this.el.jointsLegend.textContent = c ? `Joints of ${c.label || c.id}, left → right` : 'Joints';
    const ol = this.el.joints;
    ol.replaceChildren();
    if (!c) return;
    if (c.jointNames.length === 0) {
      const li = document.createElement('li');
      li.className = 'empty';
      li.textContent = 'None yet: click joints on the 3D face or in the list below.';
      ol.append(li);
    }
    c.jointNames.forEach((j, i) => {
      const li = document.createElement('li');
      const span = document.createElement('span');
      span.className = 'joint-name';
      span.textContent = j;
      span.title = j;
      const mk = (cls: string, text: string, label: string, fn: () => void, disabled = false) => {
        const b = document.createElement('button');
        b.type = 'button';
        b.className = cls;
        b.textContent = text;
        b.setAttribute('aria-label', `${label} ${j}`);
        b.disabled = disabled;
        b.addEventListener('click', fn);
        return b;
      };
      li.append(span,
        mk('up', '↑', 'Move up', () => this.moveJoint(i, -1), i === 0),
        mk('down', '↓', 'Move down', () => this.moveJoint(i, 1), i === c.jointNames.length - 1),
        mk('remove', '✕', 'Remove', () => this.toggleJoint(j)));
      ol.append(li);
    });
  }

  /** The eye joint choices: the rig's joints, none for a head posed by blendshapes (it has no bones). */
  private renderEyes(): void {
    const names = this.draft.skinPoints ? [] : [...(this.markers?.names ?? [])].sort((a, b) => a.localeCompare(b));
    this.el.eyes.hidden = names.length === 0;
    for (const side of ['left', 'right'] as const) {
      const sel = this.el[`wiz-eye-${side}`] as HTMLSelectElement;
      if (document.activeElement === sel) continue;
      const chosen = sel.value; // one eye chosen while the other is not yet: kept
      sel.replaceChildren(new Option('— none —', ''), ...names.map((n) => new Option(n, n)));
      sel.value = this.draft.eyes?.[side] ?? (names.includes(chosen) ? chosen : '');
    }
  }

  /** Both eyes chosen (and different): the setup's <eyes>; otherwise none. */
  private setEyes(): void {
    const left = (this.el['wiz-eye-left'] as HTMLSelectElement).value;
    const right = (this.el['wiz-eye-right'] as HTMLSelectElement).value;
    if (left && right && left !== right) this.draft.eyes = { left, right };
    else delete this.draft.eyes;
    this.apply();
  }

  private renderJointList(): void {
    const ul = this.el.jointList;
    ul.replaceChildren();
    const q = (this.el.search as HTMLInputElement).value.trim().toLowerCase();
    const names = this.markers?.names ?? [];
    const c = this.canvas();
    const shown = names.filter((n) => !q || n.toLowerCase().includes(q)).slice(0, 200);
    for (const n of shown) {
      const li = document.createElement('li');
      const b = document.createElement('button');
      b.type = 'button';
      const owner = this.draft.canvases.find((k) => k.jointNames.includes(n));
      const mine = !!c && owner === c;
      b.className = mine ? 'mine' : owner ? 'taken' : '';
      b.textContent = `${mine ? '✓ ' : '+ '}${n}${owner && !mine ? ` · ${owner.label || owner.id}` : ''}`;
      b.setAttribute('aria-pressed', String(mine));
      b.setAttribute('aria-label', `${mine ? 'Remove' : 'Add'} ${n}${owner && !mine ? ` (now in ${owner.label || owner.id})` : ''}`);
      b.dataset.joint = n;
      b.addEventListener('click', () => { this.toggleJoint(n); (ul.querySelector(`button[data-joint="${CSS.escape(n)}"]`) as HTMLButtonElement | null)?.focus(); });
      li.append(b);
      ul.append(li);
    }
    if (shown.length === 0) {
      const li = document.createElement('li');
      li.className = 'empty';
      li.textContent = q ? `No joint matches "${q}".` : 'No joints.';
      ul.append(li);
    }
  }

  /** Fills the settings from the selected canvas; `force`: the focused field too (after a refused value). */
  private renderFields(force = false): void {
    const c = this.canvas();
    const set = (id: string, v: string) => { const i = this.el[id] as HTMLInputElement; if (force || document.activeElement !== i) i.value = v; };
    for (const id of ['wiz-canvas-name', 'wiz-dx', 'wiz-dy', 'wiz-x', 'wiz-y', 'wiz-w', 'wiz-h', 'wiz-z', 'wiz-collisions', 'wiz-self', 'wiz-delete', 'wiz-mirror', 'wiz-sort', 'wiz-stop-at', 'wiz-gap', 'wiz-slide-gap', ...LIMIT_FIELDS]) {
      (this.el[id === 'wiz-canvas-name' ? 'name' : id === 'wiz-z' ? 'z' : id] as HTMLInputElement).disabled = !c;
    }
    if (!c) return;
    // a setup needs a canvas: the last one cannot go
    const del = this.el['wiz-delete'] as HTMLButtonElement;
    del.disabled = this.draft.canvases.length <= 1;
    del.title = del.disabled ? 'A setup needs at least one canvas: add another first (+ New)' : 'Delete the selected canvas';
    set('name', c.label);
    set('wiz-dx', (c.dx * 1000).toFixed(2));
    set('wiz-dy', (c.dy * 1000).toFixed(2));
    set('wiz-x', String(c.x));
    set('wiz-y', String(c.y));
    set('wiz-w', String(c.width));
    set('wiz-h', String(c.height));
    (this.el.z as HTMLSelectElement).value = c.z;
    (this.el['wiz-collisions'] as HTMLInputElement).checked = c.collisions;
    (this.el['wiz-self'] as HTMLInputElement).checked = c.selfCollision;
    set('wiz-gap', c.collisionDistance === null ? '' : round3(c.collisionDistance * 1000));
    set('wiz-slide-gap', c.slideGap == null ? '' : round3(c.slideGap * 1000));
    const l = c.limit;
    set('wiz-limit-x0', l?.x ? round3(l.x[0] * 1000) : '');
    set('wiz-limit-x1', l?.x ? round3(l.x[1] * 1000) : '');
    set('wiz-limit-y0', l?.y ? round3(l.y[0] * 1000) : '');
    set('wiz-limit-y1', l?.y ? round3(l.y[1] * 1000) : '');
    set('wiz-limit-soft', l ? round3(l.soft * 100) : '');
    set('wiz-limit-spacing', l ? round3(l.spacing * 100) : '');
    const stop = this.el['wiz-stop-at'] as HTMLSelectElement;
    stop.replaceChildren(new Option('— nothing', ''), ...this.draft.canvases.filter((k) => k !== c).map((k) => new Option(k.label || k.id, k.id)));
    stop.value = c.stopAt && this.draft.canvases.some((k) => k.id === c.stopAt) ? c.stopAt : '';
    const box = this.el.colliders;
    box.replaceChildren();
    const meshes = this.owner ? this.rigOf(this.owner).meshes : [];
    // not the skin itself: the one the setup names, or the one the character poses when it names none
    const skins = new Set([this.owner?.setup.skinMesh, ...(this.owner?.skinMeshes ?? []).map((m) => meshName(m))]);
    const candidates = meshes.filter((m) => !skins.has(m));
    if (candidates.length === 0) { box.textContent = 'Colliders: the model has no other mesh.'; return; }
    // A skin of several materials (one object with eye and teeth slots) offers them on a line of their own.
    const partOf = (m: string) => [...skins].find((k) => k && m.startsWith(k + PART_SEPARATOR)) ?? null;
    const toggle = (m: string, label: string) => {
      const l = document.createElement('label');
      l.className = 'check';
      const i = document.createElement('input');
      i.type = 'checkbox';
      i.checked = c.colliders.includes(m);
      i.setAttribute('aria-label', `Collider ${m}`);
      i.addEventListener('change', () => {
        c.colliders = i.checked ? [...c.colliders, m] : c.colliders.filter((k) => k !== m);
        this.apply();
      });
      l.append(i, ` ${label}`);
      return l;
    };
    const others = candidates.filter((m) => !partOf(m));
    const parts = candidates.filter((m) => partOf(m));
    box.append(others.length ? 'Colliders: ' : 'Colliders: no other mesh.');
    for (const m of others) box.append(toggle(m, m));
    if (parts.length) {
      const line = document.createElement('span');
      line.className = 'wiz-parts';
      line.append('Parts of the skin (its materials; a part made a collider leaves the skin): ');
      for (const m of parts) line.append(toggle(m, m.slice(partOf(m)!.length + 1)));
      box.append(line);
    }
  }
}

const LIMIT_FIELDS = ['wiz-limit-x0', 'wiz-limit-x1', 'wiz-limit-y0', 'wiz-limit-y1', 'wiz-limit-soft', 'wiz-limit-spacing'];

function round3(v: number): string {
  return String(Math.round(v * 1000) / 1000);
}

/** Pairs of canvases whose boxes overlap (by more than 2 px), by label. */
export function overlaps(setup: Setup): string[] {
  const out: string[] = [];
  const cs = setup.canvases;
  for (let i = 0; i < cs.length; i++) {
    for (let k = i + 1; k < cs.length; k++) {
      const a = cs[i];
      const b = cs[k];
      const w = Math.min(a.x + a.width, b.x + b.width) - Math.max(a.x, b.x);
      const h = Math.min(a.y + a.height, b.y + b.height) - Math.max(a.y, b.y);
      if (w > 2 && h > 2) out.push(`${a.label || a.id} × ${b.label || b.id}`);
    }
  }
  return out;
}

function summarise(setup: Setup, skipped: number): string {
  const joints = setup.canvases.reduce((n, c) => n + c.jointNames.length, 0);
  const eyes = setup.eyes ? `; the eyes ${setup.eyes.left} and ${setup.eyes.right} turn with the gaze pad` : '';
  return `${setup.canvases.length} canvases, ${joints} joints${skipped ? ` (${skipped} facial joints left out: eyes, tongue, helpers)` : ''}${eyes}.`;
}

/** Every node name of a model (glTF names): what a setup may refer to. */
function nodeNames(root: THREE.Object3D): string[] {
  const names: string[] = [];
  root.traverse((o) => { const n = gltfName(o); if (n) names.push(n); });
  return names;
}

function describe(e: unknown): string {
  return e instanceof Error ? e.message : String(e);
}
