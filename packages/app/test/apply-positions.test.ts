// Posing bones from solved world positions, on three's math in Node (no DOM, no GL).
import * as THREE from 'three';
import { describe, expect, it } from 'vitest';
import { applyPositions, applyRest, type Character } from '../src/three/character.ts';

/** A chain root → head (rotated, scaled) → a → b, like the MakeHuman levator02 → 03 chain. */
function rig() {
  const root = new THREE.Group();
  const head = new THREE.Bone();
  head.position.set(0, 1.6, 0);
  head.quaternion.setFromEuler(new THREE.Euler(0.3, -0.4, 0.2));
  head.scale.setScalar(0.9);
  const a = new THREE.Bone();
  a.position.set(0.02, 0.05, 0.09);
  const b = new THREE.Bone();
  b.position.set(0.01, -0.03, 0.01);
  b.quaternion.setFromEuler(new THREE.Euler(0, 0.5, 0));
  const c = new THREE.Bone(); // not driven, but moves with b
  c.position.set(0, 0.01, 0);
  root.add(head);
  head.add(a);
  a.add(b);
  b.add(c);
  root.updateMatrixWorld(true);
  // Children listed before parents on purpose: applyPositions must order them itself.
  const bones = [b, a];
  const ch = {
    root, bones, order: [1, 0],
    restLocal: bones.map((x) => x.position.clone()),
    gaze: [],
    eyeBones: [],
  } as unknown as Character;
  return { root, a, b, c, ch };
}

const world = (o: THREE.Object3D) => { o.updateWorldMatrix(true, false); return new THREE.Vector3().setFromMatrixPosition(o.matrixWorld); };

describe('applyPositions', () => {
  it('puts every driven bone at its solved world position, through a chain of driven parents', () => {
    const { root, a, b, ch } = rig();
    const targets = [new THREE.Vector3(0.05, 1.7, 0.12), new THREE.Vector3(0.03, 1.68, 0.15)]; // b, a
    applyPositions(ch, [...targets[0].toArray(), ...targets[1].toArray()]);
    root.updateMatrixWorld(true);
    expect(world(b).distanceTo(targets[0])).toBeLessThan(1e-9);
    expect(world(a).distanceTo(targets[1])).toBeLessThan(1e-9);
  });

  it('applyRest puts the bones back', () => {
    const { root, a, b, c, ch } = rig();
    const before = [world(a), world(b), world(c)];
    applyPositions(ch, [0, 0, 0, 1, 1, 1]);
    applyRest(ch);
    root.updateMatrixWorld(true);
    [a, b, c].forEach((o, i) => expect(world(o).distanceTo(before[i])).toBeLessThan(1e-12));
  });
});
