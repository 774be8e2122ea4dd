/**
 * IndexedDB persistence of the session. One object store, "kv": the live session under
 * "session", corrupt records set aside under "corrupt-<time>" so nothing a user made is lost,
 * and a tab's work that another tab's newer save would have overwritten under "conflict-<time>".
 */
const DB_NAME = 'sketch-express';
const STORE = 'kv';

function open(): Promise<IDBDatabase> {
  return new Promise((resolve, reject) => {
    const req = indexedDB.open(DB_NAME, 1);
    req.onupgradeneeded = () => { req.result.createObjectStore(STORE); };
    req.onsuccess = () => resolve(req.result);
    req.onerror = () => reject(req.error ?? new Error('IndexedDB could not be opened'));
    req.onblocked = () => reject(new Error('IndexedDB is blocked by another tab'));
  });
}

let dbPromise: Promise<IDBDatabase> | null = null;
function db(): Promise<IDBDatabase> {
  dbPromise ??= open();
  dbPromise.catch(() => { dbPromise = null; });
  return dbPromise;
}

function run<T>(mode: IDBTransactionMode, fn: (store: IDBObjectStore) => IDBRequest<T>): Promise<T> {
  return db().then((d) => new Promise<T>((resolve, reject) => {
    const tx = d.transaction(STORE, mode);
    const req = fn(tx.objectStore(STORE));
    tx.oncomplete = () => resolve(req.result);
    tx.onerror = () => reject(tx.error ?? req.error ?? new Error('IndexedDB transaction failed'));
    tx.onabort = () => reject(tx.error ?? new Error('IndexedDB transaction aborted'));
  }));
}

export function readValue(key: string): Promise<unknown> {
  return run('readonly', (s) => s.get(key));
}

export function writeValue(key: string, value: unknown): Promise<unknown> {
  return run('readwrite', (s) => s.put(value, key));
}

export function deleteValue(key: string): Promise<unknown> {
  return run('readwrite', (s) => s.delete(key));
}

/**
 * Writes `value` (an object with a numeric `rev`) under `key` only if the record stored there
 * is still at revision `expectRev` (absent, or without `rev`, counts as 0): one transaction, so
 * two tabs cannot both win. Resolves to the stored revision when it was not (nothing written),
 * else to null.
 */
export function writeIfRevision(key: string, value: { rev: number }, expectRev: number): Promise<number | null> {
  return db().then((d) => new Promise<number | null>((resolve, reject) => {
    const tx = d.transaction(STORE, 'readwrite');
    const store = tx.objectStore(STORE);
    let other: number | null = null;
    const get = store.get(key);
    get.onsuccess = () => {
      const stored = revisionOf(get.result);
      if (stored === expectRev) store.put(value, key);
      else other = stored;
    };
    tx.oncomplete = () => resolve(other);
    tx.onerror = () => reject(tx.error ?? new Error('IndexedDB transaction failed'));
    tx.onabort = () => reject(tx.error ?? new Error('IndexedDB transaction aborted'));
  }));
}

/** A stored record's revision: its numeric `rev`, else 0. */
export function revisionOf(record: unknown): number {
  const rev = (record as { rev?: unknown } | null | undefined)?.rev;
  return typeof rev === 'number' && Number.isFinite(rev) ? rev : 0;
}
