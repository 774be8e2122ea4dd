import type { Canvas, Setup } from '@sketch-express/core';

export interface CanvasFramesModel {
  /** The setup being edited (canvases may have no joints yet). */
  setup(): Setup;
  selected(): string;
  select(id: string): void;
  /** A canvas was moved or resized: live while dragging, final on release / key up. */
  changed(canvas: Canvas, live: boolean): void;
}

const MIN_W = 30;
const MIN_H = 20;

/**
 * Editable frames over the drawing window while the setup wizard is open: a move grip and a
 * resize grip on the selected canvas (pointer drag, or arrow keys: 4 px, Shift 20 px; the other
 * canvases' grips are hidden by the style sheet, so they never cover a label). The frame bodies let
 * pointer events through, so drawing keeps working to preview the setup.
 */
export class CanvasFrames {
  private readonly layer: HTMLElement;

  constructor(private readonly frame: HTMLElement, private readonly model: CanvasFramesModel) {
    this.layer = document.createElement('div');
    this.layer.className = 'canvas-frames';
    this.layer.hidden = true;
    frame.append(this.layer);
  }

  show(on: boolean): void {
    this.layer.hidden = !on;
    if (on) this.render();
  }

  /** Drawing-window px → CSS px. */
  private get scale(): number {
    return this.frame.clientWidth / this.model.setup().drawingWindow.width || 1;
  }

  private key = '';
  private shown: Canvas[] = [];

  /** Redraws the frames; keeps the elements (and keyboard focus) when only places or selection changed. */
  render(): void {
    if (this.layer.hidden) return;
    const setup = this.model.setup();
    const k = this.scale;
    const key = setup.canvases.map((c) => `${c.id}:${c.label}:${c.jointNames.length === 0}`).join('|');
    if (key === this.key && setup.canvases.length === this.shown.length && setup.canvases.every((c, i) => c === this.shown[i])) {
      setup.canvases.forEach((c, i) => {
        const box = this.layer.children[i] as HTMLElement;
        place(box, c, k);
        box.classList.toggle('selected', c.id === this.model.selected());
      });
      return;
    }
    this.key = key;
    this.shown = [...setup.canvases];
    this.layer.replaceChildren();
    for (const c of setup.canvases) {
      const box = document.createElement('div');
      box.className = 'canvas-frame';
      box.classList.toggle('selected', c.id === this.model.selected());
      box.classList.toggle('empty', c.jointNames.length === 0);
      box.dataset.canvas = c.id;
      place(box, c, k);
      if (c.jointNames.length === 0) {
        const note = document.createElement('span');
        note.className = 'frame-note';
        note.textContent = `${c.label || c.id}: no joints yet`;
        box.append(note);
      }
      box.append(this.grip(c, 'move', '✥'), this.grip(c, 'resize', '◢'));
      this.layer.append(box);
    }
  }

  private grip(c: Canvas, kind: 'move' | 'resize', glyph: string): HTMLButtonElement {
    const b = document.createElement('button');
    b.type = 'button';
    b.className = `frame-grip ${kind}`;
    b.textContent = glyph;
    const name = c.label || c.id;
    b.setAttribute('aria-label', `${kind === 'move' ? 'Move' : 'Resize'} canvas ${name} (drag, or arrow keys)`);
    b.title = `${kind === 'move' ? 'Move' : 'Resize'} ${name}`;
    const setup = this.model.setup();
    const apply = (dx: number, dy: number, from: { x: number; y: number; width: number; height: number }) => {
      const W = setup.drawingWindow.width;
      const H = setup.drawingWindow.height;
      if (kind === 'move') {
        c.x = Math.round(clamp(from.x + dx, 0, W - c.width));
        c.y = Math.round(clamp(from.y + dy, 0, H - c.height));
      } else {
        c.width = Math.round(clamp(from.width + dx, MIN_W, W - c.x));
        c.height = Math.round(clamp(from.height + dy, MIN_H, H - c.y));
      }
      place(b.parentElement as HTMLElement, c, this.scale);
    };
    b.addEventListener('pointerdown', (e) => {
      if (e.pointerType === 'mouse' && e.button !== 0) return;
      e.preventDefault();
      e.stopPropagation();
      if (c.id !== this.model.selected()) this.model.select(c.id);
      const from = { x: c.x, y: c.y, width: c.width, height: c.height };
      const x0 = e.clientX;
      const y0 = e.clientY;
      const k = this.scale;
      try { b.setPointerCapture(e.pointerId); } catch { /* synthetic events */ }
      const move = (m: PointerEvent) => {
        if (m.pointerId !== e.pointerId) return;
        apply((m.clientX - x0) / k, (m.clientY - y0) / k, from);
        this.model.changed(c, true);
      };
      const up = (m: PointerEvent) => {
        if (m.pointerId !== e.pointerId) return;
        b.removeEventListener('pointermove', move);
        b.removeEventListener('pointerup', up);
        b.removeEventListener('pointercancel', up);
        this.model.changed(c, false);
      };
      b.addEventListener('pointermove', move);
      b.addEventListener('pointerup', up);
      b.addEventListener('pointercancel', up);
    });
    b.addEventListener('keydown', (e) => {
      const step = e.shiftKey ? 20 : 4;
      const d = { ArrowLeft: [-step, 0], ArrowRight: [step, 0], ArrowUp: [0, -step], ArrowDown: [0, step] }[e.key];
      if (!d) return;
      e.preventDefault();
      e.stopPropagation();
      apply(d[0], d[1], { x: c.x, y: c.y, width: c.width, height: c.height });
      this.model.changed(c, true);
    });
    b.addEventListener('keyup', (e) => { if (e.key.startsWith('Arrow')) this.model.changed(c, false); });
    b.addEventListener('focus', () => { if (c.id !== this.model.selected()) this.model.select(c.id); });
    return b;
  }
}

function place(el: HTMLElement, c: Canvas, k: number): void {
  el.style.left = `${c.x * k}px`;
  el.style.top = `${c.y * k}px`;
  el.style.width = `${c.width * k}px`;
  el.style.height = `${c.height * k}px`;
}

function clamp(v: number, lo: number, hi: number): number {
  return v < lo ? lo : v > hi ? hi : v;
}
