import { getStroke } from 'perfect-freehand';
import { interpolateNurbs, sampleNurbs, type Canvas, type Setup } from '@sketch-express/core';
import { keepSide } from './keep-side.ts';
import { alongCurve, mergePartialStroke } from './merge-partial-stroke.ts';
import { MAX_ZOOM, focusView, fullView, panView, viewAt, viewZoom, zoomViewAt, type DrawingView } from './drawing-view.ts';

/** A stroke that never goes further than this from where it started (CSS px) is a tap: it selects the canvas and draws nothing. */
const TAP_SLOP_CSS = 4;
/**
 * A stroke that replaces a curve but spans less than this fraction of its canvas's longer side
 * (a click that slipped) would squeeze every joint of the canvas into a point: it is taken back.
 */
const SHORT_STROKE_FRACTION = 0.1;

/** What the drawing window shows; supplied by the app, read every frame. */
export interface DrawingModel {
  setup: Setup;
  selected: string;
  /** Current edit points (canvas px), live while drawing; null = at rest. */
  editPoints(canvasId: string): ArrayLike<number> | null;
  /** Edit points of the neutral curve (canvas px). */
  neutral(canvasId: string): ArrayLike<number>;
  /** Edit points whose joint the solve held back, and where the joint is instead (canvas px). */
  held?(canvasId: string): readonly HeldPoint[];
  /** Where each joint of the canvas may go (its `<limit>`), x0, y0, x1, y1 per joint in canvas px; null: none shown. */
  limitBoxes?(canvasId: string): Float64Array | null;
}

/** An edit point whose joint stopped short: at the setup's limit, or at a collision. */
export interface HeldPoint {
  index: number;
  x: number;
  y: number;
  by: 'limit' | 'collision';
}

/** Held points closer than this (CSS px) to their edit point are not drawn. */
const HELD_MIN_CSS = 3;

/** High-level gestures the drawing window reports. Points are canvas px (y down), flat x,y. */
export interface DrawingHandlers {
  select(canvasId: string): void;
  /** The stroke so far, already merged with the old curve for a partial modification. */
  strokeMove(canvasId: string, polyline: Float64Array, partial: boolean): void;
  strokeEnd(canvasId: string, polyline: Float64Array, partial: boolean): void;
  /** Edit point `index` dragged: the whole edit point array as it would be. */
  dragMove(canvasId: string, editPoints: Float64Array): void;
  dragEnd(canvasId: string, editPoints: Float64Array): void;
  /** The gesture is taken back (a tap, a second finger, Escape); `why` says so when the user should know. */
  cancel(canvasId: string, why?: string): void;
}

const CURVE_SAMPLES = 96;
/** How close (CSS px) a stroke end must be to the curve for a partial modification. */
const PARTIAL_TOLERANCE_CSS = 14;
/** How close (CSS px) a press must be to an edit point to drag it. */
const GRAB_TOLERANCE_CSS = 8;
/** An arrow key moves the keyboard's edit point by this fraction of its canvas (Shift: ×5). */
const KEY_STEP = 0.02;

interface Ink { x: number[]; y: number[]; p: number[] }

type Gesture =
  | { kind: 'stroke'; pointerId: number; canvas: Canvas; ink: Ink; old: Float64Array | null; simulate: boolean }
  /**
   * A press on an edit point drags it, unless the pointer comes back to the curve further along
   * than halfway to the next edit point: then it is a partial modification that began on a handle
   * (`redraw`), decided afresh on every move and on release.
   */
  | { kind: 'drag'; pointerId: number; canvas: Canvas; index: number; points: Float64Array; pressed: Float64Array; ink: Ink; old: Float64Array; simulate: boolean; redraw: boolean }
  | { kind: 'pan'; pointerId: number; clientX: number; clientY: number }
  | { kind: 'pinch'; pointerId: number; other: number; dist: number; at: [number, number]; zoom: number };

/**
 * The paper's drawing window: labelled canvases over a picture of the face. Renders the strokes
 * (perfect-freehand while drawing), each canvas's NURBS with its edit points, and the neutral
 * curve as a faint ghost. Pointer Events, coalesced, with pressure. With the keyboard (the ink
 * focused): [ and ] pick an edit point of the selected canvas, { and } the canvas, the arrow keys
 * move the point (Shift: further) as a drag would, starting from the rest curve on an undrawn
 * canvas, and Escape takes back the move not yet released.
 *
 * Zoom (ui/drawing-view.ts): `toggleZoom` shows the selected canvas as large as fits, and follows
 * the selection while on; the wheel zooms at the cursor; a right- or middle-button drag, or any
 * drag that starts between the canvases, pans; two fingers pinch and pan (a second finger takes
 * back the stroke the first one began). The frame keeps its size; everything drawn, the labels,
 * the picture and the input go through the view.
 */
export class DrawingWindow {
  private readonly ctx: CanvasRenderingContext2D;
  private scale = 1; // CSS px per drawing-window px, zoom included
  private fit = 1; // CSS px per drawing-window px of the whole window (zoom 1)
  private view: DrawingView = { x: 0, y: 0, width: 1, height: 1 };
  /** The drawing-window size the view is for (null: not laid out yet). */
  private viewFor: { width: number; height: number } | null = null;
  /** The view follows the selected canvas (zoomed to it), and which one it shows now. */
  private focusMode = false;
  private focusedId = '';
  /** The setup wizard places canvases on the whole window: no zoom meanwhile. */
  private locked = false;
  /** The face picture and the view it was rendered for (placed under the current view). */
  private picture: { el: HTMLElement; view: DrawingView } | null = null;
  /** Touch pointers down on the ink, client px (two make a pinch). */
  private touches = new Map<number, [number, number]>();
  /** Called after the view changed (zoom or pan). */
  onView: (() => void) | null = null;
  private dpr = 1;
  private gesture: Gesture | null = null;
  private dirty = true;
  private labels = new Map<string, HTMLElement>();
  /** Which inner corner each label sits in (bit 0: right, bit 1: bottom), away from the curve. */
  private labelCorner = new Map<string, number>();
  private setupDrawn: Setup | null = null;
  /** Cached NURBS samples by canvas, keyed on the edit point values. */
  private curveCache = new Map<string, { key: string; samples: Float64Array }>();
  /** The keyboard's edit point in the selected canvas, and an arrow-key move not yet released. */
  private keyPoint = 0;
  private keyEdit: { canvas: Canvas; points: Float64Array } | null = null;
  private readonly status: HTMLElement;

