import { parsePose, parseSetup, parseStrokes, type Pose, type Setup } from '@sketch-express/core';
import { readInput, readText, type CliIO } from './io.ts';
import { readModelBytes, type Model } from './model/read-model.ts';

export async function loadModel(io: CliIO, file: string): Promise<Model> {
  return readModelBytes(new Uint8Array(await readInput(io, file)), file);
}

/** Reads a setup and checks its joints against the model's (when given), with line numbers. */
export async function loadSetup(io: CliIO, file: string, model?: Model): Promise<Setup> {
  const text = await readText(io, file);
  return parseSetup(text, { fileName: file, jointNames: model ? model.joints.keys() : undefined });
}

export async function loadPose(io: CliIO, file: string): Promise<Pose> {
  return parsePose(await readText(io, file), file);
}

export async function loadStrokes(io: CliIO, file: string) {
  return parseStrokes(await readText(io, file), file);
}
