import { sampleAnimation, SketchExpressError, solveShape, type Animation, type AnimationSolver, type Pose, type Setup, type Solver, type Vec3 } from '@sketch-express/core';
import type { Document, WebIO } from '@gltf-transform/core';
import { createWebIO, writeUncompressed } from './web-io.ts';
// The clip and blendshape layout is the CLI's (`sketch-express animate`): both use the same
// glTF-Transform helpers from @sketch-express/three/gltf, so the app's export and the CLI's are the
// same file for the same animation. That entry is imported lazily, on the first export.

/**
 * Morph targets on the skin: none, the current pose, one per distinct key pose (as `animate
 * --blendshapes keys`), or a set of poses solved beforehand (`shapes`): the pose library's, the
 * starter poses, or the 52 ARKit shapes (as `sketch-express shapes`).
 */
export const BLENDSHAPE_CHOICES = ['none', 'current', 'keys', 'library', 'starters', 'arkitShapes'] as const;
export type BlendshapeChoice = (typeof BLENDSHAPE_CHOICES)[number];

/** A pose to bake as a morph target: its name and the joints' posed world positions. */
export interface ShapePose { name: string; posed: Record<string, Vec3> }

export interface ExportGlbOptions {
  blendshapes: BlendshapeChoice;
  /** With 'library', 'starters' or 'arkitShapes': the poses, solved (solvePoseSet). */
  shapes?: ShapePose[];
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
  /** No clip: the character posed as it is now (exportPosedGlb). */
  still?: boolean;
}

/** Where the character's GLB comes from: its bytes (an import), or its URL (the bundled cast). */
export interface ModelSource { url: string; bytes?: Uint8Array | null }

/** Relative to the face size, like the CLI's MOVE_TOLERANCE. */
const MOVE_TOLERANCE = 1e-6;

/**
 * The character's GLB (its bytes, or read from `model` when that is a URL; everything in it preserved) with the animation as a
 * named glTF clip of joint translations sampled at the animation's fps, and optionally morph
 * targets. The animation is sampled by the core on `solver` (its state is left reset: re-sync it).
 */
export async function exportAnimatedGlb(
  model: ModelSource,
  setup: Setup,
  solver: AnimationSolver & { faceSize: number; restPositions: Float64Array },
  animation: Animation,
  currentPose: Pose,
  options: ExportGlbOptions,
): Promise<ExportGlbResult> {
  const file = decodeURIComponent(model.url.split('/').pop() ?? 'model.glb');
  const { addAnimationClip, addFittedBlendshapeClip, addGazeToClip, addKeyMorphTargets, describeDocument, findSkinMesh } = await import('@sketch-express/three/gltf');
  if (setup.skinPoints && options.blendshapes !== 'none') {
    throw new SketchExpressError(`${file} is posed by its own blendshapes: the clip animates their weights, so there are no key poses to add as morph targets (choose "No shapes")`);
  }
  const { io, document } = await readModelDocument(model, file);
  const gltf = describeDocument(document, file);
  // (keys made on another character carry its joints: fitted here, as the timeline shows them)
  const samples = sampleAnimation(animation, solver, { transfer: true });
  const tolerance = MOVE_TOLERANCE * solver.faceSize;
  const name = animation.name || 'animation';
  const clip = setup.skinPoints
    ? (({ name: n, samples: k, durationSec, nodes }) => ({ name: n, samples: k, durationSec, channels: nodes }))(addFittedBlendshapeClip(gltf, setup, solver.restPositions, samples, name))
    : addAnimationClip(gltf, samples, name, tolerance);

  let morphTargets: string[] = [];
  if (options.blendshapes !== 'none') {
    let poses: ShapePose[];
    if (options.blendshapes === 'current') poses = solveShapes(solver, [{ ...currentPose, name: currentPose.name || 'current' }]);
    else if (options.blendshapes === 'keys') {
      // As the CLI: a pose used by several keys (same name, same strokes) is one target.
      const seen = new Set<string>();
      const distinct: Pose[] = [];
      animation.keys.forEach((k, i) => {
        const name = k.pose.name || `key${i}`;
        const id = JSON.stringify([name, k.pose.canvases]);
        if (seen.has(id)) return;
        seen.add(id);
        distinct.push({ ...k.pose, name });
      });
      poses = solveShapes(solver, distinct);
    } else poses = givenShapes(options);
    morphTargets = addKeyMorphTargets(gltf, findSkinMesh(gltf, setup.skinMesh), poses, tolerance).names;
  }
  // the keys' gaze: weights channels of the eye shapes in the same clip, once the skin has all its
  // targets (skin points: already in the fitted channels)
  clip.channels.push(...addGazeToClip(gltf, setup, samples, name));
  const out = await writeUncompressed(io, document, gltf.turn);
  return { bytes: out, clip: clip.name, fps: samples.fps, samples: clip.samples, durationSec: clip.durationSec, channels: clip.channels, morphTargets };
}

/**
 * The character's GLB posed as it is now, the file `sketch-express solve --out` writes for the same
 * pose: joint translations (bones) or fitted morph weights (a head posed by blendshapes), and the
 * gaze on its eye shapes or eye joints. With `blendshapes: 'current'` the model stays at rest and
 * gains the pose as a morph target instead (a blendshape to dial in elsewhere). `solver` holds the
 * pose (its positions are what the app shows).
 */
