import type { Mesh, Object3D } from 'three';

/** The glTF name of a loaded object: GLTFLoader sanitises `name` ("lips.L" → "lipsL") and keeps the original in userData.name. */
export function gltfName(o: Object3D): string {
  return typeof o.userData.name === 'string' ? o.userData.name : o.name;
}

/** Where a loaded three.js mesh came from in its glTF file (kept in `userData.gltfMesh`). */
export interface GltfMeshTag {
  /** Index of the glTF mesh. */
  mesh: number;
  /** The glTF mesh's name ('' when it has none). */
  name: string;
  /** Which of its primitives this three.js mesh is. */
  primitive: number;
}

/** What tagGltfMeshes reads of GLTFLoader's result. */
export interface LoadedGltf {
  scene: Object3D;
  parser: {
    associations: Map<unknown, { meshes?: number; primitives?: number } | undefined>;
    json: { meshes?: { name?: string }[] };
  };
}

/**
 * Marks every mesh of a scene loaded by three's GLTFLoader with the glTF mesh and primitive it
 * came from. GLTFLoader turns a mesh of several primitives into a Group of three.js meshes
 * named "skin", "skin_1", …; the glTF side (the CLI, Blender) sees one mesh "skin". With the tag,
 * meshName and gltfPrimitives give the app the same mesh as the CLI. Call once after loading.
 */
export function tagGltfMeshes(gltf: LoadedGltf): void {
  gltf.scene.traverse((o) => {
    const a = gltf.parser.associations.get(o);
    if (a?.meshes === undefined) return;
    // The Group GLTFLoader makes of a mesh with several primitives (also that mesh's node).
    if (!(o as Mesh).isMesh) { o.userData.gltfMeshGroup = a.meshes; return; }
    const tag: GltfMeshTag = { mesh: a.meshes, name: gltf.parser.json.meshes?.[a.meshes]?.name ?? '', primitive: a.primitives ?? 0 };
    o.userData.gltfMesh = tag;
  });
}

function tagOf(o: Object3D): GltfMeshTag | null {
  const t = o.userData.gltfMesh as GltfMeshTag | undefined;
  return t && typeof t.mesh === 'number' ? t : null;
}

/** A primitive of a glTF mesh of several primitives: a child of the Group that is its node. */
function isPartOfGroup(o: Object3D): boolean {
  const t = tagOf(o);
  return !!t && !!o.parent && o.parent.userData.gltfMeshGroup === t.mesh;
}

/** The glTF node's name of a loaded mesh (the Group's, for one primitive of several). */
export function meshNodeName(o: Mesh): string {
  return isPartOfGroup(o) ? gltfName(o.parent!) : gltfName(o);
}

/**
 * The name the CLI knows a loaded mesh by (its ModelMesh.name): the glTF mesh's name, else its
 * node's name. An untagged mesh (not from tagGltfMeshes) is known by its own glTF name.
 */
export function meshName(o: Mesh): string {
  const t = tagOf(o);
  return (t && t.name) || meshNodeName(o);
}

/**
 * Every primitive of the glTF mesh a loaded mesh belongs to, on the same node, in primitive
 * order (the order the CLI merges them in): the whole skin, not the one primitive GLTFLoader made
 * of its lips' material. An untagged mesh is its own.
 */
export function gltfPrimitives(o: Mesh): Mesh[] {
  const t = tagOf(o);
  if (!t || !isPartOfGroup(o)) return [o];
  return (o.parent!.children.filter((c) => (c as Mesh).isMesh && tagOf(c)?.mesh === t.mesh) as Mesh[])
    .sort((a, b) => tagOf(a)!.primitive - tagOf(b)!.primitive);
}

/** The meshes of a scene grouped as glTF meshes (each group: gltfPrimitives), in scene order. */
export function gltfMeshGroups(meshes: Mesh[]): Mesh[][] {
  const seen = new Set<Mesh>();
  const groups: Mesh[][] = [];
  for (const m of meshes) {
    if (seen.has(m)) continue;
    const g = gltfPrimitives(m);
    g.forEach((k) => seen.add(k));
    groups.push(g);
  }
  return groups;
}

/**
 * Parts of a glTF mesh (beyond one mesh per object): a mesh whose primitives carry two or more
 * differently named materials — one Blender object with skin, eye and teeth material slots —
 * offers each material's primitives as `"<mesh name>/<material name>"`, so a setup can name the
 * eyes as a collider (and they then leave the skin). The CLI names them the same way.
 */
export const PART_SEPARATOR = '/';

/** The material names a glTF mesh's parts are named by, in primitive order (first use); [] when it has fewer than two. */
export function partMaterials(names: readonly string[]): string[] {
  const distinct = [...new Set(names.filter((n) => n !== ''))];
  return distinct.length >= 2 ? distinct : [];
}

/** The part of its glTF mesh a loaded primitive belongs to (`"skin mesh/eye"`), or null when the mesh has no parts. */
export function meshPartName(o: Mesh): string | null {
  const material = materialName(o);
  const names = gltfPrimitives(o).map(materialName);
  return partMaterials(names).includes(material) ? meshName(o) + PART_SEPARATOR + material : null;
}

function materialName(o: Mesh): string {
  const m = Array.isArray(o.material) ? o.material[0] : o.material;
  return m?.name ?? '';
}
