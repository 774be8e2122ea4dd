import { fileURLToPath } from 'node:url';
import { resolve } from 'node:path';

/** The repository root (bundled characters and setups are resolved from it). */
export const REPO_ROOT = resolve(fileURLToPath(new URL('.', import.meta.url)), '../../..');
