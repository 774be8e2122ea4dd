export { SketchExpressError } from './errors.ts';
export type { Vec2, Vec3 } from './math.ts';

export type { Stroke, EditPoints, ResampleMode } from './stroke/stroke.ts';
export { resampleStroke } from './stroke/resample-stroke.ts';
export { parseStrokes, MAX_STROKES_BYTES, type CanvasStroke } from './stroke/parse-strokes.ts';
export { repairStroke, repairStrokeInto, reversePoints, type StrokeRepair, type StrokeRepairStats } from './stroke/repair-stroke.ts';

export type { NurbsCurve } from './nurbs/nurbs-curve.ts';
export { interpolateNurbs } from './nurbs/interpolate-nurbs.ts';
export { evaluateNurbs, sampleNurbs } from './nurbs/evaluate-nurbs.ts';

export { computeDeformationWindow, type DeformationWindow } from './window/deformation-window.ts';
export { mapToWindow, mapFromWindow } from './mapping/map-to-window.ts';
export { computeJointFrame, type JointFrame } from './mapping/joint-frame.ts';
export { castZTangent, castZNormal } from './mapping/cast-z-tangent.ts';

export { computeBounds, createHit, createRay, RAY_FAR, RAY_NEAR, segmentHitsBox, setRay, type Ray, type Surface, type SurfaceHit } from './ray/surface.ts';
export { createBruteForceSurface } from './ray/brute-force-surface.ts';
export { readJsonInput } from './json-input.ts';
export { fileKind, JSON_KIND, looksLikeSetupXml } from './file-kind.ts';

export { resolveCollision, isStrokeAllowedAfterCollision, type CollisionOptions } from './collision/resolve-collision.ts';

export { CANVAS_DEFAULTS, Z_MODES, getCanvas, type Canvas, type JointLimit, type Setup, type ZMode } from './setup/setup.ts';
export { applyJointLimit, LIMIT_GROWTH, limitOffset, limitScale, scaleJointLimit } from './limit/apply-joint-limit.ts';
export { keepJointSpacing } from './limit/keep-joint-spacing.ts';
export { startsInside } from './collision/starts-inside.ts';
export { parseSetup, MAX_SETUP_BYTES, type ParseSetupOptions } from './setup/parse-setup.ts';
export { serializeSetup } from './setup/serialize-setup.ts';
export { checkSetupScale } from './setup/check-setup-scale.ts';
export { checkFaceOrientation, faceOrientation, faceTurnNote, type FaceOrientation } from './setup/face-orientation.ts';

export { POSE_FORMAT, type Pose, type CanvasPose } from './pose/pose.ts';
export { EDIT_POINT_MAX, EDIT_POINT_MIN, parsePose, serializePose, MAX_POSE_BYTES } from './pose/parse-pose.ts';
export { poseD } from './pose/pose-d.ts';
export { mirrorPose, type MirroredPose } from './pose/mirror-pose.ts';
export { GAZE_PITCH_DEG, GAZE_SHAPES, GAZE_YAW_DEG, gazeEyeRotation, gazeFromWeights, gazeWeights, type Gaze, type GazeShape } from './gaze/gaze.ts';

export {
  createSolver,
  SOLVE_DEFAULTS,
  type Solver,
  type SolverInput,
  type SolverOptions,
  type CanvasOptions,
  type RestJoints,
} from './solver/create-solver.ts';
export { solvePose } from './retarget/solve-pose.ts';
export { transferEditPoints } from './retarget/transfer-edit-points.ts';
export { transferPose, type PoseTransferReport, type TransferTarget } from './retarget/transfer-pose.ts';
export { ACROSS_THE_FACE, acrossSource, joinAcross, splitAcross, type AcrossTheFace } from './retarget/across-the-face.ts';

