import * as THREE from 'three';
import { ARKIT_SHAPES, MIN_SHARED_SHAPES, shapeKey, type BlendshapeHead, type BlendshapeTemplate, type Vec3 } from '@sketch-express/core';
import { applyPositions, applyRest, mergeWorld, vertexWorldMatrix, type Character, type StashedMorphs } from './character.ts';

const ARKIT_KEYS = new Set(ARKIT_SHAPES.map(shapeKey));

/** A mesh's morph targets: on the geometry, or set aside in a stash (posing by bones takes them off). */
export function morphsOf(mesh: THREE.Mesh, stash?: StashedMorphs): StashedMorphs | null {
  if (stash) return stash;
  const position = mesh.geometry.morphAttributes.position as THREE.BufferAttribute[] | undefined;
  if (!position?.length || !mesh.morphTargetDictionary) return null;
  return { position, relative: mesh.geometry.morphTargetsRelative, dictionary: { ...mesh.morphTargetDictionary } };
}

/** How many of a mesh's morph targets have ARKit names (jawOpen, eyeBlinkLeft, …). */
export function arkitShapeCount(morphs: StashedMorphs | null): number {
  return morphs ? Object.keys(morphs.dictionary).filter((n) => ARKIT_KEYS.has(shapeKey(n))).length : 0;
}

const _p = new THREE.Vector3();
const _d = new THREE.Vector3();
const _v = new THREE.Matrix4();
const _m = new THREE.Matrix3();

/**
 * The core BlendshapeHead of a loaded skin (one mesh, or the primitives of one glTF mesh, merged
 * in order as the CLI merges them): rest world positions, and every morph target's world
 * displacement per vertex. A skinned mesh's displacement goes through the linear part of the
 * vertex's rest world matrix (vertexWorldMatrix: its skinning, then the mesh's world matrix).
 * The shapes are the first mesh's targets in index order; other primitives by name. The mesh must
 * be at rest with every morph influence 0.
 */
export function meshBlendshapeHead(meshes: THREE.Mesh[], stashes: (StashedMorphs | undefined)[] = []): BlendshapeHead {
  const rest = mergeWorld(meshes);
  const positions = rest.getAttribute('position').array as Float32Array;
  const index = rest.index!.array as Uint32Array;
  const first = morphsOf(meshes[0], stashes[0]);
  const names = first ? Object.entries(first.dictionary).sort((a, b) => a[1] - b[1]).map(([n]) => n) : [];
  const shapes = names.map((name) => ({ name, deltas: new Float32Array(positions.length) }));
  let start = 0;
  meshes.forEach((mesh, k) => {
    const morphs = morphsOf(mesh, stashes[k]);
    const base = mesh.geometry.getAttribute('position');
    const count = base.count;
    mesh.updateWorldMatrix(true, false);
    const targets = names.map((n) => (morphs && morphs.dictionary[n] !== undefined ? morphs.position[morphs.dictionary[n]] : null));
    for (let v = 0; v < count; v++) {
      // A displacement goes through the linear part of the vertex's rest matrix (as the CLI's reader).
      _m.setFromMatrix4(vertexWorldMatrix(mesh, v, _v));
      for (let s = 0; s < shapes.length; s++) {
        const t = targets[s];
        if (!t) continue;
        _d.fromBufferAttribute(t, v);
        if (morphs && !morphs.relative) _d.sub(_p.fromBufferAttribute(base, v));
        if (_d.x === 0 && _d.y === 0 && _d.z === 0) continue;
        _d.applyMatrix3(_m).toArray(shapes[s].deltas, 3 * (start + v));
      }
    }
    start += count;
  });
  return { positions, index, shapes };
}

/**
 * What a head posed by blendshapes is set up from: a character posed by bones with ARKit-named
 * blendshapes on its skin (the bundled cast), as suggestBlendshapeSetup's template. Read at
 * rest; the character's pose is put back. Null when the character has no such shapes.
 */
export function characterTemplate(ch: Character): BlendshapeTemplate | null {
  if (ch.blendshapes || ch.setup.skinPoints) return null;
  const stashes = ch.skinMeshes.map((m) => ch.surfaces.morphs?.get(m));
  if (stashes.some((s) => arkitShapeCount(s ?? null) < MIN_SHARED_SHAPES)) return null;
  const posed = ch.solver.positions.slice();
  applyRest(ch);
  try {
    const head = meshBlendshapeHead(ch.skinMeshes, stashes);
    const rest = new Map<string, Vec3>(ch.solver.jointNames.map((n, i) => [n, [ch.rest[3 * i], ch.rest[3 * i + 1], ch.rest[3 * i + 2]]]));
    return { setup: ch.setup, rest, head };
  } finally {
    applyPositions(ch, posed);
  }
}
