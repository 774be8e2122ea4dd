import type { Browser, Page } from 'playwright-core';
// @ts-expect-error -- plain JS helper shared with the benchmark
import { launchBrowser, startApp } from '../scripts/harness.js';

export interface OpenApp {
  server: { url: string; close(): Promise<void> };
  chrome: { browser: Browser; close(): Promise<void> };
  page: Page;
  /** Uncaught page errors, as they happen. */
  errors: string[];
}

/** The built app served and opened at 1280×720 in headless Chromium, once the whole cast is in. */
export async function openApp(): Promise<OpenApp> {
  const server = await startApp({ dev: false });
  const chrome = await launchBrowser();
  const page: Page = await chrome.browser.newPage({ viewport: { width: 1280, height: 720 } });
  const errors: string[] = [];
  page.on('pageerror', (e) => errors.push(e.message));
  await page.goto(server.url);
  await page.waitForFunction(() => (window as any).sketchExpress);
  await page.evaluate(async () => { await (window as any).sketchExpress.ready; await (window as any).sketchExpress.castReady; });
  return { server, chrome, page, errors };
}
