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
  /** First hit of the ray origin + s·dir (dir unit length), near ≤ s ≤ far. Both triangle sides count. */
  raycast(origin: ArrayLike<number>, dir: ArrayLike<number>, near: number, far: number, out: SurfaceHit): boolean;
  /** Closest surface point to p; out.distance is |p − point|. False only for an empty surface. */
  closestPoint(p: ArrayLike<number>, out: SurfaceHit): boolean;
}

export function createHit(): SurfaceHit {
  return { distance: Infinity, point: [0, 0, 0], normal: [0, 0, 1] };
}
