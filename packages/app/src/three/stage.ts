import * as THREE from 'three';
import { OutputPass } from 'three/examples/jsm/postprocessing/OutputPass.js';

/**
 * One renderer for every 3D view, with soft studio lighting. Its canvas covers the window above
 * the panels (pointer events pass through) and each view is a scissored region of it, so the
 * shaders compile once and one WebGL context serves the face, the retargeting tiles, the
 * drawing-window picture and the pose thumbnails. Characters are attached to the stage only
 * while they are drawn. The drawing buffer is preserved so one region can be redrawn alone.
 */
export class Stage {
  readonly renderer: THREE.WebGLRenderer;
  readonly scene = new THREE.Scene();
  private readonly key = new THREE.DirectionalLight(0xfff1e0, 1.6);
  private readonly fill = new THREE.DirectionalLight(0xdfe8ff, 0.6);

  constructor(canvas: HTMLCanvasElement) {
    const software = isSoftwareGL();
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: !software, alpha: true, premultipliedAlpha: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(software ? 1 : Math.min(window.devicePixelRatio || 1, 2));
    this.renderer.outputColorSpace = THREE.SRGBColorSpace;
    this.renderer.toneMapping = THREE.NeutralToneMapping;
    // Soft studio lighting from plain lights: a broad sky/ground fill, a warm key and a cool fill.
    // (A PMREM environment looks similar but costs seconds of shader compilation on software GL.)
    this.key.position.set(0.5, 1, 1.2);
    this.fill.position.set(-1, 0.2, 0.8);
    this.scene.add(this.key, this.key.target, this.fill, this.fill.target, new THREE.HemisphereLight(0xfff8f0, 0x6f6a66, 1.6));
  }

  render(objects: THREE.Object3D[], camera: THREE.Camera): void {
    // Lights ride with the camera: the face is always lit from the front, key slightly above right.
    const right = new THREE.Vector3(1, 0, 0).applyQuaternion(camera.quaternion);
    const up = new THREE.Vector3(0, 1, 0).applyQuaternion(camera.quaternion);
    const back = new THREE.Vector3(0, 0, 1).applyQuaternion(camera.quaternion);
    this.key.position.copy(back).addScaledVector(right, 0.6).addScaledVector(up, 0.7);
    this.fill.position.copy(back).addScaledVector(right, -0.9).addScaledVector(up, -0.1);
    for (const o of objects) this.scene.add(o);
    this.renderer.render(this.scene, camera);
    for (const o of objects) this.scene.remove(o);
  }

  /** Clears the whole canvas to transparent. */
  clearAll(): void {
    const r = this.renderer;
    r.setScissorTest(false);
    r.setClearColor(0x000000, 0);
    r.clear();
  }

  /**
   * Renders into the part of the window `rect` covers (CSS px, viewport coordinates), drawing
   * only where it overlaps `clip` (e.g. a scrolled list's visible area).
   */
  renderRegion(objects: THREE.Object3D[], camera: THREE.Camera, rect: DOMRect, background: THREE.ColorRepresentation, clip?: DOMRect): boolean {
    const r = this.renderer;
    const height = r.domElement.clientHeight;
    const left = Math.max(rect.left, clip?.left ?? -Infinity, 0);
    const right = Math.min(rect.right, clip?.right ?? Infinity, r.domElement.clientWidth);
    const top = Math.max(rect.top, clip?.top ?? -Infinity, 0);
    const bottom = Math.min(rect.bottom, clip?.bottom ?? Infinity, height);
    if (right - left < 1 || bottom - top < 1) return false;
    r.setViewport(rect.left, height - rect.bottom, rect.width, rect.height);
    r.setScissor(left, height - bottom, right - left, bottom - top);
    r.setScissorTest(true);
    r.setClearColor(background, 1);
    this.render(objects, camera);
    r.setScissorTest(false);
    return true;
  }

  /** Renders to an offscreen target and returns the picture as a 2D canvas (top row first). */
  snapshot(objects: THREE.Object3D[], camera: THREE.Camera, width: number, height: number, background?: THREE.ColorRepresentation): HTMLCanvasElement {
    const grabber = this.grabber(width, height, background);
    try {
      return grabber.grab(objects, camera);
    } finally {
      grabber.dispose();
    }
  }

  /** A reusable offscreen picture of `width` × `height` px, for many frames (a video). */
  grabber(width: number, height: number, background?: THREE.ColorRepresentation): FrameGrabber {
    return new FrameGrabber(this, width, height, background ?? 0xf1efea);
  }
}

/** One view in a grabbed picture: what, seen from where, where in the picture (px, from the top left). */
export interface GrabTile {
  objects: THREE.Object3D[];
  camera: THREE.Camera;
  x: number;
  y: number;
  width: number;
  height: number;
  label?: string;
}

/**
 * Renders the stage offscreen into one 2D canvas, again and again (the same render targets,
 * pixel buffer and canvases each time): a video's frames without an allocation per frame.
 * three.js tone-maps only what it draws on screen, so the views are drawn into a linear target
 * and an OutputPass applies the renderer's tone mapping and sRGB encoding, as the 3D view has
 * them; the picture then goes over the background (the background itself is not tone-mapped,
 * as on screen, and any part no view covers shows it).
 */
