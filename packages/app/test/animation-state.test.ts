import { describe, expect, it } from 'vitest';
import { isNeutralCanvas, parseSetup, type Pose } from '@sketch-express/core';
import {
  applyPoseToDoc,
  checkAnimationFits,
  deleteKey,
  emptyAnimation,
  keyIndexAt,
  keyNameAt,
  moveKey,
  neighbourKeys,
  readStoredAnimation,
  setKey,
  snapKeysToFrames,
  snapToFrame,
} from '../src/state/animation.ts';
import { checkDoc, cloneDoc, completeDoc, emptyDoc, sameDoc } from '../src/state/doc.ts';

const pose = (name: string, v = 0.5): Pose => ({
  format: 'sketch-express-pose', version: 1, name,
  canvases: { mouth: { editPoints: [[0, v], [0.5, v], [1, v]], d: [0.01, 0.02], z: 'tangent' } },
});
const times = (a: ReturnType<typeof emptyAnimation>) => a.keys.map((k) => k.timeSec);
const keyNameAtTest = (t: number) => `key ${t.toFixed(2)}`;

const SETUP = `<?xml version="1.0"?>
<sketchExpressSetup version="1" name="tiny"><drawingWindow width="200" height="100"/>
  <canvas id="mouth" x="0" y="0" width="100" height="50" dx="0.01" dy="0.01"><joint name="a"/><joint name="b"/><joint name="c"/></canvas>
  <canvas id="brow" x="100" y="0" width="100" height="50" dx="0.01" dy="0.01"><joint name="d"/><joint name="e"/></canvas>
</sketchExpressSetup>`;

describe('snapToFrame', () => {
  it('rounds to the nearest frame and to µs', () => {
    expect(snapToFrame(0.51, 30)).toBe(0.5);
    expect(snapToFrame(1 / 30 + 0.001, 30)).toBe(0.033333);
    expect(snapToFrame(-1, 24)).toBe(0);
  });
});

describe('snapKeysToFrames (a new frame rate)', () => {
  it('puts every key on the new grid, in order', () => {
    const a = emptyAnimation();
    for (const t of [0, 0.5, 2.2]) setKey(a, t, pose(String(t)));
    expect(snapKeysToFrames(a, 24)).toBeNull();
    expect(times(a)).toEqual([0, 0.5, 2.208333]); // 2.2 s = frame 52.8 → 53
    expect(a.keys.map((k) => k.pose.name)).toEqual(['0', '0.5', '2.2']);
  });

  it('leaves the keys an undo step holds as they were (new key objects, cloneDoc shares them)', () => {
    const doc = emptyDoc();
    doc.animation = emptyAnimation();
    for (const t of [0, 0.7]) setKey(doc.animation, t, pose(keyNameAtTest(t)));
    const before = cloneDoc(doc);
    expect(snapKeysToFrames(doc.animation, 12)).toBeNull();
    expect(times(doc.animation)).toEqual([0, 0.666667]);
    expect(doc.animation.keys[1].pose.name).toBe('key 0.67');
    expect(times(before.animation!)).toEqual([0, 0.7]);
    expect(before.animation!.keys[1].pose.name).toBe('key 0.70');
    expect(doc.animation.keys[0], 'a key already on the grid is kept as it is').toBe(before.animation!.keys[0]);
  });

  it('moves none when two keys would share a frame, and names them', () => {
    const a = emptyAnimation();
    for (const t of [0, 1 / 30, 2 / 30]) setKey(a, snapToFrame(t, 30), pose(String(t)));
    expect(snapKeysToFrames(a, 12)).toEqual([0, 0.033333]);
    expect(times(a)).toEqual([0, 0.033333, 0.066667]);
  });
});