  constructor(
    private readonly host: HTMLElement,
    private readonly frame: HTMLElement,
    private readonly ink: HTMLCanvasElement,
    private readonly labelLayer: HTMLElement,
    private readonly model: DrawingModel,
    private readonly on: DrawingHandlers,
  ) {
    this.ctx = ink.getContext('2d')!;
    new ResizeObserver(() => this.layout()).observe(host);
    ink.addEventListener('pointerdown', (e) => this.down(e));
    ink.addEventListener('pointermove', (e) => this.move(e));
    ink.addEventListener('pointerup', (e) => this.up(e));
    ink.addEventListener('pointercancel', (e) => this.cancel(e));
    ink.addEventListener('lostpointercapture', (e) => {
      const g = this.gesture;
      if (g && (g.pointerId === e.pointerId || (g.kind === 'pinch' && g.other === e.pointerId))) this.cancel(e);
      this.touches.delete(e.pointerId);
    });
    ink.addEventListener('contextmenu', (e) => e.preventDefault());
    ink.addEventListener('wheel', (e) => this.wheel(e), { passive: false });
    ink.tabIndex = 0;
    ink.addEventListener('keydown', (e) => this.keyDown(e));
    ink.addEventListener('keyup', (e) => { if (e.key.startsWith('Arrow')) this.finishKeyEdit(); });
    ink.addEventListener('focus', () => { this.announce(); this.dirty = true; });
    ink.addEventListener('blur', () => { this.finishKeyEdit(); this.dirty = true; });
    this.status = document.createElement('div');
    this.status.className = 'visually-hidden';
    this.status.id = 'ink-status';
    this.status.setAttribute('aria-live', 'polite');
    ink.after(this.status);
  }

  /** The canvas the keyboard works on: the selected one. */
  private keyCanvas(): Canvas | null {
    const list = this.model.setup.canvases;
    return list.find((c) => c.id === this.model.selected) ?? list[0] ?? null;
  }

  /** Says which edit point the keyboard holds (a polite live region, for screen readers). */
  private announce(): void {
    const c = this.keyCanvas();
    if (!c) return;
    this.keyPoint = Math.min(this.keyPoint, c.jointNames.length - 1);
    this.status.textContent = `${c.label || c.id}: edit point ${this.keyPoint + 1} of ${c.jointNames.length} (${c.jointNames[this.keyPoint]})`;
  }

  private keyDown(e: KeyboardEvent): void {
    if (this.gesture || e.ctrlKey || e.metaKey || e.altKey) return;
    const c = this.keyCanvas();
    if (!c) return;
    const n = c.jointNames.length;
    const list = this.model.setup.canvases;
    const arrows: Record<string, [number, number]> = { ArrowLeft: [-1, 0], ArrowRight: [1, 0], ArrowUp: [0, -1], ArrowDown: [0, 1] };
    if (e.key === '[' || e.key === ']') {
      this.finishKeyEdit();
      this.keyPoint = (Math.min(this.keyPoint, n - 1) + (e.key === ']' ? 1 : n - 1)) % n;
    } else if (e.key === '{' || e.key === '}') {
      this.finishKeyEdit();
      const next = list[(list.indexOf(c) + (e.key === '}' ? 1 : list.length - 1)) % list.length];
      this.keyPoint = 0;
      this.on.select(next.id);
    } else if (arrows[e.key]) {
      if (!this.keyEdit || this.keyEdit.canvas !== c) {
        this.finishKeyEdit();
        const ep = this.model.editPoints(c.id);
        const start = ep && ep.length === 2 * n ? ep : this.model.neutral(c.id);
        this.keyEdit = { canvas: c, points: Float64Array.from(start) };
      }
      const [dx, dy] = arrows[e.key];
      const step = KEY_STEP * (e.shiftKey ? 5 : 1);
      const i = Math.min(this.keyPoint, n - 1);
      const p = this.keyEdit.points;
      p[2 * i] = clamp(p[2 * i] + dx * step * c.width, 0, c.width);
      p[2 * i + 1] = clamp(p[2 * i + 1] + dy * step * c.height, 0, c.height);
      this.on.dragMove(c.id, p);
    } else if (e.key === 'Escape' && this.keyEdit) {
      this.keyEdit = null;
      this.on.cancel(c.id);
    } else return;
    e.preventDefault();
    e.stopPropagation();
    this.announce();
    this.dirty = true;
  }

  /** Releases an arrow-key move: one undo step, like the end of a drag. */
  private finishKeyEdit(): void {
    const k = this.keyEdit;
    if (!k) return;
    this.keyEdit = null;
    this.on.dragEnd(k.canvas.id, k.points);
  }

  get drawing(): boolean { return this.gesture !== null; }

  /** Device pixels per drawing-window pixel, as laid out now. */
  get pixelScale(): number { return this.scale * this.dpr; }

  invalidate(): void { this.dirty = true; }

