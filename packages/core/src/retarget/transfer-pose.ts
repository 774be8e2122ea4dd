import { SketchExpressError } from '../errors.ts';
import { POSE_FORMAT, type CanvasPose, type Pose } from '../pose/pose.ts';
import type { Setup } from '../setup/setup.ts';
import { poseD } from '../pose/pose-d.ts';
import { transferEditPoints } from './transfer-edit-points.ts';
import { ACROSS_THE_FACE, acrossSource, joinAcross, splitAcross } from './across-the-face.ts';

/** What transferPose needs of the target: its setup and its neutral curves (a Solver has both). */
export interface TransferTarget {
  readonly setup: Setup;
  neutralEditPoints(canvasId: string, d?: readonly [number, number]): Float64Array;
}

export interface PoseTransferReport {
  /** Canvases whose edit points were carried to the target's joint count. */
  transferred: string[];
  /** Canvases of the pose the target's setup does not have. */
  skipped: string[];
}

/**
 * A pose made on one rig, fitted to another rig's setup by canvas id (transfer across rigs,
 * beyond the paper): canvases the target lacks are dropped; a canvas with the target's joints
 * keeps its edit points (the paper's retargeting) — as does one of the same count whose pose does
 * not name its joints; one with another count, or naming other joints, is carried by its neutral
 * curve (transferEditPoints, which needs the pose's `neutral`); a right and left pair (browR,
 * browL) goes into one canvas across the face (brows) and back (across-the-face.ts). z carries over and
 * d keeps its proportion to the setup's d (poseD); the result is in the target's terms (its d,
 * setupD and `neutral` curves). Throws, naming the canvas, when a canvas of
 * another count has no neutral curve, and when no canvas of the pose is in the target's setup.
 */
export function transferPose(pose: Pose, target: TransferTarget): PoseTransferReport & { pose: Pose } {
  const report: PoseTransferReport = { transferred: [], skipped: [] };
  const canvases: Record<string, CanvasPose> = {};
  for (const [id, cp] of Object.entries(acrossTheFace(pose.canvases, target.setup))) {
    const c = target.setup.canvases.find((k) => k.id === id);
    if (!c) {
      report.skipped.push(id);
      continue;
    }
    const k = c.jointNames.length;
    const d = poseD(cp, c);
    const neutralPx = target.neutralEditPoints(id, d);
    const neutral: [number, number][] = [];
    for (let i = 0; i < k; i++) neutral.push([neutralPx[2 * i] / c.width, neutralPx[2 * i + 1] / c.height]);
    let editPoints = cp.editPoints.map(([u, v]) => [u, v] as [number, number]);
    // Another rig's joints, even as many, sit elsewhere in the window: carried by the neutral curves.
    const otherJoints = !!cp.joints && cp.neutral?.length === cp.editPoints.length && (cp.joints.length !== k || cp.joints.some((j, i) => j !== c.jointNames[i]));
    if (editPoints.length !== k || otherJoints) {
      if (!cp.neutral || cp.neutral.length !== cp.editPoints.length) {
        throw new SketchExpressError(`pose canvas "${id}" has ${cp.editPoints.length} edit points for ${k} joints here and no neutral curve to transfer it by (poses saved by this version carry one)`);
      }
      const out = transferEditPoints(cp.editPoints.flat(), cp.neutral.flat(), neutral.flat());
      editPoints = neutral.map((_, i) => [out[2 * i], out[2 * i + 1]] as [number, number]);
      report.transferred.push(id);
    }
    canvases[id] = { editPoints, d, setupD: [c.dx, c.dy], z: cp.z, neutral, joints: [...c.jointNames] };
  }
  if (report.skipped.length > 0 && report.skipped.length === Object.keys(pose.canvases).length) {
    throw new SketchExpressError(`none of the pose's canvases (${report.skipped.map((c) => `"${c}"`).join(', ')}) is in setup "${target.setup.name}"`);
  }
  return { ...report, pose: { format: POSE_FORMAT, version: 1, name: pose.name, canvases, ...(pose.gaze ? { gaze: [pose.gaze[0], pose.gaze[1]] as [number, number] } : {}) } };
}

/**
 * The pose's canvases with each right and left pair the target has as one canvas across the face
 * joined into it, and each across-the-face canvas the target has as a pair split into them
 * (across-the-face.ts), edit points and neutral curves alike; only with neutral curves. The
 * result names its joints, so the transfer goes by the neutral curves even when the counts agree.
 */
function acrossTheFace(poseCanvases: Record<string, CanvasPose>, setup: Setup): Record<string, CanvasPose> {
  const has = (id: string) => setup.canvases.some((c) => c.id === id);
  const inPose = (id: string) => !!poseCanvases[id]?.neutral && poseCanvases[id].neutral!.length === poseCanvases[id].editPoints.length;
  // A pair with one side drawn: the other side at rest. Its stand-in is the drawn side's neutral
  // curve, drawn as neutral: no displacement, which is all the transfer carries.
  const pairHas = (id: string) => inPose(id) || ACROSS_THE_FACE.some((p) => (id === p.right && inPose(p.left)) || (id === p.left && inPose(p.right)));
  const side = (id: string, other: string): CanvasPose => poseCanvases[id] ?? { ...poseCanvases[other], editPoints: poseCanvases[other].neutral!, joints: undefined };
  const names = (cp: CanvasPose, id: string) => cp.joints ?? cp.editPoints.map((_, i) => `${id}.${i}`);
  const pairs = (f: Float64Array) => Array.from({ length: f.length >> 1 }, (_, i) => [f[2 * i], f[2 * i + 1]] as [number, number]);
  const out = { ...poseCanvases };
  const used: string[] = [];
  for (const c of setup.canvases) {
    const from = acrossSource(c.id, has, pairHas);
    if (!from) continue;
    used.push(...from.from);
    if (from.side === 'across') {
      const r = side(from.pair.right, from.pair.left);
      const l = side(from.pair.left, from.pair.right);
      out[c.id] = {
        ...r,
        editPoints: pairs(joinAcross(r.editPoints.flat(), l.editPoints.flat())),
        neutral: pairs(joinAcross(r.neutral!.flat(), l.neutral!.flat())),
        joints: [...names(r, from.pair.right), ...names(l, from.pair.left)],
      };
    } else {
      const x = poseCanvases[from.pair.across];
      const n = x.editPoints.length;
      const half = Math.ceil(n / 2);
      const all = names(x, from.pair.across);
      out[c.id] = {
        ...x,
        editPoints: pairs(splitAcross(x.editPoints.flat(), from.side)),
        neutral: pairs(splitAcross(x.neutral!.flat(), from.side)),
        joints: from.side === 'right' ? all.slice(0, half) : all.slice(n - half),
      };
    }
  }
  for (const id of used) delete out[id];
  return out;
}
