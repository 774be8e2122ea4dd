import type { FaceCapture } from './face-capture.ts';

/** Each shape's highest weight in a capture, those reaching `threshold`, strongest first. */
export function shapePeaks(capture: FaceCapture, threshold = 0.05): [string, number][] {
  const S = capture.shapes.length;
  const frames = capture.times.length;
  return capture.shapes
    .map((name, s): [string, number] => {
      let m = 0;
      for (let f = 0; f < frames; f++) m = Math.max(m, capture.weights[f * S + s]);
      return [name, m];
    })
    .filter(([, m]) => m >= threshold)
    .sort((a, b) => b[1] - a[1]);
}
