import { Document, Logger, NodeIO } from '@gltf-transform/core';
import { ALL_EXTENSIONS } from '@gltf-transform/extensions';
import { MeshoptDecoder, MeshoptEncoder } from 'meshoptimizer';
import { SketchExpressError } from '@sketch-express/core';
import { describeDocument, gltfResources, type Model } from '@sketch-express/three/gltf';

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

/** Reads a GLB from bytes (the size is checked first) and describes it for the engine. */
export async function readModelBytes(bytes: Uint8Array, file: string): Promise<Model> {
  if (bytes.byteLength > MAX_MODEL_BYTES) {
    throw new SketchExpressError(`${file}: ${(bytes.byteLength / 2 ** 20).toFixed(1)} MiB is over the ${MAX_MODEL_BYTES / 2 ** 20} MiB limit`, { file });
  }
  let document: Document;
  try {
    document = await (await createIO()).readBinary(bytes);
  } catch (e) {
    throw new SketchExpressError(`${file}: not a readable GLB (${(e as Error).message})`, { file });
  }
  checkAccessors(document, file);
  return describeDocument(document, file);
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
  let document: Document;
  try {
    document = await (await createIO()).readJSON({ json: json as never, resources });
  } catch (e) {
    throw new SketchExpressError(`${file}: not a readable glTF (${(e as Error).message})`, { file });
  }
  checkAccessors(document, file);
  return describeDocument(document, file);
}

/**
 * Every accessor holds whole elements: one whose count runs past its buffer (a damaged or
 * hand-edited file) is read short, and would be written back as an invalid glTF.
 */
function checkAccessors(document: Document, file: string): void {
  document.getRoot().listAccessors().forEach((a, i) => {
    const n = a.getArray()?.length ?? 0;
    const size = a.getElementSize();
    if (n % size !== 0) {
      throw new SketchExpressError(`${file}: accessor ${i}${a.getName() ? ` ("${a.getName()}")` : ''} holds ${n} values, not a whole number of ${a.getType()} elements (${size} each): its count runs past its buffer; the file is damaged (sketch-express validate ${file} says more)`, { file });
    }
  });
}
