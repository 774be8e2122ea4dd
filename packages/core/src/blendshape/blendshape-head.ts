/**
 * A head posed by blendshapes (morph targets) rather than bones — the ARKit-style heads of
 * Ready Player Me, VRoid exports, Character Creator, MetaHuman and face-capture pipelines.
 * World space at rest, model units, +Y up, facing +Z (the glTF convention).
 */
export interface BlendshapeHead {
  /** Skin rest positions, flat x, y, z. */
  positions: ArrayLike<number>;
  /** Three vertex indices per triangle. */
  index: ArrayLike<number>;
  /** The morph targets: name and world displacement of every vertex at full weight (x, y, z per vertex). */
  shapes: { name: string; deltas: ArrayLike<number> }[];
}

/**
 * A morph target's name as a comparable key: ARKit names written in any of the usual ways match
 * (`jawOpen`, `JawOpen`, `blendShape1.jawOpen`, `ARKit:jawOpen`, `mouthSmile_L` → `mouthsmileleft`).
 */
export function shapeKey(name: string): string {
  let s = name.slice(Math.max(name.lastIndexOf('.'), name.lastIndexOf(':'), name.lastIndexOf('|')) + 1);
  s = s.replace(/[_\s-][Ll]$/, 'Left').replace(/[_\s-][Rr]$/, 'Right');
  return s.toLowerCase().replace(/[^a-z0-9]/g, '');
}

/**
 * Where a head's face is: the box of the vertices that some shape moves by at least `share` of
 * the largest displacement of any shape, its centre and size. Heads come alone or on whole
 * bodies; what moves is the face either way.
 */
export function faceBox(head: BlendshapeHead, share = 0.05): { min: [number, number, number]; max: [number, number, number]; size: number } {
  const n = Math.floor(head.positions.length / 3);
  const motion = vertexMotion(head);
  let peak = 0;
  for (let v = 0; v < n; v++) peak = Math.max(peak, motion[v]);
  const min: [number, number, number] = [Infinity, Infinity, Infinity];
  const max: [number, number, number] = [-Infinity, -Infinity, -Infinity];
  for (let v = 0; v < n; v++) {
    if (!(motion[v] >= share * peak) || peak === 0) continue;
    for (let k = 0; k < 3; k++) {
      const p = head.positions[3 * v + k];
      if (p < min[k]) min[k] = p;
      if (p > max[k]) max[k] = p;
    }
  }
  if (min[0] > max[0]) return { min: [0, 0, 0], max: [0, 0, 0], size: 0 };
  return { min, max, size: Math.max(max[0] - min[0], max[1] - min[1]) };
}

/** The largest displacement of each vertex over all shapes. */
export function vertexMotion(head: BlendshapeHead): Float64Array {
  const n = Math.floor(head.positions.length / 3);
  const out = new Float64Array(n);
  for (const s of head.shapes) {
    const d = s.deltas;
    for (let v = 0; v < n; v++) {
      const m = Math.hypot(d[3 * v], d[3 * v + 1], d[3 * v + 2]);
      if (m > out[v]) out[v] = m;
    }
  }
  return out;
}
