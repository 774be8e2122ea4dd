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

/**
 * A ray as eight numbers: origin x, y, z, unit direction x, y, z, near, far — the segment
 * origin + s·dir, near ≤ s ≤ far. One packed buffer rather than four arguments: the solver casts
 * dozens of rays per pointer event, and a number passed to a function that is not inlined is
 * boxed on the heap, while a buffer written in place costs nothing.
 */
export type Ray = Float64Array;

/** Slots of a Ray. */
export const RAY_NEAR = 6;
export const RAY_FAR = 7;

export function createRay(): Ray {
  return new Float64Array(8);
}

/** Writes the ray origin + s·dir, near ≤ s ≤ far (dir must be unit length); returns it. */
export function setRay(ray: Ray, origin: ArrayLike<number>, dir: ArrayLike<number>, near: number, far: number): Ray {
  ray[0] = origin[0];
  ray[1] = origin[1];
  ray[2] = origin[2];
  ray[3] = dir[0];
  ray[4] = dir[1];
  ray[5] = dir[2];
  ray[RAY_NEAR] = near;
  ray[RAY_FAR] = far;
  return ray;
}

export interface Surface {
  /** Axis-aligned box around the surface, if known: lets callers skip rays that cannot hit it. */
  readonly bounds?: { min: [number, number, number]; max: [number, number, number] };
  /** First hit along the ray (see Ray), within [near, far]. Both triangle sides count. */
  raycast(ray: Ray, out: SurfaceHit): boolean;
  /** Closest surface point to p; out.distance is |p − point|. False only for an empty surface. */
  closestPoint(p: ArrayLike<number>, out: SurfaceHit): boolean;
}

export function createHit(): SurfaceHit {
  return { distance: Infinity, point: [0, 0, 0], normal: [0, 0, 1] };
}

/** Whether the ray's segment (near ≤ s ≤ far) touches the box grown by margin (slab test). */
export function segmentHitsBox(ray: Ray, box: { min: ArrayLike<number>; max: ArrayLike<number> }, margin: number): boolean {
  let t0 = ray[RAY_NEAR];
  let t1 = ray[RAY_FAR];
  for (let k = 0; k < 3; k++) {
    const o = ray[k];
    const d = ray[3 + k];
    // A hair of slack, as in the triangle tests, so grazing rays are never culled.
    const slack = margin + 1e-9 * (box.max[k] - box.min[k] + 1);
    const lo = box.min[k] - slack;
    const hi = box.max[k] + slack;
    if (Math.abs(d) < 1e-15) {
      if (o < lo || o > hi) return false;
      continue;
    }
    let a = (lo - o) / d;
    let b = (hi - o) / d;
    if (a > b) {
      const swap = a;
      a = b;
      b = swap;
    }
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
