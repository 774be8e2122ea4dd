import type { Page } from 'playwright-core';

export interface CanvasRect { rect: { x: number; y: number; width: number; height: number } }

/** The drawing window re-lays out one frame after the side column changes (ResizeObserver): wait two frames. */
export function settle(page: Page): Promise<void> {
  return page.evaluate(() => new Promise<void>((r) => requestAnimationFrame(() => requestAnimationFrame(() => setTimeout(r, 50)))));
}

/** Draws with the mouse along f(u), u ∈ [0, 1], in canvas-relative coordinates (0..1 of its rect), 25 samples. */
export async function drawStroke(page: Page, c: CanvasRect, f: (u: number) => [number, number]): Promise<void> {
  const { x, y, width: w, height: h } = c.rect;
  const at = (u: number) => { const [a, b] = f(u); return [x + w * a, y + h * b] as const; };
  await page.mouse.move(...at(0));
  await page.mouse.down();
  for (let i = 1; i <= 24; i++) await page.mouse.move(...at(i / 24));
  await page.mouse.up();
}
