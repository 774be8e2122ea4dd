// Khronos glTF validator on a GLB in memory.
import validator from 'gltf-validator';

export async function validateGlb(bytes) {
  const report = await validator.validateBytes(new Uint8Array(bytes), { maxIssues: 200, writeTimestamp: false });
  const { numErrors, numWarnings, numInfos, numHints, messages } = report.issues;
  return { numErrors, numWarnings, numInfos, numHints, messages };
}
