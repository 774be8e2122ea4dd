/**
 * The part of the drawing window on screen, in drawing-window px (y down). It always has the
 * drawing window's aspect ratio, so zooming never changes the layout around it: the whole window
 * is zoom 1, a view half as wide is zoom 2. Pure functions; ui/drawing-window.ts applies them.
 */
export interface DrawingView {
  x: number;
  y: number;
  width: number;
  height: number;
}

interface Size { width: number; height: number }
interface Box { x: number; y: number; width: number; height: number }

/** Deepest zoom: a lid canvas fills the window at about this. */
export const MAX_ZOOM = 8;
/** Room left around a focused canvas, as a fraction of its size on each side. */
export const FOCUS_MARGIN = 0.3;

export function fullView(window: Size): DrawingView {
  return { x: 0, y: 0, width: window.width, height: window.height };
}

/** How many times the view magnifies the whole drawing window. */
export function viewZoom(view: DrawingView, window: Size): number {
  return window.width / view.width;
}

/**
 * A view of `zoom` (clamped to [1, MAX_ZOOM]) centred as near (cx, cy) as the drawing window
 * allows: a view never shows past the window's edges.
 */
export function viewAt(window: Size, zoom: number, cx: number, cy: number): DrawingView {
  const z = Math.min(MAX_ZOOM, Math.max(1, Number.isFinite(zoom) ? zoom : 1));
  const width = window.width / z;
  const height = window.height / z;
  return {
    x: clamp(cx - width / 2, 0, window.width - width),
    y: clamp(cy - height / 2, 0, window.height - height),
    width,
    height,
  };
}

/** The view that shows `box` (a canvas) as large as fits with FOCUS_MARGIN around it, centred. */
export function focusView(box: Box, window: Size): DrawingView {
  const k = 1 + 2 * FOCUS_MARGIN;
  const zoom = Math.min(window.width / (box.width * k), window.height / (box.height * k));
  return viewAt(window, zoom, box.x + box.width / 2, box.y + box.height / 2);
}

/**
 * Zooms by `factor` keeping the drawing-window point (px, py) where it is on screen (the wheel
 * under the cursor), within the zoom limits and the window's edges.
 */
export function zoomViewAt(view: DrawingView, window: Size, factor: number, px: number, py: number): DrawingView {
  const zoom = Math.min(MAX_ZOOM, Math.max(1, viewZoom(view, window) * factor));
  const width = window.width / zoom;
  const height = window.height / zoom;
  // (px − x) / width stays the same fraction across the view.
  const fx = (px - view.x) / view.width;
  const fy = (py - view.y) / view.height;
  return viewAt(window, zoom, px - fx * width + width / 2, py - fy * height + height / 2);
}

/** Moves the view by (dx, dy) drawing-window px, within the window's edges. */
export function panView(view: DrawingView, window: Size, dx: number, dy: number): DrawingView {
  return viewAt(window, viewZoom(view, window), view.x + dx + view.width / 2, view.y + dy + view.height / 2);
}

function clamp(v: number, lo: number, hi: number): number {
  return v < lo ? lo : v > hi ? hi : v;
}