export type { Keyframe, Interpolation } from './animation/keyframe.ts';
export { samplePose, type NeutralCanvas } from './animation/sample-pose.ts';
export { reduceKeys } from './animation/reduce-keys.ts';
export { isNeutralCanvas } from './pose/is-neutral-canvas.ts';
export { poseAtNeutral, solveShape, type ShapeSolver } from './pose/solve-shape.ts';
export { LIP_SYNC, lipSyncKeys, mouthOpenness } from './animation/lip-sync.ts';
export { VISEMES, type Viseme } from './sound/viseme.ts';
export { measureFrameRms } from './sound/measure-frame-rms.ts';
export { downsample, downsampleFactor } from './sound/downsample.ts';
export { computeLpc } from './sound/compute-lpc.ts';
export { findPolynomialRoots } from './sound/find-polynomial-roots.ts';
export { estimateFormants, ESTIMATE_FORMANTS_DEFAULTS, type EstimateFormantsOptions, type Formant } from './sound/estimate-formants.ts';
export { classifyVowel, VOWEL_FORMANTS } from './sound/classify-vowel.ts';
export { classifyVisemes, CLASSIFY_VISEMES_DEFAULTS, type ClassifyVisemesOptions } from './sound/classify-visemes.ts';
export { holdVisemes } from './animation/hold-visemes.ts';
export { visemeKeys, VISEME_KEYS_DEFAULTS, type MouthShapes, type VisemeKeysOptions } from './animation/viseme-keys.ts';
export { suggestSetup, type SuggestSetupInput, type SetupSuggestion, type RigJoint, type FaceRegion } from './setup/suggest-setup.ts';
export {
  ANIMATION_FORMAT,
  ANIMATION_DEFAULTS,
  INTERPOLATIONS,
  MAX_ANIMATION_BYTES,
  MAX_ANIMATION_KEYS,
  MAX_ANIMATION_SECONDS,
  MAX_ANIMATION_FPS,
  MAX_ANIMATION_FRAMES,
  type Animation,
} from './animation/animation.ts';
export { parseAnimation, serializeAnimation } from './animation/parse-animation.ts';
export {
  sampleAnimation,
  animationSampleTimes,
  neutralCanvasOf,
  type AnimationSamples,
  type AnimationSolver,
  type SampleAnimationOptions,
} from './animation/sample-animation.ts';
export { jointSide, mirrorJointName, mirrorCanvas, findMissingJoints } from './setup/mirror-canvas.ts';
export { curveHeightAt, restSide, clampToCurveSide, clampJointToCurveSide } from './collision/stop-at-curve.ts';
export { ARKIT_SHAPES, MAX_CAPTURE_CHARS, MAX_CAPTURE_FRAMES, type FaceCapture } from './capture/face-capture.ts';
export { parseFaceCapture, type ParseFaceCaptureOptions } from './capture/parse-face-capture.ts';
export { anchorJoints, createCaptureRig, type CaptureRig, type JointAnchors } from './capture/capture-rig.ts';
export { captureToAnimation, type CaptureConversion, type CaptureSolver, type CaptureToAnimationOptions } from './capture/capture-to-animation.ts';
export { closestPointOnTriangle, createTrianglePoint, type TrianglePoint } from './ray/closest-point-on-triangle.ts';
export { createBlendshapeFit, type BlendshapeFit, type FitBlendshapesOptions } from './capture/fit-blendshapes.ts';
export { animationToCapture, serializeFaceCapture, type AnimationToCaptureOptions } from './capture/animation-to-capture.ts';
export { shapePeaks } from './capture/shape-peaks.ts';
export { arkitShapePoses } from './capture/arkit-shape-poses.ts';
export { faceBox, shapeKey, vertexMotion, type BlendshapeHead } from './blendshape/blendshape-head.ts';
export {
  suggestBlendshapeSetup,
  MIN_SHARED_SHAPES,
  type BlendshapeTemplate,
  type BlendshapeSetupSuggestion,
  type PlacedSkinPoint,
  type SuggestBlendshapeSetupInput,
} from './blendshape/suggest-blendshape-setup.ts';
export { createBlendshapeDriver, type BlendshapeDriver } from './blendshape/create-blendshape-driver.ts';
