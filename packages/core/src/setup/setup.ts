import { SketchExpressError } from '../errors.ts';

/** How a canvas moves its joints in depth (paper §4.1, Stage 2). */
export type ZMode = 'tangent' | 'normal' | 'none';
export const Z_MODES: readonly ZMode[] = ['tangent', 'normal', 'none'];

/**
 * A Canvas: a 2D drawing region bound to an ordered list of rig joints (paper §4). Its position
 * and size are in drawing-window pixels (y down); stroke points are in its own pixels, with
 * (0, 0) at its top-left corner.
 */
export interface Canvas {
  id: string;
  label: string;
  /** Top-left corner in the drawing window, pixels. */
  x: number;
  y: number;
  width: number;
  height: number;
  /** Deformation-window expansion d per axis, model units (metres for glTF). */
  dx: number;
  dy: number;
  z: ZMode;
  /** Joint names in edit-point order: edit point i drives jointNames[i] (left to right). */
  jointNames: string[];
  collisions: boolean;
  /** Gap kept between a joint and what it collides with, model units; null = automatic (1% of the face size). */
  collisionDistance: number | null;
  /** Lift of the self-collision ray above the skin, model units; null = automatic (1.5% of the face size). */
  collisionHeight: number | null;
  /** Whether joints also collide with the skin itself (e.g. lower lip against upper lip). */
  selfCollision: boolean;
  /** Names of meshes the joints must not enter (eyeballs, teeth). */
  colliders: string[];
  /** Id of the mirror twin (left ↔ right), or null. */
  mirror: string | null;
  /**
   * Id of a canvas whose posed curve this canvas's joints may touch but never cross (lower lip
   * against upper lip, upper lid against lower lid), keeping the collision distance. Checked
   * against the other canvas's *posed* joints, so it holds however both are drawn.
   */
  stopAt?: string | null;
  /**
   * The most a joint rises above a collider it slides over (an eyeball under a closing lid),
   * model units; null/absent = the collision distance, no rise. From the collision distance it
   * rises by SLIDE_RISE (a quarter) of the distance the joint has moved from rest, up to this: the
   * skin that the weights blend between the moved joint and the still ones (lid to brow) spans a
   * chord, which sinks into the eyeball unless the joint is lifted with the distance it went.
   */
  slideGap?: number | null;
  /** Height h of the Z-tangent ray origin above the skin, model units; null = automatic (3% of the face size). */
  rayHeight: number | null;
  /**
   * How far each joint may move from its rest position (beyond the paper: a constraint layer on
   * top of the rig's). Absent/null: the deformation window is the only bound.
   */
  limit?: JointLimit | null;
}

/**
 * A joint limit: the box of offsets from rest a canvas's joints may reach in the window's plane,
 * model units, applied to the X, Y of Stage 1 before Z (so a limited joint stays on the skin). In
 * `normal` mode, `y` bounds the push along the normal. An axis left null is free.
 */
export interface JointLimit {
  /** [min, max] offset along X (the viewer's right), min ≤ 0 ≤ max. */
  x: [number, number] | null;
  /** [min, max] offset along Y (up), min ≤ 0 ≤ max. */
  y: [number, number] | null;
  /** Fraction of each side, in [0, 1], over which the joint eases into the bound; 0 = a hard stop. */
  soft: number;
  /**
   * Neighbouring joints (left to right at rest) keep at least this fraction of their rest X gap,
   * in [0, 1]; 0 = off. Keeps a stroke bunched at one end from piling joints onto each other.
   */
  spacing: number;
}

/** A Setup: which joints belong to which canvas, for every character sharing one rig (paper §5). */
export interface Setup {
  version: 1;
  name: string;
  drawingWindow: { width: number; height: number };
  /** Name of the skin mesh used as the Z-tangent reference mesh; null = the largest skinned mesh. */
  skinMesh: string | null;
  canvases: Canvas[];
  /**
   * Skin points (beyond the paper: heads posed by blendshapes, not bones): joint name → index of
   * the skin vertex that *is* that joint. Such a joint is no node of the model; its rest position
   * is the vertex's, and the character follows the solved joints through its morph targets
   * (createBlendshapeDriver). Absent or empty for bone rigs.
   */
  skinPoints?: Record<string, number>;
  /**
   * The rig's eye joints (beyond the paper): turned to show a pose's gaze on characters without
   * eye blendshapes (`<eyes left="…" right="…"/>`). Absent: the gaze shows through eyeLook* shapes only.
   */
  eyes?: { left: string; right: string };
}

export const CANVAS_DEFAULTS = {
  x: 0,
  y: 0,
  z: 'tangent' as ZMode,
  collisions: true,
  collisionDistance: null,
  collisionHeight: null,
  selfCollision: false,
  mirror: null,
  rayHeight: null,
} as const;

/** Finds a canvas by id or throws a message listing the ids there are. */
export function getCanvas(setup: Setup, id: string): Canvas {
  const c = setup.canvases.find((k) => k.id === id);
  if (!c) {
    throw new SketchExpressError(`unknown canvas "${id}"; the setup has ${setup.canvases.map((k) => `"${k.id}"`).join(', ') || 'no canvases'}`);
  }
  return c;
}
