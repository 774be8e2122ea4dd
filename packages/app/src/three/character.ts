import * as THREE from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { createBvhSurface, gltfMeshGroups, gltfName, meshName, meshNodeName, meshPartName, tagGltfMeshes, type SurfaceMesh } from '@sketch-express/three';
import { createBlendshapeDriver, createHit, createRay, createSolver, GAZE_SHAPES, setRay, gazeEyeRotation, gazeWeights, parseSetup, shapeKey, SketchExpressError, type BlendshapeDriver, type BlendshapeHead, type Setup, type Solver, type Surface } from '@sketch-express/core';
import { arkitShapeCount, meshBlendshapeHead, morphsOf } from './mesh-blendshape-head.ts';

/** One entry of assets/characters/index.json. */
export interface CharacterEntry {
  name: string;
  model: string;
  setup: string;
  description?: string;
}

/**
 * A loaded character: its glTF scene, its setup and solver, and the bones the solver drives.
 * Posing moves each driven bone so that its world position equals the solved one.
 */
export interface Character {
  entry: CharacterEntry;
  root: THREE.Object3D;
  setup: Setup;
  solver: Solver;
  /** Bone per solver joint, in solver.jointNames order. */
  bones: THREE.Object3D[];
  /** Solver joint indices, parents before children. */
  order: number[];
  restLocal: THREE.Vector3[];
  /** Rest world positions, flat, in solver.jointNames order. */
  rest: Float64Array;
  /** World-space box of the facial joints at rest, for framing cameras. */
  faceBox: THREE.Box3;
  /** World-space box of the skin at rest. */
  skinBox: THREE.Box3;
  /** The reference mesh the solver casts onto (rest skin, world space). */
  skin: Surface;
  /** The mesh(es) of the skin, in the order the solver's reference surface merges them. */
  skinMeshes: THREE.Mesh[];
  /** BVHs built so far for this model, reused when it gets another setup. */
  surfaces: SurfaceCache;
  /** A head posed by blendshapes (a skin-point setup): no bones; the fit drives these meshes' morph weights. */
  blendshapes?: CharacterBlendshapes;
  /**
   * Meshes with eye blendshapes (eyeLook*, on the eyeballs and the lids) that show the gaze:
   * target t ← gazeWeights()[map[t]], -1 = another shape. Empty: the character cannot look around.
   */
  gaze: GazeTarget[];
  /** Without eye shapes: the setup's eye joints (`<eyes>`), turned in world space by the gaze, with their rest rotations. */
  eyeBones: { bone: THREE.Object3D; rest: THREE.Quaternion }[];
}

export interface GazeTarget {
  mesh: THREE.Mesh;
  map: Int32Array;
  /** Puts the eye shapes on the mesh (once, at the first look away: morph shaders cost start-up time); null when on. */
  attach: (() => void) | null;
}

export interface CharacterBlendshapes {
  driver: BlendshapeDriver;
  /** The skin at rest and its shapes (world space); vertex i of the skin-point setup is positions[3i..]. */
  head: BlendshapeHead;
  /** Every mesh with targets named like the driver's shapes (skin, teeth, tongue): target t ← driver weight map[t], -1 = none. */
  targets: { mesh: THREE.Mesh; map: Int32Array }[];
}

/** A mesh's morph targets (blendshapes), set aside: posing by joints never uses them. */
export interface StashedMorphs {
  position: THREE.BufferAttribute[];
  relative: boolean;
  dictionary: Record<string, number>;
}

const loader = new GLTFLoader();
const textCache = new Map<string, Promise<string>>();

export function fetchText(url: string): Promise<string> {
  let p = textCache.get(url);
  if (!p) {
    p = fetch(url).then((r) => {
      if (!r.ok) throw new SketchExpressError(`${url}: HTTP ${r.status} ${r.statusText}`);
      return r.text();
    });
    p.catch(() => textCache.delete(url));
    textCache.set(url, p);
  }
  return p;
}

