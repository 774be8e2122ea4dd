import { SketchExpressError } from '@sketch-express/core';
import { createWebIO, writeUncompressed } from './web-io.ts';
import { BLANK_PNG, readGltfJson } from './import-model.ts';

/** A file given with others (picked or dropped together): its name, its path inside a dropped folder, its bytes. */
export interface GivenFile {
  name: string;
  /** `webkitRelativePath` ("head/textures/skin.png") when a folder was given; else ''. */
  path?: string;
  bytes: Uint8Array;
}

/** The one model made of several files: a single GLB, as the importer reads it. */
export interface PackedModel {
  fileName: string;
  bytes: Uint8Array;
  /** What the user should know (textures that were not given). */
  notes: string[];
}

const BLANK: Uint8Array<ArrayBuffer> = Uint8Array.from(atob(BLANK_PNG.split(',')[1]), (c) => c.charCodeAt(0));

/**
 * A .gltf with its buffers (.bin) and textures, picked or dropped together (as Blender's "glTF
 * Separate" export writes them), packed into one GLB by glTF-Transform: what the importer, the
 * reload and the export then keep. A file referred to by a relative path ("textures/skin.png")
 * is found by that path at the end of a given file's path, else by its name alone. A missing
 * buffer is an error naming it; a missing texture is replaced by a blank one and noted. Other
 * given files are ignored. Throws a SketchExpressError naming the file.
 */
export async function packGltf(files: GivenFile[]): Promise<PackedModel> {
  const models = files.filter((f) => /\.(gltf|glb)$/i.test(f.name));
  if (models.length !== 1) {
    throw new SketchExpressError(models.length
      ? `${models.map((f) => f.name).join(', ')}: give one model at a time (with its .bin and texture files)`
      : `${files.map((f) => f.name).join(', ')}: none of these is a glTF model (.glb or .gltf)`);
  }
  const model = models[0];
  if (/\.glb$/i.test(model.name)) return { fileName: model.name, bytes: model.bytes, notes: [] };
  const { json } = readGltfJson(model.bytes, model.name, { externalBuffers: true });
  const base = dirOf(model.path || model.name);
  const find = (uri: string): GivenFile | null => {
    let rel: string;
    try { rel = decodeURIComponent(uri); } catch { rel = uri; }
    rel = rel.replace(/^\.\//, '');
    const full = (base ? `${base}/${rel}` : rel).toLowerCase();
    const name = rel.split('/').pop()!.toLowerCase();
    return files.find((f) => (f.path || f.name).toLowerCase() === full)
      ?? files.find((f) => (f.path || f.name).toLowerCase().endsWith(`/${rel.toLowerCase()}`))
      ?? files.find((f) => f.name.toLowerCase() === name)
      ?? null;
  };
  const { gltfResources } = await import('@sketch-express/three/gltf');
  const { resources, missingBuffers, missingImages } = await gltfResources(json, async (uri) => find(uri)?.bytes ?? null);
  if (missingBuffers.length) {
    throw new SketchExpressError(`${model.name}: its data ${missingBuffers.join(', ')} ${missingBuffers.length > 1 ? 'were' : 'was'} not given: pick or drop the .gltf together with ${missingBuffers.length > 1 ? 'those files' : 'that file'} (or export a single .glb)`, { file: model.name });
  }
  for (const uri of missingImages) resources[uri] = BLANK; // a 1×1 stand-in
  const io = await createWebIO();
  let bytes: Uint8Array;
  try {
    bytes = await writeUncompressed(io, await io.readJSON({ json: json as never, resources }));
  } catch (e) {
    throw new SketchExpressError(`${model.name}: could not be read with its files (${(e as Error).message})`, { file: model.name });
  }
  const notes = missingImages.length
    ? [`its texture${missingImages.length > 1 ? 's' : ''} ${missingImages.join(', ')} ${missingImages.length > 1 ? 'were' : 'was'} not given, so the face shows untextured there (and an export has blank images)`]
    : [];
  return { fileName: model.name, bytes, notes };
}

function dirOf(path: string): string {
  const i = path.lastIndexOf('/');
  return i < 0 ? '' : path.slice(0, i).toLowerCase();
}
