import type { Document, WebIO } from '@gltf-transform/core';
import type { DocumentTurn } from '@sketch-express/three/gltf';
import { MeshoptDecoder } from 'three/examples/jsm/libs/meshopt_decoder.module.js';

/**
 * glTF-Transform's browser I/O, loaded on first use (it is not in the app's first bundle): every
 * extension it knows is kept; a meshopt-compressed file is read with three's decoder (already
 * loaded for the importer).
 */
export async function createWebIO(): Promise<WebIO> {
  const [{ WebIO, Logger }, { ALL_EXTENSIONS }] = await Promise.all([import('@gltf-transform/core'), import('@gltf-transform/extensions')]);
  await MeshoptDecoder.ready;
  return new WebIO()
    .setLogger(new Logger(Logger.Verbosity.ERROR))
    .registerExtensions(ALL_EXTENSIONS)
    .registerDependencies({ 'meshopt.decoder': MeshoptDecoder });
}

/**
 * A GLB of the document, meshopt compression dropped: no encoder ships with the app. A document
 * turned to face the front (describeDocument) is written in its own axes.
 */
export async function writeUncompressed(io: WebIO, document: Document, turn: DocumentTurn | null = null): Promise<Uint8Array> {
  for (const e of document.getRoot().listExtensionsUsed()) if (e.extensionName === 'EXT_meshopt_compression') e.dispose();
  const { writeUnturned } = await import('@sketch-express/three/gltf');
  return writeUnturned(turn, () => io.writeBinary(document));
}
