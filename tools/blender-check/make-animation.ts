/**
 * Writes <dir>/anim.glb (two keys on the default character: rest at 0 s, a smile and raised brows
 * looking to the left at 1 s, back to rest at 2 s) with `sketch-express animate`, and <dir>/expected.json with the
 * joint positions the solver gives at the key times, for check_animation.py.
 */
import { writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { main } from '../../packages/cli/src/main.ts';
import { REPO_ROOT } from '../../packages/cli/src/repo-root.ts';

const dir = process.argv[2];
const model = join(REPO_ROOT, 'assets/characters/ava.glb');
const setup = join(REPO_ROOT, 'assets/setups/makehuman-face.xml');
const smile = {
  strokes: [
    { canvas: 'upperLip', points: [[0, 5], [60, 45], [132, 60], [200, 45], [264, 5]] },
    { canvas: 'browL', points: [[0, 10], [111, 0], [222, 10]] },
  ],
};
writeFileSync(join(dir, 'smile.json'), JSON.stringify(smile));
let stdout = '';
const io = { stdout: (t: string) => (stdout += t), stderr: (t: string) => process.stderr.write(t), cwd: dir };
if ((await main(['solve', '--model', model, '--setup', setup, '--strokes', 'smile.json', '--pose-out', 'smile.pose.json', '--json'], io)) !== 0) process.exit(1);
const posed = JSON.parse(stdout).joints as Record<string, { rest: number[]; posed: number[] }>;
const pose = JSON.parse((await import('node:fs')).readFileSync(join(dir, 'smile.pose.json'), 'utf8'));
pose.gaze = [0.6, 0.2]; // and the eyes look to the character's left and up: the eye shapes' weights channels
const rest = { version: 1, name: 'rest', canvases: {} };
const fps = 24;
writeFileSync(join(dir, 'anim.json'), JSON.stringify({ version: 1, name: 'smile', fps, interpolation: 'smooth', keys: [{ time: 0, pose: rest }, { time: 1, pose }, { time: 2, pose: rest }] }));
if ((await main(['animate', '--model', model, '--setup', setup, '--animation', 'anim.json', '--out', 'anim.glb'], io)) !== 0) process.exit(1);
const at = (which: 'rest' | 'posed') => Object.fromEntries(Object.entries(posed).map(([n, j]) => [n, j[which]]));
const look = (v: number) => ({ 'eye.L': { eyeLookOutLeft: 0.6 * v, eyeLookUpLeft: 0.2 * v }, 'eye.R': { eyeLookInRight: 0.6 * v } });
writeFileSync(join(dir, 'expected.json'), JSON.stringify({ fps, samples: [
  { time: 0, joints: at('rest'), shapes: look(0) }, { time: 1, joints: at('posed'), shapes: look(1) }, { time: 2, joints: at('rest'), shapes: look(0) },
] }));
