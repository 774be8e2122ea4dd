// The drawing window's picture is framed so each canvas lies over the face part it drives.
import * as THREE from 'three';
import { describe, expect, it } from 'vitest';
import { fitFrontCamera } from '../src/three/front-camera.ts';
import type { Character } from '../src/three/character.ts';

/** Projects world (X, Y) through the camera onto drawing-window px (y down). */
function toWindow(cam: THREE.OrthographicCamera, W: number, H: number, X: number, Y: number): [number, number] {
  return [((X - cam.left) / (cam.right - cam.left)) * W, ((cam.top - Y) / (cam.top - cam.bottom)) * H];
}

function fake(canvases: { id: string; x: number; y: number; width: number; height: number; min: [number, number]; max: [number, number] }[]): Character {
  return {
    setup: { drawingWindow: { width: 600, height: 760 }, canvases },
    solver: { window: (id: string) => canvases.find((c) => c.id === id)! },
    faceBox: new THREE.Box3(new THREE.Vector3(-0.05, -0.05, 0), new THREE.Vector3(0.05, 0.05, 0.1)),
    skinBox: new THREE.Box3(new THREE.Vector3(-0.08, -0.1, -0.08), new THREE.Vector3(0.08, 0.13, 0.11)),
  } as unknown as Character;
}

describe('fitFrontCamera', () => {
  it('reproduces an exact layout: 2000 px per metre, face centre at (300, 380)', () => {
    const s = 2000;
    const px = (X: number) => 300 + s * X;
    const py = (Y: number) => 380 - s * Y;
    const windows: [number, number, number, number][] = [[-0.06, 0.04, -0.01, 0.07], [0.01, 0.04, 0.06, 0.07], [-0.03, -0.05, 0.03, -0.02]];
    const canvases = windows.map(([x0, y0, x1, y1], i) => ({
      id: `c${i}`, x: px(x0), y: py(y1), width: px(x1) - px(x0), height: py(y0) - py(y1), min: [x0, y0] as [number, number], max: [x1, y1] as [number, number],
    }));
    const cam = fitFrontCamera(fake(canvases));
    for (const c of canvases) {
      const [ax, ay] = toWindow(cam, 600, 760, c.min[0], c.max[1]);
      expect(ax).toBeCloseTo(c.x, 6);
      expect(ay).toBeCloseTo(c.y, 6);
      const [bx, by] = toWindow(cam, 600, 760, c.max[0], c.min[1]);
      expect(bx).toBeCloseTo(c.x + c.width, 6);
      expect(by).toBeCloseTo(c.y + c.height, 6);
    }
    // Uniform scale: the picture is not stretched.
    expect((cam.right - cam.left) / 600).toBeCloseTo((cam.top - cam.bottom) / 760, 9);
  });

  it('falls back to framing the face box when the layout is degenerate', () => {
    const cam = fitFrontCamera(fake([{ id: 'a', x: 10, y: 10, width: 100, height: 50, min: [0, 0], max: [0, 0] }]));
    expect(Number.isFinite(cam.left) && Number.isFinite(cam.top)).toBe(true);
    expect(cam.right).toBeGreaterThan(cam.left);
    expect(cam.top).toBeGreaterThan(cam.bottom);
  });
});
