import { describe, expect, it } from 'vitest';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { readStarterPoses } from '../src/ui/starter-poses.ts';

const dir = join(import.meta.dirname, '../../../assets/poses');
/** A fetch over a map of URL → body (404 for anything else). */
const fakeFetch = (files: Record<string, string>) => (async (url: string | URL) => {
  const body = files[String(url)];
  return body === undefined ? new Response('', { status: 404 }) : new Response(body, { status: 200 });
}) as typeof fetch;
const BASE = 'http://x/assets/poses/';
const bundled = () => {
  const files: Record<string, string> = { [`${BASE}index.json`]: readFileSync(join(dir, 'index.json'), 'utf8') };
  for (const p of JSON.parse(files[`${BASE}index.json`]).poses) files[BASE + p.pose] = readFileSync(join(dir, p.pose), 'utf8');
  return files;
};

describe('readStarterPoses', () => {
  it('reads the bundled set: every pose parsed, thumbnails resolved next to the index, mouth shapes as layers', async () => {
    const poses = await readStarterPoses(`${BASE}index.json`, fakeFetch(bundled()));
    expect(poses.length).toBe(17);
    expect(poses[0]).toMatchObject({ id: 'smile', name: 'Smile', group: 'Expressions', layer: false, thumbnailUrl: `${BASE}smile.jpg` });
    // a thumbnail on each character of the cast, the default's the plain one
    const cast = JSON.parse(readFileSync(join(dir, '../characters/index.json'), 'utf8')) as { name: string; model: string }[];
    for (const p of poses) {
      expect(Object.keys(p.thumbnailUrls)).toEqual(cast.map((c) => c.name));
      expect(p.thumbnailUrls[cast[0].name]).toBe(p.thumbnailUrl);
      for (const c of cast.slice(1)) expect(p.thumbnailUrls[c.name]).toBe(`${BASE}${p.id}-${c.model.split('/').pop()!.replace('.glb', '')}.jpg`);
      for (const url of Object.values(p.thumbnailUrls)) expect(readFileSync(join(dir, url.slice(BASE.length))).subarray(0, 2)).toEqual(Buffer.from([0xff, 0xd8])); // a JPEG
    }
    expect(poses.filter((p) => p.layer).map((p) => p.id)).toEqual(['mouthA', 'mouthE', 'mouthO', 'mouthU', 'mouthMBP', 'mouthFV']);
    expect(Object.keys(poses[0].pose.canvases).length).toBeGreaterThan(0);
  });

  it('a broken set is refused whole, with the file and the problem', async () => {
    const files = bundled();
    await expect(readStarterPoses(`${BASE}missing.json`, fakeFetch(files))).rejects.toThrow(/missing\.json: HTTP 404/);
    await expect(readStarterPoses(`${BASE}index.json`, fakeFetch({ ...files, [`${BASE}index.json`]: '{"poses": [' }))).rejects.toThrow(/^index\.json: not JSON/);
    await expect(readStarterPoses(`${BASE}index.json`, fakeFetch({ ...files, [`${BASE}index.json`]: '{"poses": {}}' }))).rejects.toThrow(/index\.json: expected \{"poses": \[\.\.\.\]\}/);
    await expect(readStarterPoses(`${BASE}index.json`, fakeFetch({ ...files, [`${BASE}index.json`]: '{"poses": [{"id": "a", "name": "A", "group": "G", "pose": "a.json"}]}' })))
      .rejects.toThrow(/index\.json: poses\[0\]\.thumbnail should be a non-empty string/);
    await expect(readStarterPoses(`${BASE}index.json`, fakeFetch({ ...files, [`${BASE}index.json`]: '{"poses": [{"id": "a", "name": "A", "group": "G", "pose": "a.json", "thumbnail": "a.jpg", "thumbnails": {"Ava": 7}}]}' })))
      .rejects.toThrow(/index\.json: poses\[0\]\.thumbnails should map character names to image files/);
    await expect(readStarterPoses(`${BASE}index.json`, fakeFetch({ ...files, [`${BASE}smile.json`]: '{"version": 1, "canvases": {"upperLip": 3}}' })))
      .rejects.toThrow(/smile\.json: /);
    await expect(readStarterPoses(`${BASE}index.json`, fakeFetch({ ...files, [`${BASE}smile.json`]: 'x'.repeat(2 * 1024 * 1024) })))
      .rejects.toThrow(/smile\.json: \d+ bytes is too large/);
  });
});
