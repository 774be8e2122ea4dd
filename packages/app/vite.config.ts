import { defineConfig } from 'vite';

// The repository's own assets/ (characters, setups) are served next to the app by
// scripts/start.js, so the bundle goes to app-assets/ to keep the two apart.
export default defineConfig({
  root: import.meta.dirname,
  base: './',
  build: {
    outDir: 'dist',
    assetsDir: 'app-assets',
    emptyOutDir: true,
    target: 'es2022',
    chunkSizeWarningLimit: 1200,
    rollupOptions: {
      // @gltf-transform/core's NodeIO imports these lazily, only when used in Node; the app uses
      // WebIO. Left external, they stay unresolved dynamic imports the browser never reaches,
      // instead of a "module externalized for browser compatibility" warning on every build.
      external: ['node:fs', 'node:path'],
    },
  },
});
