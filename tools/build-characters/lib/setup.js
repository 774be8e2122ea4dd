// The shared setup file (the engine's XML): which joints each canvas drives, its
// deformation-window margins, Z mode and collision settings, and where the canvas sits in
// the drawing window (laid out in rows roughly where the region is on a front view).
export const DRAWING_WINDOW = { width: 600, height: 760 };

// rows: [top, bottom] in drawing-window pixels
const ROWS = {
  brow: [30, 160], upperLid: [175, 270], lowerLid: [280, 355], mid: [370, 490],
  upperLip: [505, 595], lowerLip: [605, 680], jaw: [690, 756],
};

// limit (beyond the paper: a constraint layer on top of the rig): each joint's offset from rest,
// metres, eased in over the last quarter (soft), and the least fraction of the rest gap between
// neighbours (spacing). Set from the starter poses' reach (tools/starter-poses) over the whole
// cast, divided by the knee (0.75) and rounded up, so no starter pose changes; the window alone
// lets a lip corner travel 5 cm, far past where the skin folds. Upper lids stay free downwards
// (they close on the eyeball and the lower lid) and keep no spacing, which spread them into the
// eye corners. Over the 8 extreme strokes of every canvas on the cast (all edit points in one
// corner or edge) this cuts the folded (flipped) skin triangles from 34,780 to 5,491 (measured
// 2026-12-25, with the lid weights that keep a full blink from folding).
export const CANVASES = [
  { id: 'browR', label: 'Right brow', row: 'brow', joints: ['brow.T.R.001', 'brow.T.R.002', 'brow.T.R.003'], dx: 0.008, dy: 0.012, z: 'tangent', mirror: 'browL', limit: { x: [-0.006, 0.006], y: [-0.013, 0.016], soft: 0.25, spacing: 0.35 } },
  { id: 'browL', label: 'Left brow', row: 'brow', joints: ['brow.T.L.003', 'brow.T.L.002', 'brow.T.L.001'], dx: 0.008, dy: 0.012, z: 'tangent', mirror: 'browR', limit: { x: [-0.006, 0.006], y: [-0.013, 0.016], soft: 0.25, spacing: 0.35 } },
  { id: 'upperLidR', label: 'Right upper lid', row: 'upperLid', joints: ['lid.T.R.003', 'lid.T.R.002', 'lid.T.R.001'], dx: 0.004, dy: 0.03, z: 'tangent', collide: ['eye.R'], distance: 0.0008, height: 0.0015, slide: 0.0025, mirror: 'upperLidL', stopAt: 'lowerLidR', limit: { x: [-0.004, 0.004], y: [-0.045, 0.007], soft: 0.25 } },
  { id: 'upperLidL', label: 'Left upper lid', row: 'upperLid', joints: ['lid.T.L.001', 'lid.T.L.002', 'lid.T.L.003'], dx: 0.004, dy: 0.03, z: 'tangent', collide: ['eye.L'], distance: 0.0008, height: 0.0015, slide: 0.0025, mirror: 'upperLidR', stopAt: 'lowerLidL', limit: { x: [-0.004, 0.004], y: [-0.045, 0.007], soft: 0.25 } },
  { id: 'lowerLidR', label: 'Right lower lid', row: 'lowerLid', joints: ['lid.B.R.001', 'lid.B.R.002', 'lid.B.R.003'], dx: 0.004, dy: 0.005, z: 'tangent', collide: ['eye.R'], distance: 0.0008, height: 0.0015, mirror: 'lowerLidL', limit: { x: [-0.004, 0.004], y: [-0.004, 0.005], soft: 0.25 } },
  { id: 'lowerLidL', label: 'Left lower lid', row: 'lowerLid', joints: ['lid.B.L.003', 'lid.B.L.002', 'lid.B.L.001'], dx: 0.004, dy: 0.005, z: 'tangent', collide: ['eye.L'], distance: 0.0008, height: 0.0015, mirror: 'lowerLidR', limit: { x: [-0.004, 0.004], y: [-0.004, 0.005], soft: 0.25 } },
  { id: 'cheekR', label: 'Right cheek', row: 'mid', joints: ['cheek.B.R', 'cheek.T.R'], dx: 0.008, dy: 0.008, z: 'tangent', mirror: 'cheekL', limit: { x: [-0.005, 0.005], y: [-0.006, 0.01], soft: 0.25, spacing: 0.35 } },
  { id: 'nose', label: 'Nose', row: 'mid', joints: ['nose.R.001', 'nose', 'nose.L.001'], dx: 0.006, dy: 0.006, z: 'tangent', limit: { x: [-0.005, 0.005], y: [-0.008, 0.016], soft: 0.25, spacing: 0.35 } },
  { id: 'cheekL', label: 'Left cheek', row: 'mid', joints: ['cheek.T.L', 'cheek.B.L'], dx: 0.008, dy: 0.008, z: 'tangent', mirror: 'cheekR', limit: { x: [-0.005, 0.005], y: [-0.006, 0.01], soft: 0.25, spacing: 0.35 } },
  { id: 'upperLip', label: 'Upper lip', row: 'upperLip', joints: ['lips.R', 'lip.T.R.001', 'lip.T.R', 'lip.T', 'lip.T.L', 'lip.T.L.001', 'lips.L'], dx: 0.01, dy: 0.008, z: 'tangent', collide: ['teeth.upper', 'teeth.lower'], distance: 0.0015, height: 0.002, limit: { x: [-0.017, 0.017], y: [-0.008, 0.02], soft: 0.25, spacing: 0.12 } },
  { id: 'lowerLip', label: 'Lower lip', row: 'lowerLip', joints: ['lip.B.R.001', 'lip.B.R', 'lip.B', 'lip.B.L', 'lip.B.L.001'], dx: 0.01, dy: 0.01, z: 'tangent', collide: ['teeth.lower', 'teeth.upper'], distance: 0.0015, height: 0.002, stopAt: 'upperLip', limit: { x: [-0.014, 0.014], y: [-0.017, 0.011], soft: 0.25, spacing: 0.12 } },
  { id: 'jaw', label: 'Jaw', row: 'jaw', joints: ['chin.R', 'jaw', 'chin.L'], dx: 0.008, dy: 0.02, z: 'none', limit: { x: [-0.005, 0.005], y: [-0.026, 0.004], soft: 0.25, spacing: 0.35 } },
];

