/**
 * A synchronous copy of the session written as the page is hidden or left. The autosave goes to
 * IndexedDB, whose writes are asynchronous: a reload within a few hundred ms of the last stroke
 * could leave before the write landed, and the stroke was lost. localStorage writes at once, so
 * the next start compares this copy with the session IndexedDB holds (state/storage.ts):
 * - the same session: the write landed, the copy goes;
 * - IndexedDB still at the revision the copy was made over: the write did not land, the copy is
 *   the newer work and becomes the session;
 * - anything else (another tab saved since, or this tab no longer saved over the session): the
 *   copy is kept aside, never dropped.
 * A copy too big for localStorage is not written (the IndexedDB save still runs).
 */
const KEY = 'sketch-express-unload';

export interface UnloadBackup {
  /** The IndexedDB revision of the session this copy was made over. */
  rev: number;
  /** This tab no longer saved over the session (another tab had saved since it read it). */
  stale: boolean;
  /** The session, as the app's checkSession reads it. */
  session: unknown;
}

/** Writes the copy; false when localStorage is unavailable or full (nothing written). */
export function writeUnloadBackup(backup: UnloadBackup): boolean {
  try {
    localStorage.setItem(KEY, JSON.stringify(backup));
    return true;
  } catch {
    try { localStorage.removeItem(KEY); } catch { /* unavailable */ }
    return false;
  }
}

/** Drops the copy (the session it holds was saved). */
export function clearUnloadBackup(): void {
  try { localStorage.removeItem(KEY); } catch { /* unavailable */ }
}

/**
 * Reads the copy left by the last page, if any: `{ backup }`, or `{ unreadable }` with its text
 * when it is not a copy this app wrote (the caller sets that text aside), or null.
 */
export function readUnloadBackup(): { backup: UnloadBackup } | { unreadable: string } | null {
  let text: string | null;
  try { text = localStorage.getItem(KEY); } catch { return null; }
  if (text === null) return null;
  try {
    const v = JSON.parse(text) as Partial<UnloadBackup> | null;
    if (v && typeof v === 'object' && typeof v.rev === 'number' && Number.isFinite(v.rev) && typeof v.stale === 'boolean' && v.session && typeof v.session === 'object') {
      return { backup: { rev: v.rev, stale: v.stale, session: v.session } };
    }
  } catch { /* not JSON */ }
  return { unreadable: text };
}
