import type { Surface, SurfaceHit } from '@sketch-express/core';

/**
 * A tape of surface query results: `record` wraps a real surface and writes every answer it
 * gives, `replay` wraps nothing and plays the answers back in the same order. A solver fed the
 * same events asks the same questions, so a replaying solver computes exactly what the recording
 * one did, while the surface itself does no work and allocates nothing — which isolates what the
 * engine's own code allocates per event from what the ray-casting library does.
 */
export interface SurfaceTape {
  record(surface: Surface): Surface;
  replay(bounds: Surface['bounds']): Surface;
  /** Rewinds the play head (for a second replay of the same events). */
  rewind(): void;
  readonly queries: number;
}

// per query: hit (0/1), distance, point xyz, normal xyz
const STRIDE = 8;

export function createSurfaceTape(capacity: number): SurfaceTape {
  const tape = new Float64Array(capacity * STRIDE);
  let written = 0;
  let read = 0;
  const write = (hit: boolean, out: SurfaceHit): boolean => {
    if (written >= capacity) throw new Error(`surface tape: more than ${capacity} queries; give createSurfaceTape a larger capacity`);
    const o = written++ * STRIDE;
    tape[o] = hit ? 1 : 0;
    tape[o + 1] = out.distance;
    for (let k = 0; k < 3; k++) {
      tape[o + 2 + k] = out.point[k];
      tape[o + 5 + k] = out.normal[k];
    }
    return hit;
  };
  const play = (out: SurfaceHit): boolean => {
    if (read >= written) throw new Error(`surface tape: replay asked query ${read + 1} but only ${written} were recorded (the events differ)`);
    const o = read++ * STRIDE;
    out.distance = tape[o + 1];
    for (let k = 0; k < 3; k++) {
      out.point[k] = tape[o + 2 + k];
      out.normal[k] = tape[o + 5 + k];
    }
    return tape[o] === 1;
  };
  return {
    record: (s) => ({
      bounds: s.bounds,
      raycast: (ray, out) => write(s.raycast(ray, out), out),
      closestPoint: (p, out) => write(s.closestPoint(p, out), out),
    }),
    replay: (bounds) => ({ bounds, raycast: (_ray, out) => play(out), closestPoint: (_p, out) => play(out) }),
    rewind: () => { read = 0; },
    get queries() { return written; },
  };
}
