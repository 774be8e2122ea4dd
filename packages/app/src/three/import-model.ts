import * as THREE from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { MeshoptDecoder } from 'three/examples/jsm/libs/meshopt_decoder.module.js';
import { createBvhSurface, describeRig, gltfPrimitives, inspectImportedRig, MAX_IMPORT_BYTES, meshName, tagGltfMeshes, type RigDescription } from '@sketch-express/three';
import { looksLikeSetupXml, SketchExpressError, suggestBlendshapeSetup, type BlendshapeTemplate, type Setup } from '@sketch-express/core';
import { arkitShapeCount, meshBlendshapeHead, morphsOf } from './mesh-blendshape-head.ts';
import type { StashedMorphs } from './character.ts';

/** A user's model, read and checked, not yet part of the session. */
export interface ImportedModel {
  fileName: string;
  byteLength: number;
  root: THREE.Object3D;
  rig: RigDescription;
  /** What was changed on the way in (textures the app cannot decode left out). */
  notes: string[];
  /** The auto-setup: by facial joints, or (no facial bones, ARKit blendshapes) by skin points carried over from a bundled character. */
  suggestion: { setup: Setup; skipped: { joint: string; reason: string }[]; kind: 'joints' | 'blendshapes'; weak: string[] };
}

const GLB_MAGIC = 0x46546c67; // "glTF"
const CHUNK_JSON = 0x4e4f534a;
/** Extensions that need a decoder the app does not ship; without one GLTFLoader cannot read the meshes. */
const NEEDS_DECODER: Record<string, string> = {
  KHR_draco_mesh_compression: 'Draco mesh compression',
  EXT_meshopt_compression: '', // three's meshopt decoder is set on the loader
  KHR_texture_basisu: '', // its textures are left out (withoutKtx2Textures): posing needs none
  KHR_mesh_quantization: '', // supported by GLTFLoader
};
/**
 * Extensions a file may *require* (`extensionsRequired`): those three's GLTFLoader reads and the
 * GLB export (glTF-Transform's WebIO) writes back. The glTF spec has a loader refuse a file that
 * requires any other: GLTFLoader only warns and draws what it can, and the export failed later.
 * (KHR_draco_mesh_compression is here so that NEEDS_DECODER names it; KHR_texture_basisu's
 * textures are left out.)
 */
export const READABLE_REQUIRED_EXTENSIONS: readonly string[] = [
  'EXT_mesh_gpu_instancing', 'EXT_meshopt_compression', 'EXT_texture_avif', 'EXT_texture_webp',
  'KHR_draco_mesh_compression', 'KHR_lights_punctual', 'KHR_materials_anisotropy', 'KHR_materials_clearcoat',
  'KHR_materials_dispersion', 'KHR_materials_emissive_strength', 'KHR_materials_ior', 'KHR_materials_iridescence',
  'KHR_materials_sheen', 'KHR_materials_specular', 'KHR_materials_transmission', 'KHR_materials_unlit',
  'KHR_materials_volume', 'KHR_mesh_quantization', 'KHR_texture_basisu', 'KHR_texture_transform',
];

/** A 1×1 transparent PNG: stands in for external images (posing needs no textures). */
export const BLANK_PNG = 'data:image/png;base64,iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAQAAAC1HAwCAAAAC0lEQVR42mNkYAAAAAYAAjCB0C8AAAAASUVORK5CYII=';

function fail(fileName: string, what: string): never {
  throw new SketchExpressError(`${fileName}: ${what}`, { file: fileName });
}

/**
 * The glTF JSON of a .glb or .gltf, checked before three.js sees it, so a bad file gets a
 * precise message instead of a loader stack: truncated GLB chunks, external buffers (a lone
 * .gltf cannot bring them), compression without a decoder.
 */
