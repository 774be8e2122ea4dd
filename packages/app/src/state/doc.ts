import { EDIT_POINT_MAX, EDIT_POINT_MIN, type Setup } from '@sketch-express/core';
import type { TimelineAnimation } from './animation.ts';

export type ZMode = 'tangent' | 'normal' | 'none';

/** What the user made on one canvas. Edit points are canvas-normalised (u = x/width, v = y/height). */
export interface CanvasState {
  editPoints: number[] | null;
  dx: number;
  dy: number;
  z: ZMode;
  collisions: boolean;
  /** false = this canvas ignores its setup's `<limit>` (absent in sessions saved before: true). */
  limits: boolean;
}

/** Everything undoable: the strokes and their settings. */
export interface Doc {
  canvases: Record<string, CanvasState>;
  /** Multipliers of d for every canvas. */
  dScale: { x: number; y: number };
  /** Multipliers of d per retargeting target (character name). */
  targets: Record<string, { x: number; y: number }>;
  collisions: boolean;
  /** false = every canvas ignores its setup's `<limit>` (as the CLI's --limits off). */
  limits: boolean;
  /** Where the eyes look, [x, y] in [-1, 1] (the gaze pad); absent or null = straight ahead. */
  gaze?: [number, number] | null;
  /** The timeline's keys, fps and interpolation (ui/timeline.ts); undoable like the strokes. */
  animation?: TimelineAnimation;
}

export function emptyDoc(): Doc {
  return { canvases: {}, dScale: { x: 1, y: 1 }, targets: {}, collisions: true, limits: true };
}

/**
 * A copy of the doc for undo, autosave and edits. The animation's keys are shared, not copied:
 * keys are values that edits replace and never change in place (setKey, moveKey, deleteKey,
 * loading), so every undo step of a session with a long animation (a minute of face capture is
 * 1800 keys, megabytes) holds one array of references instead of its own deep copy.
 */
export function cloneDoc(doc: Doc): Doc {
  const { animation, ...rest } = doc;
  const copy: Doc = structuredClone(rest);
  if (animation) copy.animation = { ...structuredClone({ ...animation, keys: [] }), keys: animation.keys.slice() };
  return copy;
}

/** Whether two docs hold the same state (keys compared by identity, see cloneDoc). */
export function sameDoc(a: Doc, b: Doc): boolean {
  const { animation: x, ...ra } = a;
  const { animation: y, ...rb } = b;
  if (JSON.stringify(ra) !== JSON.stringify(rb)) return false;
  if (!x || !y) return x === y;
  if (JSON.stringify({ ...x, keys: [] }) !== JSON.stringify({ ...y, keys: [] })) return false;
  return x.keys.length === y.keys.length && x.keys.every((k, i) => k === y.keys[i]);
}

/** Adds the setup's defaults for canvases the doc does not know yet. */
export function completeDoc(doc: Doc, setup: Setup): Doc {
  for (const c of setup.canvases) {
    if (!doc.canvases[c.id]) {
      doc.canvases[c.id] = { editPoints: null, dx: c.dx, dy: c.dy, z: c.z, collisions: c.collisions, limits: true };
    }
  }
  return doc;
}

/**
 * The doc's d are the main character's, in model units. When another character becomes the main
 * one (or an undo step made on another character comes back), each canvas's d keeps its
 * proportion to the setup's d, as a pose's does (poseD): from the `from` setup's d to the `to`
 * setup's. The same setup (the bundled cast) changes nothing.
 */
export function rebaseDoc(doc: Doc, from: Setup, to: Setup): void {
  for (const c of to.canvases) {
    const f = from.canvases.find((k) => k.id === c.id);
    const s = doc.canvases[c.id];
    if (!f || !s) continue;
    if (f.dx > 0 && f.dx !== c.dx) s.dx *= c.dx / f.dx;
    if (f.dy > 0 && f.dy !== c.dy) s.dy *= c.dy / f.dy;
  }
}

/**
 * Checks a value read back from storage or a file; throws a readable message when it is not a Doc.
 * With `dropped`, a damaged part is repaired instead and said there: a damaged canvas is dropped
 * (it comes back at rest, completeDoc), a bad d scale, retargeting d or gaze is reset, no
 * canvases are none (all at rest), and a doc that is not an object is an empty one (returned:
 * use the return value).
 */
