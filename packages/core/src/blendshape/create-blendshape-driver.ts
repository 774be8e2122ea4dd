import { SketchExpressError } from '../errors.ts';
import { ARKIT_SHAPES } from '../capture/face-capture.ts';
import type { CaptureRig } from '../capture/capture-rig.ts';
import { createBlendshapeFit, type FitBlendshapesOptions } from '../capture/fit-blendshapes.ts';
import { MIN_SHARED_SHAPES } from './suggest-blendshape-setup.ts';
import { shapeKey, type BlendshapeHead } from './blendshape-head.ts';

/**
 * Shapes left out of the fit: where the eyes look and the tongue (no stroke means them), and
 * mouthClose, ARKit's corrective for jawOpen — fitted freely it cancels jawOpen on the skin while
 * teeth and tongue, which rarely carry it, stay open and poke through the chin.
 */
const NOT_DRAWN = /^eyelook|^tongue|^mouthclose$/;
const ARKIT_KEYS = new Set(ARKIT_SHAPES.map(shapeKey));

/**
 * ARKit shapes that undo each other. Fitted freely, a pair can cancel in one axis and add up in
 * another (jawLeft + jawRight as a second jaw drop), which no animator would key and which moves
 * teeth and skin apart; the weaker of each pair is held at 0 and the rest refitted.
 */
const OPPOSITES: [string, string][] = [
  ['jawLeft', 'jawRight'],
  ['mouthLeft', 'mouthRight'],
  ['mouthSmileLeft', 'mouthFrownLeft'],
  ['mouthSmileRight', 'mouthFrownRight'],
  ['eyeBlinkLeft', 'eyeWideLeft'],
  ['eyeBlinkRight', 'eyeWideRight'],
  ['browDownLeft', 'browOuterUpLeft'],
  ['browDownRight', 'browOuterUpRight'],
  ['mouthPucker', 'mouthStretchLeft'],
  ['mouthPucker', 'mouthStretchRight'],
].map(([a, b]) => [shapeKey(a), shapeKey(b)]);

/**
 * What poses a head by blendshapes: the solved joints (skin points) in, the morph-target weights
 * that move the skin there out.
 */
export interface BlendshapeDriver {
  /** Every shape of the head, in its order: the order of `weights`. */
  readonly shapes: readonly string[];
  /** The shapes the fit may use (ARKit-named ones when the head has them; never gaze or tongue). */
  readonly fitted: readonly string[];
  /** The latest weights, one per head shape, in [0, 1]. */
  readonly weights: Float32Array;
  /**
   * Fits the weights to posed joint positions (flat x, y, z in the driver's joint order) against
   * their rest positions; returns `weights`. Allocates nothing: it runs on every pointer event.
   */
  update(posed: ArrayLike<number>, rest: ArrayLike<number>): Float32Array;
  /** Where the current weights put each joint (rest + Σ w · delta), flat, into `out`. */
  achieved(rest: ArrayLike<number>, out: Float64Array): Float64Array;
}

/**
 * The driver of a head whose setup lists skin points (`setup.skinPoints`): each joint is a skin
 * vertex, the head's shapes' displacements there form a CaptureRig, and createBlendshapeFit
 * (bounded least squares over X and Y, Z being the skin's) turns solved joints into weights.
 */
export function createBlendshapeDriver(
  head: BlendshapeHead,
  jointNames: readonly string[],
  skinPoints: Readonly<Record<string, number>>,
  options: Partial<FitBlendshapesOptions> = {},
): BlendshapeDriver {
  const n = Math.floor(head.positions.length / 3);
  const vertices = jointNames.map((name) => {
    const v = skinPoints[name];
    if (v === undefined) throw new SketchExpressError(`blendshape driver: joint "${name}" is not a skin point of the setup`);
    if (v >= n) throw new SketchExpressError(`blendshape driver: joint "${name}" is vertex ${v}, but the skin has ${n} vertices (0–${n - 1})`);
    return v;
  });
  const keys = head.shapes.map((s) => shapeKey(s.name));
  const arkit = keys.filter((k) => ARKIT_KEYS.has(k)).length >= MIN_SHARED_SHAPES;
  const use = head.shapes
    .map((_, i) => i)
    .filter((i) => !NOT_DRAWN.test(keys[i]) && (!arkit || ARKIT_KEYS.has(keys[i])))
    .filter((i) => vertices.some((v) => head.shapes[i].deltas[3 * v] !== 0 || head.shapes[i].deltas[3 * v + 1] !== 0));
  if (use.length === 0) {
    throw new SketchExpressError(`blendshape driver: none of the head's ${head.shapes.length} shapes moves the setup's skin points in X or Y; nothing could follow the strokes`);
  }
  const J = jointNames.length;
  const rig: CaptureRig = { shapes: use.map((i) => head.shapes[i].name), deltas: new Float32Array(use.length * 3 * J) };
  use.forEach((s, k) => {
    const d = head.shapes[s].deltas;
    vertices.forEach((v, j) => {
      for (let a = 0; a < 3; a++) rig.deltas[(k * J + j) * 3 + a] = d[3 * v + a];
    });
  });
  const fit = createBlendshapeFit(rig, options);
  const displacement = new Float64Array(3 * J);
  const fitted = new Float32Array(use.length);
  const usedKey = use.map((i) => keys[i]);
  const pairs = OPPOSITES.map(([a, b]) => [usedKey.indexOf(a), usedKey.indexOf(b)]).filter(([a, b]) => a >= 0 && b >= 0);
  const locked = new Uint8Array(use.length);
  const weights = new Float32Array(head.shapes.length);
  return {
    shapes: head.shapes.map((s) => s.name),
    fitted: rig.shapes,
    weights,
    update(posed, rest) {
      for (let i = 0; i < 3 * J; i++) displacement[i] = posed[i] - rest[i];
      fit.fit(displacement, fitted, true);
      let any = false;
      locked.fill(0);
      for (const [a, b] of pairs) {
        if (fitted[a] > 0 && fitted[b] > 0) {
          const weak = fitted[a] < fitted[b] ? a : b;
          fitted[weak] = 0;
          locked[weak] = 1;
          any = true;
        }
      }
      if (any) fit.fit(displacement, fitted, true, locked);
      for (let k = 0; k < use.length; k++) weights[use[k]] = fitted[k];
      return weights;
    },
    achieved(rest, out) {
      for (let i = 0; i < 3 * J; i++) out[i] = rest[i];
      for (let k = 0; k < use.length; k++) {
        const w = fitted[k];
        if (w === 0) continue;
        for (let i = 0; i < 3 * J; i++) out[i] += w * rig.deltas[k * 3 * J + i];
      }
      return out;
    },
  };
}
