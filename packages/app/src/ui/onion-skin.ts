import { interpolateNurbs, sampleNurbs, type Pose, type Setup } from '@sketch-express/core';
import type { DrawingView } from './drawing-view.ts';

const SAMPLES = 64;
/** Previous key warm, next key cool: the usual onion-skin convention. */
const COLORS = { prev: 'rgba(220, 38, 38, 0.75)', next: 'rgba(22, 163, 74, 0.8)' } as const;

/**
 * Onion skin: the curves of the previous and next keys drawn faintly on every canvas of the
 * drawing window, on their own layer under the ink (so the drawing window's code is untouched).
 */
export class OnionSkin {
  private readonly ctx: CanvasRenderingContext2D;
  private last: { setup: Setup; prev: Pose | null; next: Pose | null } | null = null;

  /** `view`: the part of the drawing window shown (zoom), null for all of it. */
  constructor(private readonly layer: HTMLCanvasElement, private readonly view: () => DrawingView | null = () => null) {
    this.ctx = layer.getContext('2d')!;
    new ResizeObserver(() => this.redraw()).observe(layer);
  }

  draw(setup: Setup, prev: Pose | null, next: Pose | null): void {
    this.last = { setup, prev, next };
    this.redraw();
  }

  redraw(): void {
    const layer = this.layer;
    const dpr = Math.min(window.devicePixelRatio || 1, 2);
    const w = Math.max(1, Math.round(layer.clientWidth * dpr));
    const h = Math.max(1, Math.round(layer.clientHeight * dpr));
    if (layer.width !== w || layer.height !== h) { layer.width = w; layer.height = h; }
    const ctx = this.ctx;
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.clearRect(0, 0, w, h);
    if (!this.last) return;
    const { setup, prev, next } = this.last;
    const v = this.view() ?? { x: 0, y: 0, width: setup.drawingWindow.width };
    const k = w / v.width; // device px per drawing-window px
    ctx.setTransform(k, 0, 0, k, -v.x * k, -v.y * k);
    const px = dpr / k;
    for (const [pose, color] of [[prev, COLORS.prev], [next, COLORS.next]] as const) {
      if (!pose) continue;
      for (const c of setup.canvases) {
        const cp = pose.canvases[c.id];
        if (!cp || cp.editPoints.length !== c.jointNames.length) continue; // no stroke: the neutral ghost already shows it
        const ep = new Float64Array(2 * cp.editPoints.length);
        cp.editPoints.forEach(([u, v], i) => { ep[2 * i] = u * c.width; ep[2 * i + 1] = v * c.height; });
        const s = ep.length >= 4 ? sampleNurbs(interpolateNurbs(ep), SAMPLES) : ep;
        ctx.beginPath();
        for (let i = 0; i < s.length / 2; i++) {
          if (i === 0) ctx.moveTo(c.x + s[0], c.y + s[1]); else ctx.lineTo(c.x + s[2 * i], c.y + s[2 * i + 1]);
        }
        ctx.lineWidth = 2 * px;
        ctx.strokeStyle = color;
        ctx.stroke();
        for (let i = 0; i < ep.length / 2; i++) {
          ctx.beginPath();
          ctx.arc(c.x + ep[2 * i], c.y + ep[2 * i + 1], 2.5 * px, 0, Math.PI * 2);
          ctx.fillStyle = color;
          ctx.fill();
        }
      }
    }
  }
}
