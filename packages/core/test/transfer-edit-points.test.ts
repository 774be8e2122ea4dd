import { describe, expect, it } from 'vitest';
import fc from 'fast-check';
import { transferEditPoints } from '../src/retarget/transfer-edit-points.ts';
import { transferPose } from '../src/retarget/transfer-pose.ts';
import { parsePose } from '../src/pose/parse-pose.ts';

const flat = (pts: [number, number][]) => Float64Array.from(pts.flat());

describe('transferEditPoints', () => {
  it('worked example: 3 → 5 points, displacements interpolated by fractional index (Eq. 1)', () => {
    const srcN = flat([[0.1, 0.5], [0.5, 0.5], [0.9, 0.5]]);
    const ep = flat([[0.1, 0.3], [0.5, 0.5], [0.9, 0.3]]); // corners up 0.2 (v down), middle still
    const dstN = flat([[0.2, 0.6], [0.35, 0.62], [0.5, 0.63], [0.65, 0.62], [0.8, 0.6]]);
    // target i sits at source index i·2/4: Δv = −0.2, −0.1, 0, −0.1, −0.2; Δu = 0
    const out = transferEditPoints(ep, srcN, dstN);
    const want = [[0.2, 0.4], [0.35, 0.52], [0.5, 0.63], [0.65, 0.52], [0.8, 0.4]].flat();
    out.forEach((x, i) => expect(x).toBeCloseTo(want[i], 15));
  });

  it('worked example: 7 → 1 takes the middle displacement; 1 → 3 moves every point alike', () => {
    const srcN = flat([[0, 0], [1, 0], [2, 0], [3, 0], [4, 0], [5, 0], [6, 0]]);
    const ep = flat([[0, 0], [1, 0], [2, 0], [3, 0.25], [4, 0], [5, 0], [6, 0]]);
    expect([...transferEditPoints(ep, srcN, flat([[0.5, 0.5]]))]).toEqual([0.5, 0.75]);
    const one = transferEditPoints(flat([[0.6, 0.4]]), flat([[0.5, 0.5]]), flat([[0.2, 0.5], [0.5, 0.5], [0.8, 0.5]]));
    [0.3, 0.4, 0.6, 0.4, 0.9, 0.4].forEach((x, i) => expect(one[i]).toBeCloseTo(x, 15));
  });

  it('property (seeded): the neutral curve transfers to the neutral curve exactly, any counts', () => {
    const curve = (min: number) => fc.array(fc.tuple(fc.double({ min: 0, max: 1, noNaN: true }), fc.double({ min: 0, max: 1, noNaN: true })), { minLength: min, maxLength: 12 });
    fc.assert(
      fc.property(curve(1), curve(1), (src, dst) => {
        const out = transferEditPoints(flat(src), flat(src), flat(dst));
        expect([...out]).toEqual(dst.flat());
      }),
      { seed: 7, numRuns: 300 },
    );
  });

  it('property (seeded): same count, same neutral is the identity; a uniform shift stays uniform', () => {
    const pt = fc.tuple(fc.double({ min: 0, max: 1, noNaN: true }), fc.double({ min: 0, max: 1, noNaN: true }));
    fc.assert(
      fc.property(fc.array(pt, { minLength: 1, maxLength: 9 }), fc.array(pt, { minLength: 1, maxLength: 9 }), fc.array(pt, { minLength: 1, maxLength: 9 }), pt,
        (ep, srcN0, dstN, [du, dv]) => {
          const srcN = ep.map((_, i) => srcN0[i % srcN0.length]);
          const same = transferEditPoints(flat(ep), flat(ep.map(() => [0, 0])), flat(ep.map(() => [0, 0])));
          same.forEach((x, i) => expect(x).toBeCloseTo(ep.flat()[i], 12));
          const shifted = transferEditPoints(flat(srcN.map(([u, v]) => [u + du, v + dv])), flat(srcN), flat(dstN));
          for (let i = 0; i < dstN.length; i++) {
            expect(shifted[2 * i]).toBeCloseTo(dstN[i][0] + du, 12);
            expect(shifted[2 * i + 1]).toBeCloseTo(dstN[i][1] + dv, 12);
          }
        }),
      { seed: 11, numRuns: 300 },
    );
  });

  it('property (seeded): any counts, any finite values: k finite points, and endpoints carry the end displacements', () => {
    const pt = fc.tuple(fc.double({ min: -2, max: 2, noNaN: true }), fc.double({ min: -2, max: 2, noNaN: true }));
    fc.assert(
      fc.property(fc.array(fc.tuple(pt, pt), { minLength: 1, maxLength: 15 }), fc.array(pt, { minLength: 1, maxLength: 15 }), (pairs, dst) => {
        const ep = pairs.map(([a]) => a), src = pairs.map(([, b]) => b);
        const out = transferEditPoints(flat(ep), flat(src), flat(dst));
        expect(out.length).toBe(2 * dst.length);
        expect(out.every(Number.isFinite)).toBe(true);
        if (ep.length > 1 && dst.length > 1) {
          // first and last target points take the first and last source displacements (Eq. 1)
          for (const [si, ti] of [[0, 0], [ep.length - 1, dst.length - 1]]) {
            for (let a = 0; a < 2; a++) expect(out[2 * ti + a]).toBeCloseTo(dst[ti][a] + ep[si][a] - src[si][a], 12);
          }
        }
      }),
      { seed: 23, numRuns: 300 },
    );
  });

  it('names the problem for mismatched or empty input', () => {
    expect(() => transferEditPoints(flat([[0, 0], [1, 1]]), flat([[0, 0]]), flat([[0, 0]]))).toThrow(/source neutral curve has 1 points for 2 edit points/);
    expect(() => transferEditPoints([], [], flat([[0, 0]]))).toThrow(/expected flat u,v pairs/);
    expect(() => transferEditPoints(flat([[0, 0]]), flat([[0, 0]]), [])).toThrow(/target neutral curve needs at least one/);
  });
});

