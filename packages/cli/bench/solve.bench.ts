/**
 * npm run bench [-- --json]: the engine's per-event cost on a real head.
 * (a) incremental: one canvas re-solved from a growing stroke, Z-tangent + collisions (what the
 *     app does on every pointer move); (b) full solve of every canvas; (c) the same full solve with
 *     three's built-in brute-force raycast, in the same run, as the baseline.
 * (d) heap bytes allocated per incremental event, with the real surfaces and with their answers
 *     replayed from a tape (what the engine itself allocates).
 * (e) a head posed by blendshapes: the same character stripped of its bones and set up on skin
 *     points; its incremental event also fits the morph weights (createBlendshapeDriver).
 * Model: the default bundled character when present, else the MakeHuman rig from ../shared.
 */
import { existsSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { PerformanceObserver } from 'node:perf_hooks';
import { setFlagsFromString } from 'node:v8';
import { runInNewContext } from 'node:vm';
import { parseSetup, suggestBlendshapeSetup, type Solver } from '@sketch-express/core';
import { createBvhSurface } from '@sketch-express/three';
import { createModelBlendshapeDriver, createModelSolver, findSkinMesh, readBlendshapeHead } from '@sketch-express/three/gltf';
import { stripToBlendshapeHead } from '../test/blendshape-head.ts';
import { readModelBytes } from '../src/model/read-model.ts';
import { REPO_ROOT } from '../src/repo-root.ts';
import { createSurfaceTape } from './replay-surface.ts';

const json = process.argv.includes('--json');

function pickModel(): { model: string; setup: string } {
  const index = join(REPO_ROOT, 'assets/characters/index.json');
  if (existsSync(index)) {
    const [first] = JSON.parse(readFileSync(index, 'utf8')) as { model: string; setup: string }[];
    if (first && existsSync(join(REPO_ROOT, first.model))) return { model: join(REPO_ROOT, first.model), setup: join(REPO_ROOT, first.setup) };
  }
  return { model: join(process.env.SKETCH_EXPRESS_FIXTURES ?? join(REPO_ROOT, '../shared/fixtures/rigs'), 'makehuman_default_rig.glb'), setup: join(REPO_ROOT, 'packages/cli/bench/makehuman-default-rig.xml') };
}

function percentile(sorted: number[], p: number): number {
  return sorted[Math.min(sorted.length - 1, Math.floor((p / 100) * sorted.length))];
}

function time(fn: (i: number) => void, iterations: number): number[] {
  for (let i = 0; i < Math.min(200, iterations); i++) fn(i); // warm up
  const out: number[] = [];
  for (let i = 0; i < iterations; i++) {
    const t0 = performance.now();
    fn(i);
    out.push((performance.now() - t0) * 1000);
  }
  return out.sort((a, b) => a - b);
}

/** A smile-like stroke per canvas, densely sampled like a 240 Hz pen (n points). */
function stroke(width: number, height: number, n: number, phase: number): Float64Array {
  const p = new Float64Array(2 * n);
  for (let i = 0; i < n; i++) {
    const u = i / (n - 1);
    p[2 * i] = u * width;
    p[2 * i + 1] = height * (0.5 + 0.3 * Math.sin(phase) * Math.cos(Math.PI * (u - 0.5)) - 0.2 * Math.cos(2 * Math.PI * u));
  }
  return p;
}

function fullSolve(solver: Solver, strokes: Map<string, Float64Array[]>, i: number): void {
  for (const [id, list] of strokes) solver.setStroke(id, list[i % list.length]);
  solver.solve();
}

const { model: modelFile, setup: setupFile } = pickModel();
const model = await readModelBytes(new Uint8Array(readFileSync(modelFile)), modelFile);
const setup = parseSetup(readFileSync(setupFile, 'utf8'), { fileName: setupFile });
// Collisions on everywhere, so the benchmark pays for them.
const collide = { ...setup, canvases: setup.canvases.map((c) => ({ ...c, collisions: true, selfCollision: true })) };
const fast = createModelSolver(model, collide);
const naive = createModelSolver(model, collide, {}, { bvh: false });

const strokes = new Map<string, Float64Array[]>();
for (const c of setup.canvases) strokes.set(c.id, Array.from({ length: 16 }, (_, k) => stroke(c.width, c.height, 120, k)));
const busiest = setup.canvases.reduce((a, b) => (b.jointNames.length > a.jointNames.length ? b : a));
// Incremental: the stroke grows point by point as the pen moves.
const growing = stroke(busiest.width, busiest.height, 400, 1);
// The prefixes are views made once: a view made per event would be the harness's allocation,
// not the engine's.
const prefixes = Array.from({ length: 398 }, (_, k) => growing.subarray(0, 2 * (2 + k)));
const penEvent = (solver: Solver, i: number): void => {
  solver.setStroke(busiest.id, prefixes[i % 398]);
  solver.solve();
};
const incremental = time((i) => penEvent(fast, i), 20000);
const full = time((i) => fullSolve(fast, strokes, i), 2000);
const naiveFull = time((i) => fullSolve(naive, strokes, i), 20);

// (d) Allocation: heap growth over windows of events between which no garbage collection ran
// (collections are observed and such windows dropped); the median window, per event.
setFlagsFromString('--expose-gc');
const gc = runInNewContext('gc') as () => void;
const gcTimes: number[] = [];
const gcObserver = new PerformanceObserver((list) => { for (const e of list.getEntries()) gcTimes.push(e.startTime, e.startTime + e.duration); });
gcObserver.observe({ entryTypes: ['gc'] });
const WARM = 400, WINDOW = 50, WINDOWS = 15;
async function bytesPerEvent(solver: Solver): Promise<number> {
  for (let i = 0; i < WARM; i++) penEvent(solver, i);
  const perEvent: number[] = [];
  for (let w = 0; w < WINDOWS; w++) {
    gc();
    await new Promise((r) => setImmediate(r)); // let the observer see the forced collection first
    gcTimes.length = 0;
    const t0 = performance.now();
    const h0 = process.memoryUsage().heapUsed;
    for (let i = 0; i < WINDOW; i++) penEvent(solver, WARM + w * WINDOW + i);
    const h1 = process.memoryUsage().heapUsed;
    const t1 = performance.now();
    await new Promise((r) => setImmediate(r));
    if (gcTimes.some((t) => t >= t0 && t <= t1)) continue;
    perEvent.push((h1 - h0) / WINDOW);
  }
  if (!perEvent.length) return NaN;
  return perEvent.sort((a, b) => a - b)[perEvent.length >> 1];
}
const tape = createSurfaceTape(400_000);
const recorded = createModelSolver(model, collide, {}, { wrap: (s) => tape.record(s) });
const setupQueries = tape.queries; // rest offsets and normals, asked once at creation
const allocReal = await bytesPerEvent(recorded);
const queriesPerEvent = (tape.queries - setupQueries) / (WARM + WINDOW * WINDOWS);
const replayed = createModelSolver(model, collide, {}, { wrap: (s) => tape.replay(s.bounds) });
const allocEngine = await bytesPerEvent(replayed);
gcObserver.disconnect();
for (const name of recorded.jointNames) {
  const a = recorded.positions, b = replayed.positions;
  const j = recorded.jointNames.indexOf(name);
  for (let k = 0; k < 3; k++) if (a[3 * j + k] !== b[3 * j + k]) throw new Error(`bench: the replayed solve differs from the recorded one at joint ${name}`);
}

// (e) The same head without bones, posed through its blendshapes (when it has ARKit ones).
let blend: { solveOnly: number[]; withFit: number[]; shapes: number; allocFit: number } | null = null;
try {
  const skin = findSkinMesh(model, setup.skinMesh);
  const template = { setup, rest: model.joints, head: readBlendshapeHead(model, skin) };
  const headModel = await readModelBytes(new Uint8Array(readFileSync(modelFile)), modelFile);
  stripToBlendshapeHead(headModel.document);
  const headSkin = findSkinMesh(headModel, setup.skinMesh);
  const suggestion = suggestBlendshapeSetup({ template, head: readBlendshapeHead(headModel, headSkin), surface: createBvhSurface(headSkin), skinMesh: headSkin.name });
  const bsSolver = createModelSolver(headModel, suggestion.setup);
  const driver = createModelBlendshapeDriver(headModel, suggestion.setup, bsSolver.jointNames);
  const solveOnly = time((i) => penEvent(bsSolver, i), 5000);
  const withFit = time((i) => { penEvent(bsSolver, i); driver.update(bsSolver.positions, bsSolver.restPositions); }, 5000);
  const h0 = process.memoryUsage().heapUsed;
  for (let i = 0; i < 200; i++) driver.update(bsSolver.positions, bsSolver.restPositions);
  blend = { solveOnly, withFit, shapes: driver.fitted.length, allocFit: (process.memoryUsage().heapUsed - h0) / 200 };
} catch (e) {
  console.log(`(e) skipped: ${(e as Error).message}`);
}

const joints = setup.canvases.reduce((s, c) => s + c.jointNames.length, 0);
const skinTris = Math.max(...model.meshes.map((m) => m.index.length / 3));
const rows = [
  ['incremental (1 canvas, ' + busiest.jointNames.length + ' joints)', incremental],
  [`full (${setup.canvases.length} canvases, ${joints} joints)`, full],
  ['full, three brute-force raycast', naiveFull],
  ...(blend ? [
    ['blendshape head: incremental, solve only', blend.solveOnly],
    [`blendshape head: incremental + fit (${blend.shapes} shapes)`, blend.withFit],
  ] as const : []),
] as const;
console.log(`model ${modelFile.replace(REPO_ROOT + '/', '')} (${skinTris} skin triangles), setup ${setupFile.replace(REPO_ROOT + '/', '')}`);
console.log('case'.padEnd(44) + 'p50 µs'.padStart(12) + 'p99 µs'.padStart(12) + 'runs'.padStart(8));
for (const [name, t] of rows) {
  console.log(name.padEnd(44) + percentile(t, 50).toFixed(1).padStart(12) + percentile(t, 99).toFixed(1).padStart(12) + String(t.length).padStart(8));
}
const speedup = percentile(naiveFull, 50) / percentile(full, 50);
console.log(`speedup (brute-force full p50 / BVH full p50): ${speedup.toFixed(0)}×`);
console.log(`heap allocated per incremental event: ${allocEngine.toFixed(0)} B in the engine (surface answers replayed), ` +
  `${allocReal.toFixed(0)} B with three-mesh-bvh's raycastFirst (~${queriesPerEvent.toFixed(1)} surface queries per event)`);
if (blend) console.log(`heap allocated per blendshape fit: ${blend.allocFit.toFixed(0)} B (no collection in the window assumed; a rough figure)`);
if (json) {
  console.log(
    JSON.stringify({
      incrementalUs: { p50: percentile(incremental, 50), p99: percentile(incremental, 99) },
      fullUs: { p50: percentile(full, 50), p99: percentile(full, 99) },
      naiveFullUs: { p50: percentile(naiveFull, 50) },
      speedup,
      allocBytesPerEvent: { engine: allocEngine, withBvh: allocReal },
      ...(blend ? { blendshapeHeadUs: { solveP50: percentile(blend.solveOnly, 50), withFitP50: percentile(blend.withFit, 50), withFitP99: percentile(blend.withFit, 99) } } : {}),
    }),
  );
}
