// The starter poses: expressions and mouth shapes sketched once on the default character, in
// terms of how far each edit point moves from its joint's rest position (metres, in the plane of
// the face). `u` runs over a canvas's edit points from -1 (its left edge) to +1 (its right edge);
// the face looks at the viewer, so an "R" canvas is on the viewer's left: browR's u = +1 is its
// inner end, browL's u = -1. Strokes made from these become pose files (build.js), solved on
// every character by the engine, like any drawing.
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { NodeIO } from '@gltf-transform/core';

const smileLips = {
  upperLip: (u) => [0.005 * u * Math.abs(u), 0.008 * u * u + 0.0008],
  lowerLip: (u) => [0.004 * u * Math.abs(u), 0.005 * u * u - 0.001],
  cheekL: () => [0.0015, 0.004], cheekR: () => [-0.0015, 0.004],
  lowerLidL: () => [0, 0.0015], lowerLidR: () => [0, 0.0015],
};
/** Inner end of a brow: browR's u = +1, browL's u = -1 (0 … 1 from outer to inner end). */
const innerR = (u) => (u + 1) / 2;
const innerL = (u) => (1 - u) / 2;
const bell = (u) => 1 - u * u;

/** Every starter pose: `name` is what the pose library shows, `group` where; `layer`: applied over the pose there is. */
export const POSES = {
  smile: { name: 'Smile', group: 'Expressions', canvases: smileLips },
  grin: {
    name: 'Grin', group: 'Expressions',
    canvases: {
      ...smileLips,
      upperLip: (u) => [0.006 * u * Math.abs(u), 0.008 * u * u + 0.0025],
      lowerLip: (u) => [0.005 * u * Math.abs(u), 0.007 * u * u - 0.004 * bell(u)],
      jaw: () => [0, -0.008],
    },
  },
  sad: {
    name: 'Sad', group: 'Expressions',
    canvases: {
      browR: (u) => [0.001 * innerR(u), 0.005 * innerR(u) ** 2 - 0.001],
      browL: (u) => [-0.001 * innerL(u), 0.005 * innerL(u) ** 2 - 0.001],
      upperLidR: () => [0, -0.0015], upperLidL: () => [0, -0.0015],
      // Corners down; the lower lip's ends follow the upper lip's curve where they are (its end
      // joints sit inside the corners), so the lips stay closed and no tooth shows on a wide mouth.
      upperLip: (u) => [-0.0008 * u, -0.005 * u * u],
      lowerLip: (u) => [-0.0007 * u, -0.0024 * u * u + 0.0012 * bell(u)],
      jaw: () => [0, 0.001],
    },
  },
  angry: {
    name: 'Angry', group: 'Expressions',
    canvases: {
      browR: (u) => [0.003 * innerR(u), -0.006 * innerR(u) - 0.001],
      browL: (u) => [-0.003 * innerL(u), -0.006 * innerL(u) - 0.001],
      upperLidR: () => [0, -0.002], upperLidL: () => [0, -0.002],
      lowerLidR: () => [0, 0.0015], lowerLidL: () => [0, 0.0015],
      nose: () => [0, 0.0015],
      upperLip: (u) => [-0.001 * u, 0.001 * bell(u) - 0.0025 * u * u],
      lowerLip: (u) => [-0.001 * u, 0.001 - 0.001 * u * u],
    },
  },
  surprise: {
    name: 'Surprise', group: 'Expressions',
    canvases: {
      browL: (u) => [0, 0.009 - 0.002 * u], browR: (u) => [0, 0.009 + 0.002 * u],
      upperLidL: () => [0, 0.003], upperLidR: () => [0, 0.003],
      jaw: () => [0, -0.015],
      lowerLip: (u) => [0, -0.004 * (1 - u * u)],
    },
  },
  fear: {
    name: 'Fear', group: 'Expressions',
    canvases: {
      browR: (u) => [0.002 * innerR(u), 0.004 + 0.004 * innerR(u)],
      browL: (u) => [-0.002 * innerL(u), 0.004 + 0.004 * innerL(u)],
      upperLidR: () => [0, 0.003], upperLidL: () => [0, 0.003],
      upperLip: (u) => [0.005 * u, -0.001 * u * u],
      lowerLip: (u) => [0.005 * u, -0.004 * bell(u) - 0.002 * u * u],
      jaw: () => [0, -0.006],
    },
  },
  disgust: {
    name: 'Disgust', group: 'Expressions',
    canvases: {
      browR: (u) => [0.001 * innerR(u), -0.003 * innerR(u)],
      browL: (u) => [-0.001 * innerL(u), -0.003 * innerL(u)],
      lowerLidR: () => [0, 0.002], lowerLidL: () => [0, 0.002],
      nose: (u) => [0, 0.004 - 0.001 * u * u],
      cheekR: () => [0, 0.003], cheekL: () => [0, 0.003],
      upperLip: (u) => [0.0015 * u, 0.0035 * bell(u) + 0.0015 * Math.max(0, -u)],
      lowerLip: (u) => [0.0015 * u, 0.001 * bell(u) - 0.001 * u * u],
    },
  },
  wink: {
    name: 'Wink', group: 'Expressions',
    canvases: {
      upperLidL: () => [0, -0.03], lowerLidL: () => [0, 0.002],
      cheekL: () => [0.001, 0.003],
      upperLip: (u) => [0.004 * Math.max(0, u) ** 2, 0.007 * Math.max(0, u) ** 2 + 0.0005],
      lowerLip: (u) => [0.003 * Math.max(0, u) ** 2, 0.004 * Math.max(0, u) ** 2],
    },
  },
  blink: {
    name: 'Blink', group: 'Expressions',
    canvases: {
      upperLidL: () => [0, -0.03], upperLidR: () => [0, -0.03], // past the lower lid: stopAt closes the eye
      lowerLidL: () => [0, 0.002], lowerLidR: () => [0, 0.002],
    },
  },
  // a sly glance: the eyes to the character's left and down, a lopsided smile
  glance: {
    name: 'Sly glance', group: 'Expressions', gaze: [0.75, -0.25],
    canvases: {
      upperLip: (u) => [0.002 * Math.max(0, u), 0.005 * Math.max(0, u) ** 2],
      upperLidL: () => [0, -0.0015], upperLidR: () => [0, -0.0015],
    },
  },
  sceptical: {
    name: 'Sceptical', group: 'Expressions',
    canvases: {
      browL: (u) => [0, 0.007 - 0.002 * u * u],
      browR: (u) => [0.001 * innerR(u), -0.003 * innerR(u) - 0.001],
      upperLidR: () => [0, -0.0015],
      upperLip: (u) => [0.002 * Math.min(0, u), 0.003 * Math.min(0, u) ** 2 - 0.0005],
      lowerLip: (u) => [0.002 * Math.min(0, u), 0.0005],
    },
  },
  // Mouth shapes for lip sync (the usual animator's set): jaw and lips only, and `layer`: applying one
  // changes only those canvases, so they key over any expression of the brows and eyes.
  mouthA: {
    name: 'A · I (ah)', group: 'Mouth shapes', layer: true,
    canvases: {
      upperLip: (u) => [0.001 * u, 0.0025 * bell(u)],
      lowerLip: (u) => [0.001 * u, -0.011 * bell(u) - 0.002],
      jaw: () => [0, -0.018],
    },
  },
  mouthE: {
    name: 'E (ee)', group: 'Mouth shapes', layer: true,
    canvases: {
      upperLip: (u) => [0.004 * u, 0.0015 * bell(u) + 0.001 * u * u],
      lowerLip: (u) => [0.004 * u, -0.005 * bell(u)],
      jaw: () => [0, -0.006],
    },
  },
  mouthO: {
    name: 'O (oh)', group: 'Mouth shapes', layer: true,
    canvases: {
      upperLip: (u) => [-0.005 * u, 0.004 * bell(u) - 0.002 * u * u],
      lowerLip: (u) => [-0.004 * u, -0.009 * bell(u)],
      jaw: () => [0, -0.014],
    },
  },
  mouthU: {
    name: 'U (oo)', group: 'Mouth shapes', layer: true,
    canvases: {
      upperLip: (u) => [-0.008 * u, 0.001 * bell(u) - 0.001 * u * u],
      lowerLip: (u) => [-0.006 * u, -0.002 * bell(u)],
      jaw: () => [0, -0.004],
    },
  },
  mouthMBP: {
    name: 'M · B · P', group: 'Mouth shapes', layer: true,
    canvases: {
      upperLip: (u) => [0, -0.0015 * bell(u)],
      lowerLip: (u) => [0, 0.002 * bell(u)],
      jaw: () => [0, 0.001],
    },
  },
  mouthFV: {
    name: 'F · V', group: 'Mouth shapes', layer: true,
    canvases: {
      upperLip: (u) => [0, 0.003 * bell(u)],
      lowerLip: (u) => [0, 0.004 * bell(u) - 0.001 * u * u],
      jaw: () => [0, -0.006],
    },
  },
};

