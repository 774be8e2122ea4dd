/**
 * The RMS over all channels of each animation frame's window of a sound: frame k / fps covers the
 * samples [k − ½, k + ½) / fps (clipped to the sound), so frame 0 is half a frame long. One value
 * per frame, max(1, ⌈duration · fps⌉) frames; an empty window is 0. The frame grid every lip-sync
 * stage shares (mouthOpenness, classifyVisemes).
 */
export function measureFrameRms(channels: readonly Float32Array[], sampleRate: number, fps: number): Float64Array {
  const n = channels.length ? channels[0].length : 0;
  const frames = Math.max(1, Math.ceil((n / sampleRate) * fps));
  const rms = new Float64Array(frames);
  for (let f = 0; f < frames; f++) {
    const a = Math.max(0, Math.round(((f - 0.5) / fps) * sampleRate));
    const b = Math.min(n, Math.round(((f + 0.5) / fps) * sampleRate));
    let sum = 0;
    for (const ch of channels) for (let i = a; i < b; i++) sum += ch[i] * ch[i];
    rms[f] = b > a ? Math.sqrt(sum / ((b - a) * channels.length)) : 0;
  }
  return rms;
}
