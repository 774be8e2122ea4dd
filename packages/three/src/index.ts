export { createBvhSurface, type SurfaceMesh, type SurfaceOptions } from './create-bvh-surface.ts';
