import type { Gaze, Setup } from '@sketch-express/core';

export interface GazePadHost {
  /** Where the eyes look now (null: straight ahead). */
  getGaze(): Gaze | null;
  /** A new gaze: `live` while dragging (no undo step yet), final on release or a key press. */
  setGaze(gaze: Gaze | null, live: boolean): void;
  /** Takes back the last undo step (a double-click's first click, so "look ahead" is one step). */
  undo(): void;
}

/** A double-click within this long of its first click makes one undo step with it (ms). */
const DOUBLE_CLICK_MS = 600;

/** Side of the pad as a fraction of the drawing window's smaller side. */
const SIZE = 0.26;
const STEP = 0.1;

/**
 * The gaze pad (beyond the paper): a small square on the drawing window where the eyes look —
 * press or drag in it and the character's eyes follow the pen (its centre is straight ahead, the
 * left edge the viewer's left), double-click or Home to look ahead again. Keyboard: arrows move
 * the gaze by 0.1 (Shift: 0.25). Placed in a corner of the drawing window no canvas covers
 * (smaller if need be; over the bottom-left corner when every corner is taken).
 */
export class GazePad {
  readonly el: HTMLDivElement;
  private readonly dot: HTMLSpanElement;
  /** Onion skin: where the previous (warm) and next (cool) keys look. */
  private readonly ghosts: [HTMLSpanElement, HTMLSpanElement];
  private dragging: number | null = null;
  /** The gaze when the pointer went down, and when its release last made an undo step (event time, ms). */
  private pressedFrom: Gaze | null = null;
  private stepAt = -Infinity;

  constructor(parent: HTMLElement, private readonly host: GazePadHost) {
    this.el = document.createElement('div');
    this.el.className = 'gaze-pad';
    this.el.id = 'gaze-pad';
    this.el.tabIndex = 0;
    this.el.setAttribute('role', 'slider');
    this.el.setAttribute('aria-label', 'Gaze: where the eyes look. Drag in the square; arrow keys move, Home looks straight ahead');
    this.el.title = 'Gaze: press or drag here and the eyes look there; double-click looks straight ahead';
    const label = document.createElement('span');
    label.className = 'canvas-label';
    label.textContent = 'Gaze';
    this.dot = document.createElement('span');
    this.dot.className = 'gaze-dot';
    this.ghosts = [0, 1].map((i) => {
      const g = document.createElement('span');
      g.className = `gaze-ghost ${i ? 'next' : 'prev'}`;
      g.hidden = true;
      return g;
    }) as [HTMLSpanElement, HTMLSpanElement];
    this.el.append(label, ...this.ghosts, this.dot);
    parent.append(this.el);
    this.el.addEventListener('pointerdown', (e) => {
      e.preventDefault();
      e.stopPropagation();
      this.el.focus();
      this.el.setPointerCapture(e.pointerId);
      this.dragging = e.pointerId;
      this.pressedFrom = this.host.getGaze();
      this.host.setGaze(this.gazeAt(e), true);
    });
    this.el.addEventListener('pointermove', (e) => {
      if (this.dragging !== e.pointerId) return;
      for (const c of e.getCoalescedEvents?.() ?? [e]) this.host.setGaze(this.gazeAt(c), true);
    });
    const end = (e: PointerEvent) => {
      if (this.dragging !== e.pointerId) return;
      this.dragging = null;
      const g = this.gazeAt(e);
      this.host.setGaze(g, false);
      // (the first click of a double-click: remember that it made an undo step)
      const from = this.pressedFrom;
      const changed = !from || from[0] !== g[0] || from[1] !== g[1];
      if (changed) this.stepAt = e.timeStamp;
    };
    this.el.addEventListener('pointerup', end);
    this.el.addEventListener('pointercancel', end);
    this.el.addEventListener('dblclick', (e) => {
      e.preventDefault();
      // "look ahead" is one step: the gaze the first click set is taken back first
      if (e.timeStamp - this.stepAt < DOUBLE_CLICK_MS) this.host.undo();
      this.stepAt = -Infinity;
      this.host.setGaze(null, false);
    });
    this.el.addEventListener('keydown', (e) => {
      const g = this.host.getGaze() ?? [0, 0];
      const step = e.shiftKey ? 0.25 : STEP;
      const moves: Record<string, [number, number]> = { ArrowLeft: [-step, 0], ArrowRight: [step, 0], ArrowUp: [0, step], ArrowDown: [0, -step] };
      if (e.key === 'Home' || e.key === '0') {
        e.preventDefault();
        e.stopPropagation();
        this.host.setGaze(null, false);
      } else if (moves[e.key]) {
        e.preventDefault();
        e.stopPropagation();
        this.host.setGaze([clamp(g[0] + moves[e.key][0]), clamp(g[1] + moves[e.key][1])], false);
      }
    });
  }

