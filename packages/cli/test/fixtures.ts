import { existsSync } from 'node:fs';

/**
 * The third-party rigs of ../shared/fixtures/rigs (never copied into the repository). Looked up
 * in $SKETCH_EXPRESS_FIXTURES, next to the checkout, then at /work/shared; tests that need them
 * skip with a message when none exists.
 */
export const FIXTURES: string =
  [process.env.SKETCH_EXPRESS_FIXTURES, new URL('../../../../shared/fixtures/rigs/', import.meta.url).pathname, '/work/shared/fixtures/rigs/']
    .filter((d): d is string => !!d)
    .map((d) => (d.endsWith('/') ? d : d + '/'))
    .find((d) => existsSync(d + 'makehuman_default_rig.glb')) ?? new URL('../../../../shared/fixtures/rigs/', import.meta.url).pathname;
