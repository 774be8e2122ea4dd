/**
 * What the method needs from a mesh: first hit along a ray and the closest point. Implemented
 * outside the pure core (three-mesh-bvh in @sketch-express/three) and by a brute-force oracle
 * here for tests. Hits report the point and the unit surface normal there (interpolated vertex
 * normals when the mesh has them, else the triangle's normal, oriented by winding).
 */
export interface SurfaceHit {
  distance: number;
  point: [number, number, number];
  normal: [number, number, number];
}

export interface Surface {
  /** Axis-aligned box around the surface, if known: lets callers skip rays that cannot hit it. */
  readonly bounds?: { min: [number, number, number]; max: [number, number, number] };
  /** First hit of the ray origin + s·dir (dir unit length), near ≤ s ≤ far. Both triangle sides count. */
  raycast(origin: ArrayLike<number>, dir: ArrayLike<number>, near: number, far: number, out: SurfaceHit): boolean;
  /** Closest surface point to p; out.distance is |p − point|. False only for an empty surface. */
  closestPoint(p: ArrayLike<number>, out: SurfaceHit): boolean;
}

export function createHit(): SurfaceHit {
  return { distance: Infinity, point: [0, 0, 0], normal: [0, 0, 1] };
}

/** Whether the segment origin + s·dir, 0 ≤ s ≤ length, touches the box grown by margin (slab test). */
export function segmentHitsBox(
  origin: ArrayLike<number>,
  dir: ArrayLike<number>,
  length: number,
  box: { min: ArrayLike<number>; max: ArrayLike<number> },
  margin: number,
): boolean {
  let t0 = 0;
  let t1 = length;
  for (let k = 0; k < 3; k++) {
    // A hair of slack, as in the triangle tests, so grazing rays are never culled.
    const slack = margin + 1e-9 * (box.max[k] - box.min[k] + 1);
    const lo = box.min[k] - slack;
    const hi = box.max[k] + slack;
    if (Math.abs(dir[k]) < 1e-15) {
      if (origin[k] < lo || origin[k] > hi) return false;
      continue;
    }
    let a = (lo - origin[k]) / dir[k];
    let b = (hi - origin[k]) / dir[k];
    if (a > b) [a, b] = [b, a];
    if (a > t0) t0 = a;
    if (b < t1) t1 = b;
    if (t0 > t1) return false;
  }
  return true;
}

/** Bounding box of flat x,y,z positions. */
export function computeBounds(positions: ArrayLike<number>): { min: [number, number, number]; max: [number, number, number] } {
  const min: [number, number, number] = [Infinity, Infinity, Infinity];
  const max: [number, number, number] = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < positions.length; i += 3) {
    for (let k = 0; k < 3; k++) {
      const v = positions[i + k];
      if (v < min[k]) min[k] = v;
      if (v > max[k]) max[k] = v;
    }
  }
  return { min, max };
}
