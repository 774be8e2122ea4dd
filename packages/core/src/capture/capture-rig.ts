import { SketchExpressError } from '../errors.ts';
import { closestPointOnTriangle, createTrianglePoint } from '../ray/closest-point-on-triangle.ts';

/** Where each joint sits on the skin: the closest triangle's three vertices and weights. */
export interface JointAnchors {
  /** Three skin vertex indices per joint. */
  vertices: Uint32Array;
  /** Their barycentric weights, three per joint. */
  weights: Float64Array;
  /** Distance from each joint to its anchor point (model units). */
  distance: Float64Array;
}

/**
 * Anchors each joint (flat x,y,z rest positions) to the closest point of the rest skin (flat
 * positions, three indices per triangle). Every triangle is tested: this runs once per character.
 */
export function anchorJoints(positions: ArrayLike<number>, index: ArrayLike<number>, joints: ArrayLike<number>): JointAnchors {
  const J = Math.floor(joints.length / 3);
  const T = Math.floor(index.length / 3);
  if (T === 0) throw new SketchExpressError('anchorJoints: the skin has no triangles');
  const out: JointAnchors = { vertices: new Uint32Array(3 * J), weights: new Float64Array(3 * J), distance: new Float64Array(J) };
  const hit = createTrianglePoint();
  const p = [0, 0, 0];
  for (let j = 0; j < J; j++) {
    p[0] = joints[3 * j];
    p[1] = joints[3 * j + 1];
    p[2] = joints[3 * j + 2];
    let best = Infinity;
    for (let t = 0; t < T; t++) {
      closestPointOnTriangle(p, positions, index[3 * t], index[3 * t + 1], index[3 * t + 2], hit);
      if (hit.distance >= best) continue;
      best = hit.distance;
      for (let k = 0; k < 3; k++) {
        out.vertices[3 * j + k] = index[3 * t + k];
        out.weights[3 * j + k] = hit.barycentric[k];
      }
    }
    out.distance[j] = best;
  }
  return out;
}

/**
 * What a face capture needs from a character: the blendshapes (morph targets) it has, and how
 * far each moves each joint's skin point — world displacements at full weight, so that a
 * capture frame's joint targets are rest + Σ weight · delta.
 */
export interface CaptureRig {
  shapes: string[];
  /** shapes × joints × 3, row-major, in the solver's joint order. */
  deltas: Float32Array;
}

/**
 * Builds a CaptureRig from joint anchors and the skin's morph targets. `vertexDelta(shape, vertex,
 * out)` writes a skin vertex's world displacement under one shape at full weight (the adapter
 * reads glTF morph targets and applies the mesh's rest transform).
 */
export function createCaptureRig(
  anchors: JointAnchors,
  shapes: readonly string[],
  vertexDelta: (shape: number, vertex: number, out: number[]) => void,
): CaptureRig {
  const J = anchors.distance.length;
  const deltas = new Float32Array(shapes.length * 3 * J);
  const d = [0, 0, 0];
  for (let s = 0; s < shapes.length; s++) {
    for (let j = 0; j < J; j++) {
      let x = 0, y = 0, z = 0;
      for (let k = 0; k < 3; k++) {
        const w = anchors.weights[3 * j + k];
        if (w === 0) continue;
        vertexDelta(s, anchors.vertices[3 * j + k], d);
        x += w * d[0];
        y += w * d[1];
        z += w * d[2];
      }
      const o = (s * J + j) * 3;
      deltas[o] = x;
      deltas[o + 1] = y;
      deltas[o + 2] = z;
    }
  }
  return { shapes: shapes.slice(), deltas };
}
