export { createBvhSurface, type SurfaceMesh, type SurfaceOptions } from './create-bvh-surface.ts';
export { describeRig, faceRootFront, inspectImportedRig, MAX_IMPORT_BYTES, type RigDescription } from './describe-rig.ts';
export { gltfMeshGroups, gltfName, gltfPrimitives, meshName, meshNodeName, meshPartName, partMaterials, PART_SEPARATOR, tagGltfMeshes, type GltfMeshTag, type LoadedGltf } from './gltf-mesh.ts';