  /** Fits the drawing window into its host, keeping the setup's aspect ratio. */
  layout(): void {
    const win = this.model.setup.drawingWindow;
    const { width, height } = win;
    const box = this.host.getBoundingClientRect();
    this.fit = Math.max(0.1, Math.min(box.width / width, box.height / height));
    this.dpr = Math.min(window.devicePixelRatio || 1, 2);
    this.frame.style.width = `${width * this.fit}px`;
    this.frame.style.height = `${height * this.fit}px`;
    this.ink.width = Math.round(width * this.fit * this.dpr);
    this.ink.height = Math.round(height * this.fit * this.dpr);
    // Another window size (another setup): back to the whole window.
    if (!this.viewFor || this.viewFor.width !== width || this.viewFor.height !== height) {
      this.view = fullView(win);
      this.viewFor = { width, height };
    }
    if (this.focusMode) this.view = this.focusedView(this.model.selected) ?? this.view;
    this.scale = this.fit * viewZoom(this.view, win);
    this.placeLabels();
    this.placePicture();
    this.dirty = true;
    this.draw();
  }

  /** Page CSS px rectangle of a canvas (for the test API), as it is shown now (zoomed or not). */
  pageRect(c: Canvas): { x: number; y: number; width: number; height: number } {
    const r = this.ink.getBoundingClientRect();
    const v = this.view;
    return { x: r.left + window.scrollX + (c.x - v.x) * this.scale, y: r.top + window.scrollY + (c.y - v.y) * this.scale, width: c.width * this.scale, height: c.height * this.scale };
  }

  // ---- zoom ----------------------------------------------------------------------------------

  /** The part of the drawing window shown (drawing-window px). */
  get viewRect(): DrawingView { return { ...this.view }; }

  /** How many times the view magnifies the drawing window (1: all of it). */
  get zoom(): number { return viewZoom(this.view, this.model.setup.drawingWindow); }

  /** True while the view follows the selected canvas. */
  get focused(): boolean { return this.focusMode; }

  /** Zoomed (in any way): back to the whole window; else zoom to the selected canvas and follow the selection. */
  toggleZoom(): void {
    if (this.zoom > 1 + 1e-6 || this.focusMode) this.showAll();
    else this.focusSelected();
  }

  /** Zooms to the selected canvas, and keeps following the selection until `showAll`. */
  focusSelected(): void {
    if (this.locked) return;
    const v = this.focusedView(this.model.selected);
    if (!v) return;
    this.focusMode = true;
    this.setView(v);
  }

  showAll(): void {
    this.focusMode = false;
    this.setView(fullView(this.model.setup.drawingWindow));
  }

  /**
   * Shows a view saved earlier (a session's): following the selection again, or the same zoom
   * and centre, clamped to this drawing window (a setup changed since, a damaged value).
   */
  restoreView(saved: DrawingView, following: boolean): void {
    if (this.locked) return;
    if (following) { this.focusSelected(); return; }
    const win = this.model.setup.drawingWindow;
    this.focusMode = false;
    this.setView(viewAt(win, win.width / saved.width, saved.x + saved.width / 2, saved.y + saved.height / 2));
  }

  /** While locked (the setup wizard), the whole window shows and zooming is off. */
  set lockedView(locked: boolean) {
    this.locked = locked;
    if (locked && (this.zoom > 1 + 1e-6 || this.focusMode)) this.showAll();
    this.invalidate(); // the wizard's extras (limit boxes) come and go with it
  }

  get lockedView(): boolean {
    return this.locked;
  }

  /**
   * The face picture now under the canvases, rendered for `view` (drawing-window px): placed
   * under the current view, stretched if the view has changed since (until a new one comes).
   */
  setPicture(el: HTMLElement, view: DrawingView): void {
    this.picture = { el, view: { ...view } };
    this.placePicture();
  }

  private focusedView(id: string): DrawingView | null {
    const c = this.model.setup.canvases.find((k) => k.id === id);
    this.focusedId = id;
    return c ? focusView(c, this.model.setup.drawingWindow) : null;
  }

  private setView(v: DrawingView): void {
    const win = this.model.setup.drawingWindow;
    const same = Math.abs(v.x - this.view.x) < 1e-9 && Math.abs(v.y - this.view.y) < 1e-9 && Math.abs(v.width - this.view.width) < 1e-9;
    this.view = v;
    this.scale = this.fit * viewZoom(v, win);
    this.placeLabels();
    this.placePicture();
    this.dirty = true;
    if (!same) this.onView?.();
  }

  private placePicture(): void {
    if (!this.picture) return;
    const { el, view: pv } = this.picture;
    const v = this.view;
    Object.assign(el.style, {
      left: `${(pv.x - v.x) * this.scale}px`, top: `${(pv.y - v.y) * this.scale}px`,
      width: `${pv.width * this.scale}px`, height: `${pv.height * this.scale}px`,
    });
  }

  private wheel(e: WheelEvent): void {
    if (this.locked || this.gesture) return;
    const step = e.deltaMode === 1 ? 0.05 : e.deltaMode === 2 ? 1 : 0.0025;
    const factor = Math.exp(-e.deltaY * step);
    // Zoomed all the way out, scrolling down leaves the page to scroll.
    if (factor < 1 && this.zoom <= 1 + 1e-6) return;
    e.preventDefault();
    const [x, y] = this.toWindow(e);
    this.focusMode = false;
    this.setView(zoomViewAt(this.view, this.model.setup.drawingWindow, factor, x, y));
  }

