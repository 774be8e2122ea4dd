import { SketchExpressError, fileLabel } from '../errors.ts';
import { fileKind, JSON_KIND } from '../file-kind.ts';
import { ARKIT_SHAPES, MAX_CAPTURE_CHARS, MAX_CAPTURE_FRAMES, type FaceCapture } from './face-capture.ts';

export interface ParseFaceCaptureOptions {
  fileName?: string;
  /**
   * Frames per second of the capture, for timecodes (HH:MM:SS:FF) and frame-number columns.
   * Default: for timecodes, the rate at which the frame number wraps to the next second (a
   * common rate within 5 % of it is taken: 10, 12, 15, 24, 25, 30, 48, 50, 60, 90, 120), or for a
   * capture shorter than a second the smallest common rate above its highest frame number; for
   * frame numbers, 60 (Live Link Face's rate).
   */
  fps?: number;
}

const RATES = [10, 12, 15, 24, 25, 30, 48, 50, 60, 90, 120];
const CANONICAL = new Map(ARKIT_SHAPES.map((s) => [s.toLowerCase(), s]));

/**
 * Reads a face capture from CSV: a header row, then one row per frame. Accepted:
 * - Live Link Face (`Timecode,BlendShapeCount,EyeBlinkLeft,…,HeadYaw,…`): timecodes
 *   HH:MM:SS:FF(.fff), a frame (with a fraction) at the capture's rate;
 * - any CSV with a `time` / `seconds` column (seconds) or a `frame` column, and blendshape
 *   columns named like ARKit's (any case; a prefix before the last `.` or `:` is ignored, as in
 *   `blendShape1.jawOpen`).
 * Comma, semicolon or tab separated. Times start at 0 at the first row. Other columns are listed
 * in `ignored`; weights outside [0, 1] are clamped and counted. Errors name the file, the line,
 * the column and the value.
 */
