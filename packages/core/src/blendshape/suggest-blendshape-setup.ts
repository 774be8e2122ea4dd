import { SketchExpressError } from '../errors.ts';
import { scaleJointLimit } from '../limit/apply-joint-limit.ts';
import type { Vec3 } from '../math.ts';
import { createHit, createRay, setRay, type Surface } from '../ray/surface.ts';
import type { Setup } from '../setup/setup.ts';
import { faceBox, shapeKey, type BlendshapeHead } from './blendshape-head.ts';

/** A character whose bone setup is carried over: its setup, its joints at rest and its blendshapes. */
export interface BlendshapeTemplate {
  setup: Setup;
  /** Rest world position of every joint of the setup. */
  rest: ReadonlyMap<string, Vec3>;
  /** The template's skin and blendshapes with the same (ARKit) names as the head's. */
  head: BlendshapeHead;
}

export interface SuggestBlendshapeSetupInput {
  template: BlendshapeTemplate;
  head: BlendshapeHead;
  /** The head's skin, for casting the carried joints onto it from the front. */
  surface: Surface;
  /** Name of the head's skin mesh, written to the setup. */
  skinMesh: string | null;
  name?: string;
}

export interface PlacedSkinPoint {
  joint: string;
  canvas: string;
  vertex: number;
  position: Vec3;
  /**
   * How alike the vertex and the template joint move under the shared blendshapes: cosine of
   * their displacement signatures, 1 = the same motion, 0 = unrelated (or a joint no shape moves).
   */
  match: number;
}

export interface BlendshapeSetupSuggestion {
  setup: Setup;
  placed: PlacedSkinPoint[];
  /** The head's shapes that the template also has (ARKit names), which placed the points. */
  sharedShapes: string[];
}

/** Fewer shared shapes than this cannot place eleven canvases. */
export const MIN_SHARED_SHAPES = 6;

/**
 * Auto-setup for a head posed by blendshapes (beyond the paper, which needs a joint rig): carries
 * a bone setup over from a template character that has the same (ARKit-named) blendshapes — by
 * default the bundled cast — so that every pose, library entry and animation made on the cast
 * applies to the head unchanged ("sketch once, use many", across rig kinds).
 *
 * Each template joint becomes a skin point of the head, found in three steps:
 * 1. per canvas, a map of the template's X, Y to the head's, fitted on landmarks the shapes
 *    give on both heads: the centroid and the 10–90% extent of what each of the canvas's most
 *    relevant shapes moves (per side for one-sided canvases), ridge-regressed towards the two
 *    faces' overall scale so a canvas with landmarks in a line still gets a sane map;
 * 2. the mapped point cast onto the head's skin from the front;
 * 3. among the vertices near the hit, the one whose motion under the shared shapes is most like
 *    the template joint's (cosine of the two displacement signatures), nearer ones preferred —
 *    which keeps the upper lip's points on the upper lip where both lips meet.
 *
 * d and the collision gaps scale with the faces' size; colliders and self-collision are dropped
 * (blendshapes keep to their sculpted shapes) and stopAt is kept.
 */
