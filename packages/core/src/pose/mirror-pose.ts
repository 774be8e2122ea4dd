import { SketchExpressError } from '../errors.ts';
import { mirrorJointName } from '../setup/mirror-canvas.ts';
import type { Canvas, Setup } from '../setup/setup.ts';
import { POSE_FORMAT, type CanvasPose, type Pose } from './pose.ts';

export interface MirroredPose {
  pose: Pose;
  /** Where each flipped canvas's stroke went: its twin's id, or its own (a centre canvas). */
  moved: Record<string, string>;
  /** Canvases of the pose kept as they were: one-sided, with no twin and not symmetric themselves. */
  unpaired: string[];
}

/**
 * The pose flipped left ↔ right (beyond the paper: the animator's "mirror pose"), a wink on one
 * eye becomes a wink on the other, and a look to one side (gaze) a look to the other. Each canvas's stroke moves to its mirror twin (the setup's
 * `mirror` pair, looked up both ways) flipped across the canvas: u → 1 − u with the edit points
 * in reverse order, as mirror drawing does, with its d and mode; a centre canvas (upper lip,
 * nose, jaw) is its own twin when its joints are symmetric by name (joint i mirrors joint
 * k − 1 − i, a centre joint itself). A canvas with neither, or whose twin in the setup has another
 * joint count than it, stays as it is and is reported; a pose made on another rig (another edit
 * point count) flips by canvas id all the same. Canvases the setup lacks throw, naming them.
 * `mirrorName` maps a joint to its twin (default: by its name's side marker).
 */
export function mirrorPose(
  pose: Pose,
  setup: Setup,
  mirrorName: (joint: string) => string | null = mirrorJointName,
): MirroredPose {
  const byId = new Map(setup.canvases.map((c) => [c.id, c]));
  const unknown = Object.keys(pose.canvases).filter((id) => !byId.has(id));
  if (unknown.length) throw new SketchExpressError(`the pose has canvases setup "${setup.name}" lacks: ${unknown.map((u) => `"${u}"`).join(', ')}`);
  const canvases: Record<string, CanvasPose> = {};
  const unpaired: string[] = [];
  const moved: Record<string, string> = {};
  for (const [id, cp] of Object.entries(pose.canvases)) {
    const c = byId.get(id)!;
    const twin = twinOf(c, setup, mirrorName);
    // (the twin must match its own canvas; the pose's edit points may be another rig's, at its
    // joint count: they flip all the same, and a transfer fits them later)
    if (!twin || twin.jointNames.length !== c.jointNames.length) {
      unpaired.push(id);
      canvases[id] ??= copy(cp);
      continue;
    }
    moved[id] = twin.id;
    canvases[twin.id] = {
      editPoints: flip(cp.editPoints),
      d: [cp.d[0], cp.d[1]],
      ...(cp.setupD ? { setupD: [cp.setupD[0], cp.setupD[1]] as [number, number] } : {}),
      z: cp.z,
      ...(cp.neutral ? { neutral: flip(cp.neutral) } : {}),
      ...(cp.joints ? { joints: mirroredJoints(cp.joints, c, twin, mirrorName) } : {}),
    };
  }
  const out: Pose = { format: POSE_FORMAT, version: 1, name: pose.name, canvases };
  if (pose.gaze) out.gaze = [pose.gaze[0] === 0 ? 0 : -pose.gaze[0], pose.gaze[1]]; // the eyes look to the other side
  return { pose: out, moved, unpaired };
}

/**
 * The joints a mirrored canvas names: the twin's when the pose was made on this setup's joints;
 * a pose of another rig keeps naming that rig's, each mirrored, in the flipped order.
 */
function mirroredJoints(joints: readonly string[], c: Canvas, twin: Canvas, mirrorName: (joint: string) => string | null): string[] {
  if (joints.length === c.jointNames.length && joints.every((j, i) => j === c.jointNames[i])) return [...twin.jointNames];
  return joints.map((_, i) => joints[joints.length - 1 - i]).map((j) => mirrorName(j) ?? j);
}

/** The canvas on the other side: the setup's pair (either way round), or the canvas itself when symmetric. */
function twinOf(c: Canvas, setup: Setup, mirrorName: (joint: string) => string | null): Canvas | null {
  const paired = c.mirror ? setup.canvases.find((k) => k.id === c.mirror) : setup.canvases.find((k) => k.mirror === c.id);
  if (paired) return paired;
  const j = c.jointNames;
  const k = j.length;
  return j.every((name, i) => (mirrorName(name) ?? name) === j[k - 1 - i]) ? c : null;
}

function flip(points: readonly (readonly [number, number])[]): [number, number][] {
  return points.map((_, i) => {
    const [u, v] = points[points.length - 1 - i];
    return [1 - u, v] as [number, number];
  });
}

function copy(cp: CanvasPose): CanvasPose {
  return JSON.parse(JSON.stringify(cp)) as CanvasPose;
}
