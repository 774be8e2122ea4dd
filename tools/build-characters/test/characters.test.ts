import { existsSync, statSync } from 'node:fs';
import { join } from 'node:path';
import { beforeAll, describe, expect, it } from 'vitest';
import validator from 'gltf-validator';
import { closestPointOnMesh, flippedTriangles, skinTranslate, triangleGradient } from '../lib/geometry.js';
import { ROOT, loadCharacter, readIndex, readSetup, type Character } from './load-character.ts';

const index = readIndex();
let cast: Character[] = [];

beforeAll(async () => {
  cast = await Promise.all(index.map(loadCharacter));
});

const MESHES = ['skin', 'eye.L', 'eye.R', 'teeth.upper', 'teeth.lower', 'tongue'];

describe('index.json', () => {
  it('lists at least 5 characters with existing model and setup paths', () => {
    expect(index.length).toBeGreaterThanOrEqual(5);
    for (const e of index) {
      expect(Object.keys(e).sort()).toEqual(['description', 'model', 'name', 'setup']);
      expect(existsSync(join(ROOT, e.model)), e.model).toBe(true);
      expect(existsSync(join(ROOT, e.setup)), e.setup).toBe(true);
    }
    expect(new Set(index.map((e) => e.setup)).size).toBe(1);
  });
});