export function readGltfJson(bytes: Uint8Array, fileName: string, { externalBuffers = false } = {}): { json: Record<string, unknown>; binary: boolean } {
  if (bytes.byteLength === 0) fail(fileName, 'the file is empty');
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  let text: string;
  let binary = false;
  if (bytes.byteLength >= 4 && view.getUint32(0, true) === GLB_MAGIC) {
    binary = true;
    if (bytes.byteLength < 20) fail(fileName, `the GLB is truncated (${bytes.byteLength} bytes, not even a header and a chunk)`);
    const version = view.getUint32(4, true);
    if (version !== 2) fail(fileName, `GLB version ${version} is not supported (only glTF 2.0)`);
    const declared = view.getUint32(8, true);
    if (declared > bytes.byteLength) fail(fileName, `the GLB is truncated: its header says ${declared} bytes, the file has ${bytes.byteLength}`);
    const jsonLength = view.getUint32(12, true);
    if (view.getUint32(16, true) !== CHUNK_JSON) fail(fileName, 'the GLB does not start with a JSON chunk');
    if (20 + jsonLength > bytes.byteLength) fail(fileName, `the GLB is truncated inside its JSON chunk (${jsonLength} bytes declared)`);
    text = new TextDecoder().decode(bytes.subarray(20, 20 + jsonLength));
  } else {
    const head = new TextDecoder().decode(bytes.subarray(0, Math.min(256, bytes.byteLength))).trimStart();
    if (looksLikeSetupXml(head)) fail(fileName, 'is a setup (XML), not a model: load it with Setup → Load XML…');
    if (!head.startsWith('{')) fail(fileName, 'not a glTF model (a .glb starts with "glTF", a .gltf with "{")');
    text = new TextDecoder().decode(bytes);
  }
  let json: Record<string, unknown>;
  try {
    json = JSON.parse(text) as Record<string, unknown>;
  } catch (e) {
    fail(fileName, `the glTF JSON is damaged (${(e as Error).message})`);
  }
  if (!json || typeof json !== 'object' || Array.isArray(json)) fail(fileName, 'the glTF JSON is not an object');
  const asset = json.asset as { version?: unknown } | undefined;
  // Our own JSON files, dropped here by mistake: say what they are and where they go.
  if (!asset) {
    const kind = json.format === 'sketch-express-pose' || (json.canvases && typeof json.canvases === 'object') ? 'a pose file: load it with Upload… under Poses'
      : Array.isArray(json.keys) && 'fps' in json ? 'an animation file: load it with Load… on the timeline'
        : Array.isArray(json.strokes) ? 'a strokes file (for `sketch-express solve --strokes`), not a model' : '';
    if (kind) fail(fileName, `this is ${kind}`);
  }
  if (!asset || typeof asset.version !== 'string' || !asset.version.startsWith('2')) {
    fail(fileName, `glTF ${asset && typeof asset.version === 'string' ? asset.version : '(no asset.version)'} is not supported (only glTF 2.0)`);
  }
  const used = [...new Set([...asArray(json.extensionsRequired), ...asArray(json.extensionsUsed)])];
  const blocking = used.filter((e) => NEEDS_DECODER[e]);
  if (blocking.length) {
    fail(fileName, `uses ${blocking.map((e) => NEEDS_DECODER[e]).join(' and ')}, which this app cannot decode; export it uncompressed (e.g. Blender: glTF export without Draco)`);
  }
  const unknown = asArray(json.extensionsRequired).filter((e) => !READABLE_REQUIRED_EXTENSIONS.includes(e));
  if (unknown.length) {
    const list = unknown.map((e) => `"${e}"`).join(', ');
    fail(fileName, `requires the glTF extension${unknown.length > 1 ? 's' : ''} ${list}, which this app does not support (a glTF reader must refuse a file whose required extensions it cannot read); export the model without ${unknown.length > 1 ? 'them' : 'it'}`);
  }
  const external = (json.buffers as { uri?: unknown }[] | undefined ?? []).filter((b) => typeof b?.uri === 'string' && !(b.uri as string).startsWith('data:'));
  if (external.length && !externalBuffers) {
    fail(fileName, `its buffers are in separate files (${external.map((b) => String(b.uri)).join(', ')}): pick or drop the .gltf together with them (or export a single .glb)`);
  }
  return { json, binary };
}

/**
 * A glTF whose textures are KTX2 (`KHR_texture_basisu`, e.g. gltfpack -tc) without them: every
 * material reference to such a texture is removed and the extension dropped, so GLTFLoader reads
 * the rest (posing needs no texture). The GLB's binary chunk is kept as it is. `dropped` = 0: the
 * input unchanged.
 */
