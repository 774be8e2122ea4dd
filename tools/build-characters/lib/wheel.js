// Fetches the anny wheel (once, into the gitignored .cache/) and reads files out of it.
// A wheel is a plain zip; the central directory is enough to find any member, so no zip
// dependency is needed: stored members are copied, deflated ones go through zlib.
import { createHash } from 'node:crypto';
import { existsSync, mkdirSync, readFileSync } from 'node:fs';
import { execFileSync } from 'node:child_process';
import { join } from 'node:path';
import { gunzipSync, inflateRawSync } from 'node:zlib';

export const ANNY_VERSION = '0.6.2';
export const ANNY_WHEEL = `anny-${ANNY_VERSION}-py3-none-any.whl`;
export const ANNY_WHEEL_SHA256 = 'bad70bdc2be0dfa9880d60129c3a1339678f08f493184f637dc2825c3e27b8d2';

export function sha256(bytes) {
  return createHash('sha256').update(bytes).digest('hex');
}

/** Path of a verified copy of the wheel, downloading it with pip if no cached copy exists. */
export function ensureWheel(cacheDir, log = () => {}) {
  mkdirSync(cacheDir, { recursive: true });
  const path = join(cacheDir, ANNY_WHEEL);
  const candidates = [path, process.env.ANNY_WHEEL].filter(Boolean);
  for (const p of candidates) {
    if (existsSync(p) && sha256(readFileSync(p)) === ANNY_WHEEL_SHA256) return p;
  }
  log(`downloading ${ANNY_WHEEL} with pip into ${cacheDir}`);
  const pip = process.env.PYTHON ?? 'python3';
  execFileSync(pip, ['-m', 'pip', 'download', `anny==${ANNY_VERSION}`, '--no-deps', '-d', cacheDir], {
    stdio: 'inherit',
  });
  const got = sha256(readFileSync(path));
  if (got !== ANNY_WHEEL_SHA256) {
    throw new Error(`ensureWheel: "${path}" has sha256 ${got}, expected ${ANNY_WHEEL_SHA256}`);
  }
  return path;
}

/** Minimal zip reader: returns { names, read(name) → Buffer, readText(name) }. */
export function openZip(bytes) {
  const buf = Buffer.isBuffer(bytes) ? bytes : Buffer.from(bytes);
  let eocd = -1;
  for (let i = buf.length - 22; i >= Math.max(0, buf.length - 65557); i--) {
    if (buf.readUInt32LE(i) === 0x06054b50) { eocd = i; break; }
  }
  if (eocd < 0) throw new Error('openZip: no end-of-central-directory record');
  const count = buf.readUInt16LE(eocd + 10);
  let p = buf.readUInt32LE(eocd + 16);
  const entries = new Map();
  for (let k = 0; k < count; k++) {
    if (buf.readUInt32LE(p) !== 0x02014b50) throw new Error(`openZip: bad central directory entry ${k}`);
    const method = buf.readUInt16LE(p + 10);
    const csize = buf.readUInt32LE(p + 20);
    const usize = buf.readUInt32LE(p + 24);
    const nlen = buf.readUInt16LE(p + 28);
    const elen = buf.readUInt16LE(p + 30);
    const clen = buf.readUInt16LE(p + 32);
    const local = buf.readUInt32LE(p + 42);
    const name = buf.toString('utf8', p + 46, p + 46 + nlen);
    entries.set(name, { method, csize, usize, local });
    p += 46 + nlen + elen + clen;
  }
  function read(name) {
    const e = entries.get(name);
    if (!e) throw new Error(`openZip: no member "${name}"`);
    const l = e.local;
    const start = l + 30 + buf.readUInt16LE(l + 26) + buf.readUInt16LE(l + 28);
    const raw = buf.subarray(start, start + e.csize);
    if (e.method === 0) return Buffer.from(raw);
    if (e.method === 8) return inflateRawSync(raw);
    throw new Error(`openZip: "${name}" uses unsupported compression ${e.method}`);
  }
  return {
    names: [...entries.keys()],
    has: (name) => entries.has(name),
    read,
    readText: (name) => {
      const b = read(name);
      return (name.endsWith('.gz') ? gunzipSync(b) : b).toString('utf8');
    },
  };
}
