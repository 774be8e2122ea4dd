import { describe, expect, it } from 'vitest';
import { parseSetup, serializeSetup, suggestSetup, SketchExpressError, type RigJoint } from '../src/index.ts';

const j = (name: string, x: number, y: number, z = 0.1, parent: string | null = 'head'): RigJoint => ({ name, position: [x, y, z], parent });

describe('suggestSetup', () => {
  it('Rigify face names: brows, lids, nose, cheeks, lips with corners on the upper lip, jaw; left to right', () => {
    const joints = [
      j('head', 0, 0.1, 0, null),
      j('brow.T.R.001', -0.03, 0.2), j('brow.T.R.002', -0.05, 0.2), j('brow.T.L.001', 0.03, 0.2), j('brow.T.L.002', 0.05, 0.2),
      j('lid.T.R', -0.04, 0.17), j('lid.B.R', -0.04, 0.16), j('lid.T.L', 0.04, 0.17), j('lid.B.L', 0.04, 0.16),
      j('nose', 0, 0.13, 0.12), j('cheek.T.R', -0.05, 0.12), j('cheek.T.L', 0.05, 0.12),
      j('lips.R', -0.025, 0.07), j('lip.T.R', -0.01, 0.075), j('lip.T.L', 0.01, 0.075), j('lips.L', 0.025, 0.07),
      j('lip.B.R', -0.01, 0.065), j('lip.B.L', 0.01, 0.065), j('chin', 0, 0.03),
      j('eye.L', 0.04, 0.165, 0.08), j('tongue', 0, 0.06, 0.05),
    ];
    const { setup, skipped } = suggestSetup({ joints, meshes: ['skin', 'eye.L', 'eye.R', 'teeth.upper', 'teeth.lower'] });
    const byId = Object.fromEntries(setup.canvases.map((c) => [c.id, c]));
    expect(byId.browR.jointNames).toEqual(['brow.T.R.002', 'brow.T.R.001']);
    expect(byId.browL.jointNames).toEqual(['brow.T.L.001', 'brow.T.L.002']);
    expect(byId.upperLidR.jointNames).toEqual(['lid.T.R']);
    expect(byId.lowerLidL.jointNames).toEqual(['lid.B.L']);
    expect(byId.upperLip.jointNames).toEqual(['lips.R', 'lip.T.R', 'lip.T.L', 'lips.L']);
    expect(byId.lowerLip.jointNames).toEqual(['lip.B.R', 'lip.B.L']);
    expect(byId.nose.jointNames).toEqual(['nose']);
    expect(byId.jaw.jointNames).toEqual(['chin']);
    expect(byId.upperLidL.colliders).toEqual(['eye.L']);
    expect(byId.upperLidL.slideGap, 'a closing lid rides over the eyeball').toBeGreaterThan(0);
    expect(byId.lowerLidL.slideGap).toBeUndefined();
    expect(byId.upperLip.colliders).toEqual(['teeth.upper', 'teeth.lower']);
    expect(byId.upperLip.selfCollision).toBe(true);
    expect(byId.browR.mirror).toBe('browL');
    expect(skipped.map((s) => s.joint).sort()).toEqual(['eye.L', 'tongue']);
    // no two canvases overlap on the drawing window (a stroke must land on one canvas)
    for (const a of setup.canvases) {
      expect(a.x >= 0 && a.y >= 0 && a.x + a.width <= setup.drawingWindow.width && a.y + a.height <= setup.drawingWindow.height).toBe(true);
      for (const b of setup.canvases) {
        if (a === b) continue;
        const apart = a.x + a.width <= b.x || b.x + b.width <= a.x || a.y + a.height <= b.y || b.y + b.height <= a.y;
        expect(apart, `${a.id} overlaps ${b.id}`).toBe(true);
      }
    }
    // valid for the parser, with the model's joints
    expect(parseSetup(serializeSetup(setup), { jointNames: joints.map((k) => k.name) })).toEqual(setup);
  });

  it('Daz Genesis and Auto-Rig Pro face names land on the same canvases as Rigify\'s, mirrors and eyes included', () => {
    const rigify = ['brow.T.R.001', 'brow.T.R.002', 'brow.T.L.001', 'brow.T.L.002', 'lid.T.R', 'lid.B.R', 'lid.T.L', 'lid.B.L', 'nose', 'cheek.T.R', 'cheek.T.L', 'lips.R', 'lip.T.R', 'lip.T.L', 'lips.L', 'lip.B.R', 'lip.B.L', 'chin', 'eye.L', 'eye.R'];
    const at: Record<string, [number, number, number]> = {
      'brow.T.R.001': [-0.03, 0.2, 0.1], 'brow.T.R.002': [-0.05, 0.2, 0.1], 'brow.T.L.001': [0.03, 0.2, 0.1], 'brow.T.L.002': [0.05, 0.2, 0.1],
      'lid.T.R': [-0.04, 0.17, 0.1], 'lid.B.R': [-0.04, 0.16, 0.1], 'lid.T.L': [0.04, 0.17, 0.1], 'lid.B.L': [0.04, 0.16, 0.1],
      nose: [0, 0.13, 0.12], 'cheek.T.R': [-0.05, 0.12, 0.1], 'cheek.T.L': [0.05, 0.12, 0.1],
      'lips.R': [-0.025, 0.07, 0.1], 'lip.T.R': [-0.01, 0.075, 0.1], 'lip.T.L': [0.01, 0.075, 0.1], 'lips.L': [0.025, 0.07, 0.1],
      'lip.B.R': [-0.01, 0.065, 0.1], 'lip.B.L': [0.01, 0.065, 0.1], chin: [0, 0.03, 0.1], 'eye.L': [0.04, 0.165, 0.08], 'eye.R': [-0.04, 0.165, 0.08],
    };
    const daz = ['rBrowInner', 'rBrowOuter', 'lBrowInner', 'lBrowOuter', 'rEyelidUpper', 'rEyelidLower', 'lEyelidUpper', 'lEyelidLower', 'Nose', 'rCheekUpper', 'lCheekUpper',
      'rLipCorner', 'rLipUpperInner', 'lLipUpperInner', 'lLipCorner', 'rLipLowerInner', 'lLipLowerInner', 'Chin', 'lEye', 'rEye'];
    const arp = ['c_eyebrow_01.r', 'c_eyebrow_02.r', 'c_eyebrow_01.l', 'c_eyebrow_02.l', 'c_eyelid_top.r', 'c_eyelid_bot.r', 'c_eyelid_top.l', 'c_eyelid_bot.l', 'c_nose_01.x', 'c_cheek_inflate.r', 'c_cheek_inflate.l',
      'c_lips_smile.r', 'c_lips_top.r', 'c_lips_top.l', 'c_lips_smile.l', 'c_lips_bot.r', 'c_lips_bot.l', 'c_chin_01.x', 'c_eye.l', 'c_eye.r'];
    const canvasesOf = (names: string[]) => {
      const { setup } = suggestSetup({ joints: [j('head', 0, 0.1, 0, null), ...names.map((n, i) => j(n, ...at[rigify[i]]))], meshes: ['skin', 'eye.L', 'eye.R'] });
      const back = new Map(names.map((n, i) => [n, rigify[i]]));
      return { canvases: setup.canvases.map((c) => ({ id: c.id, joints: c.jointNames.map((n) => back.get(n)), mirror: c.mirror })), eyes: setup.eyes && [back.get(setup.eyes.left), back.get(setup.eyes.right)] };
    };
    const want = canvasesOf(rigify);
    expect(want.eyes).toEqual(['eye.L', 'eye.R']);
    expect(canvasesOf(daz)).toEqual(want);
    expect(canvasesOf(arp)).toEqual(want);
  });

  it('unknown names under the head go by position (bands chin → brow, side by X)', () => {
    const joints = [
      j('Head', 0, 0.1, 0, null),
      j('f_01', -0.04, 0.2, 0.1, 'Head'), j('f_02', 0.04, 0.2, 0.1, 'Head'), // brows
      j('f_03', 0, 0.12, 0.1, 'Head'), // nose
      j('f_04', -0.02, 0.07, 0.1, 'Head'), j('f_05', 0.02, 0.07, 0.1, 'Head'), j('f_06', 0, 0.076, 0.1, 'Head'), // upper lip row
      j('f_07', 0, 0.06, 0.1, 'f_06'), // below the corners: lower lip (a grandchild of the head)
      j('f_08', 0, 0.0, 0.1, 'Head'), // chin
      j('Spine', 0, -0.2, 0, null), // not under the head
    ];
    const { setup, assigned } = suggestSetup({ joints });
    const region = Object.fromEntries(assigned.map((a) => [a.joint, a.region]));
    expect(region).toMatchObject({ f_01: 'browR', f_02: 'browL', f_03: 'nose', f_07: 'lowerLip', f_08: 'jaw' });
    expect(assigned.every((a) => a.by === 'position')).toBe(true);
    expect(region.Spine).toBeUndefined();
    expect(setup.canvases.length).toBeGreaterThanOrEqual(5);
  });

  it('no joint named head (Blender\'s generic "Bone.NNN"): the joint most joints hang from is the head, and says so; hands of five fingers are not', () => {
    const named = (n: number) => `Bone.${String(n).padStart(3, '0')}`;
    const joints = [
      j(named(0), 0, 0, 0, null), j(named(1), 0, -0.4, 0, named(0)), // spine, hips
      j(named(2), 0, 0.1, 0, named(0)), // the head
      j(named(3), -0.04, 0.2, 0.1, named(2)), j(named(4), 0.04, 0.2, 0.1, named(2)), // brows
      j(named(5), 0, 0.12, 0.1, named(2)), // nose
      j(named(6), -0.02, 0.07, 0.1, named(2)), j(named(7), 0.02, 0.07, 0.1, named(2)), j(named(8), 0, 0.076, 0.1, named(2)),
      j(named(9), 0, 0.0, 0.1, named(2)), // chin
      j(named(10), 0.3, -0.3, 0, named(0)), // a hand with five fingers, lower down
      ...[11, 12, 13, 14, 15].map((n) => j(named(n), 0.3 + 0.01 * n, -0.35, 0, named(10))),
    ];
    const s = suggestSetup({ joints });
    const region = Object.fromEntries(s.assigned.map((a) => [a.joint, a.region]));
    expect(region).toMatchObject({ [named(3)]: 'browR', [named(4)]: 'browL', [named(5)]: 'nose', [named(9)]: 'jaw' });
    expect(Object.keys(region).some((n) => +n.slice(5) >= 10)).toBe(false); // nothing of the hand
    expect(s.notes[0]).toBe('no joint is named "head": "Bone.002", the joint with the most joints hanging from it (7), is taken for the head, and the joints under it for the face');
    // five joints under one joint is a hand or a foot, not a face: still refused
    const hands = joints.filter((k) => !['3', '4'].includes(k.name.slice(-1)) || +k.name.slice(5) >= 10);
    expect(() => suggestSetup({ joints: hands })).toThrow(/no usable facial joints/);
  });

  it('unnamed joints that move no skin (helpers, the roots of chains) are skipped when the weights are known', () => {
    const joints = [
      j('Head', 0, 0.1, 0, null),
      j('f_01', -0.04, 0.2, 0.1, 'Head'), j('f_02', 0.04, 0.2, 0.1, 'Head'), j('f_03', 0, 0.12, 0.1, 'Head'),
      j('f_04', -0.02, 0.07, 0.1, 'Head'), j('f_05', 0.02, 0.07, 0.1, 'Head'), j('f_06', 0, 0.076, 0.1, 'Head'),
      j('chain_root', 0.01, 0.09, 0.1, 'Head'), j('f_08', 0, 0.0, 0.1, 'Head'),
    ];
    const weights = Object.fromEntries(joints.map((k) => [k.name, k.name === 'chain_root' || k.name === 'Head' ? 0 : 12]));
    const s = suggestSetup({ joints, skins: [{ name: 'skin', triangles: 1000, weights }] });
    expect(s.skipped).toContainEqual({ joint: 'chain_root', reason: 'moves no vertex of the skin (a helper, or the root of a chain)' });
    expect(s.assigned.map((a) => a.joint)).not.toContain('chain_root');
    expect(suggestSetup({ joints }).assigned.map((a) => a.joint)).toContain('chain_root'); // weights unknown: kept
  });

  it('skips coincident joints and joints sharing X on one canvas, saying why', () => {
    const joints = [j('head', 0, 0, 0, null), j('lip.T.L', 0.01, 0.07), j('lipUpper.L', 0.01, 0.07), j('mouth_a', 0, 0.07), j('mouth_b', 0.0001, 0.0705), j('lips.L', 0.03, 0.069)];
    const { skipped } = suggestSetup({ joints });
    expect(skipped.find((s) => s.joint === 'lipUpper.L')?.reason).toMatch(/same position as "lip\.T\.L"/);
    expect(skipped.find((s) => s.joint === 'mouth_b')?.reason).toMatch(/same X as "mouth_a"/);
  });

  it('proposes a limit and a least d for every canvas in proportion to the face: the same rig twice the size, twice the bounds', () => {
    const joints = [
      j('head', 0, 0.1, 0, null), j('brow.T.R', -0.04, 0.2), j('brow.T.L', 0.04, 0.2), j('lid.T.R', -0.04, 0.17), j('lid.B.R', -0.04, 0.16),
      j('nose', 0, 0.13), j('lips.R', -0.025, 0.07), j('lip.T', 0, 0.075), j('lips.L', 0.025, 0.07), j('lip.B', 0, 0.065), j('chin', 0, 0.03),
    ];
    const small = suggestSetup({ joints });
    const big = suggestSetup({ joints: joints.map((k) => ({ ...k, position: k.position.map((v) => 2 * v) as [number, number, number] })) });
    expect(big.faceSize).toBeCloseTo(2 * small.faceSize, 12);
    expect(small.faceSize).toBeCloseTo(0.17, 12); // chin 0.03 → brows 0.2
    const lip = small.setup.canvases.find((c) => c.id === 'upperLip')!.limit!;
    // the bundled setup's upper-lip box (±17 mm, −8 … +20 mm) on its 0.1159 m face, here on a 0.17 m one
    expect(lip.x).toEqual([-0.0249, 0.0249]);
    expect(lip.y).toEqual([-0.0117, 0.0293]);
    expect([lip.soft, lip.spacing]).toEqual([0.25, 0.12]);
    expect(small.setup.canvases.find((c) => c.id === 'upperLidR')!.limit!.spacing).toBe(0);
    for (const c of small.setup.canvases) {
      const b = big.setup.canvases.find((k) => k.id === c.id)!.limit!;
      for (const axis of ['x', 'y'] as const) for (const i of [0, 1]) expect(b[axis]![i] / (2 * c.limit![axis]![i])).toBeCloseTo(1, 2); // (3 significant digits)
      expect(c.limit!.x![0]).toBeLessThan(0);
      expect(c.limit!.y![1]).toBeGreaterThan(0);
    }
    // d: at least the bundled setup's for the region on this face — a one-joint jaw opens the
    // mouth (20 mm on Ava's 0.1159 m face), an upper lid reaches the lower lid it stops at ...
    const byId = Object.fromEntries(small.setup.canvases.map((c) => [c.id, c]));
    expect(byId.jaw.dy).toBeCloseTo((0.02 * 0.17) / 0.1159, 4);
    expect(byId.upperLidR.stopAt).toBe('lowerLidR');
    expect(byId.upperLidR.dy).toBeCloseTo((0.03 * 0.17) / 0.1159, 4);
    expect(byId.lowerLip.dx).toBeCloseTo((0.01 * 0.17) / 0.1159, 4); // one joint: no spread
    expect(byId.upperLip.dx).toBeCloseTo(0.3 * 0.05, 6); // 0.3 · the 50 mm mouth, more than the floor
    // ... but with no lower lid to stop it, an upper lid's window is about an eye's opening (7.5 % of the face)
    const noLower = suggestSetup({ joints: joints.filter((k) => k.name !== 'lid.B.R') }).setup.canvases.find((c) => c.id === 'upperLidR')!;
    expect(noLower.stopAt).toBeUndefined();
    expect(noLower.dy).toBeCloseTo(0.075 * 0.17, 4);
    // and it survives the XML
    expect(parseSetup(serializeSetup(small.setup)).canvases.map((c) => c.limit)).toEqual(small.setup.canvases.map((c) => c.limit));
  });

  it('two joints of one name: the name is listed once (the setup reads back), the first is kept, and the proposal says so', () => {
    const joints = [
      j('head', 0, 0.1, 0, null),
      j('lips.R', -0.025, 0.07), j('lip.T.R', -0.01, 0.075), j('lip.T.L', 0.01, 0.075), j('lips.L', 0.025, 0.07),
      j('lip.T.L', 0.012, 0.09), // a renamed copy, elsewhere
      j('lip.B.R', -0.01, 0.065), j('lip.B.L', 0.01, 0.065),
    ];
    const { setup, duplicates, notes, assigned } = suggestSetup({ joints });
    const upper = setup.canvases.find((c) => c.id === 'upperLip')!;
    expect(upper.jointNames).toEqual(['lips.R', 'lip.T.R', 'lip.T.L', 'lips.L']);
    expect(assigned.filter((a) => a.joint === 'lip.T.L')).toHaveLength(1);
    expect(duplicates).toEqual([{ joint: 'lip.T.L', count: 2 }]);
    expect(notes.join(' ')).toMatch(/2 nodes of the rig are named "lip\.T\.L".*only the first is posed/);
    expect(parseSetup(serializeSetup(setup), { jointNames: joints.map((k) => k.name) }).canvases.find((c) => c.id === 'upperLip')!.jointNames).toEqual(upper.jointNames);
  });

  it('unnamed joints near an eyeball are its lids (upper above its centre, lower below) even where the height bands say brow, and the ones above it further out are brows', () => {
    // big, high eyes (a cartoon): the lids sit in the brow band (v > 0.82, chin 0 → brows 0.2)
    const eyeR = { centre: [-0.04, 0.17, 0.085], r: 0.014 };
    const box = (c: number[], r: number) => ({ min: [c[0] - r, c[1] - r, c[2] - r] as [number, number, number], max: [c[0] + r, c[1] + r, c[2] + r] as [number, number, number] });
    const joints = [
      j('Head', 0, 0.1, 0, null),
      j('bone_01', -0.04, 0.2, 0.1, 'Head'), j('bone_02', 0.04, 0.2, 0.1, 'Head'), // brows
      j('bone_03', -0.04, 0.186, 0.092, 'Head'), j('bone_04', 0.04, 0.186, 0.092, 'Head'), // upper lids
      j('bone_05', -0.04, 0.155, 0.092, 'Head'), j('bone_06', 0.04, 0.155, 0.092, 'Head'), // lower lids
      j('bone_07', 0, 0.12, 0.12, 'Head'), // nose
      j('bone_08', -0.02, 0.07, 0.1, 'Head'), j('bone_09', 0.02, 0.07, 0.1, 'Head'), j('bone_10', 0, 0, 0.1, 'Head'), // mouth, chin
    ];
    const meshBounds = { 'Eye_R': box(eyeR.centre, eyeR.r), 'Eye_L': box([0.04, 0.17, 0.085], eyeR.r) };
    const { assigned, notes } = suggestSetup({ joints, meshes: ['Body', 'Eye_R', 'Eye_L'], meshBounds });
    const region = Object.fromEntries(assigned.map((a) => [a.joint, a.region]));
    expect(region).toMatchObject({
      bone_01: 'browR', bone_02: 'browL', bone_03: 'upperLidR', bone_04: 'upperLidL', bone_05: 'lowerLidR', bone_06: 'lowerLidL', bone_07: 'nose',
    });
    // without the eyes the bands alone put those lids in the brows
    const blind = suggestSetup({ joints });
    expect(blind.assigned.find((a) => a.joint === 'bone_05')?.region, 'a lower lid taken for an upper one').toBe('upperLidR');
    expect(blind.skipped.find((s) => s.joint === 'bone_03')?.reason, 'put on the brow beside bone_01').toMatch(/same X as "bone_01"/);
    // one mesh holding both eyes (twice as wide as high) places both
    const both = { Eyes: { min: [-0.054, 0.156, 0.071] as [number, number, number], max: [0.054, 0.184, 0.099] as [number, number, number] } };
    const one = Object.fromEntries(suggestSetup({ joints, meshes: ['Body', 'Eyes'], meshBounds: both }).assigned.map((a) => [a.joint, a.region]));
    expect(one).toMatchObject({ bone_03: 'upperLidR', bone_04: 'upperLidL', bone_05: 'lowerLidR', bone_06: 'lowerLidL', bone_01: 'browR' });
    expect(notes.join(' ')).toMatch(new RegExp(`${assigned.length} joints were assigned by position \\("bone_01", .*review the canvases`));
    expect(assigned.length).toBeGreaterThanOrEqual(9);
  });

  it('the skin: of two skinned meshes, the one the facial joints move is named in the setup when it is not the largest', () => {
    const joints = [j('head', 0, 0.1, 0, null), j('lips.R', -0.025, 0.07), j('lip.T.R', -0.01, 0.075), j('lip.T.L', 0.01, 0.075), j('lips.L', 0.025, 0.07), j('spine', 0, -0.3, 0, null)];
    const skins: { name: string; triangles: number; weights: Record<string, number> }[] = [
      { name: 'Body', triangles: 20000, weights: { spine: 9000, head: 400, 'lip.T.L': 2 } },
      { name: 'Head', triangles: 6000, weights: { head: 3000, 'lips.R': 40, 'lip.T.R': 35, 'lip.T.L': 35, 'lips.L': 40 } },
    ];
    const two = suggestSetup({ joints, meshes: ['Body', 'Head'], skins });
    expect(two.setup.skinMesh).toBe('Head');
    expect(two.notes.join(' ')).toMatch(/the skin is "Head", the mesh the facial joints move, not "Body", the largest/);
    expect(parseSetup(serializeSetup(two.setup)).skinMesh).toBe('Head');
    // a tongue moved wholly by one of them is not the face
    const tongue = suggestSetup({ joints, meshes: ['Body', 'Tongue'], skins: [{ ...skins[1], name: 'Skin', triangles: 9000 }, { name: 'Tongue', triangles: 7000, weights: { 'lips.L': 3500 } }] });
    expect(tongue.setup.skinMesh).toBeNull();
    // the largest is the one they move: nothing named (app and CLI take it anyway)
    const one = suggestSetup({ joints, meshes: ['Body', 'Head'], skins: [{ ...skins[0], weights: { 'lips.R': 400, 'lip.T.R': 400, 'lip.T.L': 400, 'lips.L': 400 } }, skins[1]] });
    expect(one.setup.skinMesh).toBeNull();
    expect(suggestSetup({ joints, skins: [skins[0]] }).setup.skinMesh).toBeNull();
  });

  it('a body rig without facial joints is refused with a clear message', () => {
    const body = [j('Hips', 0, 1, 0, null), j('Spine', 0, 1.2, 0, 'Hips'), j('Head', 0, 1.6, 0, 'Spine'), j('HeadTop_End', 0, 1.8, 0, 'Head')];
    expect(() => suggestSetup({ joints: body })).toThrow(SketchExpressError);
    expect(() => suggestSetup({ joints: body })).toThrow(/no usable facial joints/);
  });
});
