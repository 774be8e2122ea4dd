import { basename } from 'node:path';
import { serializeSetup, SketchExpressError, suggestBlendshapeSetup, suggestSetup, type Setup } from '@sketch-express/core';
import { createBvhSurface } from '@sketch-express/three';
import { describeModelRig, findBlendshapeMesh, findSkinMesh, readBlendshapeHead, type Model } from '@sketch-express/three/gltf';
import { oneOf, outputFile, parseCommandArgs } from '../args.ts';
import { report, UsageError, writeAtomic, type CliIO } from '../io.ts';
import { loadModel, loadSetup } from '../load.ts';
import { defaultCharacter } from './characters.ts';

export const SETUP_USAGE = `sketch-express setup suggest MODEL.glb [--by joints|blendshapes] [--out setup.xml] [--json]   (auto-setup; XML on stdout)`;

/** `setup suggest`: proposes a setup from the model's joint names and positions. */
export async function setupCommand(argv: string[], io: CliIO): Promise<number> {
  const [sub, ...rest] = argv;
  if (sub !== 'suggest') throw new UsageError(`setup: unknown subcommand ${sub ? `"${sub}"` : '(none)'}; expected "suggest"`);
  const { values, positionals } = parseCommandArgs('setup suggest', rest, { out: { type: 'string' }, json: { type: 'boolean' }, by: { type: 'string' } }, true);
  outputFile('setup suggest', 'out', values.out, '.xml');
  if (positionals.length !== 1) throw new UsageError('setup suggest: give exactly one MODEL.glb');
  const by = oneOf('setup suggest', 'by', values.by, ['joints', 'blendshapes'] as const);
  const file = positionals[0];
  const model = await loadModel(io, file);
  // No --by: facial joints when the model has them, else its ARKit blendshapes.
  const blendshapeMesh = findBlendshapeMesh(model);
  if (by === 'blendshapes' || (by === undefined && blendshapeMesh && !hasFacialJoints(model))) {
    if (!blendshapeMesh) {
      throw new SketchExpressError(`${file}: no mesh has named ARKit blendshapes (jawOpen, mouthSmileLeft, eyeBlinkLeft, … in mesh.extras.targetNames); nothing to set up by blendshapes`, { file });
    }
    return suggestByBlendshapes(io, file, model, blendshapeMesh, values);
  }
  let suggestion;
  try {
    suggestion = suggestSetup({ ...describeModelRig(model), name: `Auto-setup for ${basename(file)}` });
  } catch (e) {
    throw Object.assign(e as Error, { message: `${file}: ${(e as Error).message}` });
  }
  if (model.turn) suggestion.notes.unshift(model.turn.note);
  const xml = serializeSetup(suggestion.setup);
  if (values.out) await writeAtomic(io, values.out, xml);
  if (values.json) {
    report(io, JSON.stringify({
      setup: suggestion.setup, assigned: suggestion.assigned, skipped: suggestion.skipped, faceSize: suggestion.faceSize,
      duplicates: suggestion.duplicates, notes: suggestion.notes,
    }) + '\n');
  } else if (!values.out) {
    report(io, xml);
  }
  const { canvases } = suggestion.setup;
  io.stderr(
    `note: ${canvases.length} canvases, ${canvases.reduce((s, c) => s + c.jointNames.length, 0)} joints (${canvases.map((c) => `${c.id}: ${c.jointNames.length}`).join(', ')})` +
      (suggestion.skipped.length ? `; skipped ${suggestion.skipped.map((s) => `"${s.joint}"`).join(', ')}` : '') +
      '\n' +
      suggestion.notes.map((n) => `warning: ${n}\n`).join(''),
  );
  return 0;
}

function hasFacialJoints(model: Model): boolean {
  try {
    suggestSetup({ joints: [...model.joints].map(([name, position]) => ({ name, position, parent: model.jointParents.get(name) ?? null })) });
    return true;
  } catch {
    return false;
  }
}

/**
 * A head posed by blendshapes: the bundled default character's setup carried over to the head's
 * skin points (suggestBlendshapeSetup), so poses made on the cast apply to it.
 */
async function suggestByBlendshapes(
  io: CliIO,
  file: string,
  model: Model,
  skin: Model['meshes'][number],
  values: { out?: string; json?: boolean },
): Promise<number> {
  const character = await defaultCharacter(io);
  const templateModel = await loadModel(io, character.model);
  const templateSetup: Setup = await loadSetup(io, character.setup, templateModel);
  const template = {
    setup: templateSetup,
    rest: templateModel.joints,
    head: readBlendshapeHead(templateModel, findSkinMesh(templateModel, templateSetup.skinMesh)),
  };
  let suggestion;
  try {
    suggestion = suggestBlendshapeSetup({
      template,
      head: readBlendshapeHead(model, skin),
      surface: createBvhSurface(skin),
      skinMesh: skin.name || null,
      name: `Auto-setup for ${basename(file)} (blendshapes)`,
    });
  } catch (e) {
    if (!(e instanceof SketchExpressError) || e.message.startsWith(file)) throw e;
    throw new SketchExpressError(`${file}: ${e.message}`, { file });
  }
  const xml = serializeSetup(suggestion.setup);
  if (values.out) await writeAtomic(io, values.out, xml);
  if (values.json) report(io, JSON.stringify({ setup: suggestion.setup, placed: suggestion.placed, sharedShapes: suggestion.sharedShapes }) + '\n');
  else if (!values.out) report(io, xml);
  const weak = suggestion.placed.filter((p) => p.match < 0.8);
  io.stderr(
    `note: ${suggestion.setup.canvases.length} canvases, ${suggestion.placed.length} skin points on "${skin.name || '(unnamed mesh)'}", carried over from ${basename(character.setup)} ` +
      `by ${suggestion.sharedShapes.length} shared blendshapes; the head is posed through its blendshapes` +
      (weak.length ? `; weak matches (check them): ${weak.map((p) => `"${p.joint}" ${p.match.toFixed(2)}`).join(', ')}` : '') +
      '\n',
  );
  return 0;
}