function fileName(url: string): string {
  return url.split('/').pop() ?? url;
}

/**
 * The skin a setup that names none poses, as the CLI picks it (findSetupSkin): for skin points the
 * glTF mesh with most ARKit-named blendshapes (ties: most triangles), else the skinned glTF mesh
 * with most triangles (any mesh when none is skinned) — all its primitives, in order.
 */
function defaultSkin(meshes: THREE.Mesh[], setup: Setup, arkit: (m: THREE.Mesh) => number): THREE.Mesh[] {
  const triangles = (g: THREE.Mesh[]) => g.reduce((n, m) => n + (m.geometry.index?.count ?? m.geometry.getAttribute('position').count), 0);
  const groups = gltfMeshGroups(meshes);
  const best = (pool: THREE.Mesh[][], score: (g: THREE.Mesh[]) => number) =>
    pool.reduce<THREE.Mesh[] | null>((a, g) => (!a || score(g) > score(a) ? g : a), null);
  if (setup.skinPoints) {
    const heads = groups.filter((g) => arkit(g[0]) > 0);
    if (heads.length) return best(heads, (g) => arkit(g[0]) * 1e7 + triangles(g))!;
  }
  const skinned = groups.filter((g) => g.some((m) => (m as THREE.SkinnedMesh).isSkinnedMesh));
  return best(skinned.length ? skinned : groups, triangles) ?? [];
}

const _bone = new THREE.Matrix4();

/**
 * The world matrix of one vertex at the current pose, as the CLI reads it (vertexMatrices):
 * skinned, mesh world × bind⁻¹ × Σ weight · bone world × bone inverse × bind; else the mesh's
 * world matrix. Call after updateMatrixWorld.
 */
export function vertexWorldMatrix(mesh: THREE.Mesh, vertex: number, out: THREE.Matrix4): THREE.Matrix4 {
  const skinned = mesh as THREE.SkinnedMesh;
  const skinIndex = mesh.geometry.getAttribute('skinIndex');
  const skinWeight = mesh.geometry.getAttribute('skinWeight');
  if (!skinned.isSkinnedMesh || !skinIndex || !skinWeight) return out.copy(mesh.matrixWorld);
  const e = out.elements;
  e.fill(0);
  for (let k = 0; k < 4; k++) {
    const w = skinWeight.getComponent(vertex, k);
    if (w === 0) continue;
    const b = skinIndex.getComponent(vertex, k);
    const be = _bone.multiplyMatrices(skinned.skeleton.bones[b].matrixWorld, skinned.skeleton.boneInverses[b]).elements;
    for (let c = 0; c < 16; c++) e[c] += be[c] * w;
  }
  return out.premultiply(skinned.bindMatrixInverse).multiply(skinned.bindMatrix).premultiply(mesh.matrixWorld);
}

/**
 * World-space copy of a mesh's geometry at its current (rest) pose, skinning and morphs applied;
 * with the file's normals in world space when it has them (the CLI's surfaces use the same).
 */
export function worldGeometry(mesh: THREE.Mesh): THREE.BufferGeometry {
  const src = mesh.geometry;
  const pos = src.getAttribute('position');
  const nor = src.getAttribute('normal');
  const out = new Float32Array(pos.count * 3);
  const normals = nor ? new Float32Array(pos.count * 3) : null;
  const v = new THREE.Vector3();
  const m = new THREE.Matrix4();
  const nm = new THREE.Matrix3();
  for (let i = 0; i < pos.count; i++) {
    mesh.getVertexPosition(i, v); // applies morph targets and skinning, in the mesh's space
    v.applyMatrix4(mesh.matrixWorld);
    out[3 * i] = v.x; out[3 * i + 1] = v.y; out[3 * i + 2] = v.z;
    if (normals) {
      v.fromBufferAttribute(nor, i).applyMatrix3(nm.getNormalMatrix(vertexWorldMatrix(mesh, i, m))).normalize();
      normals[3 * i] = v.x; normals[3 * i + 1] = v.y; normals[3 * i + 2] = v.z;
    }
  }
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(out, 3));
  if (normals) g.setAttribute('normal', new THREE.BufferAttribute(normals, 3));
  if (src.index) g.setIndex(src.index.clone());
  return g;
}