describe('setKey / moveKey / deleteKey', () => {
  it('keeps keys sorted and replaces a key at the same time', () => {
    const a = emptyAnimation();
    expect(setKey(a, 1, pose('b'))).toBe(0);
    expect(setKey(a, 0, pose('a'))).toBe(0);
    expect(setKey(a, 2, pose('c'))).toBe(2);
    expect(times(a)).toEqual([0, 1, 2]);
    setKey(a, 1 + 1e-7, pose('b2'));
    expect(times(a)).toEqual([0, 1, 2]);
    expect(a.keys[1].pose.name).toBe('b2');
  });

  it('stores a copy of the pose', () => {
    const a = emptyAnimation();
    const p = pose('a');
    setKey(a, 0, p);
    p.canvases.mouth.editPoints[0][1] = 9;
    expect(a.keys[0].pose.canvases.mouth.editPoints[0][1]).toBe(0.5);
  });

  it('moves a key past its neighbour, and onto one (the moved key wins)', () => {
    const a = emptyAnimation();
    setKey(a, 0, pose('a'));
    setKey(a, 1, pose('b'));
    setKey(a, 2, pose('c'));
    expect(moveKey(a, 0, 1.5)).toEqual({ index: 1, replaced: false });
    expect(a.keys.map((k) => k.pose.name)).toEqual(['b', 'a', 'c']);
    expect(moveKey(a, 1, 2)).toEqual({ index: 1, replaced: true });
    expect(times(a)).toEqual([1, 2]);
    expect(a.keys[1].pose.name).toBe('a');
    expect(moveKey(a, 0, 1)).toEqual({ index: 0, replaced: false });
    deleteKey(a, 0);
    deleteKey(a, 5);
    expect(times(a)).toEqual([2]);
    expect(keyIndexAt(a, 2)).toBe(0);
    expect(keyIndexAt(a, 1)).toBe(-1);
  });

  it('a name made from a key\'s time ("key 1.50") follows it, moved, pasted or snapped; other names stay', () => {
    const a = emptyAnimation();
    setKey(a, 1.5, pose(keyNameAt(1.5)));
    setKey(a, 0.5, pose('Smile'));
    moveKey(a, 1, 1.8);
    moveKey(a, 0, 0.25);
    expect(a.keys.map((k) => k.pose.name)).toEqual(['Smile', 'key 1.80']);
    setKey(a, 12.2, a.keys[1].pose); // a paste
    expect(a.keys[2].pose.name).toBe('key 12.2');
    expect(snapKeysToFrames(a, 2)).toBe(null);
    expect(a.keys.map((k) => [k.timeSec, k.pose.name])).toEqual([[0.5, 'Smile'], [2, 'key 2.00'], [12, 'key 12.0']]);
    setKey(a, 3, pose('key frame'));
    expect(a.keys.find((k) => k.timeSec === 3)!.pose.name).toBe('key frame');
  });
});

describe('neighbourKeys', () => {
  it('names the keys strictly before and after the time', () => {
    const a = emptyAnimation();
    for (const t of [0, 1, 2]) setKey(a, t, pose(`k${t}`));
    const at = (t: number) => { const n = neighbourKeys(a, t); return [n.prev?.timeSec ?? null, n.next?.timeSec ?? null]; };
    expect(at(1)).toEqual([0, 2]);
    expect(at(0.5)).toEqual([0, 1]);
    expect(at(0)).toEqual([null, 1]);
    expect(at(3)).toEqual([2, null]);
  });
});

describe('readStoredAnimation', () => {
  it('reads back what the app stores, keys empty or not', () => {
    const a = emptyAnimation();
    expect(readStoredAnimation(structuredClone(a)).keys).toEqual([]);
    setKey(a, 0, pose('a'));
    setKey(a, 0.5, pose('b', 0.7));
    const back = readStoredAnimation(structuredClone(a));
    expect(times(back)).toEqual([0, 0.5]);
    expect(back.keys[1].pose.canvases.mouth.editPoints[1]).toEqual([0.5, 0.7]);
  });

  it('throws a readable message for damaged records', () => {
    const a = emptyAnimation();
    setKey(a, 0, pose('a'));
    setKey(a, 1, pose('b'));
    const bad = structuredClone(a);
    bad.keys[1].timeSec = -5;
    expect(() => readStoredAnimation(bad)).toThrow(/keys\[1\]\.time is -5/);
    expect(() => readStoredAnimation({ ...a, fps: 0 })).toThrow(/fps is 0/);
    expect(() => readStoredAnimation({ ...emptyAnimation(), interpolation: 'cubic' })).toThrow(/interpolation/);
    expect(() => readStoredAnimation('garbage')).toThrow(/not an object/);
    expect(() => readStoredAnimation({ keys: 3 })).toThrow(/no list of keys/);
  });
});

describe('checkAnimationFits / applyPoseToDoc / isNeutralCanvas', () => {
  const setup = parseSetup(SETUP);

  it('names the key that does not fit the setup', () => {
    const a = emptyAnimation();
    setKey(a, 0, pose('a'));
    expect(() => checkAnimationFits(a, setup)).not.toThrow();
    const p = pose('b');
    p.canvases.nose = p.canvases.mouth;
    setKey(a, 1, p);
    expect(() => checkAnimationFits(a, setup)).toThrow(/keys\[1\]\.pose: the pose has canvases setup "tiny" lacks: "nose"/);
    const q = pose('c');
    q.canvases.brow = q.canvases.mouth;
    expect(() => checkAnimationFits({ keys: [{ timeSec: 0, pose: q }] }, setup)).toThrow(/canvas "brow" has 3 edit points, setup "tiny" has 2 joints/);
  });

  it('writes the pose into the doc: d back through the all-canvases multiplier, missing canvases at rest', () => {
    const doc = completeDoc(emptyDoc(), setup);
    doc.dScale = { x: 2, y: 1 };
    doc.canvases.brow.editPoints = [0, 0, 1, 1];
    applyPoseToDoc(doc, setup, pose('a', 0.25));
    expect(doc.canvases.mouth.editPoints).toEqual([0, 0.25, 0.5, 0.25, 1, 0.25]);
    expect([doc.canvases.mouth.dx, doc.canvases.mouth.dy]).toEqual([0.005, 0.02]);
    expect(doc.canvases.brow.editPoints).toBeNull();
  });

  it('tells a neutral canvas from a stroke', () => {
    const n = pose('n').canvases.mouth;
    expect(isNeutralCanvas(structuredClone(n), n)).toBe(true);
    expect(isNeutralCanvas({ ...n, d: [0.01, 0.03] }, n)).toBe(false);
    expect(isNeutralCanvas(pose('x', 0.6).canvases.mouth, n)).toBe(false);
    expect(isNeutralCanvas(n, null)).toBe(false);
  });
});