  private placeLabels(): void {
    const setup = this.model.setup;
    if (this.setupDrawn !== setup) {
      this.labelLayer.replaceChildren();
      this.labels.clear();
      for (const c of setup.canvases) {
        const el = document.createElement('div');
        el.className = 'canvas-label';
        el.textContent = c.label || c.id;
        this.labelLayer.append(el);
        this.labels.set(c.id, el);
      }
      this.setupDrawn = setup;
      this.curveCache.clear();
    }
    for (const c of setup.canvases) {
      const el = this.labels.get(c.id)!;
      // The setup wizard's selected canvas has its grips in its right corners: its label, in a
      // left one, is cut short (…) where it would run under them.
      const gripped = this.locked && c.id === this.model.selected;
      el.style.maxWidth = gripped ? `${Math.max(24, c.width * this.scale - gripSize() - 2)}px` : '';
      // Label size in drawing-window units (its CSS size is fixed, the window scales).
      const w = el.offsetWidth / this.scale;
      const h = el.offsetHeight / this.scale;
      // Not while a stroke is drawn: a label jumping corners under the pen distracts.
      if (!this.drawing || !this.labelCorner.has(c.id)) this.labelCorner.set(c.id, this.labelCornerFor(c, w, h));
      const corner = this.labelCorner.get(c.id)!;
      el.style.left = `${(corner & 1 ? c.x + c.width - w - this.view.x : c.x - this.view.x) * this.scale}px`;
      el.style.top = `${(corner & 2 ? c.y + c.height - h - this.view.y : c.y - this.view.y) * this.scale}px`;
      el.dataset.corner = String(corner);
      el.classList.toggle('selected', c.id === this.model.selected);
    }
  }

  /**
   * The inner corner of canvas `c` whose label box (w × h) lies farthest from the canvas's curve
   * (its edit points and the midpoints between them, or the neutral curve's): the label never
   * hides the stroke or an edit point to grab while another corner is free; when none is, the
   * corner that hides the fewest. Top left on ties. The canvas the setup wizard has selected keeps
   * to its left corners: its move and resize grips hold the right ones.
   */
  private labelCornerFor(c: Canvas, w: number, h: number): number {
    const ep = this.model.editPoints(c.id) ?? this.model.neutral(c.id);
    const gripped = this.locked && c.id === this.model.selected;
    let best = 0;
    let bestScore = -Infinity;
    for (let corner = 0; corner < 4; corner++) {
      if (gripped && corner & 1) continue;
      const x0 = corner & 1 ? c.width - w : 0;
      const y0 = corner & 2 ? c.height - h : 0;
      let score = Infinity;
      let inside = 0;
      const n = ep.length >> 1;
      for (let i = 0; i < 2 * n - 1; i++) {
        // even i: edit point i/2; odd i: the midpoint between two edit points
        const a = i >> 1;
        const b = Math.min(n - 1, a + (i & 1));
        const x = (ep[2 * a] + ep[2 * b]) / 2;
        const y = (ep[2 * a + 1] + ep[2 * b + 1]) / 2;
        const dx = Math.max(x0 - x, 0, x - (x0 + w));
        const dy = Math.max(y0 - y, 0, y - (y0 + h));
        const d = Math.hypot(dx, dy);
        if (d === 0) inside++;
        score = Math.min(score, d);
      }
      // A free corner scores its clearance; when every corner is crowded, the fewest points hidden.
      if (score === 0) score = -inside;
      if (score > bestScore + (bestScore > 0 ? 1 : 0)) {
        best = corner;
        bestScore = score;
      }
    }
    return best;
  }

  // ---- input ---------------------------------------------------------------------------------

  private toWindow(e: MouseEvent): [number, number] {
    const r = this.ink.getBoundingClientRect();
    return [this.view.x + (e.clientX - r.left) / this.scale, this.view.y + (e.clientY - r.top) / this.scale];
  }

  private canvasAt(x: number, y: number): Canvas | null {
    let best: Canvas | null = null;
    for (const c of this.model.setup.canvases) {
      if (x >= c.x && x <= c.x + c.width && y >= c.y && y <= c.y + c.height) {
        // Overlapping boxes: the one whose centre is nearest (relative to its size) wins.
        if (!best || centreDistance(c, x, y) < centreDistance(best, x, y)) best = c;
      }
    }
    return best;
  }

  private grab(x: number, y: number): { canvas: Canvas; index: number; points: Float64Array } | null {
    const tol = GRAB_TOLERANCE_CSS / this.scale;
    let found: { canvas: Canvas; index: number; points: Float64Array } | null = null;
    let bestD = tol;
    for (const c of this.model.setup.canvases) {
      // Only a drawn curve's points are handles: strokes often start on the ghost, and must draw.
      const ep = this.model.editPoints(c.id);
      // A curve saved for another joint count (the setup changed) is redrawn, not dragged.
      if (!ep || ep.length !== 2 * c.jointNames.length) continue;
      for (let i = 0; i < ep.length / 2; i++) {
        const d = Math.hypot(c.x + ep[2 * i] - x, c.y + ep[2 * i + 1] - y);
        // Prefer the selected canvas when points of two canvases are equally close.
        const bias = c.id === this.model.selected ? 0.5 : 0;
        if (d - bias < bestD) { bestD = d - bias; found = { canvas: c, index: i, points: Float64Array.from(ep) }; }
      }
    }
    return found;
  }

