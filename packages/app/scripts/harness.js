// Shared by the end-to-end tests and the benchmark: start the app server on a free port and
// drive Debian's chromium through playwright-core (never a downloaded browser).
import { spawn } from 'node:child_process';
import { existsSync, mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const appDir = resolve(dirname(fileURLToPath(import.meta.url)), '..');
const repoDir = resolve(appDir, '..', '..');
export const CHROMIUM = process.env.CHROMIUM ?? '/usr/bin/chromium';
const FIXTURE = resolve(repoDir, '..', 'shared', 'fixtures', 'rigs', 'makehuman_default_rig.glb');

/** Which characters the app can show here: the bundled cast, else the dev fixture, else none. */
export function characterSource() {
  if (existsSync(join(repoDir, 'assets', 'characters', 'index.json'))) return { query: '', dev: false };
  if (existsSync(FIXTURE)) return { query: '?characters=dev/characters.json', dev: true };
  return null;
}

/**
 * Starts scripts/start.js on a free port; resolves once it prints its URL. Each server builds
 * into its own temporary folder (`dist` in the result), removed by close(), so test files that
 * run in parallel never serve each other's half-written build.
 */
export function startApp({ dev = false, build = true } = {}) {
  const dist = build ? mkdtempSync(join(tmpdir(), 'sketch-express-dist-')) : join(appDir, 'dist');
  const child = spawn(process.execPath, [join(appDir, 'scripts', 'start.js')], {
    env: { ...process.env, PORT: '0', SKETCH_EXPRESS_DEV: dev ? '1' : '0', SKETCH_EXPRESS_NO_BUILD: build ? '0' : '1', SKETCH_EXPRESS_DIST: dist },
    stdio: ['ignore', 'pipe', 'pipe'],
  });
  const cleanup = () => { if (build) rmSync(dist, { recursive: true, force: true }); };
  let log = '';
  return new Promise((ok, fail) => {
    const timer = setTimeout(() => { child.kill(); fail(new Error(`app server did not start in 60 s:\n${log}`)); }, 60_000);
    const onData = (chunk) => {
      log += chunk;
      const m = /(http:\/\/127\.0\.0\.1:\d+\/)/.exec(log);
      if (m) {
        clearTimeout(timer);
        ok({
          url: m[1],
          dist,
          close: () => new Promise((done) => {
            if (child.exitCode !== null) { cleanup(); return done(); }
            child.once('exit', () => { cleanup(); done(); });
            child.kill();
          }),
        });
      }
    };
    child.stdout.on('data', onData);
    child.stderr.on('data', (c) => { log += c; });
    child.once('exit', (code) => { clearTimeout(timer); cleanup(); fail(new Error(`app server exited with ${code}:\n${log}`)); });
  });
}

/** Launches headless chromium with a fresh profile; close() also removes the profile. */
export async function launchBrowser() {
  const { chromium } = await import('playwright-core');
  const profile = mkdtempSync(join(tmpdir(), 'sketch-express-chromium-'));
  const browser = await chromium.launch({
    executablePath: CHROMIUM,
    ignoreDefaultArgs: true,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
      '--disable-component-update', '--disable-sync', '--enable-unsafe-swiftshader', '--remote-debugging-pipe', `--user-data-dir=${profile}`],
  });
  return {
    browser,
    close: async () => { await browser.close().catch(() => {}); rmSync(profile, { recursive: true, force: true }); },
  };
}

export function chromiumAvailable() {
  return existsSync(CHROMIUM);
}
