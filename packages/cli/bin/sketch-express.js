#!/usr/bin/env node
// Runs the TypeScript sources directly through tsx, so the CLI needs no build step.
import { register } from 'tsx/esm/api';
register();
// A reader that stops early (`| head`) closes the pipe: the rest of the output has nowhere to go.
process.stdout.on('error', (e) => { if (e.code === 'EPIPE') process.exit(process.exitCode ?? 0); else throw e; });
const { main } = await import('../src/main.ts');
process.exitCode = await main(process.argv.slice(2));
