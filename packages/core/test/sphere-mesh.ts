import { createBruteForceSurface } from '../src/index.ts';

/** UV sphere as flat positions + index + outward normals: a stand-in head for exact tests. */
export function sphereMesh(radius: number, center: [number, number, number] = [0, 0, 0], rings = 48, segments = 96) {
  const positions: number[] = [];
  const normals: number[] = [];
  const index: number[] = [];
  for (let r = 0; r <= rings; r++) {
    const phi = (Math.PI * r) / rings;
    for (let s = 0; s <= segments; s++) {
      const theta = (2 * Math.PI * s) / segments;
      const n = [Math.sin(phi) * Math.sin(theta), Math.cos(phi), Math.sin(phi) * Math.cos(theta)];
      normals.push(...n);
      positions.push(center[0] + radius * n[0], center[1] + radius * n[1], center[2] + radius * n[2]);
    }
  }
  for (let r = 0; r < rings; r++) {
    for (let s = 0; s < segments; s++) {
      const a = r * (segments + 1) + s;
      const b = a + segments + 1;
      index.push(a, b, a + 1, b, b + 1, a + 1);
    }
  }
  return { positions: new Float64Array(positions), normals: new Float64Array(normals), index: new Uint32Array(index) };
}

/**
 * A sphere of radius R at the origin as a brute-force skin, and the point of its front (+Z)
 * half above (x, y): the stand-in head several tests solve on.
 */
export function sphereHead(R: number) {
  const head = sphereMesh(R);
  const skin = createBruteForceSurface(head.positions, head.index, head.normals);
  const onSphere = (x: number, y: number): [number, number, number] => [x, y, Math.sqrt(R * R - x * x - y * y)];
  return { head, skin, onSphere };
}
