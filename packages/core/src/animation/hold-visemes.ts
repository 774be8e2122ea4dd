import type { Viseme } from '../sound/viseme.ts';

/**
 * The shapes with every run shorter than `minFrames` merged into a neighbour, so no mouth shape
 * flickers on for a frame: runs of 1 frame first, then 2, … each into the longer of the runs beside
 * it (the earlier on a tie), which then joins the other when they match. Merging only lengthens
 * runs, so one pass per length leaves none shorter (linear time); a sequence shorter than
 * `minFrames` ends as one run. minFrames ≤ 1 returns a copy.
 */
export function holdVisemes(visemes: ArrayLike<Viseme>, minFrames: number): Viseme[] {
  const label: Viseme[] = [];
  const len: number[] = [];
  for (let f = 0; f < visemes.length; f++) {
    if (f > 0 && visemes[f] === visemes[f - 1]) len[len.length - 1]++;
    else {
      label.push(visemes[f]);
      len.push(1);
    }
  }
  // the runs as a doubly linked list: merging unlinks in constant time
  const runs = label.length;
  const prev = Int32Array.from({ length: runs }, (_, r) => r - 1);
  const next = Int32Array.from({ length: runs }, (_, r) => (r + 1 < runs ? r + 1 : -1));
  let head = runs ? 0 : -1;
  const unlink = (r: number) => {
    if (prev[r] !== -1) next[prev[r]] = next[r];
    else head = next[r];
    if (next[r] !== -1) prev[next[r]] = prev[r];
  };
  for (let l = 1; l < minFrames; l++) {
    for (let r = head; r !== -1; r = next[r]) {
      if (len[r] !== l || (prev[r] === -1 && next[r] === -1)) continue;
      const p = prev[r];
      const q = next[r];
      const into = q === -1 || (p !== -1 && len[p] >= len[q]) ? p : q;
      len[into] += len[r];
      unlink(r);
      if (p !== -1 && q !== -1 && label[p] === label[q]) {
        len[p] += len[q];
        unlink(q);
      }
      r = p !== -1 ? p : q; // continue after the run that grew
    }
  }
  const out: Viseme[] = [];
  for (let r = head; r !== -1; r = next[r]) for (let i = 0; i < len[r]; i++) out.push(label[r]);
  return out;
}
