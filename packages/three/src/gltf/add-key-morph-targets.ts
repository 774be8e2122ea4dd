import type { Node, Primitive } from '@gltf-transform/core';
import { Matrix4 } from 'three';
import { SketchExpressError, type Vec3 } from '@sketch-express/core';
import { poseModel } from './pose-model.ts';
import type { Model, ModelMesh } from './describe-document.ts';

export interface MorphTargetReport {
  mesh: string;
  /** Names in target order (after any targets the mesh already had). */
  names: string[];
  /** Vertices that move in each new target, summed over the primitives that use it. */
  movedVertices: number[];
}

/**
 * Bakes poses into glTF morph targets (blendshapes) on the skin mesh: for each pose, the skin is
 * skinned with the posed skeleton (linear blend skinning, as glTF defines it) and the difference
 * to the rest skin is stored per vertex in the primitive's own (bind) space, so weight 1 on a
 * target with the skeleton at rest shows that pose. Deltas below `tolerance` are zero, and the
 * targets are written as sparse accessors (only moved vertices are stored). Target names go to
 * `mesh.extras.targetNames`, which three.js and Blender read; the mesh's default weights are 0.
 */
export function addKeyMorphTargets(model: Model, skin: ModelMesh, poses: { name: string; posed: Record<string, Vec3> }[], tolerance: number): MorphTargetReport {
  const doc = model.document;
  const root = doc.getRoot();
  const node = root.listNodes().find((n) => n.getMesh() && n.getName() === skin.nodeName);
  const mesh = node?.getMesh();
  if (!node || !mesh) throw new SketchExpressError(`${model.file}: cannot find the node of the skin mesh "${skin.name}"`, { file: model.file });
  const prims = mesh.listPrimitives().filter((p) => p.getAttribute('POSITION'));
  const existing = prims.length ? prims[0].listTargets().length : 0;
  if (prims.some((p) => p.listTargets().length !== existing)) {
    throw new SketchExpressError(`${model.file}: the primitives of mesh "${skin.name}" have different morph target counts`, { file: model.file });
  }
  const oldNames = (mesh.getExtras() as { targetNames?: unknown }).targetNames;
  const names: string[] = Array.from({ length: existing }, (_, i) => (Array.isArray(oldNames) && typeof oldNames[i] === 'string' ? oldNames[i] : `target${i}`));
  const used = new Set(names);
  const unique = (want: string): string => {
    let n = want;
    for (let i = 2; used.has(n); i++) n = `${want}.${i}`;
    used.add(n);
    return n;
  };

  const buffer = root.listBuffers()[0] ?? doc.createBuffer();
  // Primitives often share one vertex buffer (MakeHuman: body, eyes, teeth are index ranges of
  // one POSITION accessor); they then share the rest skinning and each target's accessor.
  const groups = new Map<string, { prim: Primitive; restWorld: Float64Array; restInv: Float64Array; users: Primitive[] }>();
  const ids = new Map<object, number>();
  const idOf = (o: object | null): number => {
    if (!o) return -1;
    if (!ids.has(o)) ids.set(o, ids.size);
    return ids.get(o)!;
  };
  for (const p of prims) {
    const key = ['POSITION', 'JOINTS_0', 'WEIGHTS_0', 'JOINTS_1', 'WEIGHTS_1'].map((a) => idOf(p.getAttribute(a))).join(',');
    const g = groups.get(key);
    if (g) g.users.push(p);
    else groups.set(key, { prim: p, restWorld: skinnedPositions(node, p), restInv: restBlendInverse(node, p), users: [p] });
  }
  const movedVertices: number[] = [];
  const jointT = new Map<Node, number[]>();
  for (const j of node.getSkin()?.listJoints() ?? []) jointT.set(j, j.getTranslation().slice());
  for (const pose of poses) {
    const name = unique(pose.name);
    let moved = 0;
    try {
      poseModel(model, pose.posed);
      let k = 0;
      for (const { prim, restWorld: rw, restInv: inv, users } of groups.values()) {
        const posedWorld = skinnedPositions(node, prim);
        const delta = new Float32Array(rw.length);
        for (let i = 0; i < rw.length; i += 3) {
          const dx = posedWorld[i] - rw[i];
          const dy = posedWorld[i + 1] - rw[i + 1];
          const dz = posedWorld[i + 2] - rw[i + 2];
          if (Math.abs(dx) <= tolerance && Math.abs(dy) <= tolerance && Math.abs(dz) <= tolerance) continue;
          // Back into bind space through the linear part of the inverse rest skinning matrix
          // (the identity for most rigs): M·(v + δ) = posed ⇔ δ = M⁻¹·(posed − rest).
          const e = inv.subarray((i / 3) * 16, (i / 3) * 16 + 16);
          delta[i] = e[0] * dx + e[4] * dy + e[8] * dz;
          delta[i + 1] = e[1] * dx + e[5] * dy + e[9] * dz;
          delta[i + 2] = e[2] * dx + e[6] * dy + e[10] * dz;
        }
        // Sparse (indices + moved values) pays off while few vertices move; dense otherwise.
        const groupMoved = countMoved(delta);
        moved += groupMoved * users.length;
        const acc = doc
          .createAccessor(`${name}.${k++}.POSITION`)
          .setType('VEC3')
          .setArray(delta)
          .setBuffer(buffer)
          .setSparse(3 * groupMoved < delta.length / 3);
        for (const p of users) p.addTarget(doc.createPrimitiveTarget(name).setAttribute('POSITION', acc));
      }
    } finally {
      for (const [j, t] of jointT) j.setTranslation(t as [number, number, number]);
    }
    names.push(name);
    movedVertices.push(moved);
  }
  mesh.setExtras({ ...(mesh.getExtras() as object), targetNames: names });
  mesh.setWeights(new Array(names.length).fill(0));
  return { mesh: skin.name, names: names.slice(existing), movedVertices };
}

