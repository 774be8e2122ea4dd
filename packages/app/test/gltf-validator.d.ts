// The Khronos validator ships no types; what the timeline e2e test uses (as packages/cli/src/gltf-validator.d.ts).
declare module 'gltf-validator' {
  export function validateBytes(data: Uint8Array, options?: { maxIssues?: number }): Promise<{ issues: { numErrors: number; numWarnings: number } }>;
}
