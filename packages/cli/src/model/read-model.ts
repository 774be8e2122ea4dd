import { Document, Logger, NodeIO } from '@gltf-transform/core';
import { ALL_EXTENSIONS } from '@gltf-transform/extensions';
import { MeshoptDecoder, MeshoptEncoder } from 'meshoptimizer';
import { SketchExpressError } from '@sketch-express/core';
import { describeDocument, gltfResources, writeUnturned, type Model } from '@sketch-express/three/gltf';

export { describeDocument, findSkinMesh, type Model, type ModelMesh } from '@sketch-express/three/gltf';

/** Larger than any face model we expect; refuses to parse arbitrary huge files. */
export const MAX_MODEL_BYTES = 100 * 1024 * 1024;

/** glTF I/O for the CLI. Its logger only reports errors: notices such as "sparse accessors have
 * >50% non-zero elements" are about files we pass through untouched and would break `--json`-
 * style output on stderr-watching tools. Every Khronos and EXT extension glTF-Transform knows is
 * read and written back, meshopt-compressed files (gltfpack's output) included; Draco needs a
 * decoder we do not ship, and says so. */
export async function createIO(): Promise<NodeIO> {
  await Promise.all([MeshoptDecoder.ready, MeshoptEncoder.ready]);
  return new NodeIO()
    .setLogger(new Logger(Logger.Verbosity.ERROR))
    .registerExtensions(ALL_EXTENSIONS)
    .registerDependencies({ 'meshopt.decoder': MeshoptDecoder, 'meshopt.encoder': MeshoptEncoder });
}

/** The model's document as a GLB, in the file's own axes (a face turned to the front for the engine is turned back). */
export async function writeModel(model: Model): Promise<Uint8Array> {
  const io = await createIO();
  return writeUnturned(model.turn, () => io.writeBinary(model.document));
}

/** Reads a GLB from bytes (the size is checked first) and describes it for the engine. */
export async function readModelBytes(bytes: Uint8Array, file: string): Promise<Model> {
  if (bytes.byteLength > MAX_MODEL_BYTES) {
    throw new SketchExpressError(`${file}: ${(bytes.byteLength / 2 ** 20).toFixed(1)} MiB is over the ${MAX_MODEL_BYTES / 2 ** 20} MiB limit`, { file });
  }
  const json = glbJson(bytes);
  checkExtensions(json, file);
  checkAccessorBounds(json, file);
  let document: Document;
  try {
    document = await (await createIO()).readBinary(bytes);
  } catch (e) {
    throw new SketchExpressError(`${file}: not a readable GLB (${(e as Error).message})`, { file });
  }
  return describeDamaged(document, file);
}

/** describeDocument, a damaged file's script error (a skin naming a missing node, say) said as damage. */
function describeDamaged(document: Document, file: string): Model {
  try {
    return describeDocument(document, file);
  } catch (e) {
    if (e instanceof SketchExpressError) throw e.message.startsWith(`${file}: `) ? e : new SketchExpressError(`${file}: ${e.message}`, { file });
    throw new SketchExpressError(`${file}: the model is damaged: its parts do not fit together (${(e as Error).message}); sketch-express validate ${file} says where`, { file });
  }
}

/**
 * Reads a .gltf and the files it names (buffers, textures; relative to it, as Blender's "glTF
 * Separate" writes them) and describes it for the engine. `read` gives a named file's bytes
 * (the size checked first) and throws a SketchExpressError naming it; a file the .gltf names
 * that is not there gets a message saying which.
 */
export async function readModelGltf(text: string, file: string, read: (uri: string) => Promise<Uint8Array>): Promise<Model> {
  let json: { buffers?: { uri?: unknown }[]; images?: { uri?: unknown }[] };
  try {
    json = JSON.parse(text);
  } catch (e) {
    throw new SketchExpressError(`${file}: the glTF JSON is damaged (${(e as Error).message})`, { file });
  }
  if (!json || typeof json !== 'object') throw new SketchExpressError(`${file}: the glTF JSON is not an object`, { file });
  const failed: Record<string, string> = {};
  const { resources, missingBuffers, missingImages } = await gltfResources(json, (uri) => read(uri).catch((err: Error) => {
    failed[uri] = err.message;
    return null;
  }));
  const missing = [...missingBuffers, ...missingImages][0];
  if (missing !== undefined) {
    throw new SketchExpressError(`${file}: names ${missing}, which could not be read (${failed[missing]}); keep the .gltf next to its .bin and textures, or export a single .glb`, { file });
  }
  const total = Object.values(resources).reduce((n, b) => n + b.byteLength, text.length);
  if (total > MAX_MODEL_BYTES) throw new SketchExpressError(`${file}: with its files over the ${MAX_MODEL_BYTES / 2 ** 20} MiB limit`, { file });
  checkExtensions(json, file);
  checkAccessorBounds(json, file);
  let document: Document;
  try {
    document = await (await createIO()).readJSON({ json: json as never, resources });
  } catch (e) {
    throw new SketchExpressError(`${file}: not a readable glTF (${(e as Error).message})`, { file });
  }
  return describeDamaged(document, file);
}

