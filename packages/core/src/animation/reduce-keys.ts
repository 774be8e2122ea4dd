import type { Keyframe } from './keyframe.ts';

/**
 * Ramer–Douglas–Peucker over time: keeps the first and last key and, between two kept keys, the
 * key farthest from their linear blend while that distance (the largest difference of any edit
 * point coordinate) exceeds the tolerance. Every key must have the same canvases and counts (as
 * captureToAnimation makes them); played linearly, the result stays within the tolerance of
 * every dropped key. Used for face captures and lip sync.
 */
export function reduceKeys(keys: Keyframe[], tolerance: number): Keyframe[] {
  if (keys.length <= 2) return keys;
  const ids = Object.keys(keys[0].pose.canvases);
  // a gaze spans [-1, 1], twice a canvas: halved, one tolerance fits both
  const flat = keys.map((k) => [...ids.flatMap((id) => k.pose.canvases[id].editPoints.flat()), ...(k.pose.gaze ?? []).map((g) => g / 2)]);
  const keep = new Uint8Array(keys.length);
  keep[0] = keep[keys.length - 1] = 1;
  const stack: [number, number][] = [[0, keys.length - 1]];
  while (stack.length) {
    const [a, b] = stack.pop()!;
    let worst = -1;
    let at = -1;
    for (let k = a + 1; k < b; k++) {
      const f = (keys[k].timeSec - keys[a].timeSec) / (keys[b].timeSec - keys[a].timeSec);
      let d = 0;
      for (let i = 0; i < flat[k].length; i++) d = Math.max(d, Math.abs(flat[a][i] + f * (flat[b][i] - flat[a][i]) - flat[k][i]));
      if (d > worst) {
        worst = d;
        at = k;
      }
    }
    if (at > 0 && worst > tolerance) {
      keep[at] = 1;
      stack.push([a, at], [at, b]);
    }
  }
  return keys.filter((_, k) => keep[k]);
}
