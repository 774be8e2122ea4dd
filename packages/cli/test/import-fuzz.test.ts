import { describe, expect, it } from 'vitest';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import fc from 'fast-check';
import { SketchExpressError } from '@sketch-express/core';
import { MAX_MODEL_BYTES, readModelBytes } from '../src/model/read-model.ts';
import { REPO_ROOT } from '../src/repo-root.ts';

const GLB = new Uint8Array(readFileSync(join(REPO_ROOT, 'assets/characters/ava.glb')));

describe('model import never crashes on bad bytes', () => {
  it('seed 808: truncated and byte-flipped GLBs either load or throw SketchExpressError naming the file', async () => {
    await fc.assert(
      fc.asyncProperty(fc.integer({ min: 0, max: GLB.length }), fc.array(fc.tuple(fc.nat(GLB.length - 1), fc.integer({ min: 0, max: 255 })), { maxLength: 8 }), async (cut, flips) => {
        const bytes = GLB.slice(0, cut);
        for (const [at, v] of flips) if (at < bytes.length) bytes[at] = v;
        try {
          const model = await readModelBytes(bytes, 'fuzz.glb');
          expect(model.joints).toBeInstanceOf(Map);
        } catch (e) {
          expect(e).toBeInstanceOf(SketchExpressError);
          expect((e as Error).message.startsWith('fuzz.glb: ')).toBe(true);
        }
      }),
      { seed: 808, numRuns: 60 },
    );
  });

  it('a huge upload is refused before parsing', async () => {
    const huge = new Uint8Array(MAX_MODEL_BYTES + 1);
    await expect(readModelBytes(huge, 'huge.glb')).rejects.toThrow(/huge\.glb: 100\.0 MiB is over the 100 MiB limit/);
  });

  it('empty and non-glTF input get a clear message', async () => {
    await expect(readModelBytes(new Uint8Array(), 'empty.glb')).rejects.toThrow(/empty\.glb: not a readable GLB/);
    await expect(readModelBytes(new TextEncoder().encode('{"asset": 1}'), 'text.glb')).rejects.toThrow(/text\.glb: not a readable GLB/);
  });

  it('an accessor whose count runs past its buffer view (a damaged file) is refused, naming it, not read into the next view', async () => {
    let index = -1;
    const out = withJson((json) => {
      // an index accessor (SCALAR): one that runs past its view reads the next view's bytes, whole elements
      index = json.accessors.findIndex((a: { type: string }) => a.type === 'SCALAR');
      json.accessors[index].count = json.bufferViews[json.accessors[index].bufferView].byteLength / 2 + 1;
    });
    await expect(readModelBytes(out, 'damaged.glb')).rejects.toThrow(new RegExp(`damaged\\.glb: accessor ${index} .*holds \\d+ SCALAR elements, \\d+ bytes, but its buffer view \\d+ has \\d+: the file is damaged`));
  });

  it('Draco compression, and a required extension glTF-Transform cannot read, are said in words before the reader runs', async () => {
    // (the reader's own message for Draco named its decoder's internals: "reading 'DT_FLOAT32'")
    const draco = withJson((json) => { json.extensionsUsed = ['KHR_draco_mesh_compression']; json.extensionsRequired = ['KHR_draco_mesh_compression']; });
    await expect(readModelBytes(draco, 'draco.glb')).rejects.toThrow(/^draco\.glb: its meshes use Draco compression \(KHR_draco_mesh_compression\), which sketch-express cannot decode; export it uncompressed/);
    const future = withJson((json) => { json.extensionsUsed = ['EXT_future_mesh']; json.extensionsRequired = ['EXT_future_mesh']; });
    await expect(readModelBytes(future, 'future.glb')).rejects.toThrow(/^future\.glb: requires the glTF extension "EXT_future_mesh", which sketch-express cannot read/);
    // only used, not required: read (a reader ignores what it does not know)
    const used = withJson((json) => { json.extensionsUsed = ['EXT_future_mesh']; });
    expect((await readModelBytes(used, 'used.glb')).joints.size).toBe(41);
  });

  it('a vertex weighted to a joint its skin does not have (a damaged write) is said to be damaged, naming it, not a script error', async () => {
    // JOINTS_0 of the skin mesh pointing past the skin's joints: the skin lists one joint only
    const one = withJson((json) => { json.skins[0].joints = json.skins[0].joints.slice(0, 1); json.accessors[json.skins[0].inverseBindMatrices].count = 1; });
    await expect(readModelBytes(one, 'one.glb')).rejects.toThrow(/^one\.glb: mesh of node "[^"]+": vertex \d+ is weighted to joint \d+ of its skin, which has 1 joints \(the file is damaged\)/);
  });
});

/** ava.glb with its JSON chunk changed by `mutate`, re-packed (padded to 4 bytes), the binary chunk kept. */
function withJson(mutate: (json: any) => void): Uint8Array {
  const view = new DataView(GLB.buffer, GLB.byteOffset);
  const jsonLength = view.getUint32(12, true);
  const json = JSON.parse(new TextDecoder().decode(GLB.subarray(20, 20 + jsonLength)));
  mutate(json);
  let text = JSON.stringify(json);
  while (text.length % 4) text += ' ';
  const head = new TextEncoder().encode(text);
  const rest = GLB.subarray(20 + jsonLength);
  const out = new Uint8Array(20 + head.length + rest.length);
  const w = new DataView(out.buffer);
  out.set(GLB.subarray(0, 12));
  w.setUint32(8, out.length, true);
  w.setUint32(12, head.length, true);
  w.setUint32(16, 0x4e4f534a, true); // 'JSON'
  out.set(head, 20);
  out.set(rest, 20 + head.length);
  return out;
}