describe('cloneDoc / sameDoc share the animation keys', () => {
  it('a clone shares the key objects in its own array; edits (which replace keys) leave the original alone; sameDoc sees them', () => {
    const doc = completeDoc(emptyDoc(), parseSetup(SETUP));
    doc.animation = emptyAnimation();
    for (let i = 0; i < 1800; i++) setKey(doc.animation, i / 30, pose(`k${i}`, (i % 7) / 7));
    const copy = cloneDoc(doc);
    expect(copy.animation!.keys).not.toBe(doc.animation.keys);
    expect(copy.animation!.keys[5]).toBe(doc.animation.keys[5]);
    expect(copy.canvases).not.toBe(doc.canvases);
    expect(copy.canvases).toEqual(doc.canvases);
    expect(sameDoc(copy, doc)).toBe(true);
    setKey(copy.animation!, 1 / 30, pose('changed'));
    expect(doc.animation.keys[1].pose.name).toBe('k1');
    expect(sameDoc(copy, doc)).toBe(false);
    const moved = cloneDoc(doc);
    moveKey(moved.animation!, 3, 100);
    expect(times(doc.animation).slice(0, 4)).toEqual([0, 1 / 30, 2 / 30, 0.1]);
    expect(sameDoc(moved, doc)).toBe(false);
    const deleted = cloneDoc(doc);
    deleteKey(deleted.animation!, 0);
    expect(doc.animation.keys.length).toBe(1800);
    expect(sameDoc(deleted, doc)).toBe(false);
    const renamed = cloneDoc(doc);
    renamed.animation!.fps = 24;
    expect(sameDoc(renamed, doc)).toBe(false);
    const stroke = cloneDoc(doc);
    stroke.canvases.mouth.editPoints = [0, 0, 1, 1, 2, 2];
    expect(doc.canvases.mouth.editPoints).toBeNull();
    expect(sameDoc(stroke, doc)).toBe(false);
    const none = cloneDoc(emptyDoc());
    expect(none.animation).toBeUndefined();
    expect(sameDoc(none, emptyDoc())).toBe(true);
    expect(sameDoc(none, { ...emptyDoc(), animation: emptyAnimation() })).toBe(false);
  });
});

describe('checkDoc: the limits switches', () => {
  it('a session saved before the switches existed reads back with limits on', () => {
    const doc = completeDoc(emptyDoc(), parseSetup(SETUP));
    const old = JSON.parse(JSON.stringify(doc));
    delete old.limits;
    for (const c of Object.values(old.canvases) as Record<string, unknown>[]) delete c.limits;
    const read = checkDoc(old);
    expect(read.limits).toBe(true);
    expect(Object.values(read.canvases).map((c) => c.limits)).toEqual([true, true]);
    expect(sameDoc(read, doc)).toBe(true);
  });

  it('a bad flag is refused, naming the canvas', () => {
    const doc = completeDoc(emptyDoc(), parseSetup(SETUP)) as unknown as { canvases: Record<string, { limits: unknown }>; limits: unknown };
    doc.canvases.brow.limits = 'yes';
    expect(() => checkDoc(doc)).toThrow('saved strokes: canvas "brow" has a bad limits flag');
    doc.canvases.brow.limits = false;
    doc.limits = 0;
    expect(() => checkDoc(doc)).toThrow('saved strokes: bad limits flag');
  });
});

describe('checkDoc salvaging (dropped given)', () => {
  it('no canvases: all at rest, the rest of the doc kept; not an object: an empty doc; each loss said', () => {
    const doc = completeDoc(emptyDoc(), parseSetup(SETUP)) as unknown as Record<string, unknown>;
    doc.canvases = null;
    doc.dScale = { x: 2, y: 1 };
    const dropped: string[] = [];
    const read = checkDoc(doc, dropped);
    expect(read.canvases).toEqual({});
    expect(read.dScale).toEqual({ x: 2, y: 1 });
    expect(dropped).toEqual(['no canvases']);
    for (const bad of [42, null, 'x', [1, 2]]) {
      const lost: string[] = [];
      expect(sameDoc(checkDoc(bad, lost), emptyDoc())).toBe(true);
      expect(lost).toEqual(['the strokes and the timeline are not an object']);
      expect(() => checkDoc(bad)).toThrow('saved strokes: not an object');
    }
    expect(() => checkDoc({ ...doc, canvases: null })).toThrow('saved strokes: no canvases');
  });
});
