import type { Viseme } from './viseme.ts';

/**
 * Thresholds on the first two formants, from the men's averages of Peterson & Barney, "Control
 * methods used in a study of the vowels", J. Acoust. Soc. Am. 24(2), 1952, table II (F1/F2, Hz):
 * hod /ɑ/ 730/1090, had /æ/ 660/1720, hud /ʌ/ 640/1190, hawed /ɔ/ 570/840, hood /ʊ/ 440/1020,
 * who'd /u/ 300/870, heed /i/ 270/2290, hid /ɪ/ 390/1990, head /ɛ/ 530/1840, heard /ɝ/ 490/1350.
 * Women's are ~15 % higher (/ɑ/ 850/1220, /ɔ/ 590/920, /u/ 370/950, /i/ 310/2790), so each
 * boundary sits between the classes for both.
 */
export const VOWEL_FORMANTS = {
  /** F1 above this is an open vowel, A (/ɑ/ 730, /æ/ 660; /ʌ/ 640 and /ɔ/ 570 stay below). */
  openF1Hz: 650,
  /** F2 below this (and F1 not open) is a back rounded vowel, O or U (/ɔ/ 840, /u/ 870, /ʊ/ 1020; /ʌ/ 1190 above). */
  backF2Hz: 1150,
  /** A back vowel with F1 below this is U (/u/ 300, /ʊ/ 440, women's /u/ 370), else O (/ɔ/ 570, 590). */
  closeF1Hz: 450,
  /** F2 above this (and F1 not open) is a front vowel, E (/i/ 2290, /ɪ/ 1990, /ɛ/ 1840). */
  frontF2Hz: 1700,
};

/**
 * The mouth shape of a vowel by its first two formants (Hz): A when F1 is high (jaw open); else O
 * or U when F2 is low (lips rounded: U when F1 is low too); else E when F2 is high (lips spread);
 * else A (the central vowels /ʌ/, /ɝ/, which the open shape covers as loudness-only lip sync did).
 */
export function classifyVowel(f1Hz: number, f2Hz: number): Exclude<Viseme, 'MBP' | 'FV'> {
  const t = VOWEL_FORMANTS;
  if (f1Hz > t.openF1Hz) return 'A';
  if (f2Hz < t.backF2Hz) return f1Hz < t.closeF1Hz ? 'U' : 'O';
  if (f2Hz > t.frontF2Hz) return 'E';
  return 'A';
}