export function suggestBlendshapeSetup(input: SuggestBlendshapeSetupInput): BlendshapeSetupSuggestion {
  const { template, head } = input;
  const byKey = new Map(template.head.shapes.map((s) => [shapeKey(s.name), s]));
  const pairs: { t: ArrayLike<number>; h: ArrayLike<number>; name: string }[] = [];
  for (const s of head.shapes) {
    const t = byKey.get(shapeKey(s.name));
    if (t) pairs.push({ t: t.deltas, h: s.deltas, name: s.name });
  }
  if (pairs.length < MIN_SHARED_SHAPES) {
    throw new SketchExpressError(
      `the head's ${head.shapes.length} blendshape${head.shapes.length === 1 ? '' : 's'} share${head.shapes.length === 1 ? 's' : ''} ${pairs.length ? `only ${pairs.length} name${pairs.length === 1 ? '' : 's'} (${pairs.map((p) => p.name).join(', ')})` : 'no names'} ` +
        `with the template's ARKit shapes; an auto-setup by blendshapes needs at least ${MIN_SHARED_SHAPES} (jawOpen, mouthSmileLeft, eyeBlinkLeft, browInnerUp, …)`,
    );
  }
  const C = pairs.length;
  const tBox = faceBox(template.head);
  const hBox = faceBox(head);
  if (!(hBox.size > 0)) throw new SketchExpressError('the head\'s blendshapes move no vertex');
  const tc = [(tBox.min[0] + tBox.max[0]) / 2, (tBox.min[1] + tBox.max[1]) / 2];
  const hc = [(hBox.min[0] + hBox.max[0]) / 2, (hBox.min[1] + hBox.max[1]) / 2];
  const gx = (hBox.max[0] - hBox.min[0]) / (tBox.max[0] - tBox.min[0] || 1);
  const gy = (hBox.max[1] - hBox.min[1]) / (tBox.max[1] - tBox.min[1] || 1);

  const tCentroids = centroids(template.head.positions, pairs.map((p) => p.t), tc[0]);
  const hCentroids = centroids(head.positions, pairs.map((p) => p.h), hc[0]);
  const signature = (deltas: 't' | 'h', v: number, out: Float64Array) => {
    for (let s = 0; s < C; s++) {
      const d = pairs[s][deltas];
      out[3 * s] = d[3 * v];
      out[3 * s + 1] = d[3 * v + 1];
      out[3 * s + 2] = d[3 * v + 2];
    }
    return out;
  };

  const hn = Math.floor(head.positions.length / 3);
  const hp = head.positions;
  const ray = createRay();
  const hit = createHit();
  const radius = 0.08 * hBox.size;
  const sigT = new Float64Array(3 * C);
  const sigH = new Float64Array(3 * C);
  const used = new Set<number>();
  const placed: PlacedSkinPoint[] = [];
  const skinPoints: Record<string, number> = {};

  const canvases = template.setup.canvases.map((c) => {
    const rest = c.jointNames.map((n) => {
      const p = template.rest.get(n);
      if (!p) throw new SketchExpressError(`template: no rest position for joint "${n}" of canvas "${c.id}"`);
      return p;
    });
    const anchors = rest.map((p) => nearestVertex(template.head.positions, p));
    // Side: one-sided canvases take landmarks on their side only.
    const mx = rest.reduce((s, p) => s + p[0], 0) / rest.length - tc[0];
    const side = mx > 0.08 * (tBox.max[0] - tBox.min[0]) ? 2 : mx < -0.08 * (tBox.max[0] - tBox.min[0]) ? 1 : 0;
    // The canvas's most relevant shapes: those that move its joints most.
    const relevance = pairs.map((_, s) => {
      let m = 0;
      for (const v of anchors) m += Math.hypot(pairs[s].t[3 * v], pairs[s].t[3 * v + 1], pairs[s].t[3 * v + 2]);
      return { s, m };
    });
    const top = relevance.filter((r) => r.m > 0).sort((a, b) => b.m - a.m).slice(0, 5).map((r) => r.s)
      .filter((s) => tCentroids[s][side] && hCentroids[s][side]);
    const from = top.map((s) => tCentroids[s][side]!);
    const to = top.map((s) => hCentroids[s][side]!);
    // centroid and extent of each shape's region, per axis: three landmark pairs per shape
    const axis = (l: number[][], k: number) => l.flatMap((p) => [p[k], p[2 + k], p[4 + k]]);
    const mapX = fitAxis(axis(from, 0), axis(to, 0), gx, tc[0], hc[0], tBox.max[0] - tBox.min[0]);
    const mapY = fitAxis(axis(from, 1), axis(to, 1), gy, tc[1], hc[1], tBox.max[1] - tBox.min[1]);

    c.jointNames.forEach((name, i) => {
      const x = mapX(rest[i][0]);
      const y = mapY(rest[i][1]);
      const front = hBox.max[2] + hBox.size;
      setRay(ray, [x, y, front], [0, 0, -1], 0, 4 * hBox.size + (front - hBox.min[2]));
      let px: number, py: number, pz: number;
      if (input.surface.raycast(ray, hit)) {
        [px, py, pz] = hit.point;
      } else {
        const v = nearestVertex(hp, [x, y, hBox.max[2]], true);
        [px, py, pz] = [hp[3 * v], hp[3 * v + 1], hp[3 * v + 2]];
      }
      signature('t', anchors[i], sigT);
      const normT = norm(sigT);
      let best = -1;
      let bestScore = Infinity;
      let bestMatch = 0;
      for (let v = 0; v < hn; v++) {
        const dist = Math.hypot(hp[3 * v] - px, hp[3 * v + 1] - py, hp[3 * v + 2] - pz);
        if (dist > radius || used.has(v)) continue;
        signature('h', v, sigH);
        const normH = norm(sigH);
        let cos = 0;
        if (normT > 0 && normH > 0) {
          for (let k = 0; k < 3 * C; k++) cos += sigT[k] * sigH[k];
          cos /= normT * normH;
        }
        const score = (normT > 0 ? 1 - cos : 0) + 0.5 * (dist / radius) ** 2;
        if (score < bestScore) {
          bestScore = score;
          best = v;
          bestMatch = cos;
        }
      }
      if (best < 0) best = nearestVertex(hp, [px, py, pz], false, used);
      used.add(best);
      skinPoints[name] = best;
      placed.push({ joint: name, canvas: c.id, vertex: best, position: [hp[3 * best], hp[3 * best + 1], hp[3 * best + 2]], match: bestMatch });
    });
    return {
      ...c,
      jointNames: [...c.jointNames],
      dx: round(c.dx * gx),
      dy: round(c.dy * gy),
      // on, for stopAt alone: no colliders, no self-collision (blendshapes keep to their sculpts)
      collisions: c.collisions,
      selfCollision: false,
      colliders: [],
      // the gap stopAt keeps, at the head's scale
      collisionDistance: c.collisionDistance === null ? null : round(c.collisionDistance * Math.max(gx, gy)),
      collisionHeight: c.collisionHeight === null ? null : round(c.collisionHeight * Math.max(gx, gy)),
      rayHeight: c.rayHeight === null ? null : round(c.rayHeight * Math.max(gx, gy)),
      ...(c.limit ? { limit: scaleJointLimit(c.limit, gx, gy) } : {}),
    };
  });
  return {
    setup: {
      version: 1,
      name: input.name ?? `${template.setup.name || 'Setup'} (blendshapes)`,
      drawingWindow: { ...template.setup.drawingWindow },
      skinMesh: input.skinMesh,
      canvases,
      skinPoints,
    },
    placed,
    sharedShapes: pairs.map((p) => p.name),
  };
}

