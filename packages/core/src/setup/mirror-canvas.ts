import { SketchExpressError } from '../errors.ts';
import type { Canvas, Setup } from './setup.ts';

/**
 * Side markers rigs use, tried in order: `.L`/`.R` (Blender, Rigify), `_L`/`_R`, `-L`/`-R`,
 * `Left`/`Right` anywhere, `L `/`R ` prefixes (3ds Max Biped, "Bip01 L Eye"), and a bare `L`/`R`
 * before a capital (Rocketbox "Bip01 LEyeBlinkTop"), a lower-case `l`/`r` starting the name before
 * a capital (Daz Genesis "lBrowInner", "rEye"), and `_L_`/`_R_` inside it (Unreal's
 * "FACIAL_L_LipCorner", Character Creator's "CC_Base_L_Eye", VRoid's "J_Adj_L_FaceEye"). Case is
 * kept.
 */
const PATTERNS: [RegExp, (m: string) => string][] = [
  [/([._-])([LlRr])(?=$|[._-]\d*$|\.\d+$)/, (m) => m[0] + swap(m[1])],
  [/_([LR])_/, (m) => `_${swap(m[1])}_`],
  [/(Left|Right|left|right|LEFT|RIGHT)/, (m) => ({ Left: 'Right', Right: 'Left', left: 'right', right: 'left', LEFT: 'RIGHT', RIGHT: 'LEFT' })[m]!],
  [/(^|\s)([LR]) /, (m) => m.replace(/[LR]/, (c) => swap(c))],
  [/(^|\s)([LR])(?=[A-Z])/, (m) => m.replace(/[LR]/, (c) => swap(c))],
  [/^[lr](?=[A-Z])/, (m) => swap(m)],
];

function swap(c: string): string {
  return c === 'L' ? 'R' : c === 'R' ? 'L' : c === 'l' ? 'r' : 'l';
}

/** The side a joint's name says it is on (the character's own left or right), or null when it has no side marker. */
export function jointSide(name: string): 'L' | 'R' | null {
  for (const [re] of PATTERNS) {
    const m = re.exec(name);
    if (m) return /l/i.test(m[0].replace(/right/i, '')) ? 'L' : 'R';
  }
  return null;
}

/** The name of the joint on the other side, or null when the name has no side marker. */
export function mirrorJointName(name: string): string | null {
  for (const [re, f] of PATTERNS) {
    const m = re.exec(name);
    if (m) return name.slice(0, m.index) + f(m[0]) + name.slice(m.index + m[0].length);
  }
  return null;
}

/**
 * The twin of a canvas on the other side of the face: joints mirrored by name and listed in
 * reverse (so the twin still runs left to right), placement mirrored across the drawing window,
 * label and id side-swapped, like the canvas it stops at (`stopAt`) and its colliders. Joints
 * without a side marker (centre line) are kept. Throws naming
 * the joints whose mirror the rig lacks. `mirrorName` maps a joint to its twin (default: by its
 * name's side marker; skin points may be mirrored by position instead).
 */
export function mirrorCanvas(
  canvas: Canvas,
  setup: Setup,
  rigJoints: Iterable<string>,
  mirrorName: (joint: string) => string | null = mirrorJointName,
): Canvas {
  const known = new Set(rigJoints);
  const missing: string[] = [];
  const joints = canvas.jointNames.map((j) => {
    const m = mirrorName(j) ?? j;
    if (!known.has(m)) missing.push(`"${j}" → "${m}"`);
    return m;
  });
  if (missing.length) throw new SketchExpressError(`cannot mirror canvas "${canvas.id}": the rig has no ${missing.join(', ')}`);
  const id = mirrorJointName(canvas.id) ?? swapWords(canvas.id) ?? `${canvas.id}Mirror`;
  return {
    ...canvas,
    id,
    label: swapWords(canvas.label) ?? `${canvas.label} (mirror)`,
    x: setup.drawingWindow.width - canvas.x - canvas.width,
    jointNames: joints.reverse(),
    colliders: canvas.colliders.map((c) => mirrorJointName(c) ?? c),
    mirror: canvas.id,
    // The limit's X runs the other way on the other side: [min, max] → [−max, −min].
    ...(canvas.limit ? { limit: { ...canvas.limit, x: canvas.limit.x && [-canvas.limit.x[1] || 0, -canvas.limit.x[0] || 0] } } : {}),
    // A left lid that stops at the left lower lid: its twin stops at the right one.
    ...(canvas.stopAt ? { stopAt: mirrorJointName(canvas.stopAt) ?? swapWords(canvas.stopAt) ?? canvas.stopAt } : {}),
  };
}

/** "browR" → "browL", "Right brow" → "Left brow"; null when nothing says the side. */
function swapWords(s: string): string | null {
  // (a word of its own or a camel-case part: "Left brow", "browLeft", not "Brightness")
  const words = s.replace(/(?:Left|Right)(?![a-z])|(?<![A-Za-z])(?:left|right)(?![a-z])/g, (w) => ({ Left: 'Right', Right: 'Left', left: 'right', right: 'left' })[w]!);
  if (words !== s) return words;
  const tail = s.replace(/([a-z])([LR])$/, (_, a, c) => a + swap(c));
  if (tail !== s) return tail;
  // "R brow", "brow R", "lid.L": a lone side letter
  const letter = s.replace(/(^|[^A-Za-z0-9])([LR])(?![A-Za-z0-9])/g, (_, a, c) => a + swap(c));
  return letter !== s ? letter : null;
}

/** Setup joints a character lacks, canvas by canvas: what to tell a user applying a setup to another rig. */
export function findMissingJoints(setup: Setup, rigJoints: Iterable<string>): { canvas: string; joints: string[] }[] {
  const known = new Set(rigJoints);
  return setup.canvases
    .map((c) => ({ canvas: c.id, joints: c.jointNames.filter((j) => !known.has(j)) }))
    .filter((c) => c.joints.length > 0);
}
