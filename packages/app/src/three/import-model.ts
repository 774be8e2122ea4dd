import * as THREE from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { inspectImportedRig, MAX_IMPORT_BYTES, type RigDescription } from '@sketch-express/three';
import { SketchExpressError, type SetupSuggestion } from '@sketch-express/core';

/** A user's model, read and checked, not yet part of the session. */
export interface ImportedModel {
  fileName: string;
  byteLength: number;
  root: THREE.Object3D;
  rig: RigDescription;
  suggestion: SetupSuggestion;
}

const GLB_MAGIC = 0x46546c67; // "glTF"
const CHUNK_JSON = 0x4e4f534a;
/** Extensions that need a decoder the app does not ship; without one GLTFLoader cannot read the meshes. */
const NEEDS_DECODER: Record<string, string> = {
  KHR_draco_mesh_compression: 'Draco mesh compression',
  EXT_meshopt_compression: 'meshopt compression',
  KHR_texture_basisu: 'Basis Universal (KTX2) textures',
  KHR_mesh_quantization: '', // supported by GLTFLoader
};
/** A 1×1 transparent PNG: stands in for external images (posing needs no textures). */
const BLANK_PNG = 'data:image/png;base64,iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAQAAAC1HAwCAAAAC0lEQVR42mNkYAAAAAYAAjCB0C8AAAAASUVORK5CYII=';

function fail(fileName: string, what: string): never {
  throw new SketchExpressError(`${fileName}: ${what}`, { file: fileName });
}

/**
 * The glTF JSON of a .glb or .gltf, checked before three.js sees it, so a bad file gets a
 * precise message instead of a loader stack: truncated GLB chunks, external buffers (a lone
 * .gltf cannot bring them), compression without a decoder.
 */
export function readGltfJson(bytes: Uint8Array, fileName: string): { json: Record<string, unknown>; binary: boolean } {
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
    const head = new TextDecoder().decode(bytes.subarray(0, Math.min(64, bytes.byteLength))).trimStart();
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
  if (!asset || typeof asset.version !== 'string' || !asset.version.startsWith('2')) {
    fail(fileName, `glTF ${asset && typeof asset.version === 'string' ? asset.version : '(no asset.version)'} is not supported (only glTF 2.0)`);
  }
  const used = [...new Set([...asArray(json.extensionsRequired), ...asArray(json.extensionsUsed)])];
  const blocking = used.filter((e) => NEEDS_DECODER[e]);
  if (blocking.length) {
    fail(fileName, `uses ${blocking.map((e) => NEEDS_DECODER[e]).join(' and ')}, which this app cannot decode; export it uncompressed (e.g. Blender: glTF export without Draco)`);
  }
  const external = (json.buffers as { uri?: unknown }[] | undefined ?? []).filter((b) => typeof b?.uri === 'string' && !(b.uri as string).startsWith('data:'));
  if (external.length) {
    fail(fileName, `its buffers are in separate files (${external.map((b) => String(b.uri)).join(', ')}); export a single .glb (glTF binary) instead`);
  }
  return { json, binary };
}

function asArray(v: unknown): string[] {
  return Array.isArray(v) ? v.filter((x): x is string => typeof x === 'string') : [];
}

/**
 * Reads a user's model: checks size and structure, parses it with GLTFLoader, and checks the rig
 * (skin, facial joints) with a setup proposal. Throws SketchExpressError naming the file; never
 * touches the session.
 */
export async function importModel(data: ArrayBuffer | Uint8Array, fileName: string): Promise<ImportedModel> {
  const bytes = data instanceof Uint8Array ? data : new Uint8Array(data);
  if (bytes.byteLength > MAX_IMPORT_BYTES) {
    fail(fileName, `${(bytes.byteLength / 2 ** 20).toFixed(1)} MiB is over the ${MAX_IMPORT_BYTES / 2 ** 20} MiB limit for imported models`);
  }
  const { binary } = readGltfJson(bytes, fileName);
  const manager = new THREE.LoadingManager();
  // External images of a .gltf cannot be fetched from a dropped file; posing needs none.
  manager.setURLModifier((url) => (url.startsWith('data:') || url.startsWith('blob:') ? url : BLANK_PNG));
  const loader = new GLTFLoader(manager);
  const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength) as ArrayBuffer;
  let gltf: Awaited<ReturnType<GLTFLoader['parseAsync']>>;
  try {
    gltf = await loader.parseAsync(binary ? buffer : new TextDecoder().decode(bytes), '');
  } catch (e) {
    fail(fileName, `could not be read as glTF (${e instanceof Error ? e.message : String(e)})`);
  }
  const root = gltf.scene;
  const { rig, suggestion } = inspectImportedRig(root, bytes.byteLength, fileName);
  return { fileName, byteLength: bytes.byteLength, root, rig, suggestion };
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
