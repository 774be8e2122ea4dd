/**
 * Exact minimiser of ½ wᵀH w − bᵀw over the box 0 ≤ w ≤ 1, H symmetric positive definite (S × S,
 * row-major): the primal active-set method (Nocedal & Wright, Numerical Optimization, §16.5).
 * Each step solves the free variables' equations by Cholesky; a step that would leave the box
 * stops at the first bound, which joins the active set; at a feasible stationary point the
 * bound whose multiplier has the wrong sign leaves it. Finite and exact (to rounding) — unlike
 * coordinate descent, whose stopping test passes far from the optimum on ill-conditioned
 * problems, so that two starts give two answers.
 *
 * `w` holds the start (any values; clamped) and receives the result. `locked[a]` ≠ 0 keeps w[a]
 * at 0. All scratch is allocated once per size.
 */
export interface BoxQp {
  solve(H: ArrayLike<number>, b: ArrayLike<number>, w: Float32Array | Float64Array, locked?: ArrayLike<number>): number;
}

const FREE = 0;
const LOWER = 1;
const UPPER = 2;
const LOCKED = 3;

export function createBoxQp(S: number): BoxQp {
  const state = new Uint8Array(S);
  const free = new Int32Array(S);
  const L = new Float64Array(S * S);
  const y = new Float64Array(S);
  const x = new Float64Array(S);
  const cur = new Float64Array(S);

  /** Solves H_FF x_F = b_F − H_FA w_A for the n free variables; false if H_FF is not positive definite. */
  function solveFree(H: ArrayLike<number>, b: ArrayLike<number>, n: number): boolean {
    for (let i = 0; i < n; i++) {
      const fi = free[i];
      let r = b[fi];
      for (let a = 0; a < S; a++) if (state[a] !== FREE && cur[a] !== 0) r -= H[fi * S + a] * cur[a];
      y[i] = r;
    }
    // Cholesky H_FF = L Lᵀ (lower triangle of L, n × n, row stride S).
    for (let i = 0; i < n; i++) {
      for (let j = 0; j <= i; j++) {
        let s = H[free[i] * S + free[j]];
        for (let k = 0; k < j; k++) s -= L[i * S + k] * L[j * S + k];
        if (i === j) {
          if (!(s > 0)) return false;
          L[i * S + i] = Math.sqrt(s);
        } else {
          L[i * S + j] = s / L[j * S + j];
        }
      }
    }
    for (let i = 0; i < n; i++) {
      let s = y[i];
      for (let k = 0; k < i; k++) s -= L[i * S + k] * y[k];
      y[i] = s / L[i * S + i];
    }
    for (let i = n - 1; i >= 0; i--) {
      let s = y[i];
      for (let k = i + 1; k < n; k++) s -= L[k * S + i] * x[k];
      x[i] = s / L[i * S + i];
    }
    return true;
  }

  return {
    solve(H, b, w, locked) {
      let scale = 0;
      for (let a = 0; a < S; a++) scale = Math.max(scale, Math.abs(H[a * S + a]));
      const tol = 1e-12 * (scale || 1);
      for (let a = 0; a < S; a++) {
        if (locked?.[a]) {
          state[a] = LOCKED;
          cur[a] = 0;
          continue;
        }
        const v = w[a] >= 0 && w[a] <= 1 ? w[a] : 0; // NaN or out of range: start at 0
        cur[a] = v;
        state[a] = v === 0 ? LOWER : v === 1 ? UPPER : FREE;
      }
      let steps = 0;
      for (; steps < 8 * S + 16; steps++) {
        let n = 0;
        for (let a = 0; a < S; a++) if (state[a] === FREE) free[n++] = a;
        if (n > 0 && !solveFree(H, b, n)) break; // not positive definite: keep the feasible point
        // Step towards the free optimum, stopping at the first bound in the way.
        let alpha = 1;
        let hit = -1;
        for (let i = 0; i < n; i++) {
          const a = free[i];
          const d = x[i] - cur[a];
          if (x[i] < 0 && d < 0) {
            const t = -cur[a] / d;
            if (t < alpha) [alpha, hit] = [t, i];
          } else if (x[i] > 1 && d > 0) {
            const t = (1 - cur[a]) / d;
            if (t < alpha) [alpha, hit] = [t, i];
          }
        }
        for (let i = 0; i < n; i++) cur[free[i]] += alpha * (x[i] - cur[free[i]]);
        if (hit >= 0) {
          const a = free[hit];
          cur[a] = x[hit] < 0 ? 0 : 1;
          state[a] = x[hit] < 0 ? LOWER : UPPER;
          continue;
        }
        // Stationary on the free set: release the bound whose multiplier has the wrong sign.
        let worst = -1;
        let worstG = tol;
        for (let a = 0; a < S; a++) {
          if (state[a] !== LOWER && state[a] !== UPPER) continue;
          let g = -b[a];
          for (let c = 0; c < S; c++) g += H[a * S + c] * cur[c];
          const pull = state[a] === LOWER ? -g : g; // > 0: the objective falls moving inside
          if (pull > worstG) [worstG, worst] = [pull, a];
        }
        if (worst < 0) break;
        state[worst] = FREE;
      }
      for (let a = 0; a < S; a++) w[a] = cur[a];
      return steps;
    },
  };
}
