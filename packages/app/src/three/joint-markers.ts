import * as THREE from 'three';
import { gltfName } from '@sketch-express/three';

/** How close (CSS px) a click must be to a marker's centre when the ray misses every sphere (touch). */
const PICK_TOLERANCE_CSS = 14;

const _m = new THREE.Matrix4();
const _v = new THREE.Vector3();
const _c = new THREE.Color();
const _ndc = new THREE.Vector2();
const raycaster = new THREE.Raycaster();

/**
 * The rig's joints as spheres on the 3D face, drawn through the skin (joints often sit inside
 * the head), coloured by the caller, and picked by a ray from the face camera. Positions follow
 * the bones, so markers stay on a posed face.
 */
export class JointMarkers {
  readonly mesh: THREE.InstancedMesh;
  readonly names: string[];
  private readonly bones: THREE.Object3D[];

  /**
   * `names`: which joints to show (those under the head for a full-body rig). `points`: markers
   * at fixed world positions instead of nodes (the skin points of a head posed by blendshapes).
   */
  constructor(root: THREE.Object3D, names: string[], points?: Map<string, THREE.Vector3>) {
    const byName = new Map<string, THREE.Object3D>();
    for (const [n, p] of points ?? []) {
      const o = new THREE.Object3D();
      o.position.copy(p);
      o.updateMatrixWorld(true);
      byName.set(n, o);
    }
    root.traverse((o) => { const n = gltfName(o); if (n && !byName.has(n)) byName.set(n, o); });
    this.names = names.filter((n) => byName.has(n));
    this.bones = this.names.map((n) => byName.get(n)!);
    const box = new THREE.Box3();
    for (const b of this.bones) box.expandByPoint(b.getWorldPosition(_v));
    const size = box.isEmpty() ? 0.1 : Math.max(...box.getSize(_v).toArray());
    // Big enough to hit with a finger on a tablet, small enough not to hide neighbours.
    const r = Math.max(size * 0.014, 1e-4);
    this.mesh = new THREE.InstancedMesh(
      new THREE.SphereGeometry(r, 12, 8),
      new THREE.MeshBasicMaterial({ depthTest: false, transparent: true, opacity: 0.92 }),
      Math.max(1, this.names.length),
    );
    this.mesh.count = this.names.length;
    this.mesh.renderOrder = 11;
    this.mesh.frustumCulled = false;
    this.mesh.name = 'joint-markers';
  }

  /** Moves the markers to the bones and colours them; call before each redraw of the face. */
  update(colorOf: (name: string) => THREE.ColorRepresentation): void {
    for (let i = 0; i < this.names.length; i++) {
      this.bones[i].getWorldPosition(_v);
      this.mesh.setMatrixAt(i, _m.makeTranslation(_v.x, _v.y, _v.z));
      this.mesh.setColorAt(i, _c.set(colorOf(this.names[i])));
    }
    this.mesh.instanceMatrix.needsUpdate = true;
    if (this.mesh.instanceColor) this.mesh.instanceColor.needsUpdate = true;
    this.mesh.computeBoundingSphere();
  }

  /** Page-independent viewport position (CSS px, client coordinates) of a joint, or null when off the view. */
  screenPoint(name: string, camera: THREE.Camera, rect: DOMRect): { x: number; y: number } | null {
    const i = this.names.indexOf(name);
    if (i < 0) return null;
    this.bones[i].getWorldPosition(_v).project(camera);
    if (_v.z < -1 || _v.z > 1) return null;
    return { x: rect.left + (_v.x + 1) / 2 * rect.width, y: rect.top + (1 - _v.y) / 2 * rect.height };
  }

  /** The joint under a click (client CSS px): the nearest sphere the ray hits, else the nearest centre within a few px. */
  pick(clientX: number, clientY: number, camera: THREE.Camera, rect: DOMRect): string | null {
    _ndc.set(((clientX - rect.left) / rect.width) * 2 - 1, -((clientY - rect.top) / rect.height) * 2 + 1);
    raycaster.setFromCamera(_ndc, camera);
    const hits = raycaster.intersectObject(this.mesh, false);
    const hit = hits.find((h) => h.instanceId !== undefined);
    if (hit) return this.names[hit.instanceId!];
    let best: string | null = null;
    let bestD = PICK_TOLERANCE_CSS;
    for (const n of this.names) {
      const p = this.screenPoint(n, camera, rect);
      if (!p) continue;
      const d = Math.hypot(p.x - clientX, p.y - clientY);
      if (d < bestD) { bestD = d; best = n; }
    }
    return best;
  }

  dispose(): void {
    this.mesh.geometry.dispose();
    (this.mesh.material as THREE.Material).dispose();
    this.mesh.dispose();
  }
}

/** Joints worth showing for a face: descendants of the head joint when there is one, else all. */
export function facialJointNames(joints: { name: string; parent: string | null }[]): string[] {
  const byName = new Map(joints.map((j) => [j.name, j]));
  const head = joints.find((j) => /(^|[^a-z])head$/i.test(j.name.replace(/[^A-Za-z]+$/, '')));
  if (!head) return joints.map((j) => j.name);
  const under = (j: { parent: string | null }): boolean => {
    for (let p = j.parent; p; p = byName.get(p)?.parent ?? null) if (p === head.name) return true;
    return false;
  };
  const list = joints.filter((j) => j !== head && under(j)).map((j) => j.name);
  return list.length ? list : joints.map((j) => j.name);
}
