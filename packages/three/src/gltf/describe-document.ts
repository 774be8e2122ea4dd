import type { Document, Node, Primitive } from '@gltf-transform/core';
import { Matrix3, Matrix4, Vector3 } from 'three';
import { SketchExpressError, type RigJoint, type Vec3 } from '@sketch-express/core';
import type { SurfaceMesh } from '../create-bvh-surface.ts';
import { PART_SEPARATOR, partMaterials } from '../gltf-mesh.ts';
import { faceFront, type DocumentTurn } from './face-front.ts';
import { skinJoints } from './skin-joints.ts';

export interface ModelMesh extends SurfaceMesh {
  /** Mesh name, or the node's name when the mesh has none. */
  name: string;
  nodeName: string;
  /** The glTF node that holds the mesh (names may repeat or be empty; this does not). */
  node: Node;
  skinned: boolean;
  positions: Float32Array;
  index: Uint32Array;
  normals: Float32Array | null;
  /**
   * A mesh whose primitives carry two or more named materials also comes as one ModelMesh per
   * material, named `"<mesh>/<material>"` (node name likewise), listed right after it: `parts`
   * on the whole mesh, `partOf` (the whole mesh's name) on each part.
   */
  parts?: ModelMesh[];
  partOf?: string;
  /** With parts: each primitive's triangles and material name, in order (withoutColliderParts keeps those not made colliders). */
  primitives?: (MeshData & { material: string })[];
}

interface MeshData { positions: Float32Array; normals: Float32Array | null; index: Uint32Array }

/** What the engine needs from a rigged character, read from glTF. World space, model units, rest. */
export interface Model {
  file: string;
  document: Document;
  /** Every joint of every skin, by name: rest world position. */
  joints: Map<string, Vec3>;
  /** Parent node name of each joint (null at the top of the hierarchy). */
  jointParents: Map<string, string | null>;
  meshes: ModelMesh[];
  /**
   * How the document was turned to face the front (faceFront), or null: write it with
   * writeUnturned so the file keeps its own axes.
   */
  turn: DocumentTurn | null;
}

/**
 * Reads a glTF document's joints (rest world positions from the node hierarchy) and its meshes in
 * world space at rest: skinned primitives through their skin (joint world × inverse bind matrix),
 * others through their node's world matrix. Works on any glTF-Transform Document (Node or browser).
 */
export function describeDocument(document: Document, file: string): Model {
  const turn = faceFront(document);
  const root = document.getRoot();
  const joints = new Map<string, Vec3>();
  const jointParents = new Map<string, string | null>();
  for (const [name, j] of skinJoints(document).nodes) {
    const w = j.getWorldTranslation();
    joints.set(name, [w[0], w[1], w[2]]);
    jointParents.set(name, j.getParentNode()?.getName() ?? null);
  }
  const meshes: ModelMesh[] = [];
  for (const node of root.listNodes()) {
    const mesh = node.getMesh();
    if (!mesh) continue;
    const parts: MeshData[] = [];
    const materials: string[] = [];
    for (const prim of mesh.listPrimitives()) {
      if (prim.getMode() !== 4) continue; // triangles only
      parts.push(worldPrimitive(node, prim));
      materials.push(prim.getMaterial()?.getName() ?? '');
    }
    if (!parts.length) continue;
    const whole: ModelMesh = { name: mesh.getName() || node.getName(), nodeName: node.getName(), node, skinned: !!node.getSkin(), ...merge(parts) };
    meshes.push(whole);
    const byMaterial = partMaterials(materials);
    if (byMaterial.length) {
      whole.parts = byMaterial.map((mat) => ({
        name: whole.name + PART_SEPARATOR + mat,
        nodeName: whole.nodeName + PART_SEPARATOR + mat,
        node,
        skinned: whole.skinned,
        partOf: whole.name,
        ...merge(parts.filter((_, k) => materials[k] === mat)),
      }));
      meshes.push(...whole.parts);
      whole.primitives = parts.map((p, k) => ({ ...p, material: materials[k] }));
    }
  }
  return { file, document, joints, jointParents, meshes, turn };
}

/**
 * The rig as the auto-setup (suggestSetup) sees it, as describeRig reads it in the app: joints
 * (each joint node, so names shared by several come as often as they are), mesh names with their
 * parts, and the eye meshes' bounds.
 */
