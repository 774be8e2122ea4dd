import { describe, expect, it } from 'vitest';
import fc from 'fast-check';
import { parseSetup, serializeSetup, SketchExpressError, type Setup } from '../src/index.ts';

const MINIMAL = `<sketchExpressSetup version="1">
  <canvas id="upperLip" width="400" height="200" dx="0.005" dy="0.004" z="tangent">
    <joint name="lip.T.R.001"/><joint name="lip.T.R"/><joint name="lip.T.L"/><joint name="lip.T.L.001"/>
  </canvas>
</sketchExpressSetup>`;

function errorOf(fn: () => unknown): SketchExpressError {
  try {
    fn();
  } catch (e) {
    if (e instanceof SketchExpressError) return e;
    throw e;
  }
  throw new Error('expected an error');
}

describe('parseSetup', () => {
  it('accepts the minimal form from the issue, with defaults', () => {
    const s = parseSetup(MINIMAL);
    expect(s.canvases).toHaveLength(1);
    const c = s.canvases[0];
    expect(c).toMatchObject({ id: 'upperLip', label: 'upperLip', width: 400, height: 200, dx: 0.005, dy: 0.004, z: 'tangent', collisions: true });
    expect(c.jointNames).toEqual(['lip.T.R.001', 'lip.T.R', 'lip.T.L', 'lip.T.L.001']);
    expect(s.drawingWindow).toEqual({ width: 400, height: 200 });
  });
  it('reads the full form: drawing window, skin, placement, colliders, collision settings, mirror', () => {
    const s = parseSetup(`<?xml version="1.0"?>
<sketchExpressSetup version="1" name="test">
  <drawingWindow width="600" height="800"/>
  <skin mesh="skin"/>
  <canvas id="browR" label="Right brow" x="10" y="20" width="200" height="100" dx="0.01" dy="0.01" z="none" mirror="browL"
          collisions="off" collisionDistance="0.002" collisionHeight="0.003" selfCollision="on" rayHeight="0.05">
    <joint name="a"/><collider mesh="eye.R"/>
  </canvas>
  <canvas id="browL" width="200" height="100" dx="0" dy="0" mirror="browR"><joint name="b"/></canvas>
</sketchExpressSetup>`);
    expect(s.name).toBe('test');
    expect(s.skinMesh).toBe('skin');
    expect(s.drawingWindow).toEqual({ width: 600, height: 800 });
    expect(s.canvases[0]).toMatchObject({ label: 'Right brow', x: 10, y: 20, z: 'none', mirror: 'browL', collisions: false, collisionDistance: 0.002, collisionHeight: 0.003, selfCollision: true, rayHeight: 0.05, colliders: ['eye.R'] });
  });

  const bad: [string, string, RegExp][] = [
    ['unknown joint', MINIMAL, /setup\.xml: line 3: canvas "upperLip" lists unknown joint "lip\.T\.R\.001"/],
    ['duplicate id', `<sketchExpressSetup version="1">\n<canvas id="a" width="1" height="1" dx="0" dy="0"><joint name="x"/></canvas>\n<canvas id="a" width="1" height="1" dx="0" dy="0"><joint name="y"/></canvas></sketchExpressSetup>`, /line 3: duplicate canvas id "a" \(first at line 2\)/],
    ['no joints', `<sketchExpressSetup version="1">\n<canvas id="a" width="1" height="1" dx="0" dy="0"></canvas></sketchExpressSetup>`, /line 2: canvas "a" has no joints/],
    ['non-positive size', `<sketchExpressSetup version="1">\n<canvas id="a" width="0" height="1" dx="0" dy="0"><joint name="x"/></canvas></sketchExpressSetup>`, /line 2: width="0" must be positive/],
    ['negative d', `<sketchExpressSetup version="1">\n<canvas id="a" width="1" height="1" dx="-1" dy="0"><joint name="x"/></canvas></sketchExpressSetup>`, /line 2: dx="-1" must not be negative/],
    ['negative slideGap', `<sketchExpressSetup version="1">\n<canvas id="a" width="1" height="1" dx="0" dy="0" slideGap="-0.002"><joint name="x"/></canvas></sketchExpressSetup>`, /line 2: slideGap="-0.002" must not be negative/],
    ['absurd d', `<sketchExpressSetup version="1">\n<canvas id="a" width="1" height="1" dx="1e30" dy="0"><joint name="x"/></canvas></sketchExpressSetup>`, /line 2: dx="1e30" is over 1000000 model units: no face is that large/],
    ['missing width', `<sketchExpressSetup version="1">\n<canvas id="lips" height="1" dx="0" dy="0"><joint name="x"/></canvas></sketchExpressSetup>`, /line 2: missing attribute width on canvas "lips"/],
    ['unknown mode', `<sketchExpressSetup version="1">\n<canvas id="a" width="1" height="1" dx="0" dy="0" z="sideways"><joint name="x"/></canvas></sketchExpressSetup>`, /line 2: canvas "a": unknown mode z="sideways"/],
    ['not a number', `<sketchExpressSetup version="1">\n<canvas id="a" width="wide" height="1" dx="0" dy="0"><joint name="x"/></canvas></sketchExpressSetup>`, /width="wide" is not a number/],
    ['wrong root', `<setup/>`, /root element is <setup>/],
    ['malformed', `<sketchExpressSetup version="1"><canvas id="a"`, /malformed XML/],
    ['joint in two canvases', `<sketchExpressSetup version="1">\n<canvas id="a" width="1" height="1" dx="0" dy="0"><joint name="x"/></canvas>\n<canvas id="b" width="1" height="1" dx="0" dy="0"><joint name="x"/></canvas></sketchExpressSetup>`, /line 3: joint "x" is already in canvas "a" \(line 2\)/],
    ['bad mirror', `<sketchExpressSetup version="1">\n<canvas id="a" width="1" height="1" dx="0" dy="0" mirror="zz"><joint name="x"/></canvas></sketchExpressSetup>`, /mirror="zz" names no canvas/],
    ['a drawing window of a billion pixels', `<sketchExpressSetup version="1">\n<drawingWindow width="1e9" height="1e9"/>\n<canvas id="a" width="1" height="1" dx="0" dy="0"><joint name="x"/></canvas></sketchExpressSetup>`, /line 2: width="1e9" is over 20000 px: no drawing window is that large/],
    ['a canvas placed a trillion pixels away', `<sketchExpressSetup version="1">\n<canvas id="a" x="1e12" width="1" height="1" dx="0" dy="0"><joint name="x"/></canvas></sketchExpressSetup>`, /line 2: x="1e12" is over 20000 px from the drawing window's corner/],
    ['a canvas outside the drawing window', `<sketchExpressSetup version="1">\n<drawingWindow width="600" height="760"/>\n<canvas id="browR" x="700" y="10" width="100" height="50" dx="0" dy="0"><joint name="x"/></canvas></sketchExpressSetup>`, /line 3: canvas "browR" \(x 700, y 10, 100 × 50 px\) lies outside the 600 × 760 px drawing window/],
    ['empty', ``, /no <sketchExpressSetup> root element|malformed/],
  ];
  for (const [what, xml, re] of bad) {
    it(`rejects ${what} with file, line and value`, () => {
      const e = errorOf(() => parseSetup(xml, { fileName: 'setup.xml', jointNames: ['x', 'y', 'lip.T.R'] }));
      expect(e.message).toMatch(re);
      expect(e.message.startsWith('setup.xml: ')).toBe(true);
    });
  }

  it('never expands entities: a DOCTYPE (billion laughs, external file) is refused', () => {
    const laughs = `<?xml version="1.0"?><!DOCTYPE lolz [<!ENTITY lol "lol"><!ENTITY lol2 "&lol;&lol;&lol;&lol;">]><sketchExpressSetup version="1"><canvas id="&lol2;" width="1" height="1" dx="0" dy="0"><joint name="x"/></canvas></sketchExpressSetup>`;
    expect(() => parseSetup(laughs, { fileName: 'evil.xml' })).toThrow(/evil\.xml: line 1: DOCTYPE declarations are not allowed/);
    const xxe = `<?xml version="1.0"?><!DOCTYPE s [<!ENTITY x SYSTEM "file:///etc/passwd">]><sketchExpressSetup version="1"><canvas id="a" label="&x;" width="1" height="1" dx="0" dy="0"><joint name="x"/></canvas></sketchExpressSetup>`;
    expect(() => parseSetup(xxe)).toThrow(/DOCTYPE/);
    const undeclared = `<sketchExpressSetup version="1"><canvas id="&x;" width="1" height="1" dx="0" dy="0"><joint name="x"/></canvas></sketchExpressSetup>`;
    expect(() => parseSetup(undeclared)).toThrow(SketchExpressError);
    expect(() => parseSetup(`<sketchExpressSetup version="1" name="a &amp; b">\n<canvas id="&nbsp;"/></sketchExpressSetup>`, { fileName: 's.xml' }))
      .toThrow(/^s\.xml: line 2: malformed XML: undefined entity "&nbsp;" \(a setup may use only &amp; &lt; &gt; &quot; &apos; and character references/);
  });

  it('a model, a JSON file or binary data picked for the setup is named for what it is', () => {
    expect(() => parseSetup('glTF\u0002\u0000\u0000\u0000', { fileName: 'ava.glb' })).toThrow('ava.glb: this is a GLB model, not a setup (XML starting <sketchExpressSetup version="1">)');
    expect(() => parseSetup('{"strokes": []}', { fileName: 's.json' })).toThrow('s.json: this is JSON, not a setup (XML starting <sketchExpressSetup version="1">)');
    expect(() => parseSetup('\u0000\u0001\u0002', { fileName: 'x.bin' })).toThrow('x.bin: this is binary data, not a setup');
  });

  it('refuses huge input without parsing it', () => {
    expect(() => parseSetup('<a>' + ' '.repeat(5 * 1024 * 1024) + '</a>', { fileName: 'big.xml' })).toThrow(/big\.xml: setup is \d+ characters; the limit is/);
  });

  it('fuzz (seed 99): truncations and byte flips of a valid setup never crash with anything but SketchExpressError', () => {
    const full = serializeSetup(parseSetup(MINIMAL));
    // and of one posing skin points
    const skin = full.replace(/<joint name="([^"]+)"\/>/g, (_, n: string) => `<joint name="${n}" vertex="${n.length * 37}"/>`);
    expect(parseSetup(skin).skinPoints).toBeTruthy();
    fc.assert(
      fc.property(fc.integer({ min: 0, max: full.length }), fc.integer({ min: 0, max: full.length - 1 }), fc.integer({ min: 32, max: 126 }), (cut, at, ch) => {
        const variants = [full.slice(0, cut), full.slice(0, at) + String.fromCharCode(ch) + full.slice(at + 1)];
        const k = Math.min(at, skin.length - 1);
        variants.push(skin.slice(0, Math.min(cut, skin.length)), skin.slice(0, k) + String.fromCharCode(ch) + skin.slice(k + 1));
        for (const v of variants) {
          try {
            parseSetup(v);
          } catch (e) {
            expect(e).toBeInstanceOf(SketchExpressError);
          }
        }
      }),
      { seed: 99, numRuns: 400 },
    );
  });
});

const idArb = fc.stringMatching(/^[A-Za-z][A-Za-z0-9_.]{0,8}$/);
const setupArb: fc.Arbitrary<Setup> = fc
  .uniqueArray(idArb, { minLength: 1, maxLength: 5 })
  .chain((ids) =>
    fc.tuple(
      ...ids.map((id, k) =>
        fc.record({
          id: fc.constant(id),
          label: fc.string({ maxLength: 12 }).map((s) => s.replace(/[\u0000-\u001f\ud800-\udfff]/g, '') || id),
          x: fc.integer({ min: 0, max: 500 }),
          y: fc.integer({ min: 0, max: 500 }),
          width: fc.integer({ min: 1, max: 500 }),
          height: fc.integer({ min: 1, max: 500 }),
          dx: fc.double({ min: 0, max: 1, noNaN: true }),
          dy: fc.double({ min: 0, max: 1, noNaN: true }),
          z: fc.constantFrom('tangent' as const, 'normal' as const, 'none' as const),
          jointNames: fc.uniqueArray(idArb, { minLength: 1, maxLength: 6 }).map((a) => a.map((j) => `${k}_${j}`)),
          collisions: fc.boolean(),
          collisionDistance: fc.option(fc.double({ min: 0, max: 1, noNaN: true }), { nil: null }),
          collisionHeight: fc.option(fc.double({ min: 0, max: 1, noNaN: true }), { nil: null }),
          selfCollision: fc.boolean(),
          colliders: fc.array(idArb, { maxLength: 3 }),
          mirror: fc.constant(null),
          rayHeight: fc.option(fc.double({ min: 0, max: 1, noNaN: true }), { nil: null }),
          slideGap: fc.option(fc.double({ min: 0, max: 1, noNaN: true }), { nil: undefined }),
        }, { requiredKeys: ['id', 'label', 'x', 'y', 'width', 'height', 'dx', 'dy', 'z', 'jointNames', 'collisions', 'collisionDistance', 'collisionHeight', 'selfCollision', 'colliders', 'mirror', 'rayHeight'] }),
      ),
    ),
  )
  .map((canvases) => ({
    version: 1 as const,
    name: 'prop',
    drawingWindow: { width: 1000, height: 1000 },
    skinMesh: 'skin',
    canvases,
  }))
  // half of them pose skin points (a head posed by blendshapes): every joint a vertex
  .chain((s) => fc.tuple(fc.constant(s), fc.boolean(), fc.array(fc.nat(1_000_000), { minLength: 30, maxLength: 30 })))
  .map(([s, skin, vertices]) => {
    if (!skin) return s;
    const names = s.canvases.flatMap((c) => c.jointNames);
    return { ...s, skinPoints: Object.fromEntries(names.map((n, i) => [n, vertices[i]])) };
  });

describe('serializeSetup', () => {
  it('round trip (seed 4242): parse(serialize(s)) equals s', () => {
    fc.assert(
      fc.property(setupArb, (s) => {
        expect(parseSetup(serializeSetup(s))).toEqual(s);
      }),
      { seed: 4242, numRuns: 200 },
    );
  });
});