function meshesOf(root: THREE.Object3D): THREE.Mesh[] {
  const list: THREE.Mesh[] = [];
  root.traverse((o) => { if ((o as THREE.Mesh).isMesh) list.push(o as THREE.Mesh); });
  return list;
}

function findMesh(meshes: THREE.Mesh[], name: string): THREE.Mesh[] {
  // As the CLI: the glTF mesh's name or its node's (every primitive of it); also one primitive by
  // the name GLTFLoader gave it ("skin_1"), as setups written before primitives were grouped say.
  // A part of a mesh by material ("head/eye", as the CLI names it): its primitives of that material.
  return meshes.filter((m) => meshName(m) === name || meshNodeName(m) === name || gltfName(m) === name || (m.geometry.name && m.geometry.name === name)
    || partName(m, meshName(m)) === name || partName(m, meshNodeName(m)) === name);
}

function partName(m: THREE.Mesh, of: string): string | null {
  const part = meshPartName(m);
  return part && of + part.slice(meshName(m).length);
}

export function mergeWorld(meshes: THREE.Mesh[]): THREE.BufferGeometry {
  if (meshes.length === 1) return worldGeometry(meshes[0]);
  const parts = meshes.map(worldGeometry);
  let count = 0;
  let indexCount = 0;
  for (const p of parts) { count += p.getAttribute('position').count; indexCount += p.index ? p.index.count : p.getAttribute('position').count; }
  const pos = new Float32Array(count * 3);
  const nor = parts.every((p) => p.getAttribute('normal')) ? new Float32Array(count * 3) : null;
  const idx = new Uint32Array(indexCount);
  let vo = 0; let io = 0;
  for (const p of parts) {
    const a = p.getAttribute('position').array as Float32Array;
    pos.set(a, vo * 3);
    nor?.set(p.getAttribute('normal').array as Float32Array, vo * 3);
    const n = a.length / 3;
    if (p.index) { for (let i = 0; i < p.index.count; i++) idx[io++] = p.index.getX(i) + vo; } else { for (let i = 0; i < n; i++) idx[io++] = i + vo; }
    vo += n;
  }
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(pos, 3));
  if (nor) g.setAttribute('normal', new THREE.BufferAttribute(nor, 3));
  g.setIndex(new THREE.BufferAttribute(idx, 1));
  return g;
}

/** A surface to ray-cast: the file's normals when every part has them, else face normals (as the CLI). */
function surfaceMesh(g: THREE.BufferGeometry): SurfaceMesh {
  return {
    positions: g.getAttribute('position').array,
    index: g.index ? g.index.array : null,
    normals: g.getAttribute('normal')?.array ?? null,
  };
}

/**
 * The head's width (x) and depth (z) at `center`'s height: rays across the skin's box along X
 * and along Z through `center`, from outside; where one finds no skin, the skin box's side.
 */
function headSize(skin: Surface, skinBox: THREE.Box3, center: THREE.Vector3): { x: number; z: number } {
  const size = skinBox.getSize(new THREE.Vector3());
  const across = (axis: 0 | 2): number => {
    const lo = skinBox.min.getComponent(axis) - 1e-3;
    const span = size.getComponent(axis) + 2e-3;
    const hits: number[] = [];
    for (const dir of [1, -1]) {
      const origin = center.toArray();
      origin[axis] = dir > 0 ? lo : lo + span;
      const ray = setRay(createRay(), origin, axis === 0 ? [dir, 0, 0] : [0, 0, dir], 0, span);
      const hit = createHit();
      if (!skin.raycast(ray, hit)) return size.getComponent(axis);
      hits.push(hit.point[axis]);
    }
    return Math.max(0, hits[1] - hits[0]);
  };
  return { x: across(0), z: across(2) };
}

