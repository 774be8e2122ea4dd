/**
 * Canvases one rig has as a pair, right and left, and another as one across the face (`setup
 * suggest` makes one "brows" canvas when a brow joint sits on the centre line, as on 3ds Max
 * Biped / Rocketbox heads; the bundled setup has "browR" and "browL"). Poses, animations and live
 * strokes carry over between them: the pair's curves side by side in the one canvas (the right
 * canvas's in its left half, as the drawing window shows the face), and the one canvas's first
 * half of points to the right canvas, its second half to the left (a middle point to both).
 * Edit points and neutral curves are laid out alike, so the displacement from the neutral curve
 * carries over (transferEditPoints).
 */
export interface AcrossTheFace { across: string; right: string; left: string }

export const ACROSS_THE_FACE: readonly AcrossTheFace[] = [{ across: 'brows', right: 'browR', left: 'browL' }];

/** Where a canvas `id` of a target comes from when the source lacks it: the source canvases it is laid out from, or null. */
export function acrossSource(id: string, targetHas: (id: string) => boolean, sourceHas: (id: string) => boolean):
  { pair: AcrossTheFace; side: 'across' | 'right' | 'left'; from: string[] } | null {
  for (const pair of ACROSS_THE_FACE) {
    if (id === pair.across && !targetHas(pair.right) && !targetHas(pair.left) && sourceHas(pair.right) && sourceHas(pair.left) && !sourceHas(pair.across)) {
      return { pair, side: 'across', from: [pair.right, pair.left] };
    }
    if ((id === pair.right || id === pair.left) && !targetHas(pair.across) && sourceHas(pair.across) && !sourceHas(pair.right) && !sourceHas(pair.left)) {
      return { pair, side: id === pair.right ? 'right' : 'left', from: [pair.across] };
    }
  }
  return null;
}

/** The right and left canvases' flat, canvas-normalised (u, v) as one canvas across the face: u halved, the left one's shifted right by half. */
export function joinAcross(right: ArrayLike<number>, left: ArrayLike<number>): Float64Array {
  const out = new Float64Array(right.length + left.length);
  for (let i = 0; i < right.length; i += 2) { out[i] = 0.5 * right[i]; out[i + 1] = right[i + 1]; }
  for (let i = 0; i < left.length; i += 2) { out[right.length + i] = 0.5 + 0.5 * left[i]; out[right.length + i + 1] = left[i + 1]; }
  return out;
}

/** One side of an across-the-face canvas's flat, canvas-normalised (u, v): the first (right) or last (left) ⌈n/2⌉ points, u doubled into that side's canvas. */
export function splitAcross(across: ArrayLike<number>, side: 'right' | 'left'): Float64Array {
  const n = across.length >> 1;
  const half = Math.ceil(n / 2);
  const from = side === 'right' ? 0 : n - half;
  const shift = side === 'right' ? 0 : 1;
  const out = new Float64Array(2 * half);
  for (let i = 0; i < half; i++) { out[2 * i] = 2 * across[2 * (from + i)] - shift; out[2 * i + 1] = across[2 * (from + i) + 1]; }
  return out;
}
