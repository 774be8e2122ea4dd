import { describe, expect, it } from 'vitest';
import fc from 'fast-check';
import { isAudioFile, isEmptyWav, peakBetween, waveformPeaks, wavShortfall } from '../src/ui/audio-track.ts';
import { makeWav } from './make-wav.ts';

describe('waveformPeaks', () => {
  it('takes the loudest sample of each bucket over every channel (worked example)', () => {
    // 8 samples at 4 Hz, 2 buckets per second: buckets of 2 samples.
    const left = Float32Array.from([0.1, -0.5, 0, 0, 0.25, 0.2, -1.5, 0]);
    const right = Float32Array.from([0.3, 0, 0, -0.05, 0, 0.4, 0, 0]);
    expect([...waveformPeaks([left, right], 4, 2)]).toEqual([0.5, 0.05000000074505806, 0.4000000059604645, 1]);
  });

  it('has one bucket per 1/perSecond s, the last one partial', () => {
    expect(waveformPeaks([new Float32Array(10)], 4, 2).length).toBe(5);
    expect(waveformPeaks([new Float32Array(11)], 4, 2).length).toBe(6);
    expect(waveformPeaks([], 4, 2).length).toBe(0);
  });

  it('property: every peak is the max |sample| of its bucket, 0…1 (brute force oracle)', () => {
    fc.assert(fc.property(
      fc.array(fc.float({ min: -2, max: 2, noNaN: true }), { minLength: 1, maxLength: 300 }),
      fc.integer({ min: 1, max: 40 }),
      (samples, bucket) => {
        const ch = Float32Array.from(samples);
        const peaks = waveformPeaks([ch], bucket * 10, 10);
        expect(peaks.length).toBe(Math.ceil(samples.length / bucket));
        peaks.forEach((p, b) => {
          const slice = [...ch.slice(b * bucket, (b + 1) * bucket)].map(Math.abs);
          expect(p).toBe(Math.fround(Math.min(1, Math.max(...slice))));
        });
      },
    ), { seed: 7, numRuns: 200 });
  });
});

describe('peakBetween', () => {
  const peaks = Float32Array.from([0, 0.5, 0.25, 1, 0]);
  it('is the largest peak of the buckets a time range touches, at least one bucket', () => {
    expect(peakBetween(peaks, 0, 0.1, 10)).toBe(0);
    expect(peakBetween(peaks, 0.1, 0.11, 10)).toBe(0.5);
    expect(peakBetween(peaks, 0.15, 0.35, 10)).toBe(1);
    expect(peakBetween(peaks, 0.2, 0.2, 10)).toBe(0.25);
  });
  it('is 0 outside the sound', () => {
    expect(peakBetween(peaks, 0.6, 0.9, 10)).toBe(0);
    expect(peakBetween(peaks, -1, -0.5, 10)).toBe(0);
  });
});

describe('isAudioFile', () => {
  it('goes by type, else by extension', () => {
    expect(isAudioFile({ name: 'line.bin', type: 'audio/wav' })).toBe(true);
    expect(isAudioFile({ name: 'LINE01.WAV', type: '' })).toBe(true);
    expect(isAudioFile({ name: 'take.m4a', type: '' })).toBe(true);
    expect(isAudioFile({ name: 'take.csv', type: 'text/csv' })).toBe(false);
    expect(isAudioFile({ name: 'anim.json', type: 'application/json' })).toBe(false);
    expect(isAudioFile({ name: 'head.glb', type: 'model/gltf-binary' })).toBe(false);
  });
});

describe('isEmptyWav', () => {
  const buffer = (b: Buffer) => b.buffer.slice(b.byteOffset, b.byteOffset + b.byteLength) as ArrayBuffer;
  it('tells a WAV with no samples (said as empty, not undecodable) from one with samples or another file', () => {
    expect(isEmptyWav(buffer(makeWav(0, () => 0)))).toBe(true);
    expect(isEmptyWav(buffer(makeWav(0.1, () => 0)))).toBe(false);
    expect(isEmptyWav(buffer(Buffer.from('ID3 not a wav at all')))).toBe(false);
    expect(isEmptyWav(new ArrayBuffer(0))).toBe(false);
  });
});

describe('wavShortfall', () => {
  const buffer = (b: Buffer) => b.buffer.slice(b.byteOffset, b.byteOffset + b.byteLength) as ArrayBuffer;
  it('says how much of a WAV cut short is there (a 3 s take at 22050 Hz, 16-bit mono, cut after 1.2 s)', () => {
    const whole = makeWav(3, (t) => Math.sin(t * 1000));
    const cut = whole.subarray(0, 44 + 2 * Math.round(1.2 * 22050));
    const s = wavShortfall(buffer(cut))!;
    expect(s.declaredSec).toBeCloseTo(3, 9);
    expect(s.presentSec).toBeCloseTo(1.2, 9);
  });
  it('is null for a whole WAV, a streaming one of unknown size, and another file', () => {
    expect(wavShortfall(buffer(makeWav(1, () => 0)))).toBeNull();
    const streaming = makeWav(1, () => 0);
    streaming.writeUInt32LE(0xffffffff, 40);
    expect(wavShortfall(buffer(streaming))).toBeNull();
    expect(wavShortfall(buffer(Buffer.from('OggS not a wav')))).toBeNull();
    expect(wavShortfall(new ArrayBuffer(0))).toBeNull();
  });
});
