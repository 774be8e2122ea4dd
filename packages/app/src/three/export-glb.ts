import { sampleAnimation, SketchExpressError, type Animation, type AnimationSolver, type Pose, type Setup, type Vec3 } from '@sketch-express/core';
import type { Document } from '@gltf-transform/core';
import { MeshoptDecoder } from 'three/examples/jsm/libs/meshopt_decoder.module.js';
// The clip and blendshape layout is the CLI's (`sketch-express animate`): both use the same
// glTF-Transform helpers from @sketch-express/three/gltf, so the app's export and the CLI's are the
// same file for the same animation. That entry is imported lazily, on the first export.

export type BlendshapeChoice = 'none' | 'current' | 'keys';

export interface ExportGlbOptions {
  /** Morph targets on the skin: none, the current pose, or one per distinct key pose (as `animate --blendshapes keys`). */
  blendshapes: BlendshapeChoice;
}

export interface ExportGlbResult {
  bytes: Uint8Array;
  clip: string;
  fps: number;
  samples: number;
  durationSec: number;
  /** Joints with a translation channel (bone rigs), or nodes with a morph-weights channel (heads posed by blendshapes). */
  channels: string[];
  morphTargets: string[];
}

/** Relative to the face size, like the CLI's MOVE_TOLERANCE. */
const MOVE_TOLERANCE = 1e-6;

/**
 * The character's GLB (its bytes, or read from `model` when that is a URL; everything in it preserved) with the animation as a
 * named glTF clip of joint translations sampled at the animation's fps, and optionally morph
 * targets. The animation is sampled by the core on `solver` (its state is left reset: re-sync it).
 */
export async function exportAnimatedGlb(
  model: { url: string; bytes?: Uint8Array | null },
  setup: Setup,
  solver: AnimationSolver & { faceSize: number; restPositions: Float64Array },
  animation: Animation,
  currentPose: Pose,
  options: ExportGlbOptions,
): Promise<ExportGlbResult> {
  const file = decodeURIComponent(model.url.split('/').pop() ?? 'model.glb');
  const [{ WebIO, Logger }, { ALL_EXTENSIONS }, { addAnimationClip, addFittedBlendshapeClip, addGazeToClip, addKeyMorphTargets, describeDocument, findSkinMesh }] = await Promise.all([
    import('@gltf-transform/core'),
    import('@gltf-transform/extensions'),
    import('@sketch-express/three/gltf'),
  ]);
  if (setup.skinPoints && options.blendshapes !== 'none') {
    throw new SketchExpressError(`${file} is posed by its own blendshapes: the clip animates their weights, so there are no key poses to add as morph targets (choose "No shapes")`);
  }
  await MeshoptDecoder.ready;
  let bytes = model.bytes ?? null;
  if (!bytes) {
    const res = await fetch(model.url).catch(() => null);
    if (!res?.ok) throw new SketchExpressError(`${file}: the model could not be read again for export (${res ? `HTTP ${res.status}` : 'network error'}); a character imported from a file must be imported again in this session`);
    bytes = new Uint8Array(await res.arrayBuffer());
  }
  // Every extension glTF-Transform knows is kept. A meshopt-compressed import is read with three's
  // decoder (already loaded for the import) and written uncompressed: no encoder ships with the app.
  const io = new WebIO()
    .setLogger(new Logger(Logger.Verbosity.ERROR))
    .registerExtensions(ALL_EXTENSIONS)
    .registerDependencies({ 'meshopt.decoder': MeshoptDecoder });
  let document: Document;
  try {
    // GLB, or a .gltf with its buffers embedded as data: URIs (what the importer accepts).
    const glb = bytes[0] === 0x67 && bytes[1] === 0x6c && bytes[2] === 0x54 && bytes[3] === 0x46; // "glTF"
    document = glb ? await io.readBinary(bytes) : await io.readJSON({ json: JSON.parse(new TextDecoder().decode(bytes)), resources: {} });
  } catch (e) {
    throw new SketchExpressError(`${file}: not a readable glTF (${(e as Error).message})`);
  }
  const gltf = describeDocument(document, file);
  const samples = sampleAnimation(animation, solver);
  const tolerance = MOVE_TOLERANCE * solver.faceSize;
  const name = animation.name || 'animation';
  const clip = setup.skinPoints
    ? (({ name: n, samples: k, durationSec, nodes }) => ({ name: n, samples: k, durationSec, channels: nodes }))(addFittedBlendshapeClip(gltf, setup, solver.restPositions, samples, name))
    : addAnimationClip(gltf, samples, name, tolerance);

  let morphTargets: string[] = [];
  if (options.blendshapes !== 'none') {
    const poses: { name: string; posed: Record<string, Vec3> }[] = [];
    const solveTo = (pose: Pose, name: string) => {
      solver.reset();
      solver.loadPose(pose);
      solver.solve();
      poses.push({ name, posed: positionsOf(solver) });
    };
    if (options.blendshapes === 'current') solveTo(currentPose, currentPose.name || 'current');
    else {
      // As the CLI: a pose used by several keys (same name, same strokes) is one target.
      const seen = new Set<string>();
      animation.keys.forEach((k, i) => {
        const name = k.pose.name || `key${i}`;
        const id = JSON.stringify([name, k.pose.canvases]);
        if (seen.has(id)) return;
        seen.add(id);
        solveTo(k.pose, name);
      });
    }
    solver.reset();
    morphTargets = addKeyMorphTargets(gltf, findSkinMesh(gltf, setup.skinMesh), poses, tolerance).names;
  }
  // the keys' gaze: weights channels of the eye shapes in the same clip, once the skin has all its
  // targets (skin points: already in the fitted channels)
  clip.channels.push(...addGazeToClip(gltf, setup, samples, name));
  for (const e of document.getRoot().listExtensionsUsed()) if (e.extensionName === 'EXT_meshopt_compression') e.dispose();
  const out = await io.writeBinary(document);
  return { bytes: out, clip: clip.name, fps: samples.fps, samples: clip.samples, durationSec: clip.durationSec, channels: clip.channels, morphTargets };
}

function positionsOf(solver: AnimationSolver): Record<string, Vec3> {
  const out: Record<string, Vec3> = {};
  solver.jointNames.forEach((n, i) => { out[n] = [solver.positions[3 * i], solver.positions[3 * i + 1], solver.positions[3 * i + 2]]; });
  return out;
}