function depth(o: THREE.Object3D): number {
  let d = 0;
  for (let p = o.parent; p; p = p.parent) d++;
  return d;
}

export async function loadCharacter(entry: CharacterEntry, baseUrl: string): Promise<Character> {
  const modelUrl = new URL(entry.model, baseUrl).href;
  const setupUrl = new URL(entry.setup, baseUrl).href;
  const [gltf, setupText] = await Promise.all([
    loader.loadAsync(modelUrl).catch((err: unknown) => {
      throw new SketchExpressError(`${fileName(entry.model)}: could not load the model (${err instanceof Error ? err.message : String(err)})`);
    }),
    fetchText(setupUrl),
  ]);
  const setup = parseSetup(setupText, { fileName: fileName(entry.setup) });
  tagGltfMeshes(gltf);
  gltf.scene.name = entry.name;
  return buildCharacter(entry, gltf.scene, setup);
}

/** Surfaces (BVHs) of one model at rest, kept so a new setup for it is built without recomputing them. */
export interface SurfaceCache {
  /** Which skin `skin` was built for: the setup's skin mesh, and the primitives kept when parts of it are colliders. */
  skinMesh?: string | null;
  skin?: Surface;
  skinBox?: THREE.Box3;
  colliders: Record<string, Surface>;
  /** Morph targets taken off the model's meshes at the first build (face captures read them). */
  morphs?: Map<THREE.Mesh, StashedMorphs>;
}

/**
 * A character from a loaded scene and a setup (the setup wizard calls this for each change). The
 * scene must be at rest (applyRest first when it was posed). Throws naming the joints it lacks.
 */