export function describeModelRig(model: Model): { joints: RigJoint[]; meshes: string[]; meshBounds: Record<string, { min: Vec3; max: Vec3 }>; skins: { name: string; triangles: number; weights: Record<string, number> }[] } {
  const { nodes, duplicates } = skinJoints(model.document);
  const joints: RigJoint[] = [...model.joints].map(([name, position]) => ({ name, position, parent: model.jointParents.get(name) ?? null }));
  // the others of a shared name after the one a setup poses (suggestSetup keeps the first and says so)
  const extra = new Set<Node>();
  for (const skin of duplicates.length ? model.document.getRoot().listSkins() : []) {
    for (const j of skin.listJoints()) {
      if (nodes.get(j.getName()) === j || extra.has(j) || !duplicates.some((d) => d.joint === j.getName())) continue;
      extra.add(j);
      const w = j.getWorldTranslation();
      joints.push({ name: j.getName(), position: [w[0], w[1], w[2]], parent: j.getParentNode()?.getName() ?? null });
    }
  }
  const meshBounds: Record<string, { min: Vec3; max: Vec3 }> = {};
  for (const m of model.meshes) {
    if (!/eye/i.test(m.name) || m.positions.length === 0) continue;
    const min: Vec3 = [Infinity, Infinity, Infinity];
    const max: Vec3 = [-Infinity, -Infinity, -Infinity];
    const p = m.positions;
    for (let i = 0; i < p.length; i += 3) {
      for (let k = 0; k < 3; k++) {
        if (p[i + k] < min[k]) min[k] = p[i + k];
        if (p[i + k] > max[k]) max[k] = p[i + k];
      }
    }
    meshBounds[m.name] = { min, max };
  }
  return { joints, meshes: model.meshes.map((m) => m.name), meshBounds, skins: skinWeightsOf(model) };
}

/** Per skinned mesh (whole, not its parts): its triangles and each joint's summed skin weight, as describeRig gives them in the app. */
function skinWeightsOf(model: Model): { name: string; triangles: number; weights: Record<string, number> }[] {
  const out: { name: string; triangles: number; weights: Record<string, number> }[] = [];
  for (const m of model.meshes) {
    const skin = m.node.getSkin();
    if (!m.skinned || m.partOf || !skin) continue;
    const weights: Record<string, number> = {};
    const names = skin.listJoints().map((j) => j.getName());
    const ji = [0, 0, 0, 0];
    const wi = [0, 0, 0, 0];
    for (const prim of m.node.getMesh()!.listPrimitives()) {
      const j0 = prim.getAttribute('JOINTS_0');
      const w0 = prim.getAttribute('WEIGHTS_0');
      if (prim.getMode() !== 4 || !j0 || !w0) continue;
      for (let v = 0; v < j0.getCount(); v++) {
        j0.getElement(v, ji);
        w0.getElement(v, wi);
        for (let k = 0; k < 4; k++) if (wi[k] > 0 && names[ji[k]]) weights[names[ji[k]]] = (weights[names[ji[k]]] ?? 0) + wi[k];
      }
    }
    out.push({ name: m.name, triangles: m.index.length / 3, weights });
  }
  return out;
}

function worldPrimitive(node: Node, prim: Primitive): MeshData {
  const pos = prim.getAttribute('POSITION');
  if (!pos) throw new SketchExpressError(`mesh of node "${node.getName()}" has a primitive without POSITION`);
  const n = pos.getCount();
  const nor = prim.getAttribute('NORMAL');
  const positions = new Float32Array(3 * n);
  const normals = nor ? new Float32Array(3 * n) : null;
  const matrixAt = vertexMatrices(node, prim);
  const skinned = !!(node.getSkin() && prim.getAttribute('JOINTS_0') && prim.getAttribute('WEIGHTS_0'));
  const v = new Vector3();
  const d = new Vector3();
  const m = new Matrix4();
  const nm = new Matrix3();
  const p = [0, 0, 0];
  if (!skinned) nm.getNormalMatrix(matrixAt(0, m));
  for (let i = 0; i < n; i++) {
    matrixAt(i, m);
    v.fromArray(pos.getElement(i, p)).applyMatrix4(m).toArray(positions, 3 * i);
    if (nor && normals) {
      if (skinned) nm.getNormalMatrix(m);
      d.fromArray(nor.getElement(i, p)).applyMatrix3(nm).normalize().toArray(normals, 3 * i);
    }
  }
  const idx = prim.getIndices();
  const index = idx ? Uint32Array.from(idx.getArray() as ArrayLike<number>) : Uint32Array.from({ length: n }, (_, i) => i);
  return { positions, normals, index };
}

