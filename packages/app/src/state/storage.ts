/**
 * IndexedDB persistence of the session. One object store, "kv": the live session under
 * "session", corrupt records set aside under "corrupt-<time>" so nothing a user made is lost.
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