/** The default setup's canvases (id, sizes, d, joints in edit-point order) and the default character's rest joints. */
export async function readDefault(root) {
  const index = JSON.parse(readFileSync(join(root, 'assets/characters/index.json'), 'utf8'));
  const setupPath = join(root, index[0].setup);
  const xml = readFileSync(setupPath, 'utf8');
  const canvases = [...xml.matchAll(/<canvas ([^>]*)>([\s\S]*?)<\/canvas>/g)].map((m) => ({
    ...Object.fromEntries([...m[1].matchAll(/(\w+)="([^"]*)"/g)].map((a) => [a[1], a[2]])),
    joints: [...m[2].matchAll(/<joint name="([^"]+)"/g)].map((j) => j[1]),
  }));
  const doc = await new NodeIO().read(join(root, index[0].model));
  const world = new Map(doc.getRoot().listNodes().map((n) => [n.getName(), n.getWorldTranslation()]));
  return { index, setupPath, canvases, world };
}

/**
 * A pose's strokes in canvas pixels (the strokes file of `sketch-express solve`): each canvas's
 * edit-point targets (rest joint + offset, through the canvas's deformation window), joined by
 * equal sample counts so index resampling (paper Eq. 1) puts the edit points exactly on them.
 */
export function strokesFor(pose, canvases, world) {
  const strokes = [];
  for (const c of canvases) {
    const f = pose.canvases[c.id];
    if (!f) continue;
    const ps = c.joints.map((n) => world.get(n));
    const w0 = [Math.min(...ps.map((p) => p[0])) - +c.dx, Math.min(...ps.map((p) => p[1])) - +c.dy];
    const w1 = [Math.max(...ps.map((p) => p[0])) + +c.dx, Math.max(...ps.map((p) => p[1])) + +c.dy];
    const toCanvas = (x, y) => [((x - w0[0]) / (w1[0] - w0[0])) * +c.width, ((w1[1] - y) / (w1[1] - w0[1])) * +c.height];
    const targets = ps.map((p, i) => {
      const u = ps.length === 1 ? 0 : (2 * i) / (ps.length - 1) - 1;
      const [dx, dy] = f(u);
      const [x, y] = toCanvas(p[0] + dx, p[1] + dy);
      return [Math.min(+c.width, Math.max(0, x)), Math.min(+c.height, Math.max(0, y))];
    });
    const points = [];
    const per = 8;
    for (let i = 0; i + 1 < targets.length; i++) {
      for (let k = 0; k < per; k++) {
        const t = k / per;
        points.push(targets[i].map((v, a) => +(v + t * (targets[i + 1][a] - v)).toFixed(2)));
      }
    }
    points.push(targets.at(-1).map((v) => +v.toFixed(2)));
    strokes.push({ canvas: c.id, points });
  }
  return strokes;
}