export function parseFaceCapture(text: string, options: ParseFaceCaptureOptions = {}): FaceCapture {
  const where = fileLabel(options.fileName);
  const fail = (msg: string, line?: number): never => {
    throw new SketchExpressError(`${where}${line ? `line ${line}: ` : ''}${msg}`, { file: options.fileName, line });
  };
  if (options.fps !== undefined && !(options.fps > 0 && options.fps <= 1000)) fail(`fps must be in (0, 1000], got ${options.fps}`);
  if (text.length > MAX_CAPTURE_CHARS) fail(`the capture is ${text.length} characters; the limit is ${MAX_CAPTURE_CHARS}`);
  const lines = text.split(/\r\n|\n|\r/);
  let h = 0;
  while (h < lines.length && lines[h].trim() === '') h++;
  if (h === lines.length) fail('the capture is empty; expected a CSV header (Timecode or time, then blendshape columns such as JawOpen)');
  const kind = fileKind(text);
  if (kind) fail(`this is ${kind === JSON_KIND ? 'JSON (an animation or a pose?)' : kind}, not a face capture (a CSV with a header such as Timecode,…,JawOpen,…)`);
  const header = lines[h].replace(/^\uFEFF/, '');
  const sep = header.includes(',') ? ',' : header.includes(';') ? ';' : header.includes('\t') ? '\t' : ',';
  const names = header.split(sep).map((s) => s.trim().replace(/^"(.*)"$/, '$1'));

  let timeCol = -1;
  let timeKind = 'seconds' as 'timecode' | 'seconds' | 'frame';
  const shapeCols: number[] = [];
  const shapes: string[] = [];
  const ignored: string[] = [];
  for (let c = 0; c < names.length; c++) {
    const raw = names[c];
    const lower = raw.toLowerCase();
    const kind = lower === 'timecode' ? 'timecode' : ['time', 'seconds', 'time_s', 'timestamp'].includes(lower) ? 'seconds' : lower === 'frame' ? 'frame' : null;
    if (kind && timeCol < 0) {
      timeCol = c;
      timeKind = kind;
      continue;
    }
    const canonical = CANONICAL.get(lower.slice(Math.max(lower.lastIndexOf('.'), lower.lastIndexOf(':')) + 1));
    if (canonical && !shapes.includes(canonical)) {
      shapeCols.push(c);
      shapes.push(canonical);
    } else if (raw) ignored.push(raw);
  }
  if (timeCol < 0) fail(`no time column in the header; expected "Timecode" (Live Link Face), "time" (seconds) or "frame"`, h + 1);
  if (!shapes.length) fail(`no blendshape columns in the header; expected ARKit names such as JawOpen, EyeBlinkLeft, MouthSmileLeft (got ${names.slice(0, 6).map((n) => `"${n}"`).join(', ')}${names.length > 6 ? ', …' : ''})`, h + 1);

  const rows: { line: number; cells: string[] }[] = [];
  for (let i = h + 1; i < lines.length; i++) {
    if (lines[i].trim() === '') continue;
    if (rows.length >= MAX_CAPTURE_FRAMES) fail(`more than ${MAX_CAPTURE_FRAMES} frames`, i + 1);
    const cells = lines[i].split(sep);
    // (more values than names: one name is missing from the header, and every value after it
    // would drive the wrong shape — a jaw shut, a lip pulled the other way; a trailing separator is fine)
    if (cells.length > names.length && cells.slice(names.length).some((c) => c.trim() !== '')) {
      fail(`the row has ${cells.length} columns but the header names ${names.length}: a column's name is missing from the header, so the values after it would go to the wrong shapes`, i + 1);
    }
    rows.push({ line: i + 1, cells });
  }
  if (!rows.length) fail('the capture has a header but no frames');

  // Times, in the capture's own units first (timecode frames need the rate).
  const raw = new Float64Array(rows.length);
  const frames = new Float64Array(rows.length); // timecode: frame number within its second
  let maxFrame = 0;
  for (let r = 0; r < rows.length; r++) {
    const { line, cells } = rows[r];
    if (cells[timeCol] === undefined) fail(`${names[timeCol]} is missing: the row has ${cells.length} of the header's ${names.length} columns`, line);
    const cell = cells[timeCol].trim().replace(/^"(.*)"$/, '$1');
    if (timeKind === 'timecode') {
      const m = /^(\d+):(\d{1,2}):(\d{1,2})[:;.](\d+(?:\.\d+)?)$/.exec(cell);
      if (!m) fail(`Timecode "${cell}" is not HH:MM:SS:FF${decimalComma(cell)}`, line);
      raw[r] = Number(m![1]) * 3600 + Number(m![2]) * 60 + Number(m![3]);
      frames[r] = Number(m![4]);
      maxFrame = Math.max(maxFrame, Math.floor(frames[r]));
    } else {
      const v = cell === '' ? NaN : Number(cell);
      if (!Number.isFinite(v)) fail(`${names[timeCol]} "${cell}" is not a number${decimalComma(cell)}`, line);
      raw[r] = v;
    }
  }
  let fps = options.fps ?? 0;
  if (timeKind === 'timecode' && !fps) {
    // Where the seconds tick over, the frame number wraps: prev + 1 + (frames skipped) = rate.
    let wrapAt = 0;
    for (let r = 1; r < rows.length; r++) {
      if (raw[r] === raw[r - 1] + 1 && frames[r] < frames[r - 1]) wrapAt = Math.max(wrapAt, Math.floor(frames[r - 1]) + 1 - Math.floor(frames[r]));
    }
    const least = Math.max(wrapAt, maxFrame + 1);
    const common = RATES.find((f) => f >= maxFrame + 1 && Math.abs(f - least) <= 0.05 * least);
    fps = wrapAt ? common ?? least : RATES.filter((f) => f !== 50).find((f) => f > maxFrame) ?? maxFrame + 1;
  }
  if (timeKind === 'frame' && !fps) fps = 60;
  const times = new Float64Array(rows.length);
  // Relative to the first row, whole seconds apart from the frames: a timecode's hours would
  // cost precision in the sum.
  let wrap = 0;
  for (let r = 0; r < rows.length; r++) {
    let t = wrap + (timeKind === 'timecode' ? raw[r] - raw[0] + (frames[r] - frames[0]) / fps : timeKind === 'frame' ? (raw[r] - raw[0]) / fps : raw[r] - raw[0]);
    // A timecode that passes midnight starts again at 00:00:00.
    if (timeKind === 'timecode' && r > 0 && t + 12 * 3600 < times[r - 1]) {
      wrap += 24 * 3600;
      t += 24 * 3600;
    }
    times[r] = t;
  }
  const start = timeKind === 'timecode' ? raw[0] + frames[0] / fps : timeKind === 'frame' ? raw[0] / fps : raw[0];
  for (let r = 1; r < rows.length; r++) {
    if (!(times[r] > times[r - 1])) {
      fail(`time ${formatTime(times[r] + start)} does not come after the previous row's ${formatTime(times[r - 1] + start)}; rows must be in time order`, rows[r].line);
    }
  }
  if (timeKind === 'seconds' && !fps) {
    fps = rows.length > 1 ? Number(((rows.length - 1) / times[rows.length - 1]).toPrecision(4)) : 30;
  }

  const weights = new Float32Array(rows.length * shapes.length);
  let clamped = 0;
  for (let r = 0; r < rows.length; r++) {
    const { line, cells } = rows[r];
    for (let k = 0; k < shapeCols.length; k++) {
      if (cells[shapeCols[k]] === undefined) fail(`${names[shapeCols[k]]} is missing: the row has ${cells.length} of the header's ${names.length} columns`, line);
      const cell = cells[shapeCols[k]].trim();
      const v = cell === '' ? NaN : Number(cell);
      if (!Number.isFinite(v)) fail(`${names[shapeCols[k]]} "${cell}" is not a number${decimalComma(cell)}`, line);
      const w = Math.min(1, Math.max(0, v));
      if (w !== v) clamped++;
      weights[r * shapes.length + k] = w;
    }
  }
  return { times, shapes, weights, fps, ignored, clamped };
}

function formatTime(t: number): string {
  return `${t.toFixed(3)} s`;
}

/** A hint for a value written with a decimal comma (a spreadsheet in a European locale saves "0,5"). */
function decimalComma(cell: string): string {
  return /\d,\d/.test(cell) ? ' (a decimal comma? save the CSV with decimal points: 0.5, not 0,5)' : '';
}