export async function exportPosedGlb(model: ModelSource, setup: Setup, solver: Solver, pose: Pose, blendshapes: BlendshapeChoice, shapes?: ShapePose[]): Promise<ExportGlbResult> {
  const file = decodeURIComponent(model.url.split('/').pop() ?? 'model.glb');
  if (blendshapes === 'keys') throw new SketchExpressError('the animation has no keys yet: draw a pose and press "+ Key" (or choose "No shapes" to export the pose as it is)');
  if (setup.skinPoints && blendshapes !== 'none') {
    throw new SketchExpressError(`${file} is posed by its own blendshapes: there is no pose to add as a morph target (choose "No shapes")`);
  }
  const { addKeyMorphTargets, applySolvedPose, describeDocument, findSkinMesh, posedPositions } = await import('@sketch-express/three/gltf');
  const { io, document } = await readModelDocument(model, file);
  const gltf = describeDocument(document, file);
  let morphTargets: string[] = [];
  const moved: string[] = [];
  const tolerance = MOVE_TOLERANCE * solver.faceSize;
  solver.jointNames.forEach((n, i) => {
    if (Math.hypot(...[0, 1, 2].map((a) => solver.positions[3 * i + a] - solver.restPositions[3 * i + a])) > tolerance) moved.push(n);
  });
  if (blendshapes === 'current') {
    morphTargets = addKeyMorphTargets(gltf, findSkinMesh(gltf, setup.skinMesh), [{ name: pose.name || 'current', posed: posedPositions(solver) }], tolerance).names;
  } else if (blendshapes === 'library' || blendshapes === 'starters' || blendshapes === 'arkitShapes') {
    morphTargets = addKeyMorphTargets(gltf, findSkinMesh(gltf, setup.skinMesh), givenShapes({ blendshapes, shapes }), tolerance).names;
  } else {
    applySolvedPose(gltf, solver, pose.gaze);
  }
  return { bytes: await writeUncompressed(io, document, gltf.turn), clip: '', fps: 0, samples: 0, durationSec: 0, channels: moved, morphTargets, still: true };
}

/**
 * Solves each pose from the solver's reset state, as a key is sampled (its own d and z; the
 * app's collision and limit switches through `reset`), and takes its joints' positions; leaves
 * the solver reset. The gaze is not baked: eyes turn by their own shapes or joints.
 */
function solveShapes(solver: AnimationSolver, poses: Pose[]): ShapePose[] {
  const out = poses.map((pose, i) => {
    solver.reset();
    solver.loadPose(pose, { transfer: true }); // (a key made on another character: fitted here)
    solver.solve();
    return { name: pose.name || `pose${i + 1}`, posed: positionsOf(solver) };
  });
  solver.reset();
  return out;
}

/**
 * A set of poses (the library's, the starter poses) as shapes, each fitted to this rig by `fit`
 * (transferPose, as applying it does) and taken less what its neutral curves give here
 * (solveShape: the CLI's `shapes`).
 */
export function solvePoseSet(solver: AnimationSolver & { restPositions: Float64Array }, poses: Pose[], fit: (p: Pose) => Pose): ShapePose[] {
  return poses.map((pose, i) => {
    let at: Float64Array;
    try {
      at = solveShape(solver, pose, (p) => { solver.loadPose(fit(p)); });
    } catch (e) {
      throw new SketchExpressError(`pose "${pose.name || `pose${i + 1}`}": ${(e as Error).message}`);
    }
    const posed: Record<string, Vec3> = {};
    solver.jointNames.forEach((n, j) => { posed[n] = [at[3 * j], at[3 * j + 1], at[3 * j + 2]]; });
    return { name: pose.name || `pose${i + 1}`, posed };
  });
}

function givenShapes(options: ExportGlbOptions): ShapePose[] {
  if (options.shapes?.length) return options.shapes;
  throw new SketchExpressError(options.blendshapes === 'library'
    ? 'the pose library is empty: save a pose first (Save pose), or choose other shapes'
    : options.blendshapes === 'starters' ? 'the starter poses are not loaded, so there are no starter shapes to add' : 'there are no ARKit shapes to add');
}

/** Reads the character's glTF with every extension glTF-Transform knows (meshopt through three's decoder). */
async function readModelDocument(model: ModelSource, file: string): Promise<{ io: WebIO; document: Document }> {
  let bytes = model.bytes ?? null;
  if (!bytes) {
    const res = await fetch(model.url).catch(() => null);
    if (!res?.ok) throw new SketchExpressError(`${file}: the model could not be read again for export (${res ? `HTTP ${res.status}` : 'network error'}); a character imported from a file must be imported again in this session`);
    bytes = new Uint8Array(await res.arrayBuffer());
  }
  const io = await createWebIO();
  let document: Document;
  try {
    // GLB, or a .gltf with its buffers embedded as data: URIs (what the importer accepts).
    const glb = bytes[0] === 0x67 && bytes[1] === 0x6c && bytes[2] === 0x54 && bytes[3] === 0x46; // "glTF"
    document = glb ? await io.readBinary(bytes) : await io.readJSON({ json: JSON.parse(new TextDecoder().decode(bytes)), resources: {} });
  } catch (e) {
    throw new SketchExpressError(`${file}: not a readable glTF (${(e as Error).message})`);
  }
  return { io, document };
}

function positionsOf(solver: AnimationSolver): Record<string, Vec3> {
  const out: Record<string, Vec3> = {};
  solver.jointNames.forEach((n, i) => { out[n] = [solver.positions[3 * i], solver.positions[3 * i + 1], solver.positions[3 * i + 2]]; });
  return out;
}