function round(v: number): number {
  return Number(v.toPrecision(4));
}

function norm(a: Float64Array): number {
  let s = 0;
  for (let i = 0; i < a.length; i++) s += a[i] * a[i];
  return Math.sqrt(s);
}

/**
 * Per shape and side ([both sides, x < centre, x > centre]; null where it moves nothing), the
 * landmarks of what it moves by at least 30% of its largest displacement there: the
 * displacement-weighted centroid, and the 10% and 90% quantiles of x and of y (the region's
 * extent, robust to a stray vertex) — flat [cx, cy, x10, y10, x90, y90].
 */
function centroids(positions: ArrayLike<number>, shapes: ArrayLike<number>[], cx: number): (number[] | null)[][] {
  const n = Math.floor(positions.length / 3);
  const xs: number[] = [];
  const ys: number[] = [];
  const q = (a: number[], f: number) => a[Math.min(a.length - 1, Math.floor(f * a.length))];
  return shapes.map((d) => {
    const out: (number[] | null)[] = [];
    for (let side = 0; side < 3; side++) {
      const inSide = (v: number) => side === 0 || (side === 1 ? positions[3 * v] < cx : positions[3 * v] > cx);
      let peak = 0;
      for (let v = 0; v < n; v++) if (inSide(v)) peak = Math.max(peak, Math.hypot(d[3 * v], d[3 * v + 1], d[3 * v + 2]));
      if (!(peak > 0)) {
        out.push(null);
        continue;
      }
      let w = 0, x = 0, y = 0;
      xs.length = 0;
      ys.length = 0;
      for (let v = 0; v < n; v++) {
        if (!inSide(v)) continue;
        const m = Math.hypot(d[3 * v], d[3 * v + 1], d[3 * v + 2]);
        if (m < 0.3 * peak) continue;
        w += m;
        x += m * positions[3 * v];
        y += m * positions[3 * v + 1];
        xs.push(positions[3 * v]);
        ys.push(positions[3 * v + 1]);
      }
      xs.sort((a, b) => a - b);
      ys.sort((a, b) => a - b);
      out.push([x / w, y / w, q(xs, 0.1), q(ys, 0.1), q(xs, 0.9), q(ys, 0.9)]);
    }
    return out;
  });
}

/**
 * One axis of a canvas's map, u ↦ ū_to + a·(u − ū_from): the slope a least-squares fitted on
 * the landmark pairs and ridge-regressed towards the faces' overall scale g (so two landmarks
 * close together cannot give a wild slope); with no landmarks, the faces' overall map.
 */
function fitAxis(from: number[], to: number[], g: number, cFrom: number, cTo: number, extent: number): (u: number) => number {
  if (from.length === 0) return (u) => cTo + g * (u - cFrom);
  const mf = from.reduce((s, v) => s + v, 0) / from.length;
  const mt = to.reduce((s, v) => s + v, 0) / to.length;
  let sxy = 0, sxx = 0;
  for (let i = 0; i < from.length; i++) {
    sxy += (from[i] - mf) * (to[i] - mt);
    sxx += (from[i] - mf) ** 2;
  }
  const lambda = (0.05 * extent) ** 2;
  const a = Math.min(4 * g, Math.max(0.25 * g, (sxy + lambda * g) / (sxx + lambda)));
  return (u) => mt + a * (u - mf);
}

/** The vertex nearest p (in x, y only when `xy`), skipping `skip`. */
function nearestVertex(positions: ArrayLike<number>, p: ArrayLike<number>, xy = false, skip?: Set<number>): number {
  const n = Math.floor(positions.length / 3);
  let best = 0;
  let bestD = Infinity;
  for (let v = 0; v < n; v++) {
    if (skip?.has(v)) continue;
    const dx = positions[3 * v] - p[0];
    const dy = positions[3 * v + 1] - p[1];
    const dz = xy ? 0 : positions[3 * v + 2] - p[2];
    const d = dx * dx + dy * dy + dz * dz;
    if (d < bestD) {
      bestD = d;
      best = v;
    }
  }
  return best;
}