describe('transferPose', () => {
  // A target rig: upperLip with 3 joints on a 200×100 canvas, jaw with 1; neutral curves in px.
  const target = {
    setup: {
      name: 'rig A',
      canvases: [
        { id: 'upperLip', width: 200, height: 100, jointNames: ['a', 'b', 'c'] },
        { id: 'jaw', width: 100, height: 100, jointNames: ['j'] },
      ],
    } as never,
    neutralEditPoints: (id: string, d?: readonly [number, number]) => {
      expect(d).toEqual([0.01, 0.02]); // the pose's own d
      return id === 'upperLip' ? Float64Array.from([20, 50, 100, 60, 180, 50]) : Float64Array.from([50, 40]);
    },
  };
  const cp = (editPoints: [number, number][], neutral?: [number, number][]) => ({ editPoints, d: [0.01, 0.02] as [number, number], z: 'tangent' as const, ...(neutral ? { neutral } : {}) });

  it('fits a pose by canvas id: another count by its neutral, the same count as is, unknown canvases skipped', () => {
    const pose = {
      format: 'sketch-express-pose' as const, version: 1 as const, name: 'smile',
      canvases: {
        upperLip: cp([[0, 0.3], [0.25, 0.5], [0.5, 0.5], [0.75, 0.5], [1, 0.3]], [[0, 0.5], [0.25, 0.5], [0.5, 0.5], [0.75, 0.5], [1, 0.5]]),
        jaw: cp([[0.5, 0.9]]),
        browL: cp([[0, 0], [1, 0]]),
      },
    };
    const r = transferPose(pose, target);
    expect(r.skipped).toEqual(['browL']);
    expect(r.transferred).toEqual(['upperLip']);
    // 5 → 3: source indices 0, 2, 4 → Δv = −0.2, 0, −0.2 on the neutral (0.1, 0.5), (0.5, 0.6), (0.9, 0.5)
    const lip = r.pose.canvases.upperLip;
    [[0.1, 0.3], [0.5, 0.6], [0.9, 0.3]].forEach(([u, v], i) => { expect(lip.editPoints[i][0]).toBeCloseTo(u, 15); expect(lip.editPoints[i][1]).toBeCloseTo(v, 15); });
    expect(lip.neutral).toEqual([[0.1, 0.5], [0.5, 0.6], [0.9, 0.5]]);
    expect(r.pose.canvases.jaw.editPoints).toEqual([[0.5, 0.9]]);
    expect(r.pose.canvases.jaw.neutral).toEqual([[0.5, 0.4]]);
    expect(Object.keys(r.pose.canvases)).toEqual(['upperLip', 'jaw']);
  });

  it('refuses a pose none of whose canvases is in the setup; an empty pose (a neutral key) is fine', () => {
    const target2 = { ...target, setup: { ...(target.setup as object), name: 'rig B' } as never };
    const only = { format: 'sketch-express-pose' as const, version: 1 as const, name: '', canvases: { browL: cp([[0, 0]]), nose: cp([[0, 0]]) } };
    expect(() => transferPose(only, target2)).toThrow(/none of the pose's canvases \("browL", "nose"\) is in setup "rig B"/);
    expect(transferPose({ ...only, canvases: {} }, target2).pose.canvases).toEqual({});
  });

  it('the same count on other joints (another rig) goes by the neutral curves; the same joints, or none named, as is', () => {
    const jaw = (joints?: string[]) => ({ ...cp([[0.5, 0.9]], [[0.5, 0.5]]), ...(joints ? { joints } : {}) });
    const fit = (joints?: string[]) => transferPose({ format: 'sketch-express-pose' as const, version: 1 as const, name: '', canvases: { jaw: jaw(joints) } }, target);
    // another rig's jaw: its displacement from its neutral (0.5, 0.5) onto this rig's (0.5, 0.4)
    const other = fit(['chin']);
    expect(other.transferred).toEqual(['jaw']);
    expect(other.pose.canvases.jaw.editPoints[0][0]).toBeCloseTo(0.5, 15);
    expect(other.pose.canvases.jaw.editPoints[0][1]).toBeCloseTo(0.8, 15);
    for (const same of [fit(['j']), fit()]) {
      expect(same.transferred).toEqual([]);
      expect(same.pose.canvases.jaw.editPoints).toEqual([[0.5, 0.9]]);
    }
    // the result names this rig's joints
    expect(other.pose.canvases.jaw.joints).toEqual(['j']);
  });

  it('names the canvas when another count has no neutral curve', () => {
    const pose = { format: 'sketch-express-pose' as const, version: 1 as const, name: '', canvases: { upperLip: cp([[0, 0], [1, 0]]) } };
    expect(() => transferPose(pose, target)).toThrow(/pose canvas "upperLip" has 2 edit points for 3 joints here and no neutral curve/);
  });
});

describe('transferPose across the face: a right and left pair ↔ one canvas', () => {
  const pose = (canvases: Record<string, { editPoints: [number, number][]; neutral: [number, number][]; joints?: string[] }>) => ({
    format: 'sketch-express-pose' as const, version: 1 as const, name: 'surprise',
    canvases: Object.fromEntries(Object.entries(canvases).map(([id, c]) => [id, { ...c, d: [0.01, 0.01] as [number, number], z: 'tangent' as const }])),
  });
  const rig = (canvases: { id: string; n: number; neutral: number[] }[]) => ({
    setup: { name: 'rig', canvases: canvases.map((c) => ({ id: c.id, width: 100, height: 100, dx: 0.01, dy: 0.01, jointNames: Array.from({ length: c.n }, (_, i) => `${c.id}${i}`) })) } as never,
    neutralEditPoints: (id: string) => Float64Array.from(canvases.find((c) => c.id === id)!.neutral.map((v) => v * 100)),
  });

  it('browR + browL (the cast) → brows (a rig with a brow joint on the centre line): each brow\'s raise in its own half', () => {
    // the right brow raised by 0.2 of its canvas, the left one by 0.1
    const r = { editPoints: [[0.1, 0.3], [0.5, 0.3], [0.9, 0.4]] as [number, number][], neutral: [[0.1, 0.5], [0.5, 0.5], [0.9, 0.6]] as [number, number][] };
    const l = { editPoints: [[0.1, 0.5], [0.5, 0.4], [0.9, 0.4]] as [number, number][], neutral: [[0.1, 0.6], [0.5, 0.5], [0.9, 0.5]] as [number, number][] };
    const target = rig([{ id: 'brows', n: 7, neutral: [0.1, 0.5, 0.2, 0.5, 0.35, 0.5, 0.5, 0.5, 0.65, 0.5, 0.8, 0.5, 0.9, 0.5] }]);
    const out = transferPose(pose({ browR: { ...r, joints: ['b1', 'b2', 'b3'] }, browL: { ...l, joints: ['b4', 'b5', 'b6'] } }), target);
    expect(out.skipped).toEqual([]);
    expect(out.transferred).toEqual(['brows']);
    const ep = out.pose.canvases.brows.editPoints;
    // displacements −0.2 ×3 then −0.1 ×3, resampled from 6 to 7 (index j·5/6): the right (first) half
    // goes up 0.2, the left (last) half 0.1, the middle in between
    const dv = ep.map(([, v]) => 0.5 - v);
    [0.2, 0.2, 0.2, 0.15, 0.1, 0.1, 0.1].forEach((want, i) => expect(dv[i], `point ${i}`).toBeCloseTo(want, 12));
    ep.forEach(([u], i) => expect(u).toBeCloseTo([0.1, 0.2, 0.35, 0.5, 0.65, 0.8, 0.9][i], 12));
    // one brow drawn: the other stays at rest
    const one = transferPose(pose({ browL: { ...l, joints: ['b4', 'b5', 'b6'] } }), target).pose.canvases.brows.editPoints.map(([, v]) => 0.5 - v);
    [0, 0, 0, 0.05, 0.1, 0.1, 0.1].forEach((want, i) => expect(one[i], `point ${i}`).toBeCloseTo(want, 12));
  });

  it('brows → browR + browL: the first half of its points to the right brow, the second to the left, the middle one to both', () => {
    const x = { editPoints: [[0.1, 0.3], [0.3, 0.4], [0.5, 0.45], [0.7, 0.2], [0.9, 0.1]] as [number, number][], neutral: [[0.1, 0.5], [0.3, 0.5], [0.5, 0.5], [0.7, 0.5], [0.9, 0.5]] as [number, number][] };
    const target = rig([{ id: 'browR', n: 3, neutral: [0.1, 0.5, 0.5, 0.5, 0.9, 0.5] }, { id: 'browL', n: 3, neutral: [0.1, 0.5, 0.5, 0.5, 0.9, 0.5] }]);
    const out = transferPose(pose({ brows: x }), target);
    expect(out.skipped).toEqual([]);
    expect(out.transferred.sort()).toEqual(['browL', 'browR']);
    expect(out.pose.canvases.browR.editPoints.map(([, v]) => v)).toEqual([0.3, 0.4, 0.45].map((v) => expect.closeTo(v, 12)));
    expect(out.pose.canvases.browL.editPoints.map(([, v]) => v)).toEqual([0.45, 0.2, 0.1].map((v) => expect.closeTo(v, 12)));
  });

  it('a pose without neutral curves is not carried across (as before: skipped)', () => {
    const noNeutral = { format: 'sketch-express-pose' as const, version: 1 as const, name: '', canvases: { browR: { editPoints: [[0.5, 0.5]] as [number, number][], d: [0.01, 0.01] as [number, number], z: 'tangent' as const } } };
    const target = rig([{ id: 'brows', n: 5, neutral: [0.1, 0.5, 0.3, 0.5, 0.5, 0.5, 0.7, 0.5, 0.9, 0.5] }, { id: 'jaw', n: 1, neutral: [0.5, 0.5] }]);
    expect(() => transferPose(noNeutral, target)).toThrow(/none of the pose's canvases \("browR"\) is in setup "rig"/);
  });
});

describe('parsePose: neutral', () => {
  const base = { version: 1, canvases: { jaw: { editPoints: [[0.5, 0.5], [0.6, 0.5]], d: [0, 0], z: 'none' } } };
  it('reads a neutral curve with one point per edit point and rejects any other', () => {
    const ok = parsePose({ ...base, canvases: { jaw: { ...base.canvases.jaw, neutral: [[0.5, 0.4], [0.6, 0.4]] } } });
    expect(ok.canvases.jaw.neutral).toEqual([[0.5, 0.4], [0.6, 0.4]]);
    expect(parsePose(base).canvases.jaw.neutral).toBeUndefined();
    expect(() => parsePose({ ...base, canvases: { jaw: { ...base.canvases.jaw, neutral: [[0.5, 0.4]] } } }, 'p.json'))
      .toThrow(/p\.json: canvases\.jaw\.neutral must be an array of 2 \[u, v\] \(one per edit point\), got 1/);
    expect(() => parsePose({ ...base, canvases: { jaw: { ...base.canvases.jaw, neutral: [[0.5, 'x'], [0.6, 0.4]] } } }, 'p.json'))
      .toThrow(/canvases\.jaw\.neutral\[0\] is \[0\.5,"x"\]/);
  });

  it('reads the joint names, one per edit point, and rejects any other', () => {
    expect(parsePose({ ...base, canvases: { jaw: { ...base.canvases.jaw, joints: ['chin.R', 'chin.L'] } } }).canvases.jaw.joints).toEqual(['chin.R', 'chin.L']);
    expect(parsePose(base).canvases.jaw.joints).toBeUndefined();
    for (const joints of [['chin.R'], ['chin.R', ''], 'chin', ['chin.R', 3]]) {
      expect(() => parsePose({ ...base, canvases: { jaw: { ...base.canvases.jaw, joints } } }, 'p.json')).toThrow(/p\.json: canvases\.jaw\.joints must be an array of 2 joint names \(one per edit point\)/);
    }
  });
});
