import { describe, expect, it } from 'vitest';
import { readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import fc from 'fast-check';
import { parsePose, parseSetup } from '@sketch-express/core';
import { createModelSolver } from '@sketch-express/three/gltf';
import { readModelBytes } from '../src/model/read-model.ts';
import { REPO_ROOT } from '../src/repo-root.ts';
import { runCli, tempDir } from './run-cli.ts';
import { extremeFolds, foldCounter } from './extreme-folds.ts';

const cast = JSON.parse(readFileSync(join(REPO_ROOT, 'assets/characters/index.json'), 'utf8')) as { name: string; model: string; setup: string; description: string }[];

async function load(entry: { model: string; setup: string }) {
  const model = await readModelBytes(new Uint8Array(readFileSync(join(REPO_ROOT, entry.model))), entry.model);
  const setup = parseSetup(readFileSync(join(REPO_ROOT, entry.setup), 'utf8'), { fileName: entry.setup, jointNames: model.joints.keys() });
  return { model, setup };
}

describe('sketch-express characters', () => {
  it('--json lists the cast with paths relative to the repo root and each description, default first', async () => {
    const r = await runCli(['characters', '--json']);
    expect(r.code).toBe(0);
    const list = JSON.parse(r.stdout);
    expect(list.length).toBeGreaterThanOrEqual(5);
    expect(Object.keys(list[0])).toEqual(['name', 'model', 'setup', 'description']);
    expect(list[0]).toEqual({ name: cast[0].name, model: cast[0].model, setup: cast[0].setup, description: cast[0].description });
    expect(list[0].description).toMatch(/\w/);
    for (const c of list) expect(c.model).toMatch(/^assets\/characters\/.+\.glb$/);
  });
});

describe('the engine on every bundled character', () => {
  for (const entry of cast) {
    it(`${entry.name}: the neutral curve gives the neutral face within 0.1 mm (Z-tangent, collisions on)`, async () => {
      const { model, setup } = await load(entry);
      const solver = createModelSolver(model, setup);
      expect(solver.warnings).toEqual([]);
      for (const c of setup.canvases) solver.setEditPoints(c.id, solver.neutralEditPoints(c.id));
      solver.solve();
      let worst = 0;
      for (let i = 0; i < solver.positions.length; i++) worst = Math.max(worst, Math.abs(solver.positions[i] - solver.restPositions[i]));
      expect(worst).toBeLessThan(1e-4);
    });
  }

  it(`seed 2026: random strokes on ${cast[0].name} give finite joints that stay near the face`, async () => {
    const { model, setup } = await load(cast[0]);
    const solver = createModelSolver(model, setup);
    fc.assert(
      fc.property(
        fc.constantFrom(...setup.canvases),
        fc.array(fc.tuple(fc.double({ min: -50, max: 450, noNaN: true }), fc.double({ min: -50, max: 250, noNaN: true })), { minLength: 2, maxLength: 30 }),
        fc.constantFrom('index' as const, 'arclength' as const),
        (canvas, points, mode) => {
          solver.setStroke(canvas.id, points.flat(), mode);
          solver.solve();
          for (let i = 0; i < solver.positions.length; i++) {
            expect(Number.isFinite(solver.positions[i])).toBe(true);
            // No joint leaves the face by more than the face size.
            expect(Math.abs(solver.positions[i] - solver.restPositions[i])).toBeLessThan(solver.faceSize);
          }
        },
      ),
      { seed: 2026, numRuns: 150 },
    );
  });

  it('a smile drawn on the upper lip raises both mouth corners on every character (sketch once, use many)', async () => {
    const pose = {
      format: 'sketch-express-pose' as const,
      version: 1 as const,
      name: 'smile',
      canvases: { upperLip: { editPoints: [[0, 0.05], [0.17, 0.45], [0.33, 0.6], [0.5, 0.65], [0.67, 0.6], [0.83, 0.45], [1, 0.05]] as [number, number][], d: [0.01, 0.008] as [number, number], z: 'tangent' as const } },
    };
    for (const entry of cast) {
      const { model, setup } = await load(entry);
      const solver = createModelSolver(model, setup);
      solver.loadPose(pose);
      solver.solve();
      for (const corner of ['lips.L', 'lips.R']) {
        const i = solver.jointIndex(corner);
        expect(solver.positions[3 * i + 1] - solver.restPositions[3 * i + 1], `${entry.name} ${corner}`).toBeGreaterThan(0.001);
      }
    }
  });
});

describe("the bundled setup's limits (a constraint layer on top of the rig)", () => {
  const starters = (JSON.parse(readFileSync(join(REPO_ROOT, 'assets/poses/index.json'), 'utf8')) as { poses: { id: string }[] }).poses;

  it('leave every starter pose as it is on every character (they sit past the poses\' reach)', async () => {
    expect(starters.length).toBeGreaterThanOrEqual(10);
    for (const entry of cast) {
      const { model, setup } = await load(entry);
      expect(setup.canvases.every((c) => c.limit)).toBe(true);
      const on = createModelSolver(model, setup);
      const off = createModelSolver(model, setup, { limits: false });
      for (const { id } of starters) {
        const file = join(REPO_ROOT, 'assets/poses', `${id}.json`);
        const pose = parsePose(readFileSync(file, 'utf8'), file);
        for (const s of [on, off]) { s.loadPose(pose); s.solve(); }
        expect(on.limited.every((f) => f === 0), `${entry.name} ${id}`).toBe(true);
        for (let i = 0; i < on.positions.length; i++) expect(on.positions[i], `${entry.name} ${id}`).toBe(off.positions[i]);
      }
    }
  });

  it('a full blink and a wink, posed by bones, fold no skin triangle on any character (the eye corners of the cartoon Pip folded 162 and 87)', async () => {
    for (const entry of cast) {
      const { model, setup } = await load(entry);
      const folded = foldCounter(model, setup);
      const solver = createModelSolver(model, setup);
      for (const id of ['blink', 'wink']) {
        const file = join(REPO_ROOT, 'assets/poses', `${id}.json`);
        solver.reset();
        solver.loadPose(parsePose(readFileSync(file, 'utf8'), file));
        solver.solve();
        expect(folded(solver), `${entry.name} ${id}`).toBe(0);
      }
    }
  });

  it('solve says how many joints the limits held, and --limits off lets the window alone bound them', async () => {
    const dir = tempDir();
    // every upper-lip edit point at the canvas's top-left corner: 5 cm of window to the left
    writeFileSync(join(dir, 'far.json'), JSON.stringify({ strokes: [{ canvas: 'upperLip', points: [[0, 0], [2, 1]] }] }));
    const args = ['solve', '--model', join(REPO_ROOT, cast[0].model), '--setup', join(REPO_ROOT, cast[0].setup), '--strokes', join(dir, 'far.json')];
    const on = await runCli(args);
    const off = await runCli([...args, '--limits', 'off']);
    expect(on.code).toBe(0);
    expect(off.code).toBe(0);
    expect(on.stdout).toMatch(/, 7 held by the setup's limits/);
    expect(off.stdout).not.toMatch(/held by/);
    const json = JSON.parse((await runCli([...args, '--json'])).stdout) as { joints: Record<string, { held?: string }> };
    const lip = (await load(cast[0])).setup.canvases.find((c) => c.id === 'upperLip')!;
    expect(lip.jointNames.map((j) => json.joints[j].held)).toEqual(Array(7).fill('limit'));
    expect(json.joints['jaw'].held).toBeUndefined();
    const largest = (t: string) => Number(/largest move ([\d.]+) mm/.exec(t)![1]);
    expect(largest(on.stdout)).toBeLessThan(27); // the upper lip's box: hypot(17, 20) mm = 26.2, plus the skin's depth change
    expect(largest(off.stdout)).toBeGreaterThan(40);
  });

  it(`fold far fewer skin triangles than the window alone at the extreme strokes of every canvas on ${cast[0].name}`, async () => {
    const { model, setup } = await load(cast[0]);
    const total = extremeFolds(model, setup);
    // measured 2026-12-25: 864 with limits, 6,136 without
    expect(total.off).toBeGreaterThan(3000);
    expect(total.on).toBeLessThan(0.25 * total.off);
  });
});