describe('GLB files', () => {
  it('pass the Khronos validator with 0 errors and are at most 3 MB', async () => {
    for (const c of cast) {
      expect(statSync(join(ROOT, c.file)).size, c.file).toBeLessThanOrEqual(3 * 1024 * 1024);
      const report = await validator.validateBytes(c.bytes, { maxIssues: 50 });
      expect(report.issues.numErrors, `${c.file}: ${JSON.stringify(report.issues.messages.slice(0, 3))}`).toBe(0);
    }
  });

  it('have the named meshes and one flat rig with identical joint names', () => {
    const names = cast[0].jointNames;
    expect(names[0]).toBe('head');
    expect(names.length).toBeGreaterThanOrEqual(31);
    for (const c of cast) {
      expect([...c.meshes.keys()].sort(), c.name).toEqual([...MESHES].sort());
      expect(c.jointNames, c.name).toEqual(names);
      expect(c.headChildren.sort(), c.name).toEqual(names.slice(1).sort());
      for (const [n, p] of c.jointWorld) {
        if (/\.L(\.|$)/.test(n)) expect(p[0], `${c.name} ${n}`).toBeGreaterThan(0);
        if (/\.R(\.|$)/.test(n)) expect(p[0], `${c.name} ${n}`).toBeLessThan(0);
      }
    }
  });

  it('place the rig symmetrically: centre joints at x = 0, .L/.R twins mirrored within 0.5 mm', () => {
    for (const c of cast) {
      for (const [n, p] of c.jointWorld) {
        if (n === 'head') continue;
        const twin = n.replace(/\.L(\.|$)/, '.R$1');
        if (twin !== n) {
          const q = c.jointWorld.get(twin)!;
          expect(Math.hypot(p[0] + q[0], p[1] - q[1], p[2] - q[2]), `${c.name} ${n}`).toBeLessThan(0.0005);
        } else if (!/\.R(\.|$)/.test(n)) {
          expect(Math.abs(p[0]), `${c.name} ${n}`).toBeLessThan(1e-6);
        }
      }
    }
  });

  it('carry the 52 Face Units as sparse morph targets on the skin', () => {
    for (const c of cast) {
      const skin = c.meshes.get('skin')!;
      expect(skin.targetNames.length, c.name).toBe(52);
      expect(skin.targetNames).toContain('jawOpen');
      expect(skin.targetNames).toContain('mouthSmileLeft');
      expect(skin.targetNames).toContain('eyeBlinkRight');
      expect(skin.sparseTargets).toBeGreaterThanOrEqual(50);
    }
  });

  it('weight lower teeth and tongue to the jaw, eyes and upper teeth to the head; skin weights normalised', () => {
    for (const c of cast) {
      const jaw = c.jointNames.indexOf('jaw');
      for (const [mesh, joint] of [['teeth.lower', jaw], ['tongue', jaw], ['eye.L', 0], ['eye.R', 0], ['teeth.upper', 0]] as const) {
        const m = c.meshes.get(mesh)!;
        for (let v = 0; v < m.weights.length / 4; v++) {
          expect(m.joints[4 * v]).toBe(joint);
          expect(m.weights[4 * v]).toBe(1);
        }
      }
      const s = c.meshes.get('skin')!;
      for (let v = 0; v < s.weights.length / 4; v++) {
        const sum = s.weights[4 * v] + s.weights[4 * v + 1] + s.weights[4 * v + 2] + s.weights[4 * v + 3];
        expect(Math.abs(sum - 1)).toBeLessThan(1e-5);
      }
    }
  });

  it('place every facial joint within 1 mm of the skin at rest', () => {
    let worst = 0;
    for (const c of cast) {
      const skin = c.meshes.get('skin')!;
      for (const n of c.jointNames.slice(1)) {
        const d = closestPointOnMesh(c.jointWorld.get(n)!, skin.positions, skin.indices).distance;
        expect(d, `${c.name} ${n}`).toBeLessThanOrEqual(0.001);
        worst = Math.max(worst, d);
      }
    }
    expect(worst).toBeLessThanOrEqual(0.001);
  });

  // the skin point a joint sits on must follow it: smoothing that levels a joint's weight away
  // leaves a control that does nothing (Walter's lower lip and Milo's lids once had < 0.05)
  it('give every facial joint at least 0.3 of its own weight on the skin vertex under it', () => {
    for (const c of cast) {
      const s = c.meshes.get('skin')!;
      const nv = s.positions.length / 3;
      c.jointNames.forEach((n, j) => {
        if (j === 0) return;
        const q = c.jointWorld.get(n)!;
        let best = 0, bd = Infinity;
        for (let v = 0; v < nv; v++) {
          const d = Math.hypot(s.positions[3 * v] - q[0], s.positions[3 * v + 1] - q[1], s.positions[3 * v + 2] - q[2]);
          if (d < bd) { bd = d; best = v; }
        }
        let own = 0;
        for (let k = 0; k < 4; k++) if (s.joints[4 * best + k] === j) own += s.weights[4 * best + k];
        expect(own, `${c.name} ${n}`).toBeGreaterThanOrEqual(0.3);
      });
    }
  });

  it('flip no skin triangle when any single joint moves 10 mm along ±X, ±Y or ±Z', () => {
    const dirs = [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]];
    for (const c of cast) {
      const s = c.meshes.get('skin')!;
      c.jointNames.forEach((n, j) => {
        // a node's translation moves its subtree: moving `head` moves every facial joint with it
        const moved = n === 'head' ? [j, ...c.headChildren.map((m) => c.jointNames.indexOf(m))] : [j];
        expect(moved.every((k) => k >= 0)).toBe(true);
        for (const d of dirs) {
          const offsets = new Map(moved.map((k) => [k, d.map((x) => x * 0.01)]));
          const posed = skinTranslate(s.positions, s.joints, s.weights, offsets);
          expect(flippedTriangles(s.positions, posed, s.indices).length, `${c.name} ${n} ${d}`).toBe(0);
        }
      });
    }
  });

  // `head` is left out: its move is rigid (above), so only the facial weights' gradients matter
  it('keep every facial joint weight gradient under 100 /m, so no 10 mm move in any direction flips a triangle', () => {
    for (const c of cast) {
      const s = c.meshes.get('skin')!;
      const nv = s.positions.length / 3, nj = c.jointNames.length;
      const W = new Float64Array(nv * nj);
      for (let v = 0; v < nv; v++) for (let k = 0; k < 4; k++) W[v * nj + s.joints[4 * v + k]] += s.weights[4 * v + k];
      let worst = 0;
      for (let t = 0; t < s.indices.length / 3; t++) {
        const [a, b, cc] = [s.indices[3 * t], s.indices[3 * t + 1], s.indices[3 * t + 2]];
        for (let j = 1; j < nj; j++) {
          const wa = W[a * nj + j], wb = W[b * nj + j], wc = W[cc * nj + j];
          if (wa === wb && wb === wc) continue;
          worst = Math.max(worst, triangleGradient(s.positions, s.indices, t, wa, wb, wc));
        }
      }
      expect(worst, c.name).toBeLessThan(100);
    }
  });

  it('vary the relative mouth width (corner distance / eye distance) by at least 15% across the cast', () => {
    const centroid = (p: Float64Array) => {
      const c = [0, 0, 0];
      for (let i = 0; i < p.length; i += 3) for (let k = 0; k < 3; k++) c[k] += (p[i + k] * 3) / p.length;
      return c;
    };
    const rel = cast.map((c) => {
      const l = c.jointWorld.get('lips.L')!, r = c.jointWorld.get('lips.R')!;
      const el = centroid(c.meshes.get('eye.L')!.positions), er = centroid(c.meshes.get('eye.R')!.positions);
      return Math.hypot(l[0] - r[0], l[1] - r[1], l[2] - r[2]) / Math.hypot(el[0] - er[0], el[1] - er[1], el[2] - er[2]);
    });
    expect(Math.max(...rel) / Math.min(...rel)).toBeGreaterThanOrEqual(1.15);
  });
});

