/**
 * The sample indices a glTF animation keeps: its float32 times must strictly increase, so of
 * samples whose times round to the same float32 the first is kept.
 */
export function distinctFloat32Frames(timesSec: ArrayLike<number>): number[] {
  const keep: number[] = [];
  for (let f = 0; f < timesSec.length; f++) {
    if (keep.length === 0 || Math.fround(timesSec[f]) > Math.fround(timesSec[keep[keep.length - 1]])) keep.push(f);
  }
  return keep;
}