  /** Shows the pad (when the main character has eye shapes) in a free corner of `setup`'s drawing window. */
  place(setup: Setup, visible: boolean): void {
    this.el.hidden = !visible;
    if (!visible) return;
    const { width: W, height: H } = setup.drawingWindow;
    const m = 0.015 * Math.min(W, H);
    // the first free corner (bottom left, bottom right, top left, top right), smaller if need be
    let spot: [number, number, number] | null = null;
    for (const k of [1, 0.8, 0.6]) {
      const s = k * SIZE * Math.min(W, H);
      const corners: [number, number][] = [[m, H - s - m], [W - s - m, H - s - m], [m, m], [W - s - m, m]];
      const free = corners.find(([x, y]) => setup.canvases.every((c) => x + s <= c.x || c.x + c.width <= x || y + s <= c.y || c.y + c.height <= y));
      if (free) { spot = [free[0], free[1], s]; break; }
    }
    const [x, y, s] = spot ?? [m, H - SIZE * Math.min(W, H) - m, SIZE * Math.min(W, H)];
    Object.assign(this.el.style, { left: `${(100 * x) / W}%`, top: `${(100 * y) / H}%`, width: `${(100 * s) / W}%`, height: `${(100 * s) / H}%` });
    this.refresh();
  }

  /** Hides the pad while the drawing window is zoomed in (it would cover the enlarged canvas). */
  conceal(on: boolean): void {
    this.el.style.visibility = on ? 'hidden' : '';
  }

  /** Moves the dot to the current gaze. */
  refresh(): void {
    const g = this.host.getGaze() ?? [0, 0];
    this.dot.style.left = `${50 + 50 * g[0]}%`;
    this.dot.style.top = `${50 - 50 * g[1]}%`;
    this.el.setAttribute('aria-valuetext', g[0] || g[1] ? `looking ${describe(g)}` : 'straight ahead');
  }

  /** Shows where the previous and next keys look (null hides a ghost). */
  showGhosts(prev: Gaze | null, next: Gaze | null): void {
    [prev, next].forEach((g, i) => {
      const el = this.ghosts[i];
      el.hidden = !g;
      if (g) Object.assign(el.style, { left: `${50 + 50 * g[0]}%`, top: `${50 - 50 * g[1]}%` });
    });
  }

  private gazeAt(e: PointerEvent): Gaze {
    const r = this.el.getBoundingClientRect();
    const u = r.width > 0 ? (e.clientX - r.left) / r.width : 0.5;
    const v = r.height > 0 ? (e.clientY - r.top) / r.height : 0.5;
    return [round(clamp(2 * u - 1)), round(clamp(1 - 2 * v))];
  }
}

function describe([x, y]: Gaze): string {
  const parts = [];
  if (Math.abs(y) >= 0.05) parts.push(y > 0 ? 'up' : 'down');
  if (Math.abs(x) >= 0.05) parts.push(x > 0 ? 'to the right' : 'to the left');
  return parts.join(' and ') || 'almost straight ahead';
}

function clamp(v: number): number {
  return Math.min(1, Math.max(-1, v));
}

function round(v: number): number {
  return Math.round(v * 1000) / 1000;
}
