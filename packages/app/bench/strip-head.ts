// Writes a bundled character without its bones (a head posed by blendshapes) for bench:app.
//   node packages/cli/bin/run-ts.js packages/app/bench/strip-head.ts IN.glb OUT.glb
import { readFileSync, writeFileSync } from 'node:fs';
import { createIO, readModelBytes } from '../../cli/src/model/read-model.ts';
import { stripToBlendshapeHead } from '../../cli/test/blendshape-head.ts';

const [input, output] = process.argv.slice(2);
const m = await readModelBytes(new Uint8Array(readFileSync(input)), input);
writeFileSync(output, await (await createIO()).writeBinary(stripToBlendshapeHead(m.document)));
