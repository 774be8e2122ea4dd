import { dirname, extname, join } from 'node:path';
import { MAX_ANIMATION_BYTES, parseAnimation, parseFaceCapture, parsePose, parseSetup, parseStrokes, readJsonInput, SketchExpressError } from '@sketch-express/core';
import { parseCommandArgs } from '../args.ts';
import { readInput, UsageError, type CliIO } from '../io.ts';
import { loadModel } from '../load.ts';
import { findBlendshapeMesh, skinJoints, targetNames } from '@sketch-express/three/gltf';

export const VALIDATE_USAGE = 'sketch-express validate FILE [--json]   (setup .xml; pose, strokes or animation .json; face capture .csv; model .glb or .gltf)';

/**
 * Checks one file and says what it is. Models also go through the Khronos glTF validator.
 * Exit 0 when valid, 1 with `error: …` naming the problem otherwise.
 */
export async function validateCommand(argv: string[], io: CliIO): Promise<number> {
  const { values, positionals } = parseCommandArgs('validate', argv, { json: { type: 'boolean' } }, true);
  if (positionals.length !== 1) throw new UsageError('validate: give exactly one FILE');
  const file = positionals[0];
  let report: Record<string, unknown>;
  try {
    report = await check(io, file);
  } catch (e) {
    // --json: stdout is still one JSON object, the error in it (and on stderr, as always)
    if (values.json && e instanceof SketchExpressError) io.stdout(JSON.stringify({ file, valid: false, error: e.message }) + '\n');
    throw e;
  }
  if (values.json) io.stdout(JSON.stringify({ file, valid: true, ...report }) + '\n');
  else io.stdout(`${file}: valid ${report.kind} (${Object.entries(report).filter(([k]) => k !== 'kind' && k !== 'warningMessages').map(([k, v]) => `${k}: ${Array.isArray(v) ? v.length : v}`).join(', ')})\n${
    Array.isArray(report.warningMessages) ? report.warningMessages.map((m) => `  warning: ${m}\n`).join('') : ''}`);
  return 0;
}

/** What `file` is, as a report; throws a SketchExpressError naming what is wrong. */
async function check(io: CliIO, file: string): Promise<Record<string, unknown>> {
  const bytes = await readInput(io, file);
  const ext = extname(file).toLowerCase();
  let report: Record<string, unknown>;
  if (ext === '.glb' || ext === '.gltf') {
    const { validateBytes, validateString } = await import('gltf-validator');
    // A .gltf's buffers and textures are read next to it (uris are percent-encoded).
    const external = async (uri: string) => new Uint8Array(await readInput(io, join(dirname(file), decodeURIComponent(uri))));
    let result;
    try {
      result = ext === '.gltf'
        ? await validateString(bytes.toString('utf8'), { maxIssues: 20, uri: file, externalResourceFunction: external })
        : await validateBytes(new Uint8Array(bytes), { maxIssues: 20 });
    } catch (e) {
      // (the validator rejects with a plain string for what is no glTF at all)
      if (e instanceof SketchExpressError) throw e;
      const why = e instanceof Error ? e.message : String(e);
      throw new SketchExpressError(`${file}: not a glTF ${ext === '.glb' ? 'binary (GLB)' : 'file'} the Khronos validator can read (${bytes.byteLength === 0 ? 'the file is empty' : why})`, { file });
    }
    const errors = result.issues.numErrors;
    if (errors > 0) {
      const first = result.issues.messages.filter((m: { severity: number }) => m.severity === 0).slice(0, 3);
      throw new SketchExpressError(
        `${file}: ${errors} glTF validation error(s): ${first.map((m: { code: string; message: string; pointer?: string }) => `${m.code} ${m.message}${m.pointer ? ` at ${m.pointer}` : ''}`).join('; ')}`,
        { file },
      );
    }
    const model = await loadModel(io, file);
    // No skin: still a model to pose when a mesh has ARKit blendshapes (setup suggest --by blendshapes).
    const head = findBlendshapeMesh(model);
    if (model.joints.size === 0 && !head) {
      throw new SketchExpressError(`${file}: valid glTF but it has no skin (no joints to pose) and no named ARKit blendshapes (morph targets) to pose instead`, { file });
    }
    // Two joints of one name: a setup can name only one of them (the first in the scene is posed).
    const shared = skinJoints(model.document).duplicates.map((d) =>
      `DUPLICATE_JOINT_NAME ${d.count} joints of the skin are named "${d.joint}": a setup names joints, so only the first in the scene is posed; rename them apart to pose each`);
    const warningMessages = [...shared, ...result.issues.messages.filter((m: { severity: number }) => m.severity === 1)
      .map((m: { code: string; message: string; pointer?: string }) => `${m.code} ${m.message}${m.pointer ? ` at ${m.pointer}` : ''}`)];
    report = {
      kind: model.joints.size ? 'model' : 'blendshape head',
      joints: model.joints.size,
      ...(head ? { blendshapeMesh: head.name, blendshapes: targetNames(model, head, '').length } : {}),
      // (a mesh's parts by material, which colliders may name, are listed under it, not as meshes)
      meshes: model.meshes.filter((m) => !m.partOf).map((m) => ({
        name: m.name, vertices: m.positions.length / 3, triangles: m.index.length / 3, skinned: m.skinned,
        ...(m.parts ? { parts: m.parts.map((p) => ({ name: p.name, vertices: p.positions.length / 3, triangles: p.index.length / 3 })) } : {}),
      })),
      warnings: result.issues.numWarnings + shared.length,
      warningMessages,
    };
  } else if (ext === '.xml') {
    const setup = parseSetup(bytes.toString('utf8'), { fileName: file });
    const joints = setup.canvases.reduce((s, c) => s + c.jointNames.length, 0);
    report = setup.skinPoints
      ? { kind: 'setup of skin points (a head posed by blendshapes)', canvases: setup.canvases.length, skinPoints: joints }
      : { kind: 'setup', canvases: setup.canvases.length, joints };
  } else if (ext === '.json') {
    const { data } = readJsonInput(bytes.toString('utf8'), file, MAX_ANIMATION_BYTES, 'file');
    if (data && typeof data === 'object' && 'strokes' in data) {
      report = { kind: 'strokes', strokes: parseStrokes(data, file).length };
    } else if (data && typeof data === 'object' && 'keys' in data) {
      const animation = parseAnimation(data, file);
      report = { kind: 'animation', keys: animation.keys.length, fps: animation.fps, interpolation: animation.interpolation };
    } else if (data && typeof data === 'object' && 'canvases' in data) {
      const pose = parsePose(data, file);
      report = { kind: 'pose', canvases: Object.keys(pose.canvases).length, ...(pose.gaze ? { gaze: pose.gaze } : {}) };
    } else {
      throw new SketchExpressError(`${file}: JSON with none of "strokes" (a strokes file), "canvases" (a pose) or "keys" (an animation)`, { file });
    }
  } else if (ext === '.csv') {
    const capture = parseFaceCapture(bytes.toString('utf8'), { fileName: file });
    report = {
      kind: 'face capture',
      frames: capture.times.length,
      seconds: capture.times[capture.times.length - 1],
      fps: capture.fps,
      blendshapes: capture.shapes.length,
      ignored: capture.ignored,
      clamped: capture.clamped,
    };
  } else {
    throw new SketchExpressError(`${file}: unknown file type "${ext || '(none)'}"; expected .xml, .json, .csv or .glb`, { file });
  }
  return report;
}
