import { describe, expect, it } from 'vitest';
import { closeSync, existsSync, lstatSync, mkdirSync, openSync, readFileSync, readdirSync, statSync, symlinkSync, writeFileSync } from 'node:fs';
import { spawnSync } from 'node:child_process';
import { join } from 'node:path';
import { createHash } from 'node:crypto';
import { readInput, standardStream, writeAllAtomic, writeAtomic } from '../src/io.ts';
import { outputFile } from '../src/args.ts';
import { REPO_ROOT } from '../src/repo-root.ts';
import { runCli, tempDir } from './run-cli.ts';

const io = (cwd: string) => ({ stdout: () => {}, stderr: () => {}, cwd });

describe('writeAtomic', () => {
  it('replaces a regular file through a temporary file, leaving nothing else behind', async () => {
    const dir = tempDir();
    writeFileSync(join(dir, 'out.json'), 'old');
    await writeAtomic(io(dir), 'out.json', 'new');
    expect(readFileSync(join(dir, 'out.json'), 'utf8')).toBe('new');
    expect(readdirSync(dir)).toEqual(['out.json']);
  });

  it('follows a symbolic link: the file it points to is replaced, the link stays a link', async () => {
    const dir = tempDir();
    writeFileSync(join(dir, 'keep.glb'), 'old');
    symlinkSync('keep.glb', join(dir, 'link.glb'));
    await writeAtomic(io(dir), 'link.glb', 'new');
    expect(lstatSync(join(dir, 'link.glb')).isSymbolicLink()).toBe(true);
    expect(readFileSync(join(dir, 'keep.glb'), 'utf8')).toBe('new');
  });

  it('a dangling link gets its target created', async () => {
    const dir = tempDir();
    symlinkSync('made.glb', join(dir, 'link.glb'));
    await writeAtomic(io(dir), 'link.glb', 'new');
    expect(lstatSync(join(dir, 'link.glb')).isSymbolicLink()).toBe(true);
    expect(readFileSync(join(dir, 'made.glb'), 'utf8')).toBe('new');
  });

  it.skipIf(!existsSync('/dev/null'))('writes to /dev/null without replacing the device', async () => {
    await writeAtomic(io(tempDir()), '/dev/null', 'discarded');
    expect(statSync('/dev/null').isCharacterDevice()).toBe(true);
  });

  it('a directory is refused by name, and of several outputs none is written when one cannot be', async () => {
    const dir = tempDir();
    mkdirSync(join(dir, 'adir'));
    await expect(writeAtomic(io(dir), 'adir', 'x')).rejects.toThrow(/^adir: cannot write \(is a directory\)$/);
    await expect(writeAllAtomic(io(dir), [['posed.glb', 'glb'], ['adir', 'pose']])).rejects.toThrow(/adir: cannot write \(is a directory\)/);
    expect(readdirSync(dir)).toEqual(['adir']);
    await writeAllAtomic(io(dir), [['posed.glb', 'glb'], ['pose.json', 'pose']]);
    expect(readdirSync(dir).sort()).toEqual(['adir', 'pose.json', 'posed.glb']);
  });
});

