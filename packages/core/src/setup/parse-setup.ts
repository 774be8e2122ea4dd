import { SaxesParser, type SaxesTag } from 'saxes';
import { SketchExpressError, fileLabel } from '../errors.ts';
import { fileKind } from '../file-kind.ts';
import { CANVAS_DEFAULTS, Z_MODES, type Canvas, type JointLimit, type Setup, type ZMode } from './setup.ts';

export interface ParseSetupOptions {
  /** Shown in error messages. */
  fileName?: string;
  /** When given, every joint of the setup must be one of these (errors give the line). */
  jointNames?: Iterable<string>;
}

/** Larger than any real setup by far; refuses to parse arbitrary big uploads. */
export const MAX_SETUP_BYTES = 4 * 1024 * 1024;
/** The largest length (d, collision distances, ray height) a setup may give, in model units. */
const MAX_LENGTH = 1e6;
/** The largest drawing window or canvas, and the farthest a canvas may sit (px): no screen is larger. */
const MAX_PIXELS = 20000;

/**
 * Parses the XML setup file. The parser never expands or fetches entities: a DOCTYPE is refused
 * outright, so there is no file disclosure and no entity-expansion blow-up. Every error names
 * the file, the line and the bad value.
 */
export function parseSetup(xml: string, options: ParseSetupOptions = {}): Setup {
  const file = options.fileName ?? null;
  const fail = (msg: string, line: number | null): never => {
    throw new SketchExpressError(`${fileLabel(file)}${line ? `line ${line}: ` : ''}${msg}`, { file, line });
  };
  if (typeof xml !== 'string') fail('setup must be text (XML)', null);
  if (xml.length > MAX_SETUP_BYTES) fail(`setup is ${xml.length} characters; the limit is ${MAX_SETUP_BYTES}`, null);
  const kind = fileKind(xml);
  if (kind && kind !== 'a setup (XML)' && kind !== 'an XML or HTML file') fail(`this is ${kind}, not a setup (XML starting <sketchExpressSetup version="1">)`, null);

  const parser = new SaxesParser({ position: true });
  let setup = null as Setup | null;
  let canvas: Canvas | null = null;
  let canvasLine = 0;
  let eyesLine = 0;
  const canvasLines = new Map<string, number>();
  const jointLines = new Map<string, { line: number; canvas: string }>();
  const stack: string[] = [];
  let rootSeen = false;

  parser.on('doctype', () => fail('DOCTYPE declarations are not allowed in a setup file', parser.line));
  // (saxes says "line:column: what." with or without a file name first; the line is ours, the period the caller's)
  parser.on('error', (e) => {
    let why = e.message.replace(/^(?:[^:]*:)?\d+:\d+: /, '').replace(/\.+$/, '');
    // (saxes does not say which: the first entity on that line that XML does not define)
    if (why === 'undefined entity') {
      const name = (xml.split('\n')[parser.line - 1] ?? '').match(/&(?!(?:amp|lt|gt|quot|apos);)[A-Za-z_][\w.-]*;/)?.[0];
      why = `undefined entity${name ? ` "${name}"` : ''} (a setup may use only &amp; &lt; &gt; &quot; &apos; and character references such as &#233;)`;
    }
    fail(`malformed XML: ${why}`, parser.line);
  });
  parser.on('text', (t) => {
    if (t.trim() && stack.length > 0) fail(`unexpected text "${t.trim().slice(0, 40)}" inside <${stack[stack.length - 1]}>`, parser.line);
  });
  parser.on('opentag', (tag: SaxesTag) => {
    const line = parser.line;
    const parent = stack[stack.length - 1];
    stack.push(tag.name);
    const a = tag.attributes as Record<string, string>;
    if (!parent) {
      if (rootSeen) fail('more than one root element', line);
      rootSeen = true;
      if (tag.name !== 'sketchExpressSetup') fail(`root element is <${tag.name}>, expected <sketchExpressSetup>`, line);
      const version = a.version ?? '1';
      if (version !== '1') fail(`unsupported version "${version}", expected "1"`, line);
      setup = { version: 1, name: a.name ?? '', drawingWindow: { width: 0, height: 0 }, skinMesh: null, canvases: [] };
      return;
    }
    const s = setup!;
    if (parent === 'sketchExpressSetup') {
      if (tag.name === 'drawingWindow') {
        s.drawingWindow = { width: positive(a, 'width', line), height: positive(a, 'height', line) };
      } else if (tag.name === 'skin') {
        s.skinMesh = required(a, 'mesh', line);
      } else if (tag.name === 'eyes') {
        if (s.eyes) fail(`a second <eyes> (the first names "${s.eyes.left}" and "${s.eyes.right}")`, line);
        s.eyes = { left: required(a, 'left', line), right: required(a, 'right', line) };
        if (s.eyes.left === s.eyes.right) fail(`<eyes> names "${s.eyes.left}" for both eyes`, line);
        eyesLine = line;
      } else if (tag.name === 'canvas') {
        canvasLine = line;
        canvas = readCanvas(a, line);
        if (canvasLines.has(canvas.id)) fail(`duplicate canvas id "${canvas.id}" (first at line ${canvasLines.get(canvas.id)})`, line);
        canvasLines.set(canvas.id, line);
      } else {
        fail(`unknown element <${tag.name}> in <sketchExpressSetup>; expected <drawingWindow>, <skin>, <eyes> or <canvas>`, line);
      }
      return;
    }
    if (parent === 'canvas' && canvas) {
      if (tag.name === 'joint') {
        const name = required(a, 'name', line);
        const prev = jointLines.get(name);
        if (prev) fail(`joint "${name}" is already in canvas "${prev.canvas}" (line ${prev.line}); a joint belongs to one canvas`, line);
        jointLines.set(name, { line, canvas: canvas.id });
        canvas.jointNames.push(name);
        if (a.vertex !== undefined) {
          const v = Number(a.vertex);
          if (a.vertex.trim() === '' || !Number.isInteger(v) || v < 0) fail(`joint "${name}": vertex="${a.vertex}" must be a skin vertex index (a whole number ≥ 0)`, line);
          (setup!.skinPoints ??= {})[name] = v;
        }
      } else if (tag.name === 'collider') {
        canvas.colliders.push(required(a, 'mesh', line));
      } else if (tag.name === 'limit') {
        if (canvas.limit) fail(`canvas "${canvas.id}" has a second <limit>; one limit applies to all its joints`, line);
        canvas.limit = readLimit(a, line, canvas.id);
      } else {
        fail(`unknown element <${tag.name}> in <canvas>; expected <joint>, <collider> or <limit>`, line);
      }
      return;
    }
    fail(`unexpected element <${tag.name}> inside <${parent}>`, line);
  });
  parser.on('closetag', (tag) => {
    stack.pop();
    if (tag.name === 'canvas' && canvas) {
      if (canvas.jointNames.length === 0) fail(`canvas "${canvas.id}" has no joints; add at least one <joint name="..."/>`, canvasLine);
      setup!.canvases.push(canvas);
      canvas = null;
    }
  });

  function required(a: Record<string, string>, key: string, line: number): string {
    const v = a[key];
    if (v === undefined || v.trim() === '') fail(`missing attribute ${key}${a.id ? ` on canvas "${a.id}"` : ''}`, line);
    return v.trim();
  }
  function num(a: Record<string, string>, key: string, line: number, fallback?: number): number {
    const raw = a[key];
    if (raw === undefined) {
      if (fallback === undefined) fail(`missing attribute ${key}${a.id ? ` on canvas "${a.id}"` : ''}`, line);
      return fallback!;
    }
    const v = Number(raw);
    if (raw.trim() === '' || !Number.isFinite(v)) fail(`${key}="${raw}" is not a number`, line);
    return v;
  }
  function positive(a: Record<string, string>, key: string, line: number): number {
    const v = num(a, key, line);
    if (v <= 0) fail(`${key}="${a[key]}" must be positive`, line);
    // (drawing-window pixels: a window of 1e9 px would be a 4e16-byte image)
    if (v > MAX_PIXELS) fail(`${key}="${a[key]}" is over ${MAX_PIXELS} px: no drawing window is that large`, line);
    return v;
  }
  function place(a: Record<string, string>, key: string, line: number, fallback: number): number {
    const v = num(a, key, line, fallback);
    if (Math.abs(v) > MAX_PIXELS) fail(`${key}="${a[key]}" is over ${MAX_PIXELS} px from the drawing window's corner: no drawing window is that large`, line);
    return v;
  }
  function nonNegative(a: Record<string, string>, key: string, line: number, fallback?: number | null): number | null {
    if (a[key] === undefined && fallback !== undefined) return fallback;
    const v = num(a, key, line);
    if (v < 0) fail(`${key}="${a[key]}" must not be negative`, line);
    // (a length in model units: metres, centimetres, millimetres — never a million of them)
    if (v > MAX_LENGTH) fail(`${key}="${a[key]}" is over ${MAX_LENGTH} model units: no face is that large`, line);
    return v;
  }
  function flag(a: Record<string, string>, key: string, line: number, fallback: boolean): boolean {
    const raw = a[key];
    if (raw === undefined) return fallback;
    if (raw === 'on' || raw === 'true') return true;
    if (raw === 'off' || raw === 'false') return false;
    return fail(`${key}="${raw}" must be "on" or "off"`, line);
  }
  /** `x="-0.01 0.012"`: a [min, max] offset from rest, min ≤ 0 ≤ max; absent = free. */
  function range(a: Record<string, string>, key: string, line: number, id: string): [number, number] | null {
    const raw = a[key];
    if (raw === undefined) return null;
    const parts = raw.trim().split(/[\s,]+/);
    const v = parts.map(Number);
    if (parts.length !== 2 || !v.every(Number.isFinite) || !(v[0] <= 0 && v[1] >= 0)) {
      fail(`canvas "${id}": <limit ${key}="${raw}"> must be two numbers "min max" with min ≤ 0 ≤ max (offsets from the rest position, model units)`, line);
    }
    return [v[0], v[1]];
  }
  function readLimit(a: Record<string, string>, line: number, id: string): JointLimit {
    for (const k of Object.keys(a)) {
      if (!['x', 'y', 'soft', 'spacing'].includes(k)) fail(`canvas "${id}": unknown attribute ${k} on <limit>; expected x, y, soft or spacing`, line);
    }
    const x = range(a, 'x', line, id);
    const y = range(a, 'y', line, id);
    const fraction = (key: 'soft' | 'spacing', what: string): number => {
      const v = num(a, key, line, 0);
      if (!(v >= 0 && v <= 1)) fail(`canvas "${id}": <limit ${key}="${a[key]}"> must be between 0 (${what}) and 1`, line);
      return v;
    };
    const soft = fraction('soft', 'a hard stop');
    const spacing = fraction('spacing', 'off');
    if (!x && !y && !spacing) fail(`canvas "${id}": <limit> limits nothing; give x="min max", y="min max" or spacing`, line);
    return { x, y, soft, spacing };
  }
  function readCanvas(a: Record<string, string>, line: number): Canvas {
    const id = required(a, 'id', line);
    const z = (a.z ?? CANVAS_DEFAULTS.z) as ZMode;
    if (!Z_MODES.includes(z)) fail(`canvas "${id}": unknown mode z="${a.z}", expected tangent, normal or none`, line);
    return {
      id,
      label: a.label ?? id,
      x: place(a, 'x', line, CANVAS_DEFAULTS.x),
      y: place(a, 'y', line, CANVAS_DEFAULTS.y),
      width: positive(a, 'width', line),
      height: positive(a, 'height', line),
      dx: nonNegative(a, 'dx', line)!,
      dy: nonNegative(a, 'dy', line)!,
      z,
      jointNames: [],
      collisions: flag(a, 'collisions', line, CANVAS_DEFAULTS.collisions),
      collisionDistance: nonNegative(a, 'collisionDistance', line, null),
      collisionHeight: nonNegative(a, 'collisionHeight', line, null),
      selfCollision: flag(a, 'selfCollision', line, CANVAS_DEFAULTS.selfCollision),
      colliders: [],
      mirror: a.mirror?.trim() ? a.mirror.trim() : null,
      rayHeight: nonNegative(a, 'rayHeight', line, null),
      ...(a.stopAt?.trim() ? { stopAt: a.stopAt.trim() } : {}),
      ...(a.slideGap !== undefined ? { slideGap: nonNegative(a, 'slideGap', line, null) } : {}),
    };
  }

  parser.write(xml).close();
  if (!setup) fail('no <sketchExpressSetup> root element', null);
  const s = setup as unknown as Setup;
  if (s.canvases.length === 0) fail('the setup has no canvases', null);
  for (const c of s.canvases) {
    if (c.mirror !== null && !canvasLines.has(c.mirror)) {
      fail(`canvas "${c.id}": mirror="${c.mirror}" names no canvas of this setup`, canvasLines.get(c.id)!);
    }
    if (c.stopAt && (!canvasLines.has(c.stopAt) || c.stopAt === c.id)) {
      fail(`canvas "${c.id}": stopAt="${c.stopAt}" must name another canvas of this setup`, canvasLines.get(c.id)!);
    }
  }
  if (s.drawingWindow.width === 0) {
    s.drawingWindow = {
      width: Math.max(...s.canvases.map((c) => c.x + c.width)),
      height: Math.max(...s.canvases.map((c) => c.y + c.height)),
    };
  } else {
    // A canvas wholly outside the drawing window could never be drawn on.
    for (const c of s.canvases) {
      if (c.x >= s.drawingWindow.width || c.y >= s.drawingWindow.height || c.x + c.width <= 0 || c.y + c.height <= 0) {
        fail(`canvas "${c.id}" (x ${c.x}, y ${c.y}, ${c.width} × ${c.height} px) lies outside the ${s.drawingWindow.width} × ${s.drawingWindow.height} px drawing window, where no stroke can reach it`, canvasLines.get(c.id)!);
      }
    }
  }
  if (s.skinPoints && Object.keys(s.skinPoints).length !== jointLines.size) {
    const bone = [...jointLines].find(([name]) => !(name in s.skinPoints!))!;
    fail(`joint "${bone[0]}" has no vertex, but other joints are skin points; a setup poses either bones or skin points (blendshapes), so give every joint a vertex or none`, bone[1].line);
  }
  if (options.jointNames) {
    const known = new Set(options.jointNames);
    if (!s.skinPoints) {
      for (const [name, where] of jointLines) {
        if (!known.has(name)) fail(`canvas "${where.canvas}" lists unknown joint "${name}"`, where.line);
      }
    }
    for (const side of ['left', 'right'] as const) {
      if (s.eyes && !known.has(s.eyes[side])) fail(`<eyes> names unknown ${side} eye joint "${s.eyes[side]}"`, eyesLine);
    }
  }
  return s;
}