export function buildCharacter(entry: CharacterEntry, root: THREE.Object3D, setup: Setup, cache: SurfaceCache = { colliders: {} }): Character {
  root.updateMatrixWorld(true);

  const meshes = meshesOf(root);
  let skinMeshes = setup.skinMesh ? findMesh(meshes, setup.skinMesh) : [];
  if (setup.skinMesh && skinMeshes.length === 0) {
    throw new SketchExpressError(`${fileName(entry.model)}: setup "${setup.name}" names skin mesh "${setup.skinMesh}", which the model does not have`);
  }
  if (skinMeshes.length === 0) skinMeshes = defaultSkin(meshes, setup, (m) => arkitShapeCount(morphsOf(m, cache.morphs?.get(m))));
  if (skinMeshes.length === 0) throw new SketchExpressError(`${fileName(entry.model)}: the model has no mesh to pose`);
  const colliderNames = new Set<string>();
  for (const c of setup.canvases) for (const n of c.colliders) colliderNames.add(n);
  // A part of the skin named as a collider (the eyes of a one-object head) leaves the reference
  // surface, as in the CLI (withoutColliderParts); skin points keep every vertex.
  const asCollider = (m: THREE.Mesh) => [partName(m, meshName(m)), partName(m, meshNodeName(m))].some((n) => n !== null && colliderNames.has(n));
  const surface = setup.skinPoints ? skinMeshes : skinMeshes.filter((m) => !asCollider(m));
  const surfaceMeshes = surface.length > 0 && surface.length < skinMeshes.length ? surface : skinMeshes;
  const skinKey = `${setup.skinMesh ?? ''}|${surfaceMeshes === skinMeshes ? '' : surfaceMeshes.map((m) => m.id).join(',')}`;
  const reuseSkin = cache.skin && cache.skinBox && (cache.skinMesh ?? '|') === skinKey;
  // A blendshape head keeps the targets the fit drives (its skin's, and same-named ones on teeth or tongue).
  const drivenKeys = setup.skinPoints
    ? new Set(skinMeshes.flatMap((m) => Object.keys(morphsOf(m, cache.morphs?.get(m))?.dictionary ?? {}).map(shapeKey)))
    : new Set<string>();
  const kept: THREE.Mesh[] = [];
  for (const m of meshes) {
    m.frustumCulled = false; // skinned bounds do not follow the bones
    const stashed = cache.morphs?.get(m);
    if (drivenKeys.size && Object.keys(morphsOf(m, stashed)?.dictionary ?? {}).some((n) => drivenKeys.has(shapeKey(n)))) {
      if (stashed) {
        m.geometry.morphAttributes = { position: stashed.position };
        m.geometry.morphTargetsRelative = stashed.relative;
        m.morphTargetDictionary = { ...stashed.dictionary };
      }
      m.morphTargetInfluences = new Array((m.geometry.morphAttributes.position ?? []).length).fill(0);
      kept.push(m);
      continue;
    }
    // The bundled faces carry 52 blendshapes that posing by joints never uses; left in, every
    // vertex walks all of them each frame (seconds of software GL per stroke). They are set
    // aside in the cache: a face capture reads them (characterCaptureRig).
    if (Object.keys(m.geometry.morphAttributes).length) {
      const position = m.geometry.morphAttributes.position as THREE.BufferAttribute[] | undefined;
      // (once: a rebuild finds just the gaze shapes left here, and the stash keeps them all)
      if (position?.length && m.morphTargetDictionary && !cache.morphs?.has(m)) {
        (cache.morphs ??= new Map()).set(m, { position, relative: m.geometry.morphTargetsRelative, dictionary: { ...m.morphTargetDictionary } });
      }
      m.geometry.morphAttributes = {};
      m.morphTargetInfluences = undefined;
      m.morphTargetDictionary = undefined;
    }
  }

  // The eye shapes go back on every mesh that has them (a bone rig takes just those eight, cheap
  // to draw) at its first look away, so the character can show where it looks (gaze).
  const gazeIndex = new Map(GAZE_SHAPES.map((n, i) => [shapeKey(n), i]));
  const gaze: Character['gaze'] = [];
  for (const m of meshes) {
    if (kept.includes(m)) {
      const map = new Int32Array(m.morphTargetInfluences!.length).fill(-1);
      for (const [n, t] of Object.entries(m.morphTargetDictionary ?? {})) map[t] = gazeIndex.get(shapeKey(n)) ?? -1;
      if (map.some((i) => i >= 0)) gaze.push({ mesh: m, map, attach: null });
      continue;
    }
    const stashed = cache.morphs?.get(m);
    const pick = stashed ? Object.entries(stashed.dictionary).filter(([n]) => gazeIndex.has(shapeKey(n))) : [];
    if (!stashed || !pick.length) continue;
    const attach = () => {
      m.geometry.morphAttributes = { position: pick.map(([, t]) => stashed.position[t]) };
      m.geometry.morphTargetsRelative = stashed.relative;
      m.morphTargetDictionary = Object.fromEntries(pick.map(([n], k) => [n, k]));
      m.morphTargetInfluences = new Array(pick.length).fill(0);
      target.attach = null;
    };
    const target: GazeTarget = { mesh: m, map: Int32Array.from(pick, ([n]) => gazeIndex.get(shapeKey(n))!), attach };
    gaze.push(target);
  }

  const colliders: Record<string, ReturnType<typeof createBvhSurface>> = {};
  for (const name of colliderNames) {
    if (cache.colliders[name]) { colliders[name] = cache.colliders[name]; continue; }
    const found = findMesh(meshes, name);
    if (found.length) colliders[name] = cache.colliders[name] = createBvhSurface(surfaceMesh(mergeWorld(found)));
  }

  const byName = new Map<string, THREE.Object3D>();
  root.traverse((o) => {
    const name = gltfName(o);
    if (name && !byName.has(name)) byName.set(name, o);
  });
  const eyeBones = gaze.length || !setup.eyes || setup.skinPoints ? [] : [setup.eyes.left, setup.eyes.right]
    .map((n) => byName.get(n))
    .filter((b): b is THREE.Object3D => !!b)
    .map((bone) => ({ bone, rest: bone.quaternion.clone() }));
  const restJoints: Record<string, [number, number, number]> = {};
  const missing: string[] = [];
  const v = new THREE.Vector3();
  const head = setup.skinPoints ? meshBlendshapeHead(skinMeshes, skinMeshes.map((m) => (kept.includes(m) ? undefined : cache.morphs?.get(m)))) : null;
  for (const c of setup.canvases) {
    for (const j of c.jointNames) {
      if (head) {
        const k = setup.skinPoints![j];
        if (3 * k + 2 >= head.positions.length) {
          throw new SketchExpressError(`${fileName(entry.model)}: skin point "${j}" is vertex ${k}, but the skin has ${head.positions.length / 3} vertices; the setup was made for another mesh`);
        }
        restJoints[j] = [head.positions[3 * k], head.positions[3 * k + 1], head.positions[3 * k + 2]];
        continue;
      }
      const bone = byName.get(j);
      if (!bone) { missing.push(j); continue; }
      bone.getWorldPosition(v);
      restJoints[j] = [v.x, v.y, v.z];
    }
  }
  if (missing.length) {
    throw new SketchExpressError(`${fileName(entry.model)}: setup "${setup.name}" uses joints the model lacks: ${[...new Set(missing)].join(', ')}`);
  }
  let skin: Surface;
  let skinBox: THREE.Box3;
  if (reuseSkin) {
    skin = cache.skin!;
    skinBox = cache.skinBox!;
  } else {
    const skinGeometry = mergeWorld(surfaceMeshes);
    skinGeometry.computeBoundingBox();
    skin = createBvhSurface(surfaceMesh(skinGeometry));
    skinBox = skinGeometry.boundingBox!.clone();
    Object.assign(cache, { skin, skinBox, skinMesh: skinKey });
  }
  const solver = createSolver({ setup, restJoints, skin, colliders });

  let blendshapes: CharacterBlendshapes | undefined;
  if (head) {
    const driver = createBlendshapeDriver(head, solver.jointNames, setup.skinPoints!);
    const byKey = new Map(driver.shapes.map((n, i) => [shapeKey(n), i]));
    blendshapes = {
      driver,
      head,
      targets: kept.map((mesh) => {
        const map = new Int32Array(mesh.morphTargetInfluences!.length).fill(-1);
        for (const [n, t] of Object.entries(mesh.morphTargetDictionary ?? {})) map[t] = byKey.get(shapeKey(n)) ?? -1;
        return { mesh, map };
      }),
    };
  }
  const bones = head ? [] : solver.jointNames.map((n) => byName.get(n)!);
  const order = bones.map((_, i) => i).sort((a, b) => depth(bones[a]) - depth(bones[b]));
  const rest = new Float64Array(solver.jointNames.length * 3);
  const faceBox = new THREE.Box3();
  solver.jointNames.forEach((n, i) => {
    rest.set(restJoints[n], 3 * i);
    faceBox.expandByPoint(v.fromArray(restJoints[n]));
  });
  // A setup of one joint (or a tight cluster) spans almost nothing: framed on it, the camera
  // would sit millimetres away. The box is at least half the head's narrower side across: the
  // skin's at the face's height (on a whole body, the skin's own box is the arms' span and the
  // shoulders' depth, and an imported rig's face showed 100 px wide).
  const headBox = headSize(skin, skinBox, faceBox.getCenter(new THREE.Vector3()));
  const least = 0.5 * Math.min(headBox.x, headBox.z);
  const faceSize = faceBox.getSize(new THREE.Vector3());
  if (Math.max(faceSize.x, faceSize.y) < least) {
    const c = faceBox.getCenter(new THREE.Vector3());
    faceBox.expandByPoint(v.set(c.x - least / 2, c.y - least / 2, c.z)).expandByPoint(v.set(c.x + least / 2, c.y + least / 2, c.z));
  }
  return {
    entry, root, setup, solver, bones, order,
    restLocal: bones.map((b) => b.position.clone()),
    rest, faceBox, skinBox, skin, skinMeshes, surfaces: cache, blendshapes, gaze, eyeBones,
  };
}

