import { dirname, join } from 'node:path';
import { parsePose, parseSetup, parseStrokes, type Pose, type Setup } from '@sketch-express/core';
import { noSkinError } from '@sketch-express/three/gltf';
import { readInput, readText, type CliIO } from './io.ts';
import { readModelBytes, readModelGltf, type Model } from './model/read-model.ts';

/** A model file: a .glb, or a .gltf with the files it names next to it. */
export async function loadModel(io: CliIO, file: string): Promise<Model> {
  const bytes = new Uint8Array(await readInput(io, file));
  if (!/\.gltf$/i.test(file)) return readModelBytes(bytes, file);
  // (relative to the .gltf's folder: its uris are percent-encoded)
  const dir = dirname(file);
  return readModelGltf(new TextDecoder().decode(bytes), file, async (uri) => {
    let rel = uri;
    try { rel = decodeURIComponent(uri); } catch { /* as written */ }
    return new Uint8Array(await readInput(io, join(dir, rel)));
  });
}

/** Reads a setup and checks its joints against the model's (when given), with line numbers. */
export async function loadSetup(io: CliIO, file: string, model?: Model): Promise<Setup> {
  const text = await readText(io, file);
  // A model with no skin: it is the model that is wrong, not each joint the setup names.
  if (model && model.joints.size === 0) {
    const setup = parseSetup(text, { fileName: file });
    if (!setup.skinPoints && setup.canvases.some((c) => c.jointNames.length)) throw noSkinError(model.file, file);
  }
  return parseSetup(text, { fileName: file, jointNames: model ? model.joints.keys() : undefined });
}

export async function loadPose(io: CliIO, file: string): Promise<Pose> {
  return parsePose(await readText(io, file), file);
}

export async function loadStrokes(io: CliIO, file: string) {
  return parseStrokes(await readText(io, file), file);
}