describe('an output is never an input of the same run', () => {
  const md5 = (f: string) => createHash('md5').update(readFileSync(f)).digest('hex');
  const ava = join(REPO_ROOT, 'assets/characters/ava.glb');
  const setup = join(REPO_ROOT, 'assets/setups/makehuman-face.xml');
  const smile = join(REPO_ROOT, 'assets/poses/smile.json');

  it('--out-dir over the models read, --out over --model, --pose-out over --strokes: refused (exit 2), the input untouched, nothing written', async () => {
    const dir = tempDir();
    mkdirSync(join(dir, 'cast'));
    writeFileSync(join(dir, 'cast/ava.glb'), readFileSync(ava));
    const before = md5(join(dir, 'cast/ava.glb'));
    const r = await runCli(['retarget', '--pose', smile, '--setup', setup, '--out-dir', 'cast', 'cast/ava.glb'], dir);
    expect(r.code).toBe(2);
    expect(r.stderr).toMatch(/cast\/ava\.glb is also an input of this run: writing it would destroy that input; choose another --out-dir/);
    expect(md5(join(dir, 'cast/ava.glb'))).toBe(before);
    // a model from elsewhere first: still refused before anything is written
    mkdirSync(join(dir, 'other'));
    writeFileSync(join(dir, 'other/pip.glb'), readFileSync(join(REPO_ROOT, 'assets/characters/pip.glb')));
    const batch = await runCli(['retarget', '--pose', smile, '--setup', setup, '--out-dir', 'cast', 'other/pip.glb', 'cast/ava.glb'], dir);
    expect(batch.code).toBe(2);
    expect(readdirSync(join(dir, 'cast'))).toEqual(['ava.glb']);
    const solve = await runCli(['solve', '--model', 'cast/ava.glb', '--setup', setup, '--pose', smile, '--out', './cast/../cast/ava.glb'], dir);
    expect(solve.code).toBe(2);
    expect(solve.stderr).toMatch(/\.\/cast\/\.\.\/cast\/ava\.glb is the same file as cast\/ava\.glb, an input of this run/);
    expect(md5(join(dir, 'cast/ava.glb'))).toBe(before);
    writeFileSync(join(dir, 's.json'), JSON.stringify({ strokes: [{ canvas: 'upperLip', points: [[10, 150], [200, 60], [390, 150]] }] }));
    const strokes = readFileSync(join(dir, 's.json'), 'utf8');
    const pose = await runCli(['solve', '--model', ava, '--setup', setup, '--strokes', 's.json', '--out', 'posed.glb', '--pose-out', 's.json'], dir);
    expect(pose.code).toBe(2);
    expect(readFileSync(join(dir, 's.json'), 'utf8')).toBe(strokes);
    expect(existsSync(join(dir, 'posed.glb')), 'of two outputs, none is written').toBe(false);
  });

  it('two outputs on one path, a link to an input, and "-" are refused; a deep missing folder is made with a note', async () => {
    const dir = tempDir();
    await expect(writeAllAtomic(io(dir), [['x.json', 'a'], ['./x.json', 'b']])).rejects.toThrow(/\.\/x\.json and x\.json are the same file: each output needs its own path/);
    expect(existsSync(join(dir, 'x.json'))).toBe(false);
    // an output named for another format than it holds (a .gltf that would hold binary glTF)
    const gltf = await runCli(['solve', '--model', ava, '--setup', setup, '--pose', smile, '--out', 'x.gltf', '--pose-out', 'x.glb'], dir);
    expect(gltf.code).toBe(2);
    expect(gltf.stderr).toMatch(/solve: --out x\.gltf: this writes a binary glTF file, so its name must end in \.glb \(x\.glb\?\)/);
    const pose = await runCli(['solve', '--model', ava, '--setup', setup, '--pose', smile, '--pose-out', 'x.glb'], dir);
    expect(pose.stderr).toMatch(/--pose-out x\.glb: this writes a JSON file, so its name must end in \.json \(x\.json\?\)/);
    expect(readdirSync(dir)).toEqual([]);
    writeFileSync(join(dir, 'take.json'), 'keep me');
    symlinkSync('take.json', join(dir, 'link.json'));
    const quiet = io(dir);
    await readInput(quiet, 'take.json');
    await expect(writeAtomic(quiet, 'link.json', 'over')).rejects.toThrow(/link\.json is the same file as take\.json, an input of this run/);
    expect(readFileSync(join(dir, 'take.json'), 'utf8')).toBe('keep me');
    await expect(writeAtomic(quiet, '-', 'x')).rejects.toThrow(/to write to standard output, name \/dev\/stdout/);
    const notes: string[] = [];
    await writeAtomic({ ...io(dir), stderr: (t) => notes.push(String(t)) }, 'a/b/c.json', '{}');
    expect(notes).toEqual(['note: created the folders from a down for a/b/c.json\n']);
    await writeAtomic({ ...io(dir), stderr: (t) => notes.push(String(t)) }, 'd/e.json', '{}');
    expect(notes, 'one missing folder (what --out-dir names) is made without a word').toHaveLength(1);
  });
});

describe('outputFile', () => {
  it('a name must end in what the output holds; only what exists and is no regular file or folder (a device) takes any name', () => {
    expect(outputFile('solve', 'out', 'a.GLB', '.glb')).toBe('a.GLB');
    expect(() => outputFile('solve', 'out', 'a', '.glb')).toThrow(/name must end in \.glb \(a\.glb\?\)/);
    expect(outputFile('solve', 'out', '/dev/null', '.glb')).toBe('/dev/null');
    // a regular file under /dev (a RAM disk) is a file like any other
    expect(() => outputFile('solve', 'out', '/dev/shm/x.gltf', '.glb')).toThrow(/--out \/dev\/shm\/x\.gltf: this writes a binary glTF file/);
    // a standard stream by its name, whatever it is redirected to (a regular file, for `> pose.json`)
    for (const name of ['/dev/stdout', '/dev/stderr', '/dev/fd/1', '/proc/self/fd/1']) expect(outputFile('solve', 'out', name, '.glb')).toBe(name);
    expect(standardStream('/dev/fd/1')).toBe('stdout');
    expect(standardStream('/proc/self/fd/2')).toBe('stderr');
    expect(standardStream('/dev/fd/3')).toBe(null);
  });
});