const COMPONENT_BYTES: Record<number, number> = { 5120: 1, 5121: 1, 5122: 2, 5123: 2, 5125: 4, 5126: 4 };
const TYPE_COMPONENTS: Record<string, number> = { SCALAR: 1, VEC2: 2, VEC3: 3, VEC4: 4, MAT2: 4, MAT3: 9, MAT4: 16 };

/**
 * Every accessor fits in its buffer view (offset + stride · (count − 1) + element size ≤ the
 * view's length): one whose count runs past it (a damaged or hand-edited file) would be read into
 * the next view's bytes, or short, and written back as an invalid glTF. `json` is the glTF JSON
 * (a GLB's first chunk); anything it cannot tell is left to the reader.
 */
function checkAccessorBounds(json: unknown, file: string): void {
  const g = json as { accessors?: unknown[]; bufferViews?: { byteLength?: unknown; byteStride?: unknown }[] } | null;
  if (!g || !Array.isArray(g.accessors) || !Array.isArray(g.bufferViews)) return;
  g.accessors.forEach((raw, i) => {
    const a = raw as { bufferView?: unknown; byteOffset?: unknown; count?: unknown; componentType?: unknown; type?: unknown; name?: unknown } | null;
    if (!a || typeof a.bufferView !== 'number' || typeof a.count !== 'number') return;
    const view = g.bufferViews![a.bufferView];
    const bytes = COMPONENT_BYTES[a.componentType as number];
    const components = TYPE_COMPONENTS[a.type as string];
    if (!view || typeof view.byteLength !== 'number' || !bytes || !components) return;
    const element = bytes * components;
    const stride = typeof view.byteStride === 'number' && view.byteStride > 0 ? view.byteStride : element;
    const offset = typeof a.byteOffset === 'number' ? a.byteOffset : 0;
    const need = a.count > 0 ? offset + stride * (a.count - 1) + element : 0;
    if (need > view.byteLength) {
      throw new SketchExpressError(`${file}: accessor ${i}${typeof a.name === 'string' && a.name ? ` ("${a.name}")` : ''} holds ${a.count} ${a.type} elements, ${need} bytes, but its buffer view ${a.bufferView} has ${view.byteLength}: the file is damaged (sketch-express validate ${file} says more)`, { file });
    }
  });
}

/**
 * Draco-compressed meshes need a decoder the CLI does not ship, and an extension the file
 * requires but glTF-Transform cannot read would be lost on export: both are said in words (the
 * reader's own messages name a decoder's internals, such as "reading 'DT_FLOAT32'").
 */
function checkExtensions(json: unknown, file: string): void {
  const g = json as { extensionsUsed?: unknown; extensionsRequired?: unknown } | null;
  if (!g || typeof g !== 'object') return;
  const list = (v: unknown) => (Array.isArray(v) ? v.filter((e): e is string => typeof e === 'string') : []);
  if ([...list(g.extensionsUsed), ...list(g.extensionsRequired)].includes('KHR_draco_mesh_compression')) {
    throw new SketchExpressError(`${file}: its meshes use Draco compression (KHR_draco_mesh_compression), which sketch-express cannot decode; export it uncompressed (e.g. Blender: glTF export without Draco) or with meshopt compression`, { file });
  }
  const known = new Set<string>(ALL_EXTENSIONS.map((e) => e.EXTENSION_NAME));
  const unknown = list(g.extensionsRequired).filter((e) => !known.has(e));
  if (unknown.length) {
    throw new SketchExpressError(`${file}: requires the glTF extension${unknown.length > 1 ? 's' : ''} ${unknown.map((e) => `"${e}"`).join(', ')}, which sketch-express cannot read; export the model without ${unknown.length > 1 ? 'them' : 'it'}`, { file });
  }
}

/** A GLB's JSON chunk, parsed; null when the bytes do not hold one (the reader then says what is wrong). */
function glbJson(bytes: Uint8Array): unknown {
  if (bytes.byteLength < 20) return null;
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  if (view.getUint32(0, true) !== 0x46546c67 || view.getUint32(16, true) !== 0x4e4f534a) return null; // 'glTF', 'JSON'
  const length = view.getUint32(12, true);
  if (20 + length > bytes.byteLength) return null;
  try {
    return JSON.parse(new TextDecoder().decode(bytes.subarray(20, 20 + length)));
  } catch {
    return null;
  }
}