  private down(e: PointerEvent): void {
    if (e.pointerType === 'touch') {
      this.touches.set(e.pointerId, [e.clientX, e.clientY]);
      this.capture(e); // its pointerup comes back here wherever the finger leaves
      if (this.touches.size === 2 && !this.locked && (!this.gesture || this.touches.has(this.gesture.pointerId))) {
        this.startPinch(e);
        return;
      }
    }
    // Palm rejection: a pen coming down while a touch (the hand resting on the screen) draws,
    // drags or pinches takes over; what the touch began is taken back.
    if (e.pointerType === 'pen' && this.gesture && this.touches.has(this.gesture.pointerId)) {
      const g = this.gesture;
      if (g.kind === 'stroke' || g.kind === 'drag') this.on.cancel(g.canvas.id);
      this.gesture = null;
    }
    if (this.gesture) return;
    if (e.pointerType === 'mouse' && e.button !== 0) {
      // Right or middle button: pans a zoomed view.
      if ((e.button === 1 || e.button === 2) && this.zoom > 1 + 1e-6) {
        this.gesture = { kind: 'pan', pointerId: e.pointerId, clientX: e.clientX, clientY: e.clientY };
        this.ink.style.cursor = 'move';
        this.capture(e);
        e.preventDefault();
      }
      return;
    }
    const [x, y] = this.toWindow(e);
    const g = this.grab(x, y);
    if (g) {
      this.gesture = {
        kind: 'drag', pointerId: e.pointerId, ...g, pressed: Float64Array.from(g.points), ink: { x: [], y: [], p: [] },
        old: this.curveSamples(g.canvas.id, g.points), simulate: e.pointerType !== 'pen', redraw: false,
      };
      this.ink.style.cursor = 'grabbing';
      this.on.select(g.canvas.id);
      this.addPoint(x, y, e.pressure);
    } else {
      const c = this.canvasAt(x, y);
      if (!c) {
        // Between the canvases of a zoomed view, a drag (mouse, pen or one finger) pans.
        if (this.zoom > 1 + 1e-6 && !this.locked) {
          this.gesture = { kind: 'pan', pointerId: e.pointerId, clientX: e.clientX, clientY: e.clientY };
          this.ink.style.cursor = 'move';
          this.capture(e);
          e.preventDefault();
        }
        return;
      }
      const committed = this.model.editPoints(c.id);
      this.gesture = {
        kind: 'stroke', pointerId: e.pointerId, canvas: c, ink: { x: [], y: [], p: [] },
        old: committed ? this.curveSamples(c.id, committed) : null,
        simulate: e.pointerType !== 'pen',
      };
      this.on.select(c.id);
      this.addPoint(x, y, e.pressure);
    }
    this.capture(e);
    e.preventDefault();
    this.dirty = true;
  }

  /**
   * A second finger: whatever the first one began (a stroke, a drag) is taken back, and the two
   * pinch (zoom about their midpoint) and pan (the midpoint moves the face with it).
   */
  private startPinch(e: PointerEvent): void {
    const g = this.gesture;
    if (g && g.kind !== 'pan' && g.kind !== 'pinch') this.on.cancel(g.canvas.id);
    const [a, b] = [...this.touches.keys()];
    const [pa, pb] = [this.touches.get(a)!, this.touches.get(b)!];
    const r = this.ink.getBoundingClientRect();
    const mid = [(pa[0] + pb[0]) / 2, (pa[1] + pb[1]) / 2];
    this.gesture = {
      kind: 'pinch', pointerId: a, other: b, dist: Math.max(1, Math.hypot(pa[0] - pb[0], pa[1] - pb[1])),
      at: [this.view.x + (mid[0] - r.left) / this.scale, this.view.y + (mid[1] - r.top) / this.scale], zoom: this.zoom,
    };
    this.focusMode = false;
    this.capture(e);
    e.preventDefault();
    this.dirty = true;
  }

  private pinchMove(g: Extract<Gesture, { kind: 'pinch' }>): void {
    const pa = this.touches.get(g.pointerId);
    const pb = this.touches.get(g.other);
    if (!pa || !pb) return;
    const win = this.model.setup.drawingWindow;
    const r = this.ink.getBoundingClientRect();
    const zoom = Math.min(MAX_ZOOM, Math.max(1, (g.zoom * Math.hypot(pa[0] - pb[0], pa[1] - pb[1])) / g.dist));
    const scale = this.fit * zoom;
    // The drawing-window point first under the fingers' midpoint stays under it.
    const x = g.at[0] - ((pa[0] + pb[0]) / 2 - r.left) / scale;
    const y = g.at[1] - ((pa[1] + pb[1]) / 2 - r.top) / scale;
    const w = win.width / zoom;
    const h = win.height / zoom;
    this.setView(viewAt(win, zoom, x + w / 2, y + h / 2));
  }

  private capture(e: PointerEvent): void {
    try {
      this.ink.setPointerCapture(e.pointerId);
    } catch {
      // Synthetic events (automation) have no active pointer to capture; the gesture still works.
    }
  }

  private addPoint(x: number, y: number, pressure: number): void {
    const g = this.gesture;
    if (!g || (g.kind !== 'stroke' && g.kind !== 'drag')) return;
    const n = g.ink.x.length;
    if (n && g.ink.x[n - 1] === x && g.ink.y[n - 1] === y) return;
    g.ink.x.push(x);
    g.ink.y.push(y);
    g.ink.p.push(pressure > 0 ? pressure : 0.5);
  }

  private move(e: PointerEvent): void {
    if (this.touches.has(e.pointerId)) this.touches.set(e.pointerId, [e.clientX, e.clientY]);
    const g = this.gesture;
    if (!g) {
      // Hovering a handle shows that it can be dragged.
      if (e.pointerType !== 'touch') {
        const [x, y] = this.toWindow(e);
        this.ink.style.cursor = this.grab(x, y) ? 'grab' : 'crosshair';
      }
      return;
    }
    if (g.kind === 'pinch') {
      if (e.pointerId === g.pointerId || e.pointerId === g.other) this.pinchMove(g);
      return;
    }
    if (g.pointerId !== e.pointerId) return;
    if (g.kind === 'pan') {
      const dx = (g.clientX - e.clientX) / this.scale;
      const dy = (g.clientY - e.clientY) / this.scale;
      g.clientX = e.clientX;
      g.clientY = e.clientY;
      this.focusMode = false;
      this.setView(panView(this.view, this.model.setup.drawingWindow, dx, dy));
      return;
    }
    // High-rate pens deliver several samples per event: keep them all for the stroke's shape.
    const events = typeof e.getCoalescedEvents === 'function' ? e.getCoalescedEvents() : [];
    if (events.length) for (const ce of events) { const [x, y] = this.toWindow(ce); this.addPoint(x, y, ce.pressure); }
    else { const [x, y] = this.toWindow(e); this.addPoint(x, y, e.pressure); }
    if (g.kind === 'stroke') {
      if (g.ink.x.length >= 2) {
        const { polyline, partial } = this.polyline(g.canvas, g.ink, g.old);
        this.on.strokeMove(g.canvas.id, polyline, partial);
      }
    } else {
      const redraw = this.redrawFromHandle(g);
      g.redraw = redraw !== null;
      if (redraw) {
        this.on.strokeMove(g.canvas.id, redraw.polyline, redraw.partial);
      } else {
        const [x, y] = this.toWindow(e);
        const c = g.canvas;
        g.points[2 * g.index] = clamp(x - c.x, 0, c.width);
        g.points[2 * g.index + 1] = clamp(y - c.y, 0, c.height);
        if (g.points.length === 4) keepSide(g.points, g.index as 0 | 1, g.pressed, GRAB_TOLERANCE_CSS / this.scale);
        this.on.dragMove(c.id, g.points);
      }
    }
    this.dirty = true;
  }

