import { SketchExpressError } from '../errors.ts';
import { POSE_FORMAT, type CanvasPose, type Pose } from '../pose/pose.ts';
import type { Interpolation, Keyframe } from './keyframe.ts';

/**
 * Neutral state of a canvas in pose terms (normalised edit points, d, mode): what a key that
 * has no stroke on that canvas means. Character-specific, so the caller provides it (a solver
 * knows it: neutralEditPoints / canvas size).
 */
export type NeutralCanvas = (canvasId: string) => CanvasPose | null;

/**
 * The pose at timeSec, interpolated in stroke space per canvas: edit points and d.
 * `linear` blends the two surrounding keys; `smooth` is a cubic Hermite curve with
 * Catmull–Rom tangents computed from the neighbouring keys' times (non-uniform spacing is
 * handled; the end keys get one-sided tangents), so motion passes through every key without
 * corners. Before the first key and after the last, the end key holds. The mode (z) of the
 * earlier key applies between two keys.
 */
export function samplePose(keys: readonly Keyframe[], timeSec: number, interpolation: Interpolation, neutral: NeutralCanvas): Pose {
  if (keys.length === 0) throw new SketchExpressError('samplePose: the animation has no keys');
  for (let i = 1; i < keys.length; i++) {
    if (!(keys[i].timeSec > keys[i - 1].timeSec)) {
      throw new SketchExpressError(`samplePose: key times must increase; key ${i} at ${keys[i].timeSec}s follows ${keys[i - 1].timeSec}s`);
    }
  }
  const ids = new Set<string>();
  for (const k of keys) for (const id of Object.keys(k.pose.canvases)) ids.add(id);
  let seg = 0;
  while (seg < keys.length - 2 && timeSec >= keys[seg + 1].timeSec) seg++;
  const k1 = keys[seg];
  const k2 = keys[Math.min(seg + 1, keys.length - 1)];
  const span = k2.timeSec - k1.timeSec;
  const s = span > 0 ? Math.min(1, Math.max(0, (timeSec - k1.timeSec) / span)) : 0;
  const canvases: Record<string, CanvasPose> = {};
  for (const id of ids) {
    const at = (i: number): CanvasPose | null => keys[Math.max(0, Math.min(keys.length - 1, i))].pose.canvases[id] ?? neutral(id);
    const c1 = at(seg);
    const c2 = at(seg + 1);
    if (!c1 || !c2) continue;
    if (keys.length === 1 || timeSec <= keys[0].timeSec || s === 0) {
      canvases[id] = clone(c1);
      continue;
    }
    if (s === 1) {
      canvases[id] = clone(c2);
      continue;
    }
    const flat1 = flatten(c1);
    const flat2 = flatten(c2);
    if (flat1.length !== flat2.length) {
      throw new SketchExpressError(`samplePose: canvas "${id}" has ${c1.editPoints.length} edit points in one key and ${c2.editPoints.length} in the next`);
    }
    const out = new Array<number>(flat1.length);
    if (interpolation === 'linear') {
      for (let i = 0; i < out.length; i++) out[i] = flat1[i] + (flat2[i] - flat1[i]) * s;
    } else {
      const c0 = at(seg - 1);
      const c3 = at(seg + 2);
      const f0 = c0 ? flatten(c0) : flat1;
      const f3 = c3 ? flatten(c3) : flat2;
      const t0 = keys[Math.max(0, seg - 1)].timeSec;
      const t1 = k1.timeSec;
      const t2 = k2.timeSec;
      const t3 = keys[Math.min(keys.length - 1, seg + 2)].timeSec;
      const h00 = 2 * s ** 3 - 3 * s ** 2 + 1;
      const h10 = s ** 3 - 2 * s ** 2 + s;
      const h01 = -2 * s ** 3 + 3 * s ** 2;
      const h11 = s ** 3 - s ** 2;
      for (let i = 0; i < out.length; i++) {
        // Tangents in value per second (finite differences over the neighbours), scaled to the segment.
        const m1 = seg > 0 && f0.length === flat1.length ? (flat2[i] - f0[i]) / (t2 - t0) : (flat2[i] - flat1[i]) / (t2 - t1);
        const m2 = seg + 2 < keys.length && f3.length === flat2.length ? (f3[i] - flat1[i]) / (t3 - t1) : (flat2[i] - flat1[i]) / (t2 - t1);
        out[i] = h00 * flat1[i] + h10 * span * m1 + h01 * flat2[i] + h11 * span * m2;
      }
    }
    const n = c1.editPoints.length;
    const editPoints: [number, number][] = [];
    for (let i = 0; i < n; i++) editPoints.push([out[2 * i], out[2 * i + 1]]);
    canvases[id] = { editPoints, d: [Math.max(0, out[2 * n]), Math.max(0, out[2 * n + 1])], z: c1.z };
  }
  return { format: POSE_FORMAT, version: 1, name: '', canvases };
}

function flatten(c: CanvasPose): number[] {
  const f: number[] = [];
  for (const [u, v] of c.editPoints) f.push(u, v);
  f.push(c.d[0], c.d[1]);
  return f;
}

function clone(c: CanvasPose): CanvasPose {
  return { editPoints: c.editPoints.map(([u, v]) => [u, v] as [number, number]), d: [c.d[0], c.d[1]], z: c.z };
}
