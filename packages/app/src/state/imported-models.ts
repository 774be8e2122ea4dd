import { deleteValue, readValue, writeValue } from './storage.ts';

/** An imported model kept in IndexedDB so it comes back after a reload, with its current setup. */
export interface ImportedRecord {
  name: string;
  fileName: string;
  /** The setup XML last applied to it. */
  setup: string;
  savedAt: number;
}

const INDEX_KEY = 'imported-models';
const bytesKey = (name: string) => `imported-model:${name}`;
/** The oldest imports are forgotten beyond this (each may be up to 100 MiB). */
export const MAX_KEPT_IMPORTS = 4;

export async function listImported(): Promise<ImportedRecord[]> {
  const v = await readValue(INDEX_KEY);
  if (!Array.isArray(v)) return [];
  return v.filter((r): r is ImportedRecord => !!r && typeof r.name === 'string' && typeof r.fileName === 'string' && typeof r.setup === 'string');
}

export async function readImportedBytes(name: string): Promise<Uint8Array | null> {
  const v = await readValue(bytesKey(name));
  return v instanceof Uint8Array ? v : v instanceof ArrayBuffer ? new Uint8Array(v) : null;
}

/** Stores (or updates) a record; with bytes, the model too. Returns the names it forgot to stay under the limit. */
export async function keepImported(record: ImportedRecord, bytes?: Uint8Array): Promise<string[]> {
  if (bytes) await writeValue(bytesKey(record.name), bytes);
  const list = (await listImported()).filter((r) => r.name !== record.name);
  list.push(record);
  list.sort((a, b) => a.savedAt - b.savedAt);
  const dropped = list.splice(0, Math.max(0, list.length - MAX_KEPT_IMPORTS)).map((r) => r.name);
  await writeValue(INDEX_KEY, list);
  for (const n of dropped) await deleteValue(bytesKey(n));
  return dropped;
}

export async function forgetImported(name: string): Promise<void> {
  await writeValue(INDEX_KEY, (await listImported()).filter((r) => r.name !== name));
  await deleteValue(bytesKey(name));
}