export function checkDoc(value: unknown, dropped?: string[]): Doc {
  const fail = (what: string): never => { throw new Error(`saved strokes: ${what}`); };
  /** A damaged part: an error, or (salvaging) repaired by `repair` and said. */
  const damaged = (what: string, repair: () => void): void => {
    if (!dropped) fail(what);
    repair();
    dropped!.push(what);
  };
  if (!value || typeof value !== 'object' || Array.isArray(value)) {
    // (salvaging: the strokes start over at rest; the session's library and settings stay)
    if (!dropped) fail('not an object');
    dropped!.push('the strokes and the timeline are not an object');
    return emptyDoc();
  }
  const d = value as Doc;
  if (!d.canvases || typeof d.canvases !== 'object' || Array.isArray(d.canvases)) damaged('no canvases', () => { d.canvases = {}; });
  for (const [id, c] of Object.entries(d.canvases)) {
    const why = canvasDamage(id, c);
    if (why) damaged(why, () => { delete d.canvases[id]; });
  }
  if (!d.dScale || !Number.isFinite(d.dScale.x) || !Number.isFinite(d.dScale.y) || d.dScale.x < 0 || d.dScale.y < 0) damaged('bad d scale', () => { d.dScale = { x: 1, y: 1 }; });
  if (!d.targets || typeof d.targets !== 'object') damaged('bad retargeting d', () => { d.targets = {}; });
  for (const [name, t] of Object.entries(d.targets)) {
    if (!t || !Number.isFinite(t.x) || !Number.isFinite(t.y) || t.x < 0 || t.y < 0) damaged(`bad retargeting d for "${name}"`, () => { delete d.targets[name]; });
  }
  if (typeof d.collisions !== 'boolean') d.collisions = true;
  if (d.limits === undefined) d.limits = true;
  else if (typeof d.limits !== 'boolean') damaged('bad limits flag', () => { d.limits = true; });
  if (d.gaze != null && !(Array.isArray(d.gaze) && d.gaze.length === 2 && d.gaze.every((v) => Number.isFinite(v) && Math.abs(v) <= 1))) damaged('bad gaze', () => { d.gaze = null; });
  return d;
}

/** What is wrong with one saved canvas, or null (an absent limits flag, from older sessions, becomes true). */
function canvasDamage(id: string, c: CanvasState): string | null {
  if (!c || typeof c !== 'object') return `canvas "${id}" is not an object`;
  if (c.editPoints !== null && (!Array.isArray(c.editPoints) || c.editPoints.some((n) => !Number.isFinite(n) || n < EDIT_POINT_MIN || n > EDIT_POINT_MAX))) return `canvas "${id}" has bad edit points`;
  if (!Number.isFinite(c.dx) || !Number.isFinite(c.dy) || c.dx < 0 || c.dy < 0) return `canvas "${id}" has a bad d`;
  if (!['tangent', 'normal', 'none'].includes(c.z)) return `canvas "${id}" has an unknown z mode "${String(c.z)}"`;
  if (typeof c.collisions !== 'boolean') return `canvas "${id}" has a bad collisions flag`;
  if (c.limits === undefined) c.limits = true;
  else if (typeof c.limits !== 'boolean') return `canvas "${id}" has a bad limits flag`;
  return null;
}

/**
 * Linear undo history of whole snapshots (a doc with its setup is a few kB; snapshots keep undo
 * exact). `clone` copies a state so later edits cannot reach into the history.
 */
export class History<T> {
  private past: T[] = [];
  private future: T[] = [];
  /** Counts every push, undo and redo: a change of it means the history moved. */
  version = 0;
  constructor(private readonly clone: (state: T) => T, private readonly limit = 200) {}

  /** Records `before` as the state to come back to. */
  push(before: T): void {
    this.version++;
    this.past.push(this.clone(before));
    if (this.past.length > this.limit) this.past.shift();
    this.future.length = 0;
  }
  /**
   * The state to go back to, or null. `current(target)` is what redo will come back to: given
   * the target, so a state that concerns one part of the app (one character's setup) can be
   * paired with that part's current state.
   */
  undo(current: (target: T) => T): T | null {
    const prev = this.past.pop();
    if (prev === undefined) return null;
    this.version++;
    this.future.push(this.clone(current(prev)));
    return prev;
  }
  redo(current: (target: T) => T): T | null {
    const next = this.future.pop();
    if (next === undefined) return null;
    this.version++;
    this.past.push(this.clone(current(next)));
    return next;
  }
  get canUndo(): boolean { return this.past.length > 0; }
  get canRedo(): boolean { return this.future.length > 0; }
  clear(): void { this.past.length = 0; this.future.length = 0; }
}
