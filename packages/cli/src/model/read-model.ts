import { Document, Logger, NodeIO } from '@gltf-transform/core';
import { ALL_EXTENSIONS } from '@gltf-transform/extensions';
import { MeshoptDecoder, MeshoptEncoder } from 'meshoptimizer';
import { SketchExpressError } from '@sketch-express/core';
import { describeDocument, type Model } from '@sketch-express/three/gltf';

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
  return describeDocument(document, file);
}