const scratchTarget = new THREE.Vector3();
const scratchInverse = new THREE.Matrix4();

/**
 * Poses the character: each driven bone's local position is set so that its world position equals
 * positions[3i..3i+2]. Parents go first, so a joint whose parent is also driven lands right too.
 */
export function applyPositions(ch: Character, positions: ArrayLike<number>): void {
  if (ch.blendshapes) {
    const w = ch.blendshapes.driver.update(positions, ch.rest);
    for (const { mesh, map } of ch.blendshapes.targets) {
      const inf = mesh.morphTargetInfluences!;
      // targets the fit never drives keep theirs (0, or the gaze's: applyGaze)
      for (let t = 0; t < map.length; t++) if (map[t] >= 0) inf[t] = w[map[t]];
    }
    return;
  }
  for (const i of ch.order) {
    const bone = ch.bones[i];
    const parent = bone.parent;
    scratchTarget.set(positions[3 * i], positions[3 * i + 1], positions[3 * i + 2]);
    if (parent) {
      parent.updateWorldMatrix(true, false);
      scratchTarget.applyMatrix4(scratchInverse.copy(parent.matrixWorld).invert());
    }
    bone.position.copy(scratchTarget);
  }
  // The renderer refreshes world matrices once per frame; nothing more to do per pointer event.
}

