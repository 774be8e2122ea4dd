export { createBvhSurface, type SurfaceMesh, type SurfaceOptions } from './create-bvh-surface.ts';
export { describeRig, gltfName, inspectImportedRig, MAX_IMPORT_BYTES, type RigDescription } from './describe-rig.ts';
