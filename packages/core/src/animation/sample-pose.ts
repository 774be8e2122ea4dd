import { SketchExpressError } from '../errors.ts';
import { POSE_FORMAT, type CanvasPose, type Pose } from '../pose/pose.ts';
import type { Interpolation, Keyframe } from './keyframe.ts';
import { poseD } from '../pose/pose-d.ts';

/**
 * Neutral state of a canvas in pose terms (normalised edit points, d, mode): what a key that
 * has no stroke on that canvas means. Character-specific, so the caller provides it (a solver
 * knows it: neutralEditPoints / canvas size, see neutralCanvasOf). Return null when unknown.
 */
export type NeutralCanvas = (canvasId: string) => CanvasPose | null;

/**
 * The pose at timeSec, interpolated in stroke space per canvas: edit points and d.
 * `linear` blends the two surrounding keys; `smooth` is a cubic Hermite curve with
 * Catmull–Rom tangents computed from the neighbouring keys' times (non-uniform spacing is
 * handled; the end keys get one-sided tangents), so motion passes through every key and its
 * velocity is continuous there (C1); `step` holds each key until the next key's time (any edit
 * point counts). Before the first key and after the last, the end key holds.
 * The mode (z) of the earlier key applies between two keys, and d blends in its setup's terms
 * (a key drawn against another setup's d is converted by poseD first). At a key's time the result is that
 * key's canvases exactly.
 *
 * A key without a canvas uses `neutral(id)`. When that is null too, the canvas cannot be blended:
 * it is at rest from that key on, and a stroke holds from the key before until the next key.
 */
