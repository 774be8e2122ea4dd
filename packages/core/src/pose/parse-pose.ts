import { readJsonInput } from '../json-input.ts';
import { Z_MODES, type ZMode } from '../setup/setup.ts';
import { POSE_FORMAT, type CanvasPose, type Pose } from './pose.ts';

/** The range of a canvas-normalised edit point: the canvas (0…1) and its own size beyond each edge. */
export const EDIT_POINT_MIN = -1;
export const EDIT_POINT_MAX = 2;

export const MAX_POSE_BYTES = 16 * 1024 * 1024;

/** Reads a pose from JSON text or an already parsed value; errors name the file and the field. */
export function parsePose(input: string | unknown, fileName?: string): Pose {
  const { data, fail } = readJsonInput(input, fileName, MAX_POSE_BYTES, 'pose');
  if (!isObject(data)) return fail('a pose must be a JSON object');
  if (data.format !== undefined && data.format !== POSE_FORMAT) fail(`format is ${JSON.stringify(data.format)}, expected "${POSE_FORMAT}"`);
  if (data.canvases === undefined && Array.isArray(data.keys)) fail(`this is an animation (it has "keys", no "canvases"), not a pose; expected "format": "${POSE_FORMAT}" and "canvases"`);
  if (data.format === undefined && data.version === undefined && data.canvases === undefined) {
    fail(`this JSON is not a Sketch Express pose (it has none of "format": "${POSE_FORMAT}", "version" and "canvases"${Object.keys(data).length ? `; its fields: ${Object.keys(data).slice(0, 5).map((k) => `"${k}"`).join(', ')}` : ''})`);
  }
  if (data.version !== 1) fail(`unsupported pose version ${JSON.stringify(data.version)}, expected 1`);
  if (!isObject(data.canvases)) fail('"canvases" must be an object mapping canvas ids to {editPoints, d, z}');
  const canvases: Record<string, CanvasPose> = {};
  for (const [id, raw] of Object.entries(data.canvases as Record<string, unknown>)) {
    const at = `canvases.${id}`;
    if (!isObject(raw)) fail(`${at} must be an object`);
    const c = raw as Record<string, unknown>;
    if (!Array.isArray(c.editPoints) || c.editPoints.length === 0) fail(`${at}.editPoints must be a non-empty array of [u, v]`);
    const points = (field: string, list: unknown[]) => list.map((p, i) => {
      if (!Array.isArray(p) || p.length !== 2 || !p.every((v) => typeof v === 'number' && Number.isFinite(v))) {
        fail(`${at}.${field}[${i}] is ${JSON.stringify(p)}, expected [u, v] with finite numbers`);
      }
      // (a point farther than a canvas's size beyond its edges is no drawing: it would fling the joints)
      if (!(p as number[]).every((v) => v >= EDIT_POINT_MIN && v <= EDIT_POINT_MAX)) {
        fail(`${at}.${field}[${i}] is ${JSON.stringify(p)}, outside the canvas by more than its size; expected u and v in ${EDIT_POINT_MIN}…${EDIT_POINT_MAX}`);
      }
      const q = p as number[];
      return [q[0], q[1]] as [number, number];
    });
    const editPoints = points('editPoints', c.editPoints as unknown[]);
    let neutral: [number, number][] | undefined;
    if (c.neutral !== undefined) {
      if (!Array.isArray(c.neutral) || c.neutral.length !== editPoints.length) {
        fail(`${at}.neutral must be an array of ${editPoints.length} [u, v] (one per edit point), got ${Array.isArray(c.neutral) ? c.neutral.length : JSON.stringify(c.neutral)}`);
      }
      neutral = points('neutral', c.neutral as unknown[]);
    }
    const joints = c.joints;
    if (joints !== undefined && (!Array.isArray(joints) || joints.length !== editPoints.length || !joints.every((j) => typeof j === 'string' && j.length > 0))) {
      fail(`${at}.joints must be an array of ${editPoints.length} joint names (one per edit point), got ${JSON.stringify(joints).slice(0, 120)}`);
    }
    const d = c.d;
    if (!Array.isArray(d) || d.length !== 2 || !d.every((v) => typeof v === 'number' && Number.isFinite(v) && v >= 0)) {
      fail(`${at}.d is ${JSON.stringify(d)}, expected [dx, dy] with non-negative numbers`);
    }
    const setupD = c.setupD;
    if (setupD !== undefined && (!Array.isArray(setupD) || setupD.length !== 2 || !setupD.every((v) => typeof v === 'number' && Number.isFinite(v) && v >= 0))) {
      fail(`${at}.setupD is ${JSON.stringify(setupD)}, expected [dx, dy] with non-negative numbers (the setup's d the pose was drawn against)`);
    }
    const z = (c.z ?? 'tangent') as ZMode;
    if (!Z_MODES.includes(z)) fail(`${at}.z is ${JSON.stringify(c.z)}, expected "tangent", "normal" or "none"`);
    canvases[id] = {
      editPoints,
      d: [(d as number[])[0], (d as number[])[1]],
      ...(setupD ? { setupD: [(setupD as number[])[0], (setupD as number[])[1]] as [number, number] } : {}),
      z,
      ...(neutral ? { neutral } : {}),
      ...(joints ? { joints: [...(joints as string[])] } : {}),
    };
  }
  const pose: Pose = { format: POSE_FORMAT, version: 1, name: typeof data.name === 'string' ? data.name : '', canvases };
  if (data.gaze !== undefined) {
    const g = data.gaze;
    if (!Array.isArray(g) || g.length !== 2 || !g.every((v) => typeof v === 'number' && Number.isFinite(v) && v >= -1 && v <= 1)) {
      fail(`gaze is ${JSON.stringify(g)}, expected [x, y] with numbers in [-1, 1] (where the eyes look; [0, 0] is straight ahead)`);
    }
    pose.gaze = [(g as number[])[0], (g as number[])[1]];
  }
  return pose;
}

/** Pose as pretty JSON (stable key order), the format `solve --pose-out` writes. */
export function serializePose(pose: Pose): string {
  return JSON.stringify({ format: POSE_FORMAT, version: 1, name: pose.name, canvases: pose.canvases, ...(pose.gaze ? { gaze: pose.gaze } : {}) }, null, 2) + '\n';
}

function isObject(v: unknown): v is Record<string, unknown> {
  return typeof v === 'object' && v !== null && !Array.isArray(v);
}
