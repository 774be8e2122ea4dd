// The parts of mediabunny the video export uses, re-exported from one module so that the
// bundler keeps only them (a namespace import of the package would keep its demuxers too). The
// export loads this module on first use: its own chunk, not part of the app's first load.
export {
  AudioBufferSource, BufferTarget, CanvasSource, Mp4OutputFormat, Output, QUALITY_HIGH, WebMOutputFormat,
  canEncodeAudio, canEncodeVideo, getFirstEncodableAudioCodec, getFirstEncodableVideoCodec,
} from 'mediabunny';
