import * as THREE from 'three';
import type { Character } from './character.ts';

/**
 * An orthographic front camera whose picture, stretched over the drawing window, puts each
 * canvas over the part of the face it drives. It is the uniform scale s and offset (tx, ty)
 * that best map each canvas's deformation window onto its box, least squares over the corners:
 * px = s·X + tx, py = −s·Y + ty (drawing-window px, y down).
 */
export function fitFrontCamera(ch: Character): THREE.OrthographicCamera {
  const { width: W, height: H } = ch.setup.drawingWindow;
  // Normal equations for [s, tx, ty].
  let sxx = 0, sx = 0, sy = 0, n = 0, bs = 0, btx = 0, bty = 0;
  for (const c of ch.setup.canvases) {
    const w = ch.solver.window(c.id);
    const corners: [number, number, number, number][] = [
      [w.min[0], w.max[1], c.x, c.y],
      [w.max[0], w.min[1], c.x + c.width, c.y + c.height],
    ];
    for (const [X, Y, px, py] of corners) {
      sxx += X * X + Y * Y; sx += X; sy += -Y; n += 1;
      bs += X * px - Y * py; btx += px; bty += py;
    }
  }
  // | sxx sx sy | |s |   | bs  |
  // | sx  n  0  | |tx| = | btx |
  // | sy  0  n  | |ty|   | bty |
  let s = n > 0 ? (bs - (sx * btx) / n - (sy * bty) / n) / (sxx - (sx * sx) / n - (sy * sy) / n) : NaN;
  let tx = (btx - sx * s) / n;
  let ty = (bty - sy * s) / n;
  if (!Number.isFinite(s) || s <= 0 || !Number.isFinite(tx) || !Number.isFinite(ty)) {
    // Degenerate layout: fit the face box into the drawing window instead.
    const b = ch.faceBox;
    const size = b.getSize(new THREE.Vector3());
    s = Math.min(W / (size.x * 2.2), H / (size.y * 2.2));
    const c = b.getCenter(new THREE.Vector3());
    tx = W / 2 - s * c.x;
    ty = H / 2 + s * c.y;
  }
  const cam = new THREE.OrthographicCamera(-tx / s, (W - tx) / s, ty / s, (ty - H) / s, 0.001, 100);
  const z = ch.skinBox.max.z + 1;
  cam.position.set(0, 0, z);
  cam.lookAt(0, 0, z - 1);
  cam.near = 0.01;
  cam.far = 1 + (ch.skinBox.max.z - ch.skinBox.min.z) + 1;
  cam.updateProjectionMatrix();
  return cam;
}
