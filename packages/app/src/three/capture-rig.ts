import * as THREE from 'three';
import { anchorJoints, createCaptureRig, SketchExpressError, type CaptureRig } from '@sketch-express/core';
import { applyPositions, applyRest, mergeWorld, type Character } from './character.ts';

const rigs = new WeakMap<Character, CaptureRig>();

/** Whether a face capture can be read on this character: its skin has named morph targets. */
export function hasCaptureShapes(ch: Character): boolean {
  return !!ch.blendshapes || ch.skinMeshes.every((m) => ch.surfaces.morphs?.has(m));
}

/** A head posed by blendshapes: its shapes' displacements at its skin points, read from the head it was built with. */
function skinPointCaptureRig(ch: Character): CaptureRig {
  const { head } = ch.blendshapes!;
  const names = ch.solver.jointNames;
  const J = names.length;
  const anchors = { vertices: new Uint32Array(3 * J), weights: new Float64Array(3 * J), distance: new Float64Array(J) };
  names.forEach((n, j) => {
    anchors.vertices.fill(ch.setup.skinPoints![n], 3 * j, 3 * j + 3);
    anchors.weights[3 * j] = 1;
  });
  return createCaptureRig(anchors, head.shapes.map((s) => s.name), (shape, vertex, out) => {
    const d = head.shapes[shape].deltas;
    out[0] = d[3 * vertex];
    out[1] = d[3 * vertex + 1];
    out[2] = d[3 * vertex + 2];
  });
}

/**
 * The character's CaptureRig (core): its skin's morph targets read at the setup joints' skin
 * points, as world displacements. three.js applies each target with the mesh's own skinning
 * (getVertexPosition, targets put back for the duration and taken off again), for the few
 * vertices around the joints only, with the character at rest for the duration. Cached per
 * character (a setup change builds a new one).
 */
export function characterCaptureRig(ch: Character): CaptureRig {
  const cached = rigs.get(ch);
  if (cached) return cached;
  if (!hasCaptureShapes(ch)) {
    throw new SketchExpressError(`${ch.entry.name} has no blendshapes (morph targets) to read a face capture with`);
  }
  if (ch.blendshapes) {
    const rig = skinPointCaptureRig(ch);
    rigs.set(ch, rig);
    return rig;
  }
  const meshes = ch.skinMeshes;
  const stash = meshes.map((m) => ch.surfaces.morphs!.get(m)!);
  // One name list: the first mesh's targets, in their index order; other meshes by name.
  const names = Object.entries(stash[0].dictionary).sort((a, b) => a[1] - b[1]).map(([n]) => n);
  const posed = ch.solver.positions.slice();
  applyRest(ch);
  const rest = mergeWorld(meshes);
  const positions = rest.getAttribute('position').array as Float32Array;
  const index = rest.index!.array as ArrayLike<number>;
  const anchors = anchorJoints(positions, index, ch.solver.restSkinPoints); // the skin under each joint, as the CLI
  const starts: number[] = [];
  let count = 0;
  for (const m of meshes) {
    starts.push(count);
    count += m.geometry.getAttribute('position').count;
  }
  const a = new THREE.Vector3();
  const b = new THREE.Vector3();
  // what the skin shows between captures (the gaze's eye shapes, or nothing), put back after
  const shown = meshes.map((m) => ({ morphs: m.geometry.morphAttributes, relative: m.geometry.morphTargetsRelative, dictionary: m.morphTargetDictionary, influences: m.morphTargetInfluences }));
  try {
    meshes.forEach((m, i) => {
      m.geometry.morphAttributes = { position: stash[i].position };
      m.geometry.morphTargetsRelative = stash[i].relative;
      m.morphTargetInfluences = new Array(stash[i].position.length).fill(0);
    });
    const rig = createCaptureRig(anchors, names, (shape, vertex, out) => {
      let k = meshes.length - 1;
      while (k > 0 && starts[k] > vertex) k--;
      const m = meshes[k];
      const target = stash[k].dictionary[names[shape]];
      const local = vertex - starts[k];
      out[0] = out[1] = out[2] = 0;
      if (target === undefined) return;
      m.getVertexPosition(local, a).applyMatrix4(m.matrixWorld);
      m.morphTargetInfluences![target] = 1;
      m.getVertexPosition(local, b).applyMatrix4(m.matrixWorld);
      m.morphTargetInfluences![target] = 0;
      out[0] = b.x - a.x;
      out[1] = b.y - a.y;
      out[2] = b.z - a.z;
    });
    rigs.set(ch, rig);
    return rig;
  } finally {
    meshes.forEach((m, i) => {
      m.geometry.morphAttributes = shown[i].morphs;
      m.geometry.morphTargetsRelative = shown[i].relative;
      m.morphTargetDictionary = shown[i].dictionary;
      m.morphTargetInfluences = shown[i].influences;
    });
    applyPositions(ch, posed);
  }
}
