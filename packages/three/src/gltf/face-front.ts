import type { Document, Node, Scene } from '@gltf-transform/core';
import { Matrix4, Quaternion } from 'three';
import { faceOrientation, faceTurnNote } from '@sketch-express/core';
import { skinJoints } from './skin-joints.ts';

/**
 * A glTF document turned, in memory, to face the front: its scenes' top nodes under one added
 * node holding the quarter turn, so that every world position read from it (joints, meshes,
 * colliders) is in glTF's frame — looking along +Z, +Y up, the character's left on +X — and
 * every local value written into it (joint translations, eye rotations, morph targets) stays in
 * the file's own frame. `restore` takes the added node out (do it before writing the file, which
 * then keeps the model's own axes), `apply` puts it back.
 */
export interface DocumentTurn {
  /** The rotation, row-major 3 × 3 (entries 0 and ±1): world' = matrix · world. */
  matrix: number[];
  /** One sentence for the user: where the face looked and what is done. */
  note: string;
  restore(): void;
  apply(): void;
}

/**
 * Turns a document whose rig's face does not look along +Z with +Y up (faceOrientation, from
 * its skin joints' rest world positions) to face the front, and returns the turn; null (the
 * document untouched) when it faces the front already or its joints do not tell.
 */
export function faceFront(document: Document): DocumentTurn | null {
  if (turns.has(document)) return turns.get(document)!;
  const joints = [...skinJoints(document).nodes].map(([name, node]) => ({ name, position: node.getWorldTranslation() as [number, number, number] }));
  const o = faceOrientation(joints);
  if (!o?.turn) {
    turns.set(document, null);
    return null;
  }
  const m = o.turn;
  const q = new Quaternion().setFromRotationMatrix(new Matrix4().set(m[0], m[1], m[2], 0, m[3], m[4], m[5], 0, m[6], m[7], m[8], 0, 0, 0, 0, 1));
  const root = document.getRoot();
  let wrapper: Node | null = null;
  /** Each scene's top nodes as they were (the nodes in no scene come back parentless by themselves). */
  let kept: [Scene, Node[]][] | null = null;
  const turn: DocumentTurn = {
    matrix: m,
    note: faceTurnNote(o),
    apply() {
      if (wrapper) return;
      const scenes = root.listScenes().map((s): [Scene, Node[]] => [s, s.listChildren()]);
      const inScene = new Set(scenes.flatMap(([, c]) => c));
      const orphans = root.listNodes().filter((n) => !n.getParentNode() && !inScene.has(n));
      wrapper = document.createNode('sketch-express:turn').setRotation([q.x, q.y, q.z, q.w]);
      for (const n of [...inScene, ...orphans]) wrapper.addChild(n);
      for (const [s] of scenes) s.addChild(wrapper);
      kept = scenes;
    },
    restore() {
      if (!wrapper || !kept) return;
      for (const n of wrapper.listChildren()) wrapper.removeChild(n);
      wrapper.dispose();
      for (const [s, children] of kept) for (const n of children) s.addChild(n);
      wrapper = null;
      kept = null;
    },
  };
  turn.apply();
  turns.set(document, turn);
  return turn;
}

/** The turn of each document faceFront turned (so that a second look finds it, not the turned joints). */
const turns = new WeakMap<Document, DocumentTurn | null>();

/**
 * Runs `write` (the file's writer) on the document with its turn taken out, so the file keeps the
 * model's own axes, and puts the turn back after.
 */
export async function writeUnturned<T>(turn: DocumentTurn | null | undefined, write: () => Promise<T>): Promise<T> {
  turn?.restore();
  try {
    return await write();
  } finally {
    turn?.apply();
  }
}
