import { readStoredAnimation } from './animation.ts';
import { writeValue } from './storage.ts';
import type { Messages } from '../ui/messages.ts';

/**
 * Checks the animation inside a saved session record before the session is read. A damaged one is
 * copied to `corrupt-animation-<time>` in IndexedDB, removed from the record and reported; the
 * strokes, poses and settings still load (an animation must never stop the app from starting).
 */
export async function setAsideBadAnimation(raw: unknown, messages: Messages): Promise<void> {
  const doc = raw && typeof raw === 'object' ? (raw as { doc?: unknown }).doc : undefined;
  if (!doc || typeof doc !== 'object' || !('animation' in doc)) return;
  const holder = doc as { animation?: unknown };
  if (holder.animation === undefined) return;
  try {
    holder.animation = readStoredAnimation(holder.animation);
  } catch (e) {
    const aside = `corrupt-animation-${new Date().toISOString()}`;
    try { await writeValue(aside, holder.animation); } catch { /* still start */ }
    delete holder.animation;
    messages.error(`The saved animation could not be read (${(e as Error).message}). It was set aside in IndexedDB as "${aside}" (Help → Kept copies); the timeline starts empty.`);
  }
}
