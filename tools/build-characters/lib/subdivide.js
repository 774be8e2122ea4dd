// One level of Catmull–Clark subdivision as a linear stencil, so the same operator smooths
// positions and the Face Unit deltas alike. Used for hm08's coarse teeth and tongue proxies.

/** faces: arrays of vertex indices (quads or triangles). → { faces (quads), stencil: [[ [old, w], ... ] per new vertex] } */
export function catmullClark(nv, faces) {
  const stencil = [];
  const add = (list, i, w) => { const e = list.find((x) => x[0] === i); if (e) e[1] += w; else list.push([i, w]); };
  const mix = (terms) => { const out = []; for (const [st, w] of terms) for (const [i, x] of st) add(out, i, x * w); return out; };
  const key = (a, b) => (a < b ? `${a},${b}` : `${b},${a}`);
  const edgeFaces = new Map();
  const vertFaces = Array.from({ length: nv }, () => []);
  const vertEdges = Array.from({ length: nv }, () => new Set());
  faces.forEach((f, fi) => f.forEach((v, k) => {
    const w = f[(k + 1) % f.length];
    const kk = key(v, w);
    if (!edgeFaces.has(kk)) edgeFaces.set(kk, []);
    edgeFaces.get(kk).push(fi);
    vertFaces[v].push(fi);
    vertEdges[v].add(kk); vertEdges[w].add(kk);
  }));
  const unit = (i) => [[i, 1]];
  const facePoint = faces.map((f) => f.map((v) => [v, 1 / f.length]));
  const edgePoint = new Map();
  for (const [kk, fs] of edgeFaces) {
    const [a, b] = kk.split(',').map(Number);
    edgePoint.set(kk, fs.length === 2
      ? mix([[unit(a), 0.25], [unit(b), 0.25], [facePoint[fs[0]], 0.25], [facePoint[fs[1]], 0.25]])
      : mix([[unit(a), 0.5], [unit(b), 0.5]]));
  }
  // new vertex order: old vertices, face points, edge points
  for (let v = 0; v < nv; v++) {
    const edges = [...vertEdges[v]];
    const boundary = edges.filter((kk) => edgeFaces.get(kk).length === 1);
    if (!edges.length) { stencil.push(unit(v)); continue; }
    if (boundary.length) {
      const ends = boundary.map((kk) => kk.split(',').map(Number).find((x) => x !== v));
      stencil.push(mix([[unit(v), 0.75], ...ends.map((e) => [unit(e), 0.25 / ends.length])]));
      continue;
    }
    const n = vertFaces[v].length;
    const F = mix(vertFaces[v].map((fi) => [facePoint[fi], 1 / n]));
    const R = mix(edges.map((kk) => { const [a, b] = kk.split(',').map(Number); return [mix([[unit(a), 0.5], [unit(b), 0.5]]), 1 / edges.length]; }));
    stencil.push(mix([[F, 1 / n], [R, 2 / n], [unit(v), (n - 3) / n]]));
  }
  const faceBase = stencil.length;
  for (const fp of facePoint) stencil.push(fp);
  const edgeIndex = new Map();
  for (const [kk, ep] of edgePoint) { edgeIndex.set(kk, stencil.length); stencil.push(ep); }
  const out = [];
  faces.forEach((f, fi) => {
    for (let k = 0; k < f.length; k++) {
      const v = f[k], next = f[(k + 1) % f.length], prev = f[(k + f.length - 1) % f.length];
      out.push([v, edgeIndex.get(key(v, next)), faceBase + fi, edgeIndex.get(key(prev, v))]);
    }
  });
  return { faces: out, stencil };
}

/** Applies a stencil to a flat per-vertex array with `dim` components. */
export function applyStencil(stencil, values, dim) {
  const out = new Float64Array(stencil.length * dim);
  stencil.forEach((terms, i) => {
    for (const [j, w] of terms) for (let k = 0; k < dim; k++) out[i * dim + k] += w * values[j * dim + k];
  });
  return out;
}
