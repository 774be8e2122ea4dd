// glTF helpers over glTF-Transform Documents, shared by the CLI (Node) and the app (browser):
// a separate entry point so the app's main bundle does not carry glTF-Transform.
export { describeDocument, describeModelRig, findSkinMesh, vertexMatrices, withoutColliderParts, type Model, type ModelMesh } from './describe-document.ts';
export { skinJoints } from './skin-joints.ts';
export { faceFront, writeUnturned, type DocumentTurn } from './face-front.ts';
export { poseModel, jointNodes } from './pose-model.ts';
export { createModelSolver, noSkinError, type ModelSurfaceOptions } from './create-model-solver.ts';
export { addAnimationClip, type AnimationClipReport } from './add-animation-clip.ts';
export { addKeyMorphTargets, type MorphTargetReport } from './add-key-morph-targets.ts';
export { readCaptureRig } from './read-capture-rig.ts';
export { findBlendshapeMesh, readBlendshapeHead, targetNames } from './read-blendshape-head.ts';
export { findSetupSkin, skinPointRest, createModelBlendshapeDriver } from './create-model-blendshape-driver.ts';
export { applyBlendshapeWeights, applyGaze, gazeWeightTable, hasGazeShapes, meshesWithShapes } from './apply-blendshape-weights.ts';
export { addBlendshapeClip, addFittedBlendshapeClip, addGazeChannels, addGazeToClip, type BlendshapeClipReport } from './add-blendshape-clip.ts';
export { addEyeRotationChannels, turnEyes } from './turn-eyes.ts';
export { applyPose, applySolvedPose, fitBlendshapes, posedPositions, showGaze, type FittedBlendshapes } from './apply-pose.ts';
export { gltfResources } from './gltf-resources.ts';