export function samplePose(keys: readonly Keyframe[], timeSec: number, interpolation: Interpolation, neutral: NeutralCanvas): Pose {
  if (keys.length === 0) throw new SketchExpressError('samplePose: the animation has no keys');
  if (!Number.isFinite(timeSec)) throw new SketchExpressError(`samplePose: time must be a finite number of seconds, got ${timeSec}`);
  for (let i = 0; i < keys.length; i++) {
    if (!Number.isFinite(keys[i].timeSec)) throw new SketchExpressError(`samplePose: key ${i} has time ${keys[i].timeSec}; expected a finite number of seconds`);
    if (i > 0 && !(keys[i].timeSec > keys[i - 1].timeSec)) {
      throw new SketchExpressError(`samplePose: key times must increase; key ${i} at ${keys[i].timeSec}s follows ${keys[i - 1].timeSec}s`);
    }
  }
  const ids = new Set<string>();
  for (const k of keys) for (const id of Object.keys(k.pose.canvases)) ids.add(id);
  let seg = 0;
  while (seg < keys.length - 2 && timeSec >= keys[seg + 1].timeSec) seg++;
  const last = keys.length - 1;
  const k1 = keys[seg];
  const k2 = keys[Math.min(seg + 1, last)];
  const span = k2.timeSec - k1.timeSec;
  const s = span > 0 ? Math.min(1, Math.max(0, (timeSec - k1.timeSec) / span)) : 0;
  const canvases: Record<string, CanvasPose> = {};
  for (const id of ids) {
    const at = (i: number): CanvasPose | null => (i < 0 || i > last ? null : (keys[i].pose.canvases[id] ?? neutral(id)));
    const c1 = at(seg);
    const c2 = at(Math.min(seg + 1, last));
    // Exactly on a key (or holding an end key): that key's canvas, never a blend.
    if (keys.length === 1 || s === 0) {
      if (c1) canvases[id] = clone(c1);
      continue;
    }
    if (s === 1) {
      if (c2) canvases[id] = clone(c2);
      continue;
    }
    if (!c1) continue;
    if (!c2 || interpolation === 'step') {
      canvases[id] = clone(c1);
      continue;
    }
    // Neutral curves (for transfer across rigs) blend along when both keys carry one.
    const withNeutral = !!c1.neutral && !!c2.neutral && c1.neutral.length === c1.editPoints.length && c2.neutral.length === c2.editPoints.length;
    // d blends in the earlier key's setup terms (keys drawn against another setup's d convert).
    const ref = c1.setupD;
    const flat1 = flatten(c1, withNeutral, ref);
    const flat2 = flatten(c2, withNeutral, ref);
    if (flat1.length !== flat2.length) {
      throw new SketchExpressError(`samplePose: canvas "${id}" has ${c1.editPoints.length} edit points in key ${seg} and ${c2.editPoints.length} in key ${seg + 1}`);
    }
    const out = new Array<number>(flat1.length);
    if (interpolation === 'linear') {
      for (let i = 0; i < out.length; i++) out[i] = flat1[i] + (flat2[i] - flat1[i]) * s;
    } else {
      // A neighbour that is missing (end of the animation, or no neutral) or of another size
      // gives a one-sided tangent; the same rule on both sides of a key keeps it C1.
      const c0 = at(seg - 1);
      const c3 = at(seg + 2);
      const f0 = c0 && (!withNeutral || c0.neutral?.length === c0.editPoints.length) ? flatten(c0, withNeutral, ref) : null;
      const f3 = c3 && (!withNeutral || c3.neutral?.length === c3.editPoints.length) ? flatten(c3, withNeutral, ref) : null;
      const has0 = f0 !== null && f0.length === flat1.length;
      const has3 = f3 !== null && f3.length === flat2.length;
      const t1 = k1.timeSec;
      const t2 = k2.timeSec;
      const t0 = has0 ? keys[seg - 1].timeSec : t1;
      const t3 = has3 ? keys[seg + 2].timeSec : t2;
      for (let i = 0; i < out.length; i++) {
        // Tangents in value per second (finite differences over the neighbours), scaled to the segment.
        const m1 = has0 ? (flat2[i] - f0[i]) / (t2 - t0) : (flat2[i] - flat1[i]) / (t2 - t1);
        const m2 = has3 ? (f3[i] - flat1[i]) / (t3 - t1) : (flat2[i] - flat1[i]) / (t2 - t1);
        out[i] = hermite(flat1[i], flat2[i], span * m1, span * m2, s);
      }
    }
    const n = c1.editPoints.length;
    const editPoints: [number, number][] = [];
    for (let i = 0; i < n; i++) editPoints.push([out[2 * i], out[2 * i + 1]]);
    // Smooth curves may overshoot; d is a distance, so it stays ≥ 0.
    canvases[id] = { editPoints, d: [Math.max(0, out[2 * n]), Math.max(0, out[2 * n + 1])], z: c1.z };
    if (ref) canvases[id].setupD = [ref[0], ref[1]];
    if (withNeutral) {
      const neutral: [number, number][] = [];
      for (let i = 0; i < n; i++) neutral.push([out[2 * n + 2 + 2 * i], out[2 * n + 3 + 2 * i]]);
      canvases[id].neutral = neutral;
    }
    // the joints, when both keys name the same ones (the rig they were drawn on)
    if (c1.joints && c2.joints && c1.joints.length === n && c1.joints.every((j, i) => j === c2.joints![i])) canvases[id].joints = [...c1.joints];
  }
  const pose: Pose = { format: POSE_FORMAT, version: 1, name: '', canvases };
  // Gaze blends like the curves (a key without one looks straight ahead), when any key has one.
  if (keys.some((k) => k.pose.gaze)) {
    const g = (i: number): readonly [number, number] => keys[Math.max(0, Math.min(last, i))].pose.gaze ?? [0, 0];
    if (keys.length === 1 || s === 0 || (interpolation === 'step' && s < 1)) pose.gaze = [...g(seg)];
    else if (s === 1) pose.gaze = [...g(seg + 1)];
    else {
      const t0 = seg > 0 ? keys[seg - 1].timeSec : k1.timeSec;
      const t3 = seg + 2 <= last ? keys[seg + 2].timeSec : k2.timeSec;
      pose.gaze = [0, 1].map((a) => {
        const p1 = g(seg)[a], p2 = g(seg + 1)[a];
        if (interpolation === 'linear') return p1 + (p2 - p1) * s;
        const m1 = seg > 0 ? (p2 - g(seg - 1)[a]) / (k2.timeSec - t0) : (p2 - p1) / span;
        const m2 = seg + 2 <= last ? (g(seg + 2)[a] - p1) / (t3 - k1.timeSec) : (p2 - p1) / span;
        const v = hermite(p1, p2, m1 * span, m2 * span, s);
        return Math.min(1, Math.max(-1, v)); // smooth curves may overshoot; a gaze stays in range
      }) as [number, number];
    }
  }
  return pose;
}

/** Cubic Hermite from p1 to p2 with end tangents m1, m2 (already scaled to the segment), at s ∈ [0, 1]. */
function hermite(p1: number, p2: number, m1: number, m2: number, s: number): number {
  const s2 = s * s;
  const s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * p1 + (s3 - 2 * s2 + s) * m1 + (-2 * s3 + 3 * s2) * p2 + (s3 - s2) * m2;
}

function flatten(c: CanvasPose, withNeutral: boolean, ref: readonly [number, number] | undefined): number[] {
  const f: number[] = [];
  for (const [u, v] of c.editPoints) f.push(u, v);
  if (ref) {
    const [dx, dy] = poseD(c, { dx: ref[0], dy: ref[1] });
    f.push(dx, dy);
  } else {
    f.push(c.d[0], c.d[1]);
  }
  if (withNeutral) for (const [u, v] of c.neutral!) f.push(u, v);
  return f;
}

function clone(c: CanvasPose): CanvasPose {
  const out: CanvasPose = { editPoints: c.editPoints.map(([u, v]) => [u, v] as [number, number]), d: [c.d[0], c.d[1]], z: c.z };
  if (c.setupD) out.setupD = [c.setupD[0], c.setupD[1]];
  if (c.neutral) out.neutral = c.neutral.map(([u, v]) => [u, v] as [number, number]);
  if (c.joints) out.joints = [...c.joints];
  return out;
}
