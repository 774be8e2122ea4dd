import { describe, expect, it } from 'vitest';
import fc from 'fast-check';
import {
  computeDeformationWindow,
  createBruteForceSurface,
  createSolver,
  isStrokeAllowedAfterCollision,
  mapToWindow,
  parsePose,
  parseSetup,
  poseD,
  resolveCollision,
  serializePose,
  solvePose,
  SketchExpressError,
  startsInside,
} from '../src/index.ts';
import { sphereMesh } from './sphere-mesh.ts';

const R = 0.1;
const head = sphereMesh(R);
const skin = createBruteForceSurface(head.positions, head.index, head.normals);
const onSphere = (x: number, y: number, depth = 0): [number, number, number] => {
  const z = Math.sqrt(R * R - x * x - y * y);
  const l = Math.hypot(x, y, z);
  return [(x / l) * (R + depth), (y / l) * (R + depth), (z / l) * (R + depth)];
};

const SETUP = parseSetup(`<sketchExpressSetup version="1">
  <canvas id="mouth" width="400" height="200" dx="0.01" dy="0.01" z="tangent"><joint name="a"/><joint name="b"/><joint name="c"/></canvas>
  <canvas id="deep" width="100" height="100" dx="0.01" dy="0.01" z="tangent"><joint name="inside"/></canvas>
  <canvas id="nose" width="100" height="100" dx="0.01" dy="0.01" z="normal"><joint name="tip"/></canvas>
  <canvas id="flat" width="100" height="100" dx="0.01" dy="0.01" z="none"><joint name="f"/></canvas>
</sketchExpressSetup>`);
const REST = {
  a: onSphere(-0.03, -0.02),
  b: onSphere(0, -0.025),
  c: onSphere(0.03, -0.02),
  inside: onSphere(0.02, 0.03, -0.007), // 7 mm under the skin, like a real jaw joint
  tip: onSphere(0, 0.005),
  f: onSphere(-0.04, 0.04),
};

describe('Stage 1: mapToWindow', () => {
  it('maps canvas corners onto the window with y flipped and d applied', () => {
    const w = computeDeformationWindow([-1, 0, 5, 1, 2, 5], 0.5, 0.25);
    expect(w).toEqual({ min: [-1.5, -0.25], max: [1.5, 2.25] });
    const out = new Float64Array(6);
    mapToWindow([0, 0, 400, 200, 100, 50], 400, 200, w, out);
    expect(Array.from(out)).toEqual([-1.5, 2.25, 1.5, -0.25, -0.75, 1.625]);
  });
  it('d = 0 gives the joints bounding box; negative d is refused', () => {
    expect(computeDeformationWindow([0, 0, 0, 2, 3, 0], 0, 0)).toEqual({ min: [0, 0], max: [2, 3] });
    expect(() => computeDeformationWindow([0, 0, 0], -1, 0)).toThrow(SketchExpressError);
  });
});