describe('an output on standard output', () => {
  const ava = join(REPO_ROOT, 'assets/characters/ava.glb');
  const setup = join(REPO_ROOT, 'assets/setups/makehuman-face.xml');
  const smile = join(REPO_ROOT, 'assets/poses/smile.json');

  it('is the data alone (the report goes to standard error); a GLB\'s bytes whole; two outputs on one stream are refused', async () => {
    const pose = await runCli(['solve', '--model', ava, '--setup', setup, '--pose', smile, '--pose-out', '/dev/stdout']);
    expect(pose.code).toBe(0);
    expect(JSON.parse(pose.stdout).format).toBe('sketch-express-pose');
    expect(pose.stderr).toMatch(/solved \d+ canvases[\s\S]*wrote \/dev\/stdout/);
    const dir = tempDir();
    const glb = await runCli(['solve', '--model', ava, '--setup', setup, '--pose', smile, '--out', '/dev/fd/1', '--pose-out', join(dir, 'p.json'), '--json']);
    expect(glb.code).toBe(0);
    expect(glb.stdout.slice(0, 4)).toBe('glTF');
    expect(glb.stdout.length).toBe(glb.stdout.charCodeAt(8) + 256 * glb.stdout.charCodeAt(9) + 65536 * glb.stdout.charCodeAt(10) + 16777216 * glb.stdout.charCodeAt(11));
    expect(JSON.parse(glb.stderr.split('\n').find((l) => l.startsWith('{'))!).canvases).toBeDefined();
    const both = await runCli(['solve', '--model', ava, '--setup', setup, '--pose', smile, '--out', '/dev/stdout', '--pose-out', '/dev/fd/1']);
    expect(both.code).toBe(2);
    expect(both.stderr).toMatch(/\/dev\/stdout and \/dev\/fd\/1 are both standard output: only one output can go there/);
    expect(both.stdout).toBe('');
  });
});

describe('standard output redirected to a file', () => {
  it('is that file: another output on it is refused, nothing lost; else it gets the data whole', () => {
    const dir = tempDir();
    const cli = join(REPO_ROOT, 'packages/cli/bin/sketch-express.js');
    const args = ['solve', '--model', join(REPO_ROOT, 'assets/characters/ava.glb'), '--setup', join(REPO_ROOT, 'assets/setups/makehuman-face.xml'), '--pose', join(REPO_ROOT, 'assets/poses/smile.json')];
    const run = (extra: string[], stdoutFile: string) => {
      const fd = openSync(join(dir, stdoutFile), 'w');
      try {
        return spawnSync(process.execPath, [cli, ...args, ...extra], { cwd: dir, stdio: ['ignore', fd, 'pipe'], encoding: 'utf8' });
      } finally {
        closeSync(fd);
      }
    };
    const same = run(['--out', '/dev/stdout', '--pose-out', 'p.json'], 'p.json');
    expect(same.status).toBe(2);
    expect(same.stderr).toMatch(/^error: p\.json and \/dev\/stdout are the same file: each output needs its own path/);
    const fine = run(['--pose-out', '/dev/stdout', '--out', 'posed.glb'], 'pose.json');
    expect(fine.status, fine.stderr).toBe(0);
    expect(JSON.parse(readFileSync(join(dir, 'pose.json'), 'utf8')).format).toBe('sketch-express-pose');
    expect(readFileSync(join(dir, 'posed.glb')).subarray(0, 4).toString()).toBe('glTF');
    expect(fine.stderr).toMatch(/wrote posed\.glb/);
  }, 60000);
});

describe('a folder that cannot be made', () => {
  it.runIf(existsSync('/proc/self'))('is an error at once, not a hang (Node\'s recursive mkdir retries /proc/nope for ever)', async () => {
    await expect(writeAtomic(io(tempDir()), '/proc/nope/a/o.json', '{}')).rejects.toThrow(/\/proc\/nope\/a\/o\.json: cannot write \(ENOENT/);
    const file = join(tempDir(), 'f');
    writeFileSync(file, 'x');
    await expect(writeAtomic(io(tempDir()), join(file, 'a', 'o.json'), '{}')).rejects.toThrow(/cannot write \(ENOTDIR/);
  }, 20000);
});
