import { basename } from 'node:path';
import { serializeSetup, suggestSetup } from '@sketch-express/core';
import { parseCommandArgs } from '../args.ts';
import { UsageError, writeAtomic, type CliIO } from '../io.ts';
import { loadModel } from '../load.ts';

export const SETUP_USAGE = 'sketch-express setup suggest MODEL.glb [--out setup.xml] [--json]   (auto-setup; XML on stdout)';

/** `setup suggest`: proposes a setup from the model's joint names and positions. */
export async function setupCommand(argv: string[], io: CliIO): Promise<number> {
  const [sub, ...rest] = argv;
  if (sub !== 'suggest') throw new UsageError(`setup: unknown subcommand ${sub ? `"${sub}"` : '(none)'}; expected "suggest"`);
  const { values, positionals } = parseCommandArgs('setup suggest', rest, { out: { type: 'string' }, json: { type: 'boolean' } }, true);
  if (positionals.length !== 1) throw new UsageError('setup suggest: give exactly one MODEL.glb');
  const file = positionals[0];
  const model = await loadModel(io, file);
  let suggestion;
  try {
    suggestion = suggestSetup({
      joints: [...model.joints].map(([name, position]) => ({ name, position, parent: model.jointParents.get(name) ?? null })),
      meshes: model.meshes.map((m) => m.name),
      name: `Auto-setup for ${basename(file)}`,
    });
  } catch (e) {
    throw Object.assign(e as Error, { message: `${file}: ${(e as Error).message}` });
  }
  const xml = serializeSetup(suggestion.setup);
  if (values.out) await writeAtomic(io, values.out, xml);
  if (values.json) {
    io.stdout(JSON.stringify({ setup: suggestion.setup, assigned: suggestion.assigned, skipped: suggestion.skipped }) + '\n');
  } else if (!values.out) {
    io.stdout(xml);
  }
  const { canvases } = suggestion.setup;
  io.stderr(
    `note: ${canvases.length} canvases, ${canvases.reduce((s, c) => s + c.jointNames.length, 0)} joints (${canvases.map((c) => `${c.id}: ${c.jointNames.length}`).join(', ')})` +
      (suggestion.skipped.length ? `; skipped ${suggestion.skipped.map((s) => `"${s.joint}"`).join(', ')}` : '') +
      '\n',
  );
  return 0;
}
