// readGltfJson: the checks a dropped file gets before three.js parses it (named fixtures).
import { describe, expect, it } from 'vitest';
import { readGltfJson, withoutKtx2Textures } from '../src/three/import-model.ts';

function glb(json: object, { declared, version = 2 }: { declared?: number; version?: number } = {}): Uint8Array {
  let text = JSON.stringify(json);
  while (text.length % 4) text += ' ';
  const body = new TextEncoder().encode(text);
  const out = new Uint8Array(20 + body.length);
  const v = new DataView(out.buffer);
  v.setUint32(0, 0x46546c67, true);
  v.setUint32(4, version, true);
  v.setUint32(8, declared ?? out.length, true);
  v.setUint32(12, body.length, true);
  v.setUint32(16, 0x4e4f534a, true);
  out.set(body, 20);
  return out;
}
const text = (s: string) => new TextEncoder().encode(s);
const asset = { asset: { version: '2.0' } };

describe('readGltfJson', () => {
  it('reads a minimal GLB and a minimal .gltf', () => {
    expect(readGltfJson(glb(asset), 'a.glb')).toEqual({ json: asset, binary: true });
    expect(readGltfJson(text(JSON.stringify(asset)), 'a.gltf')).toEqual({ json: asset, binary: false });
  });
  it('accepts embedded (data:) buffers', () => {
    const json = { ...asset, buffers: [{ uri: 'data:application/octet-stream;base64,AAAA', byteLength: 3 }] };
    expect(readGltfJson(text(JSON.stringify(json)), 'a.gltf').json).toEqual(json);
  });
  const cases: [string, Uint8Array, RegExp][] = [
    ['empty', new Uint8Array(0), /^x\.glb: the file is empty$/],
    ['magic only', text('glTF'), /truncated \(4 bytes/],
    ['declared longer than the file', glb(asset, { declared: 1000 }), /header says 1000 bytes, the file has \d+/],
    ['GLB version 1', glb(asset, { version: 1 }), /GLB version 1 is not supported/],
    ['JSON chunk past the end', glb(asset).subarray(0, 24), /truncated|header says/],
    ['not glTF at all', text('PK\u0003\u0004zip'), /not a glTF model/],
    ['a setup picked as a model', text('<?xml version="1.0"?>\n<sketchExpressSetup version="1"></sketchExpressSetup>'), /x\.glb: is a setup \(XML\), not a model: load it with Setup → Load XML…/],
    ['damaged JSON', text('{"asset": {"version": "2.0"'), /glTF JSON is damaged/],
    ['glTF 1.0', text('{"asset":{"version":"1.0"}}'), /glTF 1\.0 is not supported/],
    ['no asset', text('{}'), /no asset\.version/],
    ['Draco', text(JSON.stringify({ ...asset, extensionsUsed: ['KHR_draco_mesh_compression'] })), /Draco mesh compression, which this app cannot decode/],
    ['a required extension it cannot read', glb({ ...asset, extensionsUsed: ['EXT_future_mesh', 'KHR_texture_transform'], extensionsRequired: ['EXT_future_mesh', 'KHR_texture_transform'] }),
      /requires the glTF extension "EXT_future_mesh", which this app does not support .*export the model without it/],
    ['external buffer', text(JSON.stringify({ ...asset, buffers: [{ uri: 'scene.bin', byteLength: 4 }] })), /buffers are in separate files \(scene\.bin\): pick or drop the \.gltf together with them \(or export a single \.glb\)/],
  ];
  for (const [name, bytes, re] of cases) {
    it(`refuses: ${name}`, () => {
      expect(() => readGltfJson(bytes, 'x.glb')).toThrow(re);
    });
  }
  it('accepts meshopt compression (gltfpack output): the loader has three\'s decoder', () => {
    expect(readGltfJson(glb({ ...asset, extensionsRequired: ['EXT_meshopt_compression', 'KHR_mesh_quantization'] }), 'x.glb').binary).toBe(true);
  });
  it('an extension it cannot read that is only used, not required, is no reason to refuse (the spec has a loader ignore it)', () => {
    expect(readGltfJson(glb({ ...asset, extensionsUsed: ['EXT_future_mesh'] }), 'x.glb').binary).toBe(true);
  });
  it('leaves KTX2 (Basis) textures out instead of refusing the file: references gone, other textures and the binary chunk kept', () => {
    const json = {
      ...asset,
      extensionsUsed: ['KHR_texture_basisu', 'KHR_materials_clearcoat'],
      extensionsRequired: ['KHR_texture_basisu'],
      images: [{ mimeType: 'image/ktx2', bufferView: 0 }, { mimeType: 'image/png', bufferView: 1 }],
      textures: [{ extensions: { KHR_texture_basisu: { source: 0 } } }, { source: 1 }],
      materials: [{
        pbrMetallicRoughness: { baseColorTexture: { index: 0 }, metallicRoughnessTexture: { index: 1 } },
        normalTexture: { index: 0, scale: 1 },
        extensions: { KHR_materials_clearcoat: { clearcoatTexture: { index: 0 } } },
      }],
    };
    const bin = new Uint8Array([8, 0, 0, 0, 0x42, 0x49, 0x4e, 0x00, 1, 2, 3, 4, 5, 6, 7, 8]); // a BIN chunk header + 8 bytes
    const plain = glb(json);
    const withBin = new Uint8Array(plain.length + bin.length);
    withBin.set(plain);
    withBin.set(bin, plain.length);
    new DataView(withBin.buffer).setUint32(8, withBin.length, true);
    const read = readGltfJson(withBin, 'packed.glb');
    const out = withoutKtx2Textures(withBin, read);
    expect(out.dropped).toBe(1);
    const again = readGltfJson(out.bytes, 'packed.glb').json as any;
    expect(again.extensionsRequired).toEqual([]);
    expect(again.extensionsUsed).toEqual(['KHR_materials_clearcoat']);
    expect(again.materials[0]).toEqual({ pbrMetallicRoughness: { metallicRoughnessTexture: { index: 1 } }, extensions: { KHR_materials_clearcoat: {} } });
    expect(Array.from(out.bytes.subarray(out.bytes.length - bin.length))).toEqual(Array.from(bin));
    expect(new DataView(out.bytes.buffer).getUint32(8, true)).toBe(out.bytes.length);
    // nothing to do: the same bytes
    const none = glb(asset);
    expect(withoutKtx2Textures(none, readGltfJson(none, 'a.glb')).bytes).toBe(none);
  });
  it('names the file in every message', () => {
    for (const [, bytes] of cases) expect(() => readGltfJson(bytes, 'my face.glb')).toThrow(/^my face\.glb: /);
  });
});