describe('setup XML', () => {
  const setup = readSetup(index[0].setup);
  const joints = setup.canvases.flatMap((c) => c.joints);

  it('has at least 11 canvases and 29 joints, each joint on one canvas', () => {
    expect(setup.canvases.length).toBeGreaterThanOrEqual(11);
    expect(joints.length).toBeGreaterThanOrEqual(29);
    expect(new Set(joints).size).toBe(joints.length);
    const ids = setup.canvases.map((c) => c.attr.id);
    for (const id of ['browR', 'browL', 'upperLidR', 'upperLidL', 'lowerLidR', 'lowerLidL', 'nose', 'cheekR', 'cheekL', 'upperLip', 'lowerLip']) {
      expect(ids).toContain(id);
    }
  });

  it('names only joints and meshes that exist in every character, listed left to right', () => {
    for (const c of cast) {
      for (const canvas of setup.canvases) {
        const xs = canvas.joints.map((n) => {
          expect(c.jointWorld.has(n), `${c.name} lacks joint "${n}" of canvas ${canvas.attr.id}`).toBe(true);
          return c.jointWorld.get(n)![0];
        });
        for (let i = 1; i < xs.length; i++) expect(xs[i], `${c.name} ${canvas.attr.id}`).toBeGreaterThan(xs[i - 1]);
        for (const m of canvas.colliders) expect(c.meshes.has(m), m).toBe(true);
      }
    }
  });

  it('places canvases inside the drawing window without overlaps', () => {
    const rects = setup.canvases.map((c) => ({ id: c.attr.id, x: +c.attr.x, y: +c.attr.y, w: +c.attr.width, h: +c.attr.height }));
    for (const r of rects) {
      expect(r.x).toBeGreaterThanOrEqual(0);
      expect(r.y).toBeGreaterThanOrEqual(0);
      expect(r.x + r.w).toBeLessThanOrEqual(setup.width);
      expect(r.y + r.h).toBeLessThanOrEqual(setup.height);
    }
    for (let i = 0; i < rects.length; i++) for (let k = i + 1; k < rects.length; k++) {
      const a = rects[i], b = rects[k];
      const overlap = a.x < b.x + b.w && b.x < a.x + a.w && a.y < b.y + b.h && b.y < a.y + a.h;
      expect(overlap, `${a.id} overlaps ${b.id}`).toBe(false);
    }
  });
});
