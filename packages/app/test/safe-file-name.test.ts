import { describe, expect, it } from 'vitest';
import { safeFileName } from '../src/ui/dom.ts';

describe('safeFileName', () => {
  it('keeps letters and digits of every script, and what a name means stays readable', () => {
    expect(safeFileName("Sourire d'Émilie", 'pose')).toBe('Sourire_d_Émilie');
    expect(safeFileName('笑顔 2', 'pose')).toBe('笑顔_2');
    expect(safeFileName('Улыбка-v1.2', 'pose')).toBe('Улыбка-v1.2');
    // a decomposed é (macOS file names) is the same letter
    expect(safeFileName('Cafe\u0301', 'pose')).toBe('Café');
  });
  it('what a file system refuses or reads as a path becomes "_", with no leading dot and no trailing "_"', () => {
    expect(safeFileName('../../etc/passwd', 'pose')).toBe('etc_passwd');
    expect(safeFileName('a:b*c?"d"<e>|f\\g\u0000h', 'pose')).toBe('a_b_c_d_e_f_g_h');
    expect(safeFileName('smile!!!', 'pose')).toBe('smile');
    expect(safeFileName('.hidden', 'pose')).toBe('hidden');
  });
  it('nothing usable gives the fallback; a long name is cut at 100 characters', () => {
    expect(safeFileName('   ', 'pose')).toBe('pose');
    expect(safeFileName('🙂🙂', 'pose')).toBe('pose');
    expect(safeFileName('x'.repeat(300), 'pose')).toHaveLength(100);
  });
});