function windowOf(c, joints) {
  const ps = c.joints.map((n) => joints.get(n));
  const xs = ps.map((p) => p[0]), ys = ps.map((p) => p[1]);
  return { x0: Math.min(...xs) - c.dx, x1: Math.max(...xs) + c.dx, y0: Math.min(...ys) - c.dy, y1: Math.max(...ys) + c.dy };
}

/** Canvas rectangles in drawing-window pixels, from one character's rest joints. */
export function layoutCanvases(joints) {
  const pxPerM = DRAWING_WINDOW.width / 0.16;
  const cx = DRAWING_WINDOW.width / 2;
  const out = new Map();
  const rows = new Map();
  for (const c of CANVASES) {
    const w = windowOf(c, joints);
    // Canvases follow their window's shape, but never narrower than 1.3 : 1 so there is room to
    // draw (a tall lid window, made tall so big eyes can close, would give a sliver).
    const aspect = Math.max(1.3, (w.x1 - w.x0) / (w.y1 - w.y0));
    const centre = cx + ((w.x0 + w.x1) / 2) * pxPerM;
    if (!rows.has(c.row)) rows.set(c.row, []);
    rows.get(c.row).push({ c, aspect, centre });
  }
  for (const [row, items] of rows) {
    const [top, bottom] = ROWS[row];
    items.sort((a, b) => a.centre - b.centre);
    items.forEach((it, i) => {
      const gap = 10;
      const left = i ? (it.centre + items[i - 1].centre) / 2 + gap / 2 : gap;
      const right = i < items.length - 1 ? (it.centre + items[i + 1].centre) / 2 - gap / 2 : DRAWING_WINDOW.width - gap;
      const half = Math.min(it.centre - left, right - it.centre);
      let h = bottom - top;
      let w = h * it.aspect;
      if (w > 2 * half) { w = 2 * half; h = w / it.aspect; }
      out.set(it.c.id, {
        x: Math.round(it.centre - w / 2), y: Math.round((top + bottom) / 2 - h / 2),
        width: Math.round(w), height: Math.round(h), aspect: it.aspect,
      });
    });
  }
  return out;
}

const fmt = (v) => String(+v.toFixed(6));

export function setupXml(joints) {
  const rects = layoutCanvases(joints);
  const lines = [
    '<?xml version="1.0" encoding="UTF-8"?>',
    '<!-- Generated by tools/build-characters (npm run build:characters); shared by every character in assets/characters. -->',
    '<sketchExpressSetup version="1" name="MakeHuman face">',
    `  <drawingWindow width="${DRAWING_WINDOW.width}" height="${DRAWING_WINDOW.height}"/>`,
    '  <skin mesh="skin"/>',
  ];
  for (const c of CANVASES) {
    const r = rects.get(c.id);
    const coll = c.collide ? 'on' : 'off';
    lines.push(`  <canvas id="${c.id}" label="${c.label}" x="${r.x}" y="${r.y}" width="${r.width}" height="${r.height}"`);
    // rayHeight is left to the engine (3% of the face size) unless a canvas needs its own.
    lines.push(`          dx="${fmt(c.dx)}" dy="${fmt(c.dy)}" z="${c.z}"${c.ray ? ` rayHeight="${fmt(c.ray)}"` : ''}`);
    lines.push(`          collisions="${coll}" collisionDistance="${fmt(c.distance ?? 0)}" collisionHeight="${fmt(c.height ?? 0)}" selfCollision="${coll}"`);
    // slideGap: a closing upper lid rides higher over the eyeball the further it goes, so the lid
    // skin the weights blend between it and the brow stays outside the eye (iris never shows through).
    lines.push(`          mirror="${c.mirror ?? ''}"${c.stopAt ? ` stopAt="${c.stopAt}"` : ''}${c.slide ? ` slideGap="${fmt(c.slide)}"` : ''}>`);
    for (const j of c.joints) lines.push(`    <joint name="${j}"/>`);
    for (const m of c.collide ?? []) lines.push(`    <collider mesh="${m}"/>`);
    if (c.limit) {
      const l = c.limit;
      lines.push(`    <limit x="${fmt(l.x[0])} ${fmt(l.x[1])}" y="${fmt(l.y[0])} ${fmt(l.y[1])}" soft="${fmt(l.soft)}"${l.spacing ? ` spacing="${fmt(l.spacing)}"` : ''}/>`);
    }
    lines.push('  </canvas>');
  }
  lines.push('</sketchExpressSetup>', '');
  return lines.join('\n');
}
