/**
 * The mouth shapes lip sync picks from, as the starter poses name them (mouthMBP, mouthA, …): MBP
 * closed (M, B, P and silence), A open (ah, and the vowels no other shape fits), E spread (ee,
 * eh), O rounded open (oh, aw), U rounded narrow (oo), FV the lower lip at the teeth (F, V, and
 * the hiss of S, SH).
 */
export type Viseme = 'MBP' | 'A' | 'E' | 'O' | 'U' | 'FV';

export const VISEMES: readonly Viseme[] = ['MBP', 'A', 'E', 'O', 'U', 'FV'];