export class FrameGrabber {
  readonly canvas = document.createElement('canvas');
  private readonly linear: THREE.WebGLRenderTarget;
  private readonly output: THREE.WebGLRenderTarget;
  private readonly pass = new OutputPass();
  private readonly pixels: Uint8Array;
  private readonly image: ImageData;
  private readonly scratch = document.createElement('canvas');
  private readonly ctx: CanvasRenderingContext2D;
  private readonly background: string;
  private readonly msaa: boolean;

  constructor(private readonly stage: Stage, readonly width: number, readonly height: number, background: THREE.ColorRepresentation) {
    const floats = stage.renderer.extensions.has('EXT_color_buffer_float') || stage.renderer.extensions.has('EXT_color_buffer_half_float');
    this.msaa = !isSoftwareGL();
    this.linear = new THREE.WebGLRenderTarget(width, height, { samples: this.msaa ? 4 : 0, type: floats ? THREE.HalfFloatType : THREE.UnsignedByteType });
    this.output = new THREE.WebGLRenderTarget(width, height);
    this.pixels = new Uint8Array(width * height * 4);
    for (const c of [this.canvas, this.scratch]) { c.width = width; c.height = height; }
    this.ctx = this.canvas.getContext('2d')!;
    this.image = this.ctx.createImageData(width, height);
    this.background = `#${new THREE.Color(background).getHexString()}`;
  }

  /** Draws the objects seen by the camera into `canvas` (top row first) and returns it. */
  grab(objects: THREE.Object3D[], camera: THREE.Camera): HTMLCanvasElement {
    return this.grabTiles([{ objects, camera, x: 0, y: 0, width: this.width, height: this.height }]);
  }

  /**
   * Draws several views side by side into `canvas` (each tile in px from the top left, with an
   * optional label in its top-left corner) and returns it.
   */
  grabTiles(tiles: readonly GrabTile[]): HTMLCanvasElement {
    const { renderer } = this.stage;
    const { width, height, pixels, linear } = this;
    renderer.setClearColor(0x000000, 0);
    linear.scissorTest = true;
    for (const t of tiles) {
      // render targets count y from the bottom; each view clears its own part
      linear.viewport.set(t.x, height - t.y - t.height, t.width, t.height);
      linear.scissor.copy(linear.viewport);
      renderer.setRenderTarget(linear); // (reads the target's viewport and scissor)
      this.stage.render(t.objects, t.camera);
    }
    linear.scissorTest = false;
    linear.viewport.set(0, 0, width, height);
    this.pass.render(renderer, this.output, linear, 0, false);
    renderer.readRenderTargetPixels(this.output, 0, 0, width, height, pixels);
    renderer.setRenderTarget(null);
    const row = width * 4;
    const data = this.image.data;
    for (let y = 0; y < height; y++) data.set(pixels.subarray((height - 1 - y) * row, (height - y) * row), y * row);
    // Multisampled edges come out premultiplied (averaged with the transparent clear); ImageData is not.
    if (this.msaa) {
      for (let i = 3; i < data.length; i += 4) {
        const a = data[i];
        if (a > 0 && a < 255) for (let k = i - 3; k < i; k++) data[k] = Math.min(255, Math.round((data[k] * 255) / a));
      }
    }
    this.scratch.getContext('2d')!.putImageData(this.image, 0, 0);
    const ctx = this.ctx;
    ctx.fillStyle = this.background;
    ctx.fillRect(0, 0, width, height);
    ctx.drawImage(this.scratch, 0, 0);
    const labelled = tiles.filter((t) => t.label);
    if (labelled.length) {
      const size = Math.max(12, Math.round(height / 40));
      ctx.font = `600 ${size}px system-ui, sans-serif`;
      ctx.textBaseline = 'top';
      ctx.fillStyle = '#3b3833';
      for (const t of labelled) ctx.fillText(t.label!, t.x + size * 0.8, t.y + size * 0.6);
    }
    return this.canvas;
  }

  dispose(): void {
    this.linear.dispose();
    this.output.dispose();
    this.pass.dispose();
  }
}

let software: boolean | null = null;

/**
 * True on a software rasteriser (SwiftShader, llvmpipe). There each frame costs CPU time the
 * pointer handler needs, and multisampled canvases are the dearest part, so they go without.
 */
export function isSoftwareGL(): boolean {
  if (software === null) {
    const gl = document.createElement('canvas').getContext('webgl2');
    const info = gl?.getExtension('WEBGL_debug_renderer_info');
    const name = gl ? String(gl.getParameter(info ? info.UNMASKED_RENDERER_WEBGL : gl.RENDERER)) : '';
    software = /swiftshader|llvmpipe|softpipe|software/i.test(name);
    gl?.getExtension('WEBGL_lose_context')?.loseContext();
  }
  return software;
}

/** A perspective camera looking at the face from the front (+Z), framing box with some margin. */
export function frameFace(camera: THREE.PerspectiveCamera, box: THREE.Box3, margin = 1.6, yaw = 0): THREE.Vector3 {
  const center = box.getCenter(new THREE.Vector3());
  const size = box.getSize(new THREE.Vector3());
  const radius = Math.max(size.x, size.y, 1e-3) * margin * 0.5;
  const dist = radius / Math.tan(THREE.MathUtils.degToRad(camera.fov) / 2);
  camera.position.set(center.x + Math.sin(yaw) * dist, center.y, center.z + Math.cos(yaw) * dist);
  camera.near = dist / 50;
  camera.far = dist * 50;
  camera.lookAt(center);
  camera.updateProjectionMatrix();
  return center;
}
