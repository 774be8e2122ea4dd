import { describe, expect, it } from 'vitest';
import { existsSync, readFileSync } from 'node:fs';
import { createBruteForceSurface, createHit, createRay, setRay } from '@sketch-express/core';
import { createBvhSurface } from '../src/index.ts';
import { readModelBytes } from '../../cli/src/model/read-model.ts';

/** Deterministic PRNG (mulberry32) so every run casts the same rays. */
function rng(seed: number) {
  return () => {
    seed |= 0;
    seed = (seed + 0x6d2b79f5) | 0;
    let t = Math.imul(seed ^ (seed >>> 15), 1 | seed);
    t = (t + Math.imul(t ^ (t >>> 7), 61 | t)) ^ t;
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

import { FIXTURES } from '../../cli/test/fixtures.ts';

const FIXTURE = FIXTURES + 'makehuman_default_rig.glb';

async function headMesh() {
  if (!existsSync(FIXTURE)) return null;
  const model = await readModelBytes(new Uint8Array(readFileSync(FIXTURE)), 'makehuman_default_rig.glb');
  return model.meshes[0];
}

describe('createBvhSurface vs brute force (oracle)', () => {
  it('seed 12345: 400 random rays at the MakeHuman head give the same first hit', async () => {
    const mesh = await headMesh();
    if (!mesh) {
      console.warn('skipped: ../shared/fixtures/rigs/makehuman_default_rig.glb is absent');
      return;
    }
    const bvh = createBvhSurface(mesh);
    const brute = createBruteForceSurface(mesh.positions, mesh.index, mesh.normals);
    const random = rng(12345);
    const a = createHit();
    const b = createHit();
    let hits = 0;
    for (let i = 0; i < 400; i++) {
      // Rays from a shell around the face toward points near the head.
      const o = [(random() - 0.5) * 0.4, 0.55 + random() * 0.3, 0.35];
      const t = [(random() - 0.5) * 0.2, 0.6 + random() * 0.2, (random() - 0.5) * 0.2];
      const d = [t[0] - o[0], t[1] - o[1], t[2] - o[2]];
      const l = Math.hypot(d[0], d[1], d[2]);
      d[0] /= l;
      d[1] /= l;
      d[2] /= l;
      const ray = setRay(createRay(), o, d, 0, 10);
      const ha = bvh.raycast(ray, a);
      const hb = brute.raycast(ray, b);
      expect(ha).toBe(hb);
      if (ha) {
        hits++;
        expect(a.distance).toBeCloseTo(b.distance, 5);
        for (let k = 0; k < 3; k++) expect(a.point[k]).toBeCloseTo(b.point[k], 5);
      }
    }
    expect(hits).toBeGreaterThan(100);
  });

  it('seed 777: closest points and normals agree with brute force, and BVH reordering leaves the input untouched', async () => {
    const mesh = await headMesh();
    if (!mesh) {
      console.warn('skipped: ../shared/fixtures/rigs/makehuman_default_rig.glb is absent');
      return;
    }
    const indexCopy = mesh.index.slice();
    const bvh = createBvhSurface(mesh);
    expect(mesh.index).toEqual(indexCopy);
    const brute = createBruteForceSurface(mesh.positions, mesh.index, mesh.normals);
    const random = rng(777);
    const a = createHit();
    const b = createHit();
    for (let i = 0; i < 60; i++) {
      const p = [(random() - 0.5) * 0.2, 0.6 + random() * 0.2, random() * 0.2];
      expect(bvh.closestPoint(p, a)).toBe(true);
      brute.closestPoint(p, b);
      expect(a.distance).toBeCloseTo(b.distance, 6);
      // Normals match unless the closest point is on an edge shared by two triangles.
      const dot = a.normal[0] * b.normal[0] + a.normal[1] * b.normal[1] + a.normal[2] * b.normal[2];
      expect(dot).toBeGreaterThan(0.5);
    }
  });

  it('three brute force mode (the benchmark baseline) agrees with the BVH', () => {
    // A small closed box: 12 triangles.
    const positions = new Float32Array([-1, -1, -1, 1, -1, -1, 1, 1, -1, -1, 1, -1, -1, -1, 1, 1, -1, 1, 1, 1, 1, -1, 1, 1]);
    const index = new Uint32Array([0, 2, 1, 0, 3, 2, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4, 3, 6, 2, 3, 7, 6, 0, 4, 7, 0, 7, 3, 1, 2, 6, 1, 6, 5]);
    const fast = createBvhSurface({ positions, index });
    const naive = createBvhSurface({ positions, index }, { bvh: false });
    const a = createHit();
    const b = createHit();
    const down = setRay(createRay(), [0, 0, 5], [0, 0, -1], 0, 100);
    expect(fast.raycast(down, a)).toBe(true);
    expect(naive.raycast(down, b)).toBe(true);
    expect(a.distance).toBeCloseTo(4, 6);
    expect(b.distance).toBeCloseTo(4, 6);
    expect(Math.abs(a.normal[2])).toBeCloseTo(1, 6);
    expect(fast.raycast(setRay(createRay(), [0, 0, 5], [0, 0, -1], 0, 3), a)).toBe(false);
    // near skips the front face: the first hit is then the back one, 6 away.
    expect(fast.raycast(setRay(createRay(), [0, 0, 5], [0, 0, -1], 4.5, 100), a)).toBe(true);
    expect(a.distance).toBeCloseTo(6, 6);
    expect(naive.raycast(setRay(createRay(), [0, 0, 5], [0, 0, -1], 4.5, 100), b)).toBe(true);
    expect(b.distance).toBeCloseTo(6, 6);
    expect(naive.closestPoint([3, 0, 0], b)).toBe(true);
    expect(b.distance).toBeCloseTo(2, 6);
  });
});
