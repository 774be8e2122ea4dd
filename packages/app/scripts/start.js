#!/usr/bin/env node
// Builds the app (unless SKETCH_EXPRESS_NO_BUILD=1 and a build exists) and serves it with the
// repository's assets/ on http://127.0.0.1:$PORT (default 5173; PORT=0 picks a free port).
// SKETCH_EXPRESS_DEV=1 also serves the third-party rigs of ../shared/fixtures under /dev/ with a
// dev-only character list, for development before the bundled characters exist.
import { createServer } from 'node:http';
import { createReadStream, existsSync, statSync } from 'node:fs';
import { dirname, extname, join, normalize, resolve, sep } from 'node:path';
import { fileURLToPath } from 'node:url';

const appDir = resolve(dirname(fileURLToPath(import.meta.url)), '..');
const repoDir = resolve(appDir, '..', '..');
// SKETCH_EXPRESS_DIST builds and serves elsewhere: test servers started side by side each get
// their own, so one build never empties the folder another server is serving.
const distDir = resolve(process.env.SKETCH_EXPRESS_DIST ?? join(appDir, 'dist'));
const assetsDir = join(repoDir, 'assets');
const fixturesDir = resolve(process.env.SKETCH_EXPRESS_FIXTURES ?? join(repoDir, '..', 'shared', 'fixtures', 'rigs'));
const devDir = join(appDir, 'test', 'fixtures');
const dev = process.env.SKETCH_EXPRESS_DEV === '1';

const TYPES = {
  '.html': 'text/html; charset=utf-8', '.js': 'text/javascript; charset=utf-8', '.css': 'text/css; charset=utf-8',
  '.json': 'application/json; charset=utf-8', '.xml': 'application/xml; charset=utf-8', '.glb': 'model/gltf-binary',
  '.gltf': 'model/gltf+json', '.png': 'image/png', '.jpg': 'image/jpeg', '.svg': 'image/svg+xml', '.bin': 'application/octet-stream',
  '.ico': 'image/x-icon', '.txt': 'text/plain; charset=utf-8', '.md': 'text/plain; charset=utf-8',
};

async function buildApp() {
  if (process.env.SKETCH_EXPRESS_NO_BUILD === '1' && existsSync(join(distDir, 'index.html'))) return;
  const { build } = await import('vite');
  await build({ configFile: join(appDir, 'vite.config.ts'), logLevel: 'warn', build: { outDir: distDir } });
}

/** Maps a URL path into base, refusing anything that climbs out of it. */
function inside(base, urlPath) {
  const file = normalize(join(base, urlPath));
  return file === base || file.startsWith(base + sep) ? file : null;
}

function route(pathname) {
  if (pathname.startsWith('/assets/')) return inside(assetsDir, pathname.slice('/assets/'.length));
  if (dev && pathname.startsWith('/dev/rigs/')) return inside(fixturesDir, pathname.slice('/dev/rigs/'.length));
  if (dev && pathname.startsWith('/dev/')) return inside(devDir, pathname.slice('/dev/'.length));
  return inside(distDir, pathname === '/' ? 'index.html' : pathname.slice(1));
}

function send(res, status, text) {
  res.writeHead(status, { 'content-type': 'text/plain; charset=utf-8' });
  res.end(text);
}

export async function startServer({ port = Number(process.env.PORT ?? 5173), host = '127.0.0.1' } = {}) {
  await buildApp();
  const server = createServer(async (req, res) => {
    try {
      const { pathname } = new URL(req.url ?? '/', 'http://localhost');
      const file = route(decodeURIComponent(pathname));
      if (!file || !existsSync(file) || !statSync(file).isFile()) return send(res, 404, 'not found');
      const type = TYPES[extname(file).toLowerCase()] ?? 'application/octet-stream';
      const hashed = file.startsWith(join(distDir, 'app-assets'));
      res.writeHead(200, {
        'content-type': type,
        'content-length': statSync(file).size,
        'cache-control': hashed ? 'public, max-age=31536000, immutable' : 'no-cache',
      });
      if (req.method === 'HEAD') return res.end();
      createReadStream(file).pipe(res);
    } catch (err) {
      send(res, 500, String(err));
    }
  });
  await new Promise((ok, fail) => { server.once('error', fail); server.listen(port, host, ok); });
  const address = server.address();
  const url = `http://${host}:${typeof address === 'object' && address ? address.port : port}/`;
  return { server, url, close: () => new Promise((ok) => server.close(() => ok())) };
}

if (process.argv[1] && resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
  startServer().then(({ url }) => {
    console.log(`Sketch Express is running at ${url}${dev ? '?characters=dev/characters.json' : ''}`);
  }, (err) => {
    console.error(`error: ${err.message ?? err}`);
    process.exit(1);
  });
}