  private up(e: PointerEvent): void {
    this.touches.delete(e.pointerId);
    const g = this.gesture;
    // A pinch ends with either finger; the one left draws nothing until it is lifted too.
    if (g?.kind === 'pinch' && (e.pointerId === g.pointerId || e.pointerId === g.other)) { this.gesture = null; this.dirty = true; return; }
    if (!g || g.pointerId !== e.pointerId) return;
    this.gesture = null;
    if (g.kind === 'pan') {
      this.ink.style.cursor = 'crosshair';
      return;
    }
    if (g.kind === 'stroke') {
      // (a tap that jittered by a pixel or two is still a tap, not a stroke collapsing the curve to a point)
      let reach = 0;
      for (let i = 1; i < g.ink.x.length; i++) reach = Math.max(reach, Math.hypot(g.ink.x[i] - g.ink.x[0], g.ink.y[i] - g.ink.y[0]));
      if (g.ink.x.length >= 2 && reach * this.scale >= TAP_SLOP_CSS) {
        const { polyline, partial } = this.polyline(g.canvas, g.ink, g.old);
        this.endStroke(g.canvas, polyline, partial);
      } else {
        this.on.cancel(g.canvas.id); // a tap only selects the canvas
      }
    } else if (g.kind === 'drag') {
      const redraw = this.redrawFromHandle(g);
      if (redraw) this.endStroke(g.canvas, redraw.polyline, redraw.partial);
      else this.on.dragEnd(g.canvas.id, g.points);
    }
    this.dirty = true;
  }

  /** A stroke drawn: the curve, unless it is one that would squeeze or stack the joints (said). */
  private endStroke(c: Canvas, polyline: Float64Array, partial: boolean): void {
    if (!partial && c.jointNames.length > 1 && spanOf(polyline) < SHORT_STROKE_FRACTION * Math.max(c.width, c.height)) {
      this.on.cancel(c.id, `That stroke was too short for ${c.label || c.id}: it would squeeze its ${c.jointNames.length} joints together. Draw across the box, or from the curve back to it to change a part.`);
    } else if (!partial && c.jointNames.length >= 3 && acrossRest(polyline, this.model.neutral(c.id))) {
      this.on.cancel(c.id, `That stroke ran across ${c.label || c.id}'s curve (up and down where its joints run side by side): it would stack them and fold the skin. Draw along the box, as its dashed rest curve runs.`);
    } else {
      this.on.strokeEnd(c.id, polyline, partial);
    }
  }

  private cancel(e: PointerEvent): void {
    this.touches.delete(e.pointerId);
    const g = this.gesture;
    if (g?.kind === 'pinch' && (e.pointerId === g.pointerId || e.pointerId === g.other)) { this.gesture = null; this.dirty = true; return; }
    if (!g || g.pointerId !== e.pointerId) return;
    this.gesture = null;
    if (g.kind !== 'pan' && g.kind !== 'pinch') this.on.cancel(g.canvas.id);
    this.dirty = true;
  }

  /** The stroke so far in canvas px, merged with the old curve when it is a partial modification. */
  private polyline(c: Canvas, ink: Ink, old: Float64Array | null): { polyline: Float64Array; partial: boolean; whole: boolean } {
    const n = ink.x.length;
    const stroke = new Float64Array(2 * n);
    for (let i = 0; i < n; i++) { stroke[2 * i] = ink.x[i] - c.x; stroke[2 * i + 1] = ink.y[i] - c.y; }
    return mergePartialStroke(old, stroke, PARTIAL_TOLERANCE_CSS / this.scale);
  }

  /**
   * A drag that began on an edit point but came back to the old curve further along it than
   * halfway to the nearest other edit point (and at least two handle radii) redraws that stretch
   * — or all of the curve, when it began on an end's point and came back at the other end: the
   * merged curve, or null while it is still a drag. Edit points ~20 px apart leave little curve
   * between their handles, so partial strokes and redraws mostly start on one.
   */
  private redrawFromHandle(g: Extract<Gesture, { kind: 'drag' }>): { polyline: Float64Array; partial: boolean } | null {
    // Two edit points: a straight segment, with no stretch between its handles to redraw (the
    // merged stroke would put the dragged point back where it was pressed): a press on one drags it.
    if (g.ink.x.length < 2 || g.pressed.length === 4) return null;
    const { polyline, partial, whole } = this.polyline(g.canvas, g.ink, g.old);
    if (!partial && !whole) return this.pastNeighbour(g) ? { polyline, partial: false } : null;
    const c = g.canvas;
    const n = g.ink.x.length;
    const along = alongCurve(g.old, g.ink.x[0] - c.x, g.ink.y[0] - c.y, g.ink.x[n - 1] - c.x, g.ink.y[n - 1] - c.y);
    // (the edit points as pressed: the live ones follow the pointer, and would move the threshold with it)
    const ep = g.pressed;
    let gap = Infinity;
    for (let i = 0; i < ep.length / 2; i++) {
      if (i !== g.index) gap = Math.min(gap, Math.hypot(ep[2 * i] - ep[2 * g.index], ep[2 * i + 1] - ep[2 * g.index + 1]));
    }
    const reach = Math.max(gap === Infinity ? 0 : 0.5 * gap, (2 * GRAB_TOLERANCE_CSS) / this.scale);
    return along > reach ? { polyline, partial } : null;
  }