function countMoved(delta: Float32Array): number {
  let n = 0;
  for (let i = 0; i < delta.length; i += 3) if (delta[i] !== 0 || delta[i + 1] !== 0 || delta[i + 2] !== 0) n++;
  return n;
}

function skinMatrices(node: Node): Matrix4[] {
  const skin = node.getSkin();
  if (!skin) return [];
  const ibm = skin.getInverseBindMatrices();
  return skin.listJoints().map((j, i) => {
    const inv = new Matrix4();
    if (ibm) inv.fromArray(ibm.getElement(i, new Array(16)));
    return new Matrix4().fromArray(j.getWorldMatrix()).multiply(inv);
  });
}

/** Per-vertex blended skinning matrix Σ wᵢ·Jᵢ·IBMᵢ, or the node's world matrix when unskinned, as 16 floats per vertex. */
function blendMatrices(node: Node, prim: Primitive): Float64Array {
  const pos = prim.getAttribute('POSITION')!;
  const n = pos.getCount();
  const out = new Float64Array(16 * n);
  const joints0 = prim.getAttribute('JOINTS_0');
  const weights0 = prim.getAttribute('WEIGHTS_0');
  const mats = skinMatrices(node);
  if (!mats.length || !joints0 || !weights0) {
    const w = node.getWorldMatrix();
    for (let i = 0; i < n; i++) out.set(w, 16 * i);
    return out;
  }
  const ji = [0, 0, 0, 0];
  const wi = [0, 0, 0, 0];
  const sets: [typeof joints0, typeof weights0][] = [[joints0, weights0]];
  const j1 = prim.getAttribute('JOINTS_1');
  const w1 = prim.getAttribute('WEIGHTS_1');
  if (j1 && w1) sets.push([j1, w1]);
  for (let i = 0; i < n; i++) {
    for (const [ja, wa] of sets) {
      ja.getElement(i, ji);
      wa.getElement(i, wi);
      for (let k = 0; k < 4; k++) {
        if (wi[k] === 0) continue;
        const e = mats[ji[k]].elements;
        for (let c = 0; c < 16; c++) out[16 * i + c] += e[c] * wi[k];
      }
    }
  }
  return out;
}

function skinnedPositions(node: Node, prim: Primitive): Float64Array {
  const pos = prim.getAttribute('POSITION')!;
  const mats = blendMatrices(node, prim);
  const n = pos.getCount();
  const out = new Float64Array(3 * n);
  const p = [0, 0, 0];
  for (let i = 0; i < n; i++) {
    pos.getElement(i, p);
    const e = mats.subarray(16 * i, 16 * i + 16);
    out[3 * i] = e[0] * p[0] + e[4] * p[1] + e[8] * p[2] + e[12];
    out[3 * i + 1] = e[1] * p[0] + e[5] * p[1] + e[9] * p[2] + e[13];
    out[3 * i + 2] = e[2] * p[0] + e[6] * p[1] + e[10] * p[2] + e[14];
  }
  return out;
}

function restBlendInverse(node: Node, prim: Primitive): Float64Array {
  const mats = blendMatrices(node, prim);
  const m = new Matrix4();
  for (let i = 0; i < mats.length; i += 16) {
    m.fromArray(mats, i);
    if (m.determinant() !== 0) m.invert();
    else m.identity(); // degenerate weights: store the world delta as is
    m.toArray(mats, i);
  }
  return mats;
}
