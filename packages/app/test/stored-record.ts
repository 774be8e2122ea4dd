import type { Page } from 'playwright-core';

/**
 * Edits the app's IndexedDB from the page, as a crash mid-write, an older version or a hand edit
 * would leave it: record `key` of the "kv" store gets `patch` merged over it (shallow), and the
 * records named in `remove` are deleted. Leave the app first when the record is the session (the
 * app saves it on the way out).
 */
export function patchStored(page: Page, key: string, patch: Record<string, unknown>, remove: string[] = []): Promise<void> {
  return page.evaluate(({ key, patch, remove }) => new Promise<void>((ok, fail) => {
    const req = indexedDB.open('sketch-express', 1);
    req.onsuccess = () => {
      const tx = req.result.transaction('kv', 'readwrite');
      const store = tx.objectStore('kv');
      const get = store.get(key);
      get.onsuccess = () => {
        store.put({ ...get.result, ...patch }, key);
        for (const k of remove) store.delete(k);
      };
      tx.oncomplete = () => { req.result.close(); ok(); };
      tx.onerror = () => fail(tx.error);
    };
    req.onerror = () => fail(req.error);
  }), { key, patch, remove });
}