  /**
   * Whether a drag of an end's edit point has gone past its neighbour along the curve's chord: a
   * stroke begun on that point (a redraw ending away from the old curve's far end), not a drag,
   * which would pull a mouth corner across the mouth and fold it.
   */
  private pastNeighbour(g: Extract<Gesture, { kind: 'drag' }>): boolean {
    const ep = g.pressed;
    const n = ep.length / 2;
    if (n < 2 || (g.index !== 0 && g.index !== n - 1)) return false;
    const ux = ep[2 * n - 2] - ep[0];
    const uy = ep[2 * n - 1] - ep[1];
    if (Math.hypot(ux, uy) < 1e-9) return false;
    const along = (x: number, y: number) => (x - ep[0]) * ux + (y - ep[1]) * uy;
    const k = g.ink.x.length - 1;
    const at = along(g.ink.x[k] - g.canvas.x, g.ink.y[k] - g.canvas.y);
    return g.index === 0 ? at > along(ep[2], ep[3]) : at < along(ep[2 * n - 4], ep[2 * n - 3]);
  }

  private curveSamples(id: string, ep: ArrayLike<number>): Float64Array {
    let key = '';
    for (let i = 0; i < ep.length; i++) key += ep[i].toFixed(3) + ',';
    const hit = this.curveCache.get(id);
    if (hit && hit.key === key) return hit.samples;
    const samples = ep.length >= 4 ? sampleNurbs(interpolateNurbs(ep), CURVE_SAMPLES) : Float64Array.from(ep);
    this.curveCache.set(id, { key, samples });
    return samples;
  }

  // ---- drawing -------------------------------------------------------------------------------

  /** Redraws when something changed; call once per animation frame. */
  draw(): void {
    // Following the selection: another canvas selected (and no gesture under way) → zoom to it.
    if (this.focusMode && !this.gesture && this.model.selected !== this.focusedId) {
      const v = this.focusedView(this.model.selected);
      if (v) this.setView(v);
    }
    if (!this.dirty) return;
    this.dirty = false;
    const ctx = this.ctx;
    const k = this.scale * this.dpr;
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.clearRect(0, 0, this.ink.width, this.ink.height);
    ctx.setTransform(k, 0, 0, k, -this.view.x * k, -this.view.y * k);
    const px = 1 / this.scale; // one CSS pixel in drawing-window units
    this.placeLabels();
    for (const c of this.model.setup.canvases) {
      const selected = c.id === this.model.selected;
      ctx.fillStyle = selected ? 'rgba(224, 85, 43, 0.08)' : 'rgba(255, 255, 255, 0.10)';
      ctx.fillRect(c.x, c.y, c.width, c.height);
      ctx.lineWidth = (selected ? 2 : 1.2) * px;
      ctx.strokeStyle = selected ? 'rgba(224, 85, 43, 0.95)' : 'rgba(29, 35, 48, 0.55)';
      ctx.strokeRect(c.x, c.y, c.width, c.height);

      const ghost = this.model.neutral(c.id);
      this.pathCurve(c, this.curveSamples(`ghost:${c.id}`, ghost));
      ctx.setLineDash([4 * px, 4 * px]);
      ctx.lineWidth = 1.5 * px;
      ctx.strokeStyle = 'rgba(255, 255, 255, 0.85)';
      ctx.stroke();
      ctx.strokeStyle = 'rgba(29, 35, 48, 0.35)';
      ctx.lineWidth = 0.8 * px;
      ctx.stroke();
      ctx.setLineDash([]);
      for (let i = 0; i < ghost.length / 2; i++) {
        ctx.beginPath();
        ctx.arc(c.x + ghost[2 * i], c.y + ghost[2 * i + 1], 2.5 * px, 0, Math.PI * 2);
        ctx.strokeStyle = 'rgba(29, 35, 48, 0.4)';
        ctx.stroke();
      }

      const boxes = selected ? this.model.limitBoxes?.(c.id) : null;
      if (boxes) {
        ctx.setLineDash([3 * px, 3 * px]);
        ctx.lineWidth = 1.2 * px;
        ctx.strokeStyle = 'rgba(217, 119, 6, 0.8)';
        for (let i = 0; i < boxes.length; i += 4) ctx.strokeRect(c.x + boxes[i], c.y + boxes[i + 1], boxes[i + 2] - boxes[i], boxes[i + 3] - boxes[i + 1]);
        ctx.setLineDash([]);
      }
      const ep = this.model.editPoints(c.id);
      if (selected && document.activeElement === this.ink) {
        // The keyboard's edit point: a ring around it (on the rest curve while undrawn).
        const at = ep && ep.length === ghost.length ? ep : ghost;
        const i = Math.min(this.keyPoint, at.length / 2 - 1);
        ctx.beginPath();
        ctx.arc(c.x + at[2 * i], c.y + at[2 * i + 1], 9 * px, 0, Math.PI * 2);
        ctx.lineWidth = 2 * px;
        ctx.strokeStyle = '#facc15';
        ctx.stroke();
      }
      if (ep) {
        this.pathCurve(c, this.curveSamples(c.id, ep));
        ctx.lineWidth = 3.5 * px;
        ctx.strokeStyle = 'rgba(255, 255, 255, 0.9)';
        ctx.stroke();
        ctx.lineWidth = 2 * px;
        ctx.strokeStyle = selected ? '#c2410c' : '#1d4ed8';
        ctx.stroke();
        this.drawHeld(c, ep, px); // under the edit points, which stay on top to be grabbed
        const dragging = this.gesture?.kind === 'drag' && !this.gesture.redraw && this.gesture.canvas.id === c.id ? this.gesture.index : -1;
        for (let i = 0; i < ep.length / 2; i++) {
          ctx.beginPath();
          ctx.arc(c.x + ep[2 * i], c.y + ep[2 * i + 1], (i === dragging ? 6 : 4.5) * px, 0, Math.PI * 2);
          ctx.fillStyle = i === dragging ? '#facc15' : '#ffffff';
          ctx.fill();
          ctx.lineWidth = 1.6 * px;
          ctx.strokeStyle = selected ? '#c2410c' : '#1d4ed8';
          ctx.stroke();
        }
      }
    }
    const g = this.gesture;
    if ((g?.kind === 'stroke' || (g?.kind === 'drag' && g.redraw)) && g.ink.x.length) {
      const pts = g.ink.x.map((x, i) => [x, g.ink.y[i], g.ink.p[i]]);
      const outline = getStroke(pts, { size: 7 * px, thinning: 0.55, smoothing: 0.5, streamline: 0.35, simulatePressure: g.simulate, last: false });
      if (outline.length) {
        ctx.beginPath();
        ctx.moveTo(outline[0][0], outline[0][1]);
        for (let i = 1; i < outline.length; i++) ctx.lineTo(outline[i][0], outline[i][1]);
        ctx.closePath();
        ctx.fillStyle = 'rgba(29, 35, 48, 0.55)';
        ctx.fill();
      }
    }
  }

