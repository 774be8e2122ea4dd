import { SketchExpressError } from '../errors.ts';
import type { CaptureRig } from './capture-rig.ts';
import { createBoxQp } from './solve-box-qp.ts';

export interface FitBlendshapesOptions {
  /** Ridge term relative to the largest diagonal of DᵀD: keeps shapes the joints cannot tell apart small. Default 1e-3. */
  regularization: number;
  /**
   * Sparsity term (relative, like the ridge): prefers few shapes over many small cancelling ones.
   * Default 2e-3.
   */
  sparsity: number;
  /**
   * Weight of Z in the fit. The stroke sets a joint's X, Y; its Z is the skin's (Z-tangent), not
   * the blendshape's, so by default (0) only X, Y are matched.
   */
  zWeight: number;
}

/**
 * A blendshape fit for a CaptureRig: the weights w ∈ [0, 1] (one per rig shape) whose joint
 * displacements Σ w_k · delta_k best match given ones, min ‖W(D w − d)‖² + λ‖w‖² + μ Σ w (W
 * weighs Z, μ favours few shapes), solved exactly by a box-constrained active-set method (solveBoxQp) on the normal equations
 * (DᵀW²D is shapes × shapes, built once). The inverse of
 * what captureToAnimation reads: a pose, solved on the character, as ARKit coefficients.
 */
export interface BlendshapeFit {
  readonly shapes: readonly string[];
  /**
   * Weights for joint displacements (x,y,z per joint, the rig's joint order); `out` is reused when
   * given. `warm`: start from the weights already in `out` (a previous fit) — the same optimum
   * (the problem is strictly convex and solved exactly), reached in fewer active-set steps when
   * the displacements changed little, as between two pointer events. `locked[a]` ≠ 0 holds
   * weight a at 0.
   */
  fit(displacements: ArrayLike<number>, out?: Float32Array, warm?: boolean, locked?: ArrayLike<number>): Float32Array;
}

export function createBlendshapeFit(rig: CaptureRig, options: Partial<FitBlendshapesOptions> = {}): BlendshapeFit {
  const S = rig.shapes.length;
  const N = S ? rig.deltas.length / S : 0; // 3 × joints
  const zw = options.zWeight ?? 0;
  const axis = (i: number) => (i % 3 === 2 ? zw * zw : 1);
  const G = new Float64Array(S * S);
  for (let a = 0; a < S; a++) {
    for (let b = a; b < S; b++) {
      let g = 0;
      for (let i = 0; i < N; i++) g += axis(i) * rig.deltas[a * N + i] * rig.deltas[b * N + i];
      G[a * S + b] = G[b * S + a] = g;
    }
  }
  let maxDiag = 0;
  for (let a = 0; a < S; a++) maxDiag = Math.max(maxDiag, G[a * S + a]);
  const lambda = (options.regularization ?? 1e-3) * maxDiag;
  const mu = (options.sparsity ?? 2e-3) * maxDiag;
  const rhs = new Float64Array(S);
  const H = G.slice();
  // a hair of ridge even when none is asked for: a shape that moves no joint must not make H singular
  for (let a = 0; a < S; a++) H[a * S + a] += Math.max(lambda, 1e-12 * maxDiag) || 1e-30;
  const qp = createBoxQp(S);
  return {
    shapes: rig.shapes,
    fit(d, out = new Float32Array(S), warm = false, locked) {
      if (d.length !== N) throw new SketchExpressError(`fitBlendshapes: ${d.length} displacement values; expected ${N} (x, y, z per joint)`);
      for (let a = 0; a < S; a++) {
        let r = 0;
        for (let i = 0; i < N; i++) r += axis(i) * rig.deltas[a * N + i] * d[i];
        rhs[a] = r - mu / 2;
        if (!warm) out[a] = 0;
      }
      qp.solve(H, rhs, out, locked);
      return out;
    },
  };
}