const scratchGaze = new Float64Array(GAZE_SHAPES.length);

/** Shows where the character looks (null: straight ahead) on its eye blendshapes; call after applyPositions. */
export function applyGaze(ch: Character, gaze: readonly [number, number] | null): void {
  if (ch.eyeBones.length) turnEyeBones(ch, gaze);
  if (!ch.gaze.length) return;
  const w = gaze ? gazeWeights(gaze, scratchGaze) : scratchGaze.fill(0);
  let looking = false;
  for (let i = 0; i < w.length; i++) if (w[i] !== 0) looking = true;
  for (const target of ch.gaze) {
    if (target.attach) {
      if (!looking) continue; // straight ahead without the shapes on
      target.attach();
    }
    const inf = target.mesh.morphTargetInfluences!;
    for (let t = 0; t < target.map.length; t++) if (target.map[t] >= 0) inf[t] = w[target.map[t]];
  }
}

const scratchTurn = new THREE.Quaternion();
const scratchParent = new THREE.Quaternion();
const scratchQ: [number, number, number, number] = [0, 0, 0, 1];
const AHEAD = [0, 0] as const;

/** Eye joints turned by the gaze in world space on top of their rest rotations: parent⁻¹ · turn · parent · rest. */
function turnEyeBones(ch: Character, gaze: readonly [number, number] | null): void {
  const [x, y, z, w] = gazeEyeRotation(gaze ?? AHEAD, scratchQ);
  scratchTurn.set(x, y, z, w);
  for (const { bone, rest } of ch.eyeBones) {
    if (bone.parent) {
      bone.parent.updateWorldMatrix(true, false);
      bone.parent.getWorldQuaternion(scratchParent);
    } else scratchParent.identity();
    bone.quaternion.copy(scratchParent).invert().multiply(scratchTurn).multiply(scratchParent).multiply(rest);
  }
}

export function applyRest(ch: Character): void {
  for (const { bone, rest } of ch.eyeBones) bone.quaternion.copy(rest);
  ch.bones.forEach((b, i) => b.position.copy(ch.restLocal[i]));
  for (const { mesh } of ch.blendshapes?.targets ?? []) mesh.morphTargetInfluences!.fill(0);
  for (const { mesh, attach } of ch.gaze) if (!attach) mesh.morphTargetInfluences!.fill(0);
  ch.root.updateMatrixWorld(true);
}
