// The starter poses of the pose library (assets/poses, built by tools/starter-poses/build.ts):
// the index matches the files, every pose parses and solves on every bundled character with
// finite, bounded moves that go where the pose says, and the committed files are what the
// definitions in tools/starter-poses/poses.js give today (a stale build fails here).
import { describe, expect, it } from 'vitest';
import { existsSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { createBruteForceSurface, createHit, createRay, parsePose, parseSetup, setRay } from '@sketch-express/core';
import { createModelSolver } from '@sketch-express/three/gltf';
import { readModelBytes } from '../src/model/read-model.ts';
import { REPO_ROOT } from '../src/repo-root.ts';
// @ts-expect-error -- plain JS module of the tools
import { POSES, readDefault, strokesFor } from '../../../tools/starter-poses/poses.js';
// @ts-expect-error -- plain JS module of the tools
import { skinTranslate } from '../../../tools/build-characters/lib/geometry.js';
import { loadCharacter } from '../../../tools/build-characters/test/load-character.ts';

const dir = join(REPO_ROOT, 'assets/poses');
const index = JSON.parse(readFileSync(join(dir, 'index.json'), 'utf8')) as { setup: string; poses: { id: string; name: string; group: string; layer?: boolean; pose: string; thumbnail: string }[] };
const cast = JSON.parse(readFileSync(join(REPO_ROOT, 'assets/characters/index.json'), 'utf8')) as { name: string; model: string; setup: string }[];
const defs = POSES as Record<string, { name: string; group: string; layer?: boolean; gaze?: [number, number] }>;

async function solverOf(entry: { model: string; setup: string }) {
  const model = await readModelBytes(new Uint8Array(readFileSync(join(REPO_ROOT, entry.model))), entry.model);
  const setup = parseSetup(readFileSync(join(REPO_ROOT, entry.setup), 'utf8'), { fileName: entry.setup, jointNames: model.joints.keys() });
  return createModelSolver(model, setup);
}

describe('starter poses', () => {
  it('the index lists every definition once, with its files, in the definitions\' order', () => {
    expect(index.poses.map((p) => p.id)).toEqual(Object.keys(defs));
    for (const p of index.poses) {
      expect(p.name).toBe(defs[p.id].name);
      expect(p.group).toBe(defs[p.id].group);
      expect(p.layer === true, `${p.id} layer`).toBe(defs[p.id].layer === true);
      expect(existsSync(join(dir, p.pose)), p.pose).toBe(true);
      const jpg = readFileSync(join(dir, p.thumbnail));
      expect([...jpg.subarray(0, 3)], `${p.thumbnail} is a JPEG`).toEqual([0xff, 0xd8, 0xff]);
      expect(jpg.byteLength).toBeLessThan(12_000);
    }
    expect(join(dir, index.setup)).toBe(join(REPO_ROOT, cast[0].setup));
  });

  it('mouth shapes (layers) hold only the lips and the jaw', () => {
    for (const p of index.poses.filter((q) => q.layer)) {
      const pose = parsePose(readFileSync(join(dir, p.pose), 'utf8'), p.pose);
      expect(Object.keys(pose.canvases).sort(), p.id).toEqual(['jaw', 'lowerLip', 'upperLip']);
    }
  });

  it('the committed pose files are what the definitions give (run npm run build:poses after changing them)', async () => {
    const { canvases, world } = await readDefault(REPO_ROOT);
    const solver = await solverOf(cast[0]);
    for (const p of index.poses) {
      const committed = parsePose(readFileSync(join(dir, p.pose), 'utf8'), p.pose);
      expect(committed.name).toBe(defs[p.id].name);
      expect(committed.gaze ?? null, `${p.id} gaze`).toEqual(defs[p.id].gaze ?? null);
      solver.reset();
      for (const s of strokesFor(defs[p.id], canvases, world) as { canvas: string; points: number[][] }[]) solver.setStroke(s.canvas, s.points.flat());
      const fresh = solver.getPose();
      expect(Object.keys(committed.canvases).sort(), p.id).toEqual(Object.keys(fresh.canvases).sort());
      for (const [id, c] of Object.entries(committed.canvases)) {
        const f = fresh.canvases[id];
        expect(c.d).toEqual(f.d);
        expect(c.z).toBe(f.z);
        c.editPoints.forEach(([u, v], i) => {
          expect(u, `${p.id}.${id}[${i}].u`).toBeCloseTo(f.editPoints[i][0], 9);
          expect(v, `${p.id}.${id}[${i}].v`).toBeCloseTo(f.editPoints[i][1], 9);
        });
      }
    }
  });

  it('blink and wink close the eyes on every character: rays from the viewer at the iris meet the lid, not the eyeball', async () => {
    const ray = createRay();
    const onSkin = createHit();
    const onEye = createHit();
    const report: string[] = [];
    for (const entry of cast) {
      const solver = await solverOf(entry);
      const ch = await loadCharacter({ ...entry, description: '' });
      const skin = ch.meshes.get('skin')!;
      const atRest: Record<string, number> = {};
      for (const [id, closed] of [[null, []], ['blink', ['eye.L', 'eye.R']], ['wink', ['eye.L']]] as const) {
        solver.reset();
        if (id) solver.loadPose(parsePose(readFileSync(join(dir, `${id}.json`), 'utf8')));
        solver.solve();
        // The bundled rig is flat (every facial joint a child of "head", no rotations): skinning is
        // the weighted sum of the joints' translations.
        const offsets = new Map<number, number[]>();
        ch.jointNames.forEach((n, i) => {
          const k = solver.jointNames.indexOf(n);
          if (k >= 0) offsets.set(i, [0, 1, 2].map((a) => solver.positions[3 * k + a] - solver.restPositions[3 * k + a]));
        });
        const posedSkin = createBruteForceSurface(skinTranslate(skin.positions, skin.joints, skin.weights, offsets), skin.indices);
        for (const eyeName of ['eye.L', 'eye.R']) {
          const eye = ch.meshes.get(eyeName)!;
          const surface = createBruteForceSurface(eye.positions, eye.indices);
          const lo = [Infinity, Infinity, Infinity];
          const hi = [-Infinity, -Infinity, -Infinity];
          for (let v = 0; v < eye.positions.length; v++) { lo[v % 3] = Math.min(lo[v % 3], eye.positions[v]); hi[v % 3] = Math.max(hi[v % 3], eye.positions[v]); }
          const r = (hi[0] - lo[0]) / 2;
          let seen = 0;
          let rays = 0;
          // A grid over the iris (the middle of the eyeball's front), looking down −Z.
          for (let gx = -2; gx <= 2; gx++) {
            for (let gy = -1; gy <= 1; gy++) {
              const o = [(lo[0] + hi[0]) / 2 + 0.15 * r * gx, (lo[1] + hi[1]) / 2 + 0.15 * r * gy, hi[2] + 0.05];
              rays++;
              setRay(ray, o, [0, 0, -1], 0, 0.1);
              if (!surface.raycast(ray, onEye)) continue;
              setRay(ray, o, [0, 0, -1], 0, 0.1);
              if (!posedSkin.raycast(ray, onSkin) || onSkin.distance > onEye.distance) seen++;
            }
          }
          const shut = (closed as readonly string[]).includes(eyeName);
          report.push(`${entry.name} ${id ?? 'rest'} ${eyeName}: ${seen}/${rays}`);
          if (!id) {
            atRest[eyeName] = seen;
            expect(seen, `${entry.name}: the iris of ${eyeName} shows at rest`).toBeGreaterThanOrEqual(5);
          } else if (shut) expect(seen, `${entry.name} ${id}: the iris of ${eyeName} shows through`).toBe(0);
          else expect(seen, `${entry.name} ${id}: ${eyeName} stays as open as at rest`).toBe(atRest[eyeName]);
        }
      }
    }
    console.log(`iris rays that reach the eyeball: ${report.join(', ')}`);
  });

  it('every pose solves on every character: finite, at most 25 mm per joint, and the direction the pose names', async () => {
    for (const entry of cast) {
      const solver = await solverOf(entry);
      const at = (name: string) => 3 * solver.jointIndex(name);
      const moves: Record<string, number[]> = {};
      for (const p of index.poses) {
        solver.loadPose(parsePose(readFileSync(join(dir, p.pose), 'utf8'), p.pose));
        solver.solve();
        let max = 0;
        for (let i = 0; i < solver.positions.length; i++) expect(Number.isFinite(solver.positions[i]), `${entry.name} ${p.id}`).toBe(true);
        for (let j = 0; j < solver.jointNames.length; j++) {
          max = Math.max(max, Math.hypot(...[0, 1, 2].map((k) => solver.positions[3 * j + k] - solver.restPositions[3 * j + k])));
        }
        // Eyelids closing go far (the stroke goes past the lower lid and the collision stops them);
        // everything else stays within 25 mm.
        expect(max, `${entry.name} ${p.id} largest move`).toBeLessThan(p.id === 'blink' || p.id === 'wink' ? 0.035 : 0.025);
        moves[p.id] = [...solver.positions].map((v, i) => v - solver.restPositions[i]);
      }
      const dy = (pose: string, joint: string) => moves[pose][at(joint) + 1];
      expect(dy('smile', 'lips.L'), `${entry.name}: the smile lifts the mouth corners`).toBeGreaterThan(0.004);
      expect(dy('smile', 'lips.R')).toBeGreaterThan(0.004);
      expect(dy('sad', 'lips.L'), `${entry.name}: sad drops them`).toBeLessThan(-0.002);
      expect(dy('surprise', 'brow.T.L.002'), `${entry.name}: surprise lifts the brows`).toBeGreaterThan(0.005);
      expect(dy('angry', 'brow.T.L.003') < dy('angry', 'brow.T.L.001') - 0.0005, `${entry.name}: anger lowers the inner brow (.003) most`).toBe(true);
      expect(dy('mouthA', 'jaw'), `${entry.name}: A opens the jaw`).toBeLessThan(-0.012);
      expect(dy('mouthA', 'lip.B') - dy('mouthA', 'lip.T'), `${entry.name}: A parts the lips`).toBeLessThan(-0.008);
      const width = (pose: string) => moves[pose][at('lips.L')] - moves[pose][at('lips.R')];
      expect(width('mouthE'), `${entry.name}: E widens the mouth`).toBeGreaterThan(0.003);
      expect(width('mouthU'), `${entry.name}: U narrows it`).toBeLessThan(-0.008);
      expect(dy('wink', 'lid.T.L.002'), `${entry.name}: the wink closes the left eye`).toBeLessThan(-0.004);
      expect(Math.abs(dy('wink', 'lid.T.R.002')), `${entry.name}: …and leaves the right one`).toBeLessThan(1e-9);
    }
  });
});
