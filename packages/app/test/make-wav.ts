/**
 * A 16-bit PCM mono WAV file, built sample by sample: sound files for the tests without
 * shipping any. `sample(t)` gives the signal in [-1, 1] at t seconds.
 */
export function makeWav(seconds: number, sample: (t: number) => number, rate = 22050): Buffer {
  const n = Math.round(seconds * rate);
  const out = Buffer.alloc(44 + 2 * n);
  out.write('RIFF', 0, 'ascii');
  out.writeUInt32LE(36 + 2 * n, 4);
  out.write('WAVE', 8, 'ascii');
  out.write('fmt ', 12, 'ascii');
  out.writeUInt32LE(16, 16); // fmt chunk size
  out.writeUInt16LE(1, 20); // PCM
  out.writeUInt16LE(1, 22); // mono
  out.writeUInt32LE(rate, 24);
  out.writeUInt32LE(2 * rate, 28); // bytes per second
  out.writeUInt16LE(2, 32); // block align
  out.writeUInt16LE(16, 34); // bits per sample
  out.write('data', 36, 'ascii');
  out.writeUInt32LE(2 * n, 40);
  for (let i = 0; i < n; i++) out.writeInt16LE(Math.round(32767 * Math.max(-1, Math.min(1, sample(i / rate)))), 44 + 2 * i);
  return out;
}

/** A "line of dialogue": silence, a 220 Hz tone from `from` to `to` seconds at 0.8, silence. */
export function toneBurst(seconds: number, from: number, to: number): Buffer {
  return makeWav(seconds, (t) => (t >= from && t < to ? 0.8 * Math.sin(2 * Math.PI * 220 * t) : 0));
}