  /**
   * Where a held joint went instead of its edit point: a tether from the edit point to a ring,
   * amber for the setup's limit, red for a collision (the joints overlay's colours).
   */
  private drawHeld(c: Canvas, ep: ArrayLike<number>, px: number): void {
    const held = this.model.held?.(c.id);
    if (!held?.length) return;
    const ctx = this.ctx;
    for (const h of held) {
      const ex = c.x + ep[2 * h.index];
      const ey = c.y + ep[2 * h.index + 1];
      const hx = c.x + h.x;
      const hy = c.y + h.y;
      if (Math.hypot(hx - ex, hy - ey) < HELD_MIN_CSS * px) continue;
      const colour = h.by === 'limit' ? '#d97706' : '#dc2626';
      ctx.beginPath();
      ctx.moveTo(ex, ey);
      ctx.lineTo(hx, hy);
      ctx.lineWidth = 2.5 * px;
      ctx.strokeStyle = colour;
      ctx.stroke();
      ctx.beginPath();
      ctx.arc(hx, hy, 4 * px, 0, Math.PI * 2);
      ctx.fillStyle = 'rgba(255, 255, 255, 0.85)';
      ctx.fill();
      ctx.lineWidth = 1.8 * px;
      ctx.stroke();
    }
  }

  private pathCurve(c: Canvas, samples: ArrayLike<number>): void {
    const ctx = this.ctx;
    ctx.beginPath();
    for (let i = 0; i < samples.length / 2; i++) {
      const x = c.x + samples[2 * i];
      const y = c.y + samples[2 * i + 1];
      if (i === 0) ctx.moveTo(x, y); else ctx.lineTo(x, y);
    }
  }
}

/**
 * Strokes more than this angle (degrees) off the rest curve's direction run across it (checked on
 * canvases of three joints or more, which such a stroke stacks: a steep angry brow still draws).
 */
const ACROSS_DEG = 72;

/**
 * Whether a stroke (flat x,y) runs across the canvas's rest curve (its edit points, flat x,y):
 * its chord (first to last point) is more than `ACROSS_DEG` off the rest chord either way. A stroke
 * that comes back near where it began (a loop, chord under half its extent) has no direction and
 * is never across; nor is anything on a canvas of one joint.
 */
export function acrossRest(stroke: Float64Array, rest: ArrayLike<number>): boolean {
  if (rest.length < 4 || stroke.length < 4) return false;
  const rx = rest[rest.length - 2] - rest[0], ry = rest[rest.length - 1] - rest[1];
  const sx = stroke[stroke.length - 2] - stroke[0], sy = stroke[stroke.length - 1] - stroke[1];
  const r = Math.hypot(rx, ry), c = Math.hypot(sx, sy);
  if (!(r > 0) || c < 0.5 * spanOf(stroke)) return false;
  return Math.abs(rx * sx + ry * sy) / (r * c) < Math.cos((ACROSS_DEG * Math.PI) / 180);
}

/** The larger side of the bounding box of flat x,y points. */
function spanOf(p: Float64Array): number {
  let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
  for (let i = 0; i < p.length; i += 2) {
    x0 = Math.min(x0, p[i]); x1 = Math.max(x1, p[i]);
    y0 = Math.min(y0, p[i + 1]); y1 = Math.max(y1, p[i + 1]);
  }
  return Math.max(x1 - x0, y1 - y0);
}

function centreDistance(c: Canvas, x: number, y: number): number {
  return Math.hypot((x - c.x - c.width / 2) / c.width, (y - c.y - c.height / 2) / c.height);
}

function clamp(v: number, lo: number, hi: number): number {
  return v < lo ? lo : v > hi ? hi : v;
}

/** The CSS size of a canvas frame's move and resize grips (style.css: larger for touch). */
function gripSize(): number {
  return matchMedia('(pointer: coarse)').matches ? 32 : 22;
}