export function withoutKtx2Textures(bytes: Uint8Array, read: { json: Record<string, unknown>; binary: boolean }): { bytes: Uint8Array; dropped: number } {
  const json = read.json;
  const textures = (Array.isArray(json.textures) ? json.textures : []) as { extensions?: Record<string, unknown> }[];
  const ktx2 = new Set<number>();
  textures.forEach((t, i) => { if (t?.extensions && 'KHR_texture_basisu' in t.extensions) ktx2.add(i); });
  if (ktx2.size === 0) return { bytes, dropped: 0 };
  const out = structuredClone(json) as Record<string, unknown>;
  const drop = (o: unknown): void => {
    if (!o || typeof o !== 'object') return;
    for (const [k, v] of Object.entries(o as Record<string, unknown>)) {
      if (k.endsWith('Texture') && v && typeof v === 'object' && ktx2.has((v as { index?: number }).index ?? -1)) delete (o as Record<string, unknown>)[k];
      else drop(v);
    }
  };
  drop(out.materials);
  for (const key of ['extensionsUsed', 'extensionsRequired']) {
    if (Array.isArray(out[key])) out[key] = (out[key] as unknown[]).filter((e) => e !== 'KHR_texture_basisu');
  }
  for (const i of ktx2) delete (out.textures as { extensions?: Record<string, unknown> }[])[i].extensions!.KHR_texture_basisu;
  let text = JSON.stringify(out);
  if (!read.binary) return { bytes: new TextEncoder().encode(text), dropped: ktx2.size };
  while (text.length % 4) text += ' ';
  const body = new TextEncoder().encode(text);
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const rest = bytes.subarray(20 + view.getUint32(12, true), view.getUint32(8, true));
  const glb = new Uint8Array(20 + body.length + rest.length);
  const v = new DataView(glb.buffer);
  v.setUint32(0, 0x46546c67, true);
  v.setUint32(4, 2, true);
  v.setUint32(8, glb.length, true);
  v.setUint32(12, body.length, true);
  v.setUint32(16, 0x4e4f534a, true);
  glb.set(body, 20);
  glb.set(rest, 20 + body.length);
  return { bytes: glb, dropped: ktx2.size };
}

function asArray(v: unknown): string[] {
  return Array.isArray(v) ? v.filter((x): x is string => typeof x === 'string') : [];
}

/**
 * Reads a user's model: checks size and structure, parses it with GLTFLoader, and checks the rig
 * (skin, facial joints) with a setup proposal. Throws SketchExpressError naming the file; never
 * touches the session.
 */
