import { describe, expect, it } from 'vitest';
import { existsSync, lstatSync, mkdirSync, readFileSync, readdirSync, statSync, symlinkSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { writeAllAtomic, writeAtomic } from '../src/io.ts';
import { tempDir } from './run-cli.ts';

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