/**
 * The rest world matrix of each vertex of a primitive: skinned, Σ weight · joint world × inverse
 * bind matrix; otherwise the node's world matrix. Returns `(vertex, out) => out`.
 */
export function vertexMatrices(node: Node, prim: Primitive): (vertex: number, out: Matrix4) => Matrix4 {
  const skin = node.getSkin();
  const joints0 = prim.getAttribute('JOINTS_0');
  const weights0 = prim.getAttribute('WEIGHTS_0');
  if (!skin || !joints0 || !weights0) {
    const world = new Matrix4().fromArray(node.getWorldMatrix());
    return (_vertex, out) => out.copy(world);
  }
  const ibm = skin.getInverseBindMatrices();
  const jointMats = skin.listJoints().map((j, i) => {
    const inv = new Matrix4();
    if (ibm) inv.fromArray(ibm.getElement(i, new Array(16)));
    return new Matrix4().fromArray(j.getWorldMatrix()).multiply(inv);
  });
  const ji = [0, 0, 0, 0];
  const wi = [0, 0, 0, 0];
  return (vertex, out) => {
    joints0.getElement(vertex, ji);
    weights0.getElement(vertex, wi);
    const e = out.elements;
    e.fill(0);
    for (let k = 0; k < 4; k++) {
      if (wi[k] === 0) continue;
      const m = jointMats[ji[k]];
      if (!m) {
        throw new SketchExpressError(`mesh of node "${node.getName()}": vertex ${vertex} is weighted to joint ${ji[k]} of its skin, which has ${jointMats.length} joints (the file is damaged)`);
      }
      const je = m.elements;
      for (let c = 0; c < 16; c++) e[c] += je[c] * wi[k];
    }
    return out;
  };
}

function merge(parts: MeshData[]): MeshData {
  if (parts.length === 1) return parts[0];
  const vCount = parts.reduce((s, p) => s + p.positions.length, 0);
  const iCount = parts.reduce((s, p) => s + p.index.length, 0);
  const positions = new Float32Array(vCount);
  const normals = parts.every((p) => p.normals) ? new Float32Array(vCount) : null;
  const index = new Uint32Array(iCount);
  let vo = 0;
  let io = 0;
  for (const p of parts) {
    positions.set(p.positions, vo);
    if (normals && p.normals) normals.set(p.normals, vo);
    for (let i = 0; i < p.index.length; i++) index[io + i] = p.index[i] + vo / 3;
    vo += p.positions.length;
    io += p.index.length;
  }
  return { positions, normals, index };
}

/**
 * The skin as the reference surface: a part of it that the setup names as a collider (the eyes of
 * a one-object head) is a collider, not skin, and leaves it. Vertex numbers change, so skin-point
 * setups (whose joints are skin vertices) keep the whole mesh.
 */
export function withoutColliderParts(skin: ModelMesh, setup: { canvases: { colliders: string[] }[]; skinPoints?: unknown }): ModelMesh {
  if (!skin.parts || !skin.primitives || setup.skinPoints) return skin;
  const colliders = new Set(setup.canvases.flatMap((c) => c.colliders));
  const out = new Set(skin.parts.filter((p) => colliders.has(p.name) || colliders.has(p.nodeName)).map((p) => p.name.slice(skin.name.length + 1)));
  // every primitive of a material not made a collider (an unnamed material included), as the app keeps them
  const keep = skin.primitives.filter((p) => !out.has(p.material));
  if (keep.length === 0 || keep.length === skin.primitives.length) return skin;
  return { ...skin, parts: undefined, primitives: undefined, ...merge(keep) };
}

/** The mesh to use as skin: the setup's named mesh, else the skinned mesh with most triangles. */
export function findSkinMesh(model: Model, name: string | null): ModelMesh {
  if (name) {
    const m = model.meshes.find((k) => k.name === name || k.nodeName === name);
    if (!m) {
      throw new SketchExpressError(
        `${model.file}: the setup's skin mesh "${name}" is not in the model; it has ${model.meshes.map((k) => `"${k.name}"`).join(', ') || 'no meshes'}`,
        { file: model.file },
      );
    }
    return m;
  }
  const skinned = model.meshes.filter((m) => m.skinned);
  const pool = skinned.length ? skinned : model.meshes;
  if (!pool.length) throw new SketchExpressError(`${model.file}: the model has no triangle mesh`, { file: model.file });
  return pool.reduce((a, b) => (b.index.length > a.index.length ? b : a));
}
