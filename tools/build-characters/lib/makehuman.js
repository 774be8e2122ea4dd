// Reading the MakeHuman (hm08) assets shipped in the anny wheel: the base mesh, the
// sparse shape targets, the Rigify metarig and its weights.
export const DATA = 'anny/data';
export const MPFB = `${DATA}/mpfb2`;

/** base.obj → { positions: Float64Array (dm), uvs, faces: [{ group, v: [..], vt: [..] }] } */
export function parseObj(text) {
  const pos = [];
  const uv = [];
  const faces = [];
  let group = '';
  for (const line of text.split('\n')) {
    const c = line.charCodeAt(0);
    if (c === 118 /* v */) {
      if (line.startsWith('v ')) {
        const t = line.split(/\s+/);
        pos.push(+t[1], +t[2], +t[3]);
      } else if (line.startsWith('vt ')) {
        const t = line.split(/\s+/);
        uv.push(+t[1], +t[2]);
      }
    } else if (c === 102 /* f */ && line.startsWith('f ')) {
      const t = line.trim().split(/\s+/).slice(1);
      faces.push({
        group,
        v: t.map((s) => parseInt(s, 10) - 1),
        vt: t.map((s) => parseInt(s.split('/')[1], 10) - 1),
      });
    } else if (c === 103 /* g */ && line.startsWith('g ')) {
      group = line.slice(2).trim();
    }
  }
  return { positions: Float64Array.from(pos), uvs: Float64Array.from(uv), faces };
}

/** A .target file: "index dx dy dz" lines → { index: Int32Array, delta: Float64Array } (dm). */
export function parseTarget(text) {
  const idx = [];
  const d = [];
  for (const line of text.split('\n')) {
    if (!line || line[0] === '#') continue;
    const t = line.trim().split(/\s+/);
    if (t.length < 4) continue;
    idx.push(parseInt(t[0], 10));
    d.push(+t[1], +t[2], +t[3]);
  }
  return { index: Int32Array.from(idx), delta: Float64Array.from(d) };
}

export function addTarget(positions, target, weight) {
  if (!weight) return;
  const { index, delta } = target;
  for (let k = 0; k < index.length; k++) {
    const i = index[k] * 3;
    positions[i] += weight * delta[3 * k];
    positions[i + 1] += weight * delta[3 * k + 1];
    positions[i + 2] += weight * delta[3 * k + 2];
  }
}

// Two-anchor linear interpolation, as MakeHuman's macro modifiers do it.
function lerpWeights(value, parts) {
  const out = {};
  for (const [lo, hi, a, b] of parts) {
    if (value >= a && value <= b) {
      const t = (value - a) / (b - a);
      out[lo] = (out[lo] ?? 0) + 1 - t;
      out[hi] = (out[hi] ?? 0) + t;
      return out;
    }
  }
  throw new Error(`lerpWeights: value ${value} outside [${parts[0][2]}, ${parts.at(-1)[3]}]`);
}

/**
 * MakeHuman macro targets and their weights for a phenotype
 * { gender 0=female..1=male, age 0=baby, 0.1875=child(11y), 0.5=young(25y), 1=old(90y),
 *   muscle, weight 0..1, african, asian, caucasian ≥ 0 }.
 */
export function macroTargets(ph) {
  const gender = { female: 1 - ph.gender, male: ph.gender };
  const age = lerpWeights(ph.age, [
    ['baby', 'child', 0, 0.1875],
    ['child', 'young', 0.1875, 0.5],
    ['young', 'old', 0.5, 1],
  ]);
  const mw = [['minmuscle', 'averagemuscle', 0, 0.5], ['averagemuscle', 'maxmuscle', 0.5, 1]];
  const muscle = lerpWeights(ph.muscle, mw);
  const weight = lerpWeights(ph.weight, [['minweight', 'averageweight', 0, 0.5], ['averageweight', 'maxweight', 0.5, 1]]);
  const raceSum = ph.african + ph.asian + ph.caucasian;
  const race = { african: ph.african / raceSum, asian: ph.asian / raceSum, caucasian: ph.caucasian / raceSum };
  const out = [];
  for (const [g, wg] of Object.entries(gender)) {
    for (const [a, wa] of Object.entries(age)) {
      for (const [m, wm] of Object.entries(muscle)) {
        for (const [w, ww] of Object.entries(weight)) {
          const k = wg * wa * wm * ww;
          if (k > 1e-9) out.push([`macrodetails/universal-${g}-${a}-${m}-${w}.target.gz`, k]);
        }
      }
      for (const [r, wr] of Object.entries(race)) {
        const k = wr * wg * wa;
        if (k > 1e-9) out.push([`macrodetails/${r}-${g}-${a}.target.gz`, k]);
      }
    }
  }
  return out;
}

/** Position of a Rigify metarig joint spec ({strategy: VERTEX|MEAN|CUBE, ...}) on a shaped mesh. */
export function rigPoint(spec, positions, groups) {
  let idx;
  if (spec.strategy === 'VERTEX') idx = [spec.vertex_index];
  else if (spec.strategy === 'MEAN') idx = spec.vertex_indices;
  else if (spec.strategy === 'CUBE') {
    const r = groups[spec.cube_name];
    if (!r) throw new Error(`rigPoint: unknown cube "${spec.cube_name}"`);
    idx = [];
    for (const [a, b] of r) for (let i = a; i <= b; i++) idx.push(i);
  } else throw new Error(`rigPoint: unknown strategy "${spec.strategy}"`);
  const p = [0, 0, 0];
  for (const i of idx) for (let k = 0; k < 3; k++) p[k] += positions[3 * i + k] / idx.length;
  return p;
}

export function groupIndices(groups, name) {
  const out = [];
  for (const [a, b] of groups[name]) for (let i = a; i <= b; i++) out.push(i);
  return out;
}
