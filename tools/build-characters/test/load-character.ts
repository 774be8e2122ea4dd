// Reads a bundled character GLB back with @gltf-transform/core into plain arrays.
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { NodeIO, type Mesh } from '@gltf-transform/core';

export const ROOT = join(import.meta.dirname, '../../..');

export interface MeshData {
  name: string;
  positions: Float64Array;
  indices: Uint32Array;
  joints: Uint8Array | Uint16Array;
  weights: Float32Array;
  targetNames: string[];
  sparseTargets: number;
}

export interface Character {
  name: string;
  file: string;
  bytes: Uint8Array;
  jointNames: string[];
  jointWorld: Map<string, [number, number, number]>;
  headChildren: string[];
  meshes: Map<string, MeshData>;
}

export interface IndexEntry { name: string; model: string; setup: string; description: string }

export function readIndex(): IndexEntry[] {
  return JSON.parse(readFileSync(join(ROOT, 'assets/characters/index.json'), 'utf8'));
}

function meshData(mesh: Mesh): MeshData {
  const prim = mesh.listPrimitives()[0];
  const pos = prim.getAttribute('POSITION')!.getArray()!;
  const extras = mesh.getExtras() as { targetNames?: string[] };
  return {
    name: mesh.getName(),
    positions: Float64Array.from(pos),
    indices: Uint32Array.from(prim.getIndices()!.getArray()!),
    joints: prim.getAttribute('JOINTS_0')!.getArray() as Uint8Array,
    weights: prim.getAttribute('WEIGHTS_0')!.getArray() as Float32Array,
    targetNames: extras.targetNames ?? [],
    sparseTargets: prim.listTargets().filter((t) => t.getAttribute('POSITION')!.getSparse()).length,
  };
}

export async function loadCharacter(entry: IndexEntry): Promise<Character> {
  const bytes = new Uint8Array(readFileSync(join(ROOT, entry.model)));
  const doc = await new NodeIO().readBinary(bytes);
  const root = doc.getRoot();
  const skin = root.listSkins()[0];
  const jointNodes = skin.listJoints();
  const jointWorld = new Map<string, [number, number, number]>();
  for (const n of jointNodes) jointWorld.set(n.getName(), n.getWorldTranslation() as [number, number, number]);
  const head = jointNodes.find((n) => n.getName() === 'head')!;
  const meshes = new Map<string, MeshData>();
  for (const node of root.listNodes()) {
    const m = node.getMesh();
    if (m) meshes.set(node.getName(), meshData(m));
  }
  return {
    name: entry.name, file: entry.model, bytes,
    jointNames: jointNodes.map((n) => n.getName()),
    jointWorld,
    headChildren: head.listChildren().map((n) => n.getName()),
    meshes,
  };
}

/** <canvas> elements of the setup XML: id and joint names, in file order. */
export function readSetup(path: string) {
  const xml = readFileSync(join(ROOT, path), 'utf8');
  const drawing = /<drawingWindow width="(\d+)" height="(\d+)"/.exec(xml)!;
  const canvases = [...xml.matchAll(/<canvas ([^>]*)>([\s\S]*?)<\/canvas>/g)].map((m) => {
    const attr = Object.fromEntries([...m[1].matchAll(/(\w+)="([^"]*)"/g)].map((a) => [a[1], a[2]]));
    return {
      attr,
      joints: [...m[2].matchAll(/<joint name="([^"]+)"/g)].map((j) => j[1]),
      colliders: [...m[2].matchAll(/<collider mesh="([^"]+)"/g)].map((j) => j[1]),
    };
  });
  return { xml, width: +drawing[1], height: +drawing[2], canvases };
}