describe('createSolver on a sphere head', () => {
  it('neutral edit points give the neutral face within 0.1 mm, for every mode and a joint 7 mm inside', () => {
    const solver = createSolver({ setup: SETUP, restJoints: REST, skin });
    for (const c of SETUP.canvases) solver.setEditPoints(c.id, solver.neutralEditPoints(c.id));
    solver.solve();
    for (let i = 0; i < solver.jointNames.length * 3; i++) {
      expect(Math.abs(solver.positions[i] - solver.restPositions[i])).toBeLessThan(1e-4);
    }
  });

  it('Z-tangent keeps moved joints on the skin (and the inside joint at its depth)', () => {
    const solver = createSolver({ setup: SETUP, restJoints: REST, skin });
    solver.setStroke('mouth', [0, 0, 200, 150, 400, 0]);
    solver.setStroke('deep', [0, 100, 100, 0]);
    solver.solve();
    for (const name of ['a', 'b', 'c']) {
      const p = solver.getJointPosition(name);
      expect(Math.abs(Math.hypot(...p) - R)).toBeLessThan(2e-4); // tessellation error of the sphere
    }
    const inside = solver.getJointPosition('inside');
    expect(Math.abs(Math.hypot(...inside) - (R - 0.007))).toBeLessThan(3e-4);
    // the corners rose: canvas y 0 is the window top
    expect(solver.getJointPosition('a')[1]).toBeGreaterThan(REST.a[1]);
  });

  it('Z-normal moves only along the rest normal, by the stroke height change; none keeps rest z', () => {
    const solver = createSolver({ setup: SETUP, restJoints: REST, skin });
    const neutral = solver.neutralEditPoints('nose');
    solver.setEditPoints('nose', [neutral[0], neutral[1] - 50]); // 50 px up of a 100 px canvas
    const w = solver.window('nose');
    const expected = ((w.max[1] - w.min[1]) * 50) / 100;
    const nf = solver.neutralEditPoints('flat');
    solver.setEditPoints('flat', [nf[0] + 10, nf[1]]);
    solver.solve();
    const tip = solver.getJointPosition('tip');
    const n = REST.tip.map((v) => v / R);
    const moved = tip.map((v, k) => v - REST.tip[k]);
    expect(Math.hypot(...moved)).toBeCloseTo(expected, 4);
    // parallel to n
    expect(moved[0] * n[0] + moved[1] * n[1] + moved[2] * n[2]).toBeCloseTo(expected, 4);
    const f = solver.getJointPosition('f');
    expect(f[2]).toBe(REST.f[2]);
    expect(f[0]).toBeGreaterThan(REST.f[0]);
  });

  it('a ray that misses (stroke beyond the silhouette) falls back to a finite position', () => {
    const setup = parseSetup(`<sketchExpressSetup version="1"><canvas id="edge" width="100" height="100" dx="0.2" dy="0.2"><joint name="e"/></canvas></sketchExpressSetup>`);
    const solver = createSolver({ setup, restJoints: { e: onSphere(0.09, 0) }, skin });
    solver.setEditPoints('edge', [100, 50]);
    solver.solve();
    expect(solver.positions.every(Number.isFinite)).toBe(true);
  });

  it('missing joints are listed by name', () => {
    expect(() => createSolver({ setup: SETUP, restJoints: { a: REST.a }, skin })).toThrow(
      /lacks 5 joints the setup needs: "b", "c", "inside", "tip", "f"/,
    );
  });

  it('pose round trip: getPose → JSON → parsePose → loadPose solves the same', () => {
    const s1 = createSolver({ setup: SETUP, restJoints: REST, skin });
    s1.setStroke('mouth', [10, 20, 200, 180, 390, 30]);
    s1.setCanvasOptions('mouth', { dx: 0.02 });
    s1.solve();
    const pose = parsePose(serializePose(s1.getPose('smile')), 'smile.json');
    expect(pose.name).toBe('smile');
    expect(pose.canvases.mouth.d).toEqual([0.02, 0.01]);
    const posed = solvePose({ setup: SETUP, restJoints: REST, skin }, pose);
    for (const name of ['a', 'b', 'c']) {
      const p = s1.getJointPosition(name);
      posed[name].forEach((v, k) => expect(v).toBeCloseTo(p[k], 12));
    }
  });

  it('retargeting: the same pose on a bigger head scales with its own window', () => {
    const big = sphereMesh(2 * R);
    const bigSkin = createBruteForceSurface(big.positions, big.index, big.normals);
    const bigRest = Object.fromEntries(Object.entries(REST).map(([k, v]) => [k, v.map((x) => 2 * x)]));
    const small = createSolver({ setup: SETUP, restJoints: REST, skin });
    small.setStroke('mouth', [0, 0, 200, 150, 400, 0]);
    small.solve();
    const pose = small.getPose();
    // Doubled d keeps the windows similar, so the result doubles too.
    for (const c of Object.values(pose.canvases)) c.d = [c.d[0] * 2, c.d[1] * 2];
    const posed = solvePose({ setup: SETUP, restJoints: bigRest, skin: bigSkin }, pose);
    const a = small.getJointPosition('a');
    posed.a.forEach((v, k) => expect(v).toBeCloseTo(2 * a[k], 3));
  });

  it("retargeting to a head of another scale with its own setup: d keeps its proportion to the setup's d (setupD)", () => {
    const big = sphereMesh(2 * R);
    const bigSkin = createBruteForceSurface(big.positions, big.index, big.normals);
    const bigRest = Object.fromEntries(Object.entries(REST).map(([k, v]) => [k, v.map((x) => 2 * x)]));
    // The big head's setup: every d doubled, as the wizard or a hand-made setup would size it.
    const bigSetup = { ...SETUP, canvases: SETUP.canvases.map((c) => ({ ...c, dx: 2 * c.dx, dy: 2 * c.dy })) };
    const small = createSolver({ setup: SETUP, restJoints: REST, skin });
    small.setStroke('mouth', [0, 0, 200, 150, 400, 0]);
    small.setCanvasOptions('mouth', { dx: 0.015 }); // the user widened x on the small head
    small.solve();
    const pose = parsePose(serializePose(small.getPose('wide')), 'wide.json');
    expect(pose.canvases.mouth.setupD).toEqual([0.01, 0.01]);
    const [dx, dy] = poseD(pose.canvases.mouth, bigSetup.canvases[0]);
    expect(dx).toBeCloseTo(0.03, 15);
    expect(dy).toBeCloseTo(0.02, 15);
    const posed = solvePose({ setup: bigSetup, restJoints: bigRest, skin: bigSkin }, pose);
    for (const name of ['a', 'b', 'c']) {
      const p = small.getJointPosition(name);
      posed[name].forEach((v, k) => expect(v).toBeCloseTo(2 * p[k], 3));
    }
    // A pose file of an earlier version (no setupD) keeps its d as it is: not the big head's size.
    const old: typeof pose = JSON.parse(JSON.stringify(pose));
    delete old.canvases.mouth.setupD;
    expect(poseD(old.canvases.mouth, bigSetup.canvases[0])).toEqual([0.015, 0.01]);
    const asIs = solvePose({ setup: bigSetup, restJoints: bigRest, skin: bigSkin }, old);
    expect(Math.abs(asIs.a[0] - 2 * small.getJointPosition('a')[0])).toBeGreaterThan(1e-3);
    // The same setup: the ratio is 1, the pose solves exactly as drawn.
    const same = solvePose({ setup: SETUP, restJoints: REST, skin }, pose);
    same.c.forEach((v, k) => expect(v).toBeCloseTo(small.getJointPosition('c')[k], 12));
  });

  it('JSON that is no pose at all is said to be none, with its fields', () => {
    expect(() => parsePose('{"hello": "world"}', 'hello.json')).toThrow('hello.json: this JSON is not a Sketch Express pose (it has none of "format": "sketch-express-pose", "version" and "canvases"; its fields: "hello")');
    expect(() => parsePose('{"version": 2, "canvases": {}}', 'v2.json')).toThrow('v2.json: unsupported pose version 2, expected 1');
  });

  it('a bad setupD is refused with the field named', () => {
    const bad = { version: 1, canvases: { mouth: { editPoints: [[0, 0], [0.5, 0.5], [1, 0]], d: [0.01, 0.01], setupD: [0.01, -1], z: 'none' } } };
    expect(() => parsePose(JSON.stringify(bad), 'bad.json')).toThrow(/bad\.json.*canvases\.mouth\.setupD is \[0\.01,-1\], expected \[dx, dy\]/);
  });

  it('pose with a canvas the setup lacks, or a wrong edit point count, is refused', () => {
    const solver = createSolver({ setup: SETUP, restJoints: REST, skin });
    expect(() => solver.loadPose({ format: 'sketch-express-pose', version: 1, name: '', canvases: { brow: { editPoints: [[0, 0]], d: [0, 0], z: 'none' } } })).toThrow(/canvases this setup lacks: "brow"/);
    expect(() => solver.loadPose({ format: 'sketch-express-pose', version: 1, name: '', canvases: { mouth: { editPoints: [[0, 0]], d: [0, 0], z: 'none' } } })).toThrow(/1 edit points; this setup's canvas has 3 joints/);
  });

  it('a pose canvas that drove other joints (another rig, same count) is refused unless transferred; its own joints load', () => {
    const solver = createSolver({ setup: SETUP, restJoints: REST, skin });
    const mouth = (joints: string[]) => ({ format: 'sketch-express-pose' as const, version: 1 as const, name: '', canvases: { mouth: { editPoints: [[0, 0.2], [0.5, 0.5], [1, 0.2]] as [number, number][], d: [0.01, 0.01] as [number, number], z: 'none' as const, neutral: [[0, 0.5], [0.5, 0.5], [1, 0.5]] as [number, number][], joints } } });
    expect(() => solver.loadPose(mouth(['lip.R', 'lip', 'lip.L']))).toThrow(/pose canvas "mouth" drove the joints "lip\.R", "lip", "lip\.L"; this setup's canvas has "a", "b", "c", so the pose was made on another rig/);
    expect(solver.getEditPoints('mouth'), 'nothing changed').toBeNull();
    solver.loadPose(mouth(['lip.R', 'lip', 'lip.L']), { transfer: true });
    solver.loadPose(mouth(['a', 'b', 'c']));
    expect(solver.getEditPoints('mouth')![1]).toBeCloseTo(0.2 * 200, 9);
  });

  it('edit points far off the canvas are held a canvas\'s size beyond it, absurd d is held (controls) or refused (a pose), never thrown on late', () => {
    const solver = createSolver({ setup: SETUP, restJoints: REST, skin });
    const pose = (editPoints: [number, number][], d: [number, number] = [0.01, 0.01]) => ({ format: 'sketch-express-pose' as const, version: 1 as const, name: '', canvases: { mouth: { editPoints, d, z: 'none' as const } } });
    // a canvas's size beyond each edge is taken as it is (-1…2 normalised: a drawing dragged past the box)
    solver.loadPose(pose([[-1, 2], [0.5, 0.5], [2, -1]]));
    solver.solve();
    const edge = solver.positions.slice();
    // farther is held there: the same face
    solver.loadPose(pose([[-5, 9], [0.5, 0.5], [7, -3]]));
    solver.solve();
    expect(solver.positions).toEqual(edge);
    expect(solver.getEditPoints('mouth')).toEqual(Float64Array.of(-400, 400, 200, 100, 800, -200));
    solver.setEditPoints('mouth', Float64Array.of(-1e9, 1e9, 200, 100, 1e9, -1e9));
    solver.solve();
    expect(solver.positions).toEqual(edge);
    // non-finite is refused, naming the point; a refused pose changes nothing
    solver.loadPose(pose([[0.1, 0.5], [0.5, 0.7], [0.9, 0.5]]));
    solver.solve();
    const before = solver.positions.slice();
    expect(() => solver.loadPose(pose([[0.1, 0.5], [1e308, 0.5], [0.9, 0.5]]))).toThrow(/canvas "mouth": edit point 1 is not finite/);
    expect(() => solver.loadPose(pose([[0.1, 0.5], [0.5, 0.7], [0.9, 0.5]], [1e300, 1e300]))).toThrow(/pose canvas "mouth": d \(1e\+300, 1e\+300\) is over 1000 times/);
    solver.solve();
    expect(solver.positions).toEqual(before);
    // a control's d is held at the bound
    solver.setCanvasOptions('mouth', { dx: 1e9 });
    expect(solver.getCanvasOptions('mouth').dx).toBeCloseTo(1000 * Math.max(solver.faceSize, 0.01), 9);
  });

  it('parsePose refuses edit points outside -1…2, naming the point', () => {
    const file = (editPoints: unknown) => ({ version: 1, canvases: { mouth: { editPoints, d: [0.01, 0.01], z: 'none' } } });
    expect(() => parsePose(file([[0.5, -3], [0.5, 0.5]]), 'p.json')).toThrow(/p\.json: canvases\.mouth\.editPoints\[0\] is \[0\.5,-3\], outside the canvas by more than its size; expected u and v in -1…2/);
    expect(() => parsePose(file([[-1, 2], [0.5, 0.5]]), 'p.json')).not.toThrow();
  });

  it('parsePose names an empty file, and an animation given as a pose', () => {
    expect(() => parsePose('', 'p.json')).toThrow(/^p\.json: the file is empty; expected a JSON pose$/);
    expect(() => parsePose({ version: 1, fps: 30, keys: [] }, 'talk.json')).toThrow(/^talk\.json: this is an animation \(it has "keys", no "canvases"\), not a pose; expected "format": "sketch-express-pose" and "canvases"$/);
  });
});

describe('collisions', () => {
  const eye = sphereMesh(0.012, [0, 0, 0], 24, 48);
  const eyeSurface = createBruteForceSurface(eye.positions, eye.index, eye.normals);

  it('stops the joint at the collision distance before the collider', () => {
    const out = new Float64Array(3);
    const hit = resolveCollision([0, 0.05, 0], [0, -0.05, 0], [0, 0, 1], [eyeSurface], null, { distance: 0.002, height: 0 }, out);
    expect(hit).toBe(true);
    expect(out[1]).toBeCloseTo(0.012 + 0.002, 3);
  });

  it('invariant (seed 31337): a joint starting outside the collider never ends inside it', () => {
    fc.assert(
      fc.property(
        fc.tuple(fc.double({ min: -1, max: 1, noNaN: true }), fc.double({ min: -1, max: 1, noNaN: true }), fc.double({ min: -1, max: 1, noNaN: true })),
        fc.tuple(fc.double({ min: -0.05, max: 0.05, noNaN: true }), fc.double({ min: -0.05, max: 0.05, noNaN: true }), fc.double({ min: -0.05, max: 0.05, noNaN: true })),
        fc.double({ min: 0, max: 0.003, noNaN: true }),
        ([ux, uy, uz], to, distance) => {
          const l = Math.hypot(ux, uy, uz);
          fc.pre(l > 0.1);
          const from = [(ux / l) * 0.02, (uy / l) * 0.02, (uz / l) * 0.02]; // 8 mm outside the 12 mm eye
          const out = new Float64Array(3);
          resolveCollision(from, to, [ux / l, uy / l, uz / l], [eyeSurface], null, { distance, height: 0 }, out);
          // inside the tessellated sphere means below its inscribed radius (cos of half the segment angle)
          expect(Math.hypot(out[0], out[1], out[2])).toBeGreaterThan(0.012 * Math.cos(Math.PI / 24) - 1e-9);
        },
      ),
      { seed: 31337, numRuns: 300 },
    );
  });

  it("refuses a new stroke that points more than 90° away from the collision vector c = −s", () => {
    const s = [0, -1, 0]; // moved down into the eye
    expect(isStrokeAllowedAfterCollision(s, [0, 1, 0])).toBe(true); // back up
    expect(isStrokeAllowedAfterCollision(s, [1, 0.01, 0])).toBe(true); // 89.4° from c
    expect(isStrokeAllowedAfterCollision(s, [1, -0.01, 0])).toBe(false); // 90.6° from c
    expect(isStrokeAllowedAfterCollision(s, [0, -1, 0])).toBe(false);
  });

  it('the solver stops lid joints on an eyeball collider and flags them', () => {
    const setup = parseSetup(`<sketchExpressSetup version="1"><canvas id="lid" width="100" height="100" dx="0.001" dy="0.03" z="none" collisionDistance="0.001"><joint name="lid"/><collider mesh="eye"/></canvas></sketchExpressSetup>`);
    const solver = createSolver({ setup, restJoints: { lid: [0, 0.015, 0] }, skin, colliders: { eye: eyeSurface } });
    solver.setEditPoints('lid', [50, 100]); // pull down through the eye
    solver.solve();
    expect(solver.collided[0]).toBe(1);
    expect(solver.positions[1]).toBeCloseTo(0.013, 3);
    solver.setCanvasOptions('lid', { collisions: false });
    solver.solve();
    expect(solver.collided[0]).toBe(0);
    expect(solver.positions[1]).toBeLessThan(-0.01);
  });

  it('a joint inside a collider at rest (a lid bone at the eye centre) ignores it; its neighbour outside still stops', () => {
    expect(startsInside(eyeSurface, [0, 0, 0])).toBe(true);
    expect(startsInside(eyeSurface, [0, 0.011, 0])).toBe(true);
    expect(startsInside(eyeSurface, [0, 0.013, 0])).toBe(false);
    expect(startsInside(eyeSurface, [0.02, -0.03, 0.01])).toBe(false);
    const setup = parseSetup(`<sketchExpressSetup version="1"><canvas id="lid" width="100" height="100" dx="0.001" dy="0.03" z="none" collisionDistance="0.001">
      <joint name="pivot"/><joint name="lid"/><collider mesh="eye"/></canvas></sketchExpressSetup>`);
    const solver = createSolver({ setup, restJoints: { pivot: [-0.002, 0.002, 0], lid: [0.002, 0.015, 0] }, skin, colliders: { eye: eyeSurface } });
    expect(solver.warnings).toEqual([]);
    expect(solver.notes).toEqual(['canvas "lid": joint "pivot" sits inside collider mesh "eye" at rest, so it does not collide with it']);
    solver.setEditPoints('lid', [0, 100, 100, 100]); // both pulled down through the eye
    solver.solve();
    expect(Array.from(solver.collided)).toEqual([0, 1]);
    expect(solver.getJointPosition('pivot')[1]).toBeLessThan(-0.02); // moved as drawn, not thrown to the eye's surface
    expect(solver.getJointPosition('lid')[1]).toBeCloseTo(0.013, 3);
  });
});
