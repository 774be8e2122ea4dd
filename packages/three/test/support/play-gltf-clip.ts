// Test support shared by the CLI's animate tests and the app's timeline e2e test: read a GLB with
// three.js's GLTFLoader and play one of its clips with an AnimationMixer, as a three.js game would.
import { AnimationMixer, LoopOnce, PropertyBinding, Vector3, type AnimationClip, type Mesh, type Object3D } from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';

export interface LoadedGltf {
  scene: Object3D;
  animations: AnimationClip[];
}

export function loadGltfInThree(bytes: Uint8Array): Promise<LoadedGltf> {
  const ab = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength) as ArrayBuffer;
  return new Promise((resolve, reject) => new GLTFLoader().parse(ab, '', resolve as never, reject));
}

/**
 * Joint world positions with `clip` played at time t (seconds). Plays once and clamps, so
 * t = duration shows the last frame instead of wrapping to 0. Throws naming a joint three.js
 * cannot find.
 */
export function clipWorldPositions(gltf: LoadedGltf, clip: AnimationClip, t: number, joints: readonly string[]): Record<string, number[]> {
  return atClipTime(gltf, clip, t, () => {
    const out: Record<string, number[]> = {};
    for (const j of joints) {
      const o = gltf.scene.getObjectByName(PropertyBinding.sanitizeNodeName(j));
      if (!o) throw new Error(`clipWorldPositions: three.js has no node for joint "${j}"`);
      out[j] = o.getWorldPosition(new Vector3()).toArray();
    }
    return out;
  });
}

/** A mesh's morph influences by target name with `clip` played at time t (as clipWorldPositions). */
export function clipMorphWeights(gltf: LoadedGltf, clip: AnimationClip, t: number, meshName: string): Record<string, number> {
  return atClipTime(gltf, clip, t, () => {
    let mesh: Mesh | undefined;
    const name = PropertyBinding.sanitizeNodeName(meshName); // as GLTFLoader names nodes
    gltf.scene.traverse((o) => { if (!mesh && (o as Mesh).isMesh && (o.name === name || o.parent?.name === name)) mesh = o as Mesh; });
    if (!mesh?.morphTargetDictionary) throw new Error(`clipMorphWeights: three.js has no mesh "${meshName}" with morph targets`);
    return Object.fromEntries(Object.entries(mesh.morphTargetDictionary).map(([n, i]) => [n, mesh!.morphTargetInfluences![i]]));
  });
}

/** Reads the scene (`read`) with `clip` played at time t, then puts it back at rest. */
export function atClipTime<T>(gltf: LoadedGltf, clip: AnimationClip, t: number, read: () => T): T {
  const mixer = new AnimationMixer(gltf.scene);
  const action = mixer.clipAction(clip);
  action.setLoop(LoopOnce, 1);
  action.clampWhenFinished = true;
  action.play();
  mixer.setTime(t);
  gltf.scene.updateMatrixWorld(true);
  const out = read();
  mixer.stopAllAction();
  mixer.uncacheRoot(gltf.scene);
  return out;
}
