/**
 * IndexedDB persistence of the session. One object store, "kv": the live session under
 * "session", corrupt records set aside under "corrupt-<time>" (and "corrupt-animation-",
 * "corrupt-audio-", "corrupt-unload-") so nothing a user made is lost, a tab's work that another
 * tab's newer save would have overwritten under "conflict-<time>", and a session replaced by opening one of those
 * under "replaced-<time>" (ui/kept-copies.ts lists them all).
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

/** Every key of the store. */
export function listKeys(): Promise<string[]> {
  return run('readonly', (s) => s.getAllKeys()).then((keys) => keys.map(String));
}

/**
 * Revisions: `key` saved with `writeIfRevision` has its count of saves under `<key>-rev` (a
 * small record: checking it never reads the session itself). Absent counts as 0.
 */
function revisionKey(key: string): string {
  return `${key}-rev`;
}

function asRevision(v: unknown): number {
  return typeof v === 'number' && Number.isFinite(v) ? v : 0;
}

/** The record under `key` and its revision, read in one transaction (so they belong together). */
export function readWithRevision(key: string): Promise<{ value: unknown; rev: number }> {
  return db().then((d) => new Promise((resolve, reject) => {
    const tx = d.transaction(STORE, 'readonly');
    const store = tx.objectStore(STORE);
    const value = store.get(key);
    const rev = store.get(revisionKey(key));
    tx.oncomplete = () => resolve({ value: value.result, rev: asRevision(rev.result) });
    tx.onerror = () => reject(tx.error ?? new Error('IndexedDB transaction failed'));
    tx.onabort = () => reject(tx.error ?? new Error('IndexedDB transaction aborted'));
  }));
}

/** The revision of `key` alone. */
export function readRevision(key: string): Promise<number> {
  return readValue(revisionKey(key)).then(asRevision);
}

/**
 * Writes `value` under `key` only if its revision is still `expectRev`, and counts the save
 * (revision + 1): one transaction, so two tabs cannot both win. Resolves to the new revision,
 * or, when another save came first (nothing written), to null.
 */
export function writeIfRevision(key: string, value: unknown, expectRev: number): Promise<number | null> {
  return db().then((d) => new Promise<number | null>((resolve, reject) => {
    const tx = d.transaction(STORE, 'readwrite');
    const store = tx.objectStore(STORE);
    let written: number | null = null;
    const get = store.get(revisionKey(key));
    get.onsuccess = () => {
      if (asRevision(get.result) !== expectRev) return;
      written = expectRev + 1;
      store.put(value, key);
      store.put(written, revisionKey(key));
    };
    tx.oncomplete = () => resolve(written);
    tx.onerror = () => reject(tx.error ?? new Error('IndexedDB transaction failed'));
    tx.onabort = () => reject(tx.error ?? new Error('IndexedDB transaction aborted'));
  }));
}
