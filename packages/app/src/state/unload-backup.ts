/**
 * A synchronous copy of the session written as the page is hidden or left. The autosave goes to
 * IndexedDB, whose writes are asynchronous: a reload within a few hundred ms of the last stroke
 * could leave before the write landed, and the stroke was lost. localStorage writes at once, so
 * the next start compares each copy with the session IndexedDB holds (state/storage.ts):
 * - the same session: the write landed, the copy goes;
 * - IndexedDB at the revision the copy was made over, or past it only by the tab's own saves
 *   that were still being written then (`inFlight`): the copy is the newer work and becomes the
 *   session;
 * - anything else (another tab saved since, or this tab no longer saved over the session): the
 *   copy is kept aside, never dropped.
 * Each tab writes its own key (`sketch-express-unload-<tab>`), so one tab's save never takes
 * another's copy away; a tab removes its copy once a save of that very session has landed.
 * A copy too big for localStorage is not written (the IndexedDB save still runs).
 */
const PREFIX = 'sketch-express-unload-';

export interface UnloadBackup {
  /** The IndexedDB revision of the session this copy was made over. */
  rev: number;
  /** This tab's saves still being written when the copy was made (each counts a revision). */
  inFlight: number;
  /** This tab no longer saved over the session (another tab had saved since it read it). */
  stale: boolean;
  /** The session, as the app's checkSession reads it. */
  session: unknown;
}

/** One page's copy: its key and what it holds (`unreadable`, its text, when no copy this app wrote). */
export type LeftCopy = { key: string; backup: UnloadBackup } | { key: string; unreadable: string };

/** A key for this page's copy. */
export function unloadKey(): string {
  return `${PREFIX}${Date.now().toString(36)}-${Math.random().toString(36).slice(2, 10)}`;
}

/** Writes the copy under `key`; false when localStorage is unavailable or full (nothing written there). */
export function writeUnloadBackup(key: string, backup: UnloadBackup): boolean {
  try {
    localStorage.setItem(key, JSON.stringify(backup));
    return true;
  } catch {
    clearUnloadBackup(key); // (an older copy of this page's must not stand for newer work)
    return false;
  }
}

/** Drops the copy under `key`. */
export function clearUnloadBackup(key: string): void {
  try { localStorage.removeItem(key); } catch { /* unavailable */ }
}

/** Every copy left by earlier pages, oldest first. */
export function readUnloadBackups(): LeftCopy[] {
  const out: LeftCopy[] = [];
  let keys: string[];
  try {
    keys = Array.from({ length: localStorage.length }, (_, i) => localStorage.key(i) ?? '').filter((k) => k.startsWith(PREFIX)).sort();
  } catch {
    return out;
  }
  for (const key of keys) {
    let text: string | null;
    try { text = localStorage.getItem(key); } catch { continue; }
    if (text === null) continue;
    try {
      const v = JSON.parse(text) as Partial<UnloadBackup> | null;
      if (v && typeof v === 'object' && isCount(v.rev) && isCount(v.inFlight) && typeof v.stale === 'boolean' && v.session && typeof v.session === 'object') {
        out.push({ key, backup: { rev: v.rev, inFlight: v.inFlight, stale: v.stale, session: v.session } });
        continue;
      }
    } catch { /* not JSON */ }
    out.push({ key, unreadable: text });
  }
  return out;
}

function isCount(v: unknown): v is number {
  return typeof v === 'number' && Number.isInteger(v) && v >= 0;
}