export async function importModel(data: ArrayBuffer | Uint8Array, fileName: string, template: BlendshapeTemplate | null = null): Promise<ImportedModel> {
  let bytes = data instanceof Uint8Array ? data : new Uint8Array(data);
  if (bytes.byteLength > MAX_IMPORT_BYTES) {
    fail(fileName, `${(bytes.byteLength / 2 ** 20).toFixed(1)} MiB is over the ${MAX_IMPORT_BYTES / 2 ** 20} MiB limit for imported models`);
  }
  const read = readGltfJson(bytes, fileName);
  const { binary } = read;
  const notes: string[] = [];
  const stripped = withoutKtx2Textures(bytes, read);
  if (stripped.dropped) {
    bytes = stripped.bytes;
    notes.push(`its ${stripped.dropped} KTX2 (Basis Universal) texture${stripped.dropped > 1 ? 's were' : ' was'} left out: this app cannot decode them, so the face shows untextured (an export keeps them)`);
  }
  const manager = new THREE.LoadingManager();
  // External images of a .gltf cannot be fetched from a dropped file; posing needs none.
  manager.setURLModifier((url) => (url.startsWith('data:') || url.startsWith('blob:') ? url : BLANK_PNG));
  const loader = new GLTFLoader(manager).setMeshoptDecoder(MeshoptDecoder);
  const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength) as ArrayBuffer;
  let gltf: Awaited<ReturnType<GLTFLoader['parseAsync']>>;
  try {
    gltf = await loader.parseAsync(binary ? buffer : new TextDecoder().decode(bytes), '');
  } catch (e) {
    fail(fileName, `could not be read as glTF (${e instanceof Error ? e.message : String(e)})`);
  }
  // (a glTF with no scene — only buffers or materials — reads, but holds nothing to show)
  if (!gltf.scene) fail(fileName, 'has no scene (no nodes, meshes or skin): there is nothing to show or pose');
  const root = gltf.scene;
  let joints: Error | null = null;
  try {
    tagGltfMeshes(gltf);
    const { rig, suggestion } = inspectImportedRig(root, bytes.byteLength, fileName);
    // duplicate joint names, joints placed by position: said with the import
    notes.push(...suggestion.notes);
    return { fileName, byteLength: bytes.byteLength, root, rig, notes, suggestion: { ...suggestion, kind: 'joints', weak: [] } };
  } catch (e) {
    // A file whose parts do not fit together (a skin naming a node that is not there, after a
    // damaged write) read, but breaks what walks it: said as damage, not as a script error.
    if (!(e instanceof SketchExpressError)) fail(fileName, `is damaged: its parts do not fit together (${e instanceof Error ? e.message : String(e)}); the Khronos glTF validator (or sketch-express validate) says where`);
    joints = e;
  }
  // No usable facial bones: a head posed by its ARKit blendshapes, when it has them.
  const meshes: THREE.Mesh[] = [];
  root.traverse((o) => { if ((o as THREE.Mesh).isMesh) meshes.push(o as THREE.Mesh); });
  const skin = meshes.reduce<THREE.Mesh | null>((a, m) => (arkitShapeCount(morphsOf(m)) > (a ? arkitShapeCount(morphsOf(a)) : 0) ? m : a), null);
  // (all of its glTF mesh's primitives: a face tool may give the lips a material of their own)
  if (!skin) {
    throw new SketchExpressError(`${joints.message}; nor does any mesh have ARKit-named blendshapes (jawOpen, mouthSmileLeft, …) to pose instead`, { file: fileName });
  }
  root.updateMatrixWorld(true);
  return { fileName, byteLength: bytes.byteLength, root, rig: describeRig(root), notes, suggestion: suggestFromBlendshapes(gltfPrimitives(skin), template, fileName) };
}

/**
 * The auto-setup of a head posed by blendshapes: the template's setup carried over to points of
 * its skin (suggestBlendshapeSetup). The skin must be at rest (morph influences 0).
 */
export function suggestFromBlendshapes(
  skin: THREE.Mesh[],
  template: BlendshapeTemplate | null,
  fileName: string,
  stashes: (StashedMorphs | undefined)[] = [],
): ImportedModel['suggestion'] {
  if (!template) fail(fileName, 'has ARKit blendshapes but no facial joints, and no bundled character with blendshapes is loaded to carry a setup over from');
  const head = meshBlendshapeHead(skin, stashes);
  let suggestion;
  try {
    suggestion = suggestBlendshapeSetup({
      template,
      head,
      surface: createBvhSurface({ positions: head.positions, index: head.index }),
      skinMesh: meshName(skin[0]) || null,
      name: `Auto-setup for ${fileName} (blendshapes)`,
    });
  } catch (e) {
    fail(fileName, (e as Error).message);
  }
  return { setup: suggestion.setup, skipped: [], kind: 'blendshapes', weak: suggestion.placed.filter((p) => p.match < 0.8).map((p) => p.joint) };
}

/** Accepts what automation may pass: bytes, an array of numbers, or base64 text. */
export function toBytes(input: ArrayBuffer | Uint8Array | number[] | string): Uint8Array {
  if (input instanceof Uint8Array) return input;
  if (input instanceof ArrayBuffer) return new Uint8Array(input);
  if (Array.isArray(input)) return Uint8Array.from(input);
  if (typeof input === 'string') {
    const bin = atob(input);
    const out = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; i++) out[i] = bin.charCodeAt(i);
    return out;
  }
  throw new SketchExpressError('importModel: expected bytes (ArrayBuffer, Uint8Array, number[] or base64 text)');
}
