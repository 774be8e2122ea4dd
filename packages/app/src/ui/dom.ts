/** The element with this id; a missing one is a bug in index.html, so it throws. */
export function $(id: string): HTMLElement {
  const el = document.getElementById(id);
  if (!el) throw new Error(`index.html has no element #${id}`);
  return el;
}

/** Offers `blob` to the user as a download named `name`. */
export function saveBlob(blob: Blob, name: string): void {
  const a = document.createElement('a');
  a.href = URL.createObjectURL(blob);
  a.download = name;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}

/** A file name from a user's text: every run of characters other than letters and digits (of any script), '.' and '-' becomes '_'. */
export function safeFileName(name: string, fallback: string): string {
  // Letters and digits of every script stay ("Sourire d'Émilie" → "Sourire_d_Émilie", "笑顔" too);
  // what a file system refuses or reads as a path (/ \\ : * ? " < > |, control characters) and
  // spaces become "_"; no leading dot (a hidden file); at most 100 characters.
  const clean = [...name.normalize('NFC').replace(/[^\p{L}\p{M}\p{N}.-]+/gu, '_').replace(/^[._]+|_+$/g, '')].slice(0, 100).join('');
  return clean || fallback;
}

export function button(id: string, fn: () => void): HTMLButtonElement {
  const b = $(id) as HTMLButtonElement;
  b.addEventListener('click', fn);
  return b;
}

/**
 * Whether a key pressed on this target means text or a choice (a text or number field, a select,
 * a text area, editable content): single-key shortcuts (Space, K, 1–9) leave such keys alone.
 */
export function typesText(t: EventTarget | null): boolean {
  return t instanceof HTMLTextAreaElement || t instanceof HTMLSelectElement || (t instanceof HTMLElement && t.isContentEditable) ||
    (t instanceof HTMLInputElement && !['checkbox', 'radio', 'range', 'button', 'submit', 'file'].includes(t.type));
}

/** How the focus last moved: true after Tab (or Shift+Tab), false after a pointer press. */
let focusByKeyboard = false;
let watching = false;

/** Starts following how the focus moves (once; takesSpace reads it). */
export function watchFocusOrigin(): void {
  if (watching) return;
  watching = true;
  window.addEventListener('keydown', (e) => { if (e.key === 'Tab') focusByKeyboard = true; }, true);
  window.addEventListener('pointerdown', () => { focusByKeyboard = false; }, true);
}

/**
 * Whether Space on this target should do what the control does (tick a box, press a button)
 * rather than a shortcut: a control reached with Tab. A control focused by a click keeps Space
 * for the shortcut, as in an animation package (click + Key, then Space plays), and so does an
 * element marked `data-space="play"` (the timeline's keys). A list (select) reached with Tab
 * keeps Space (it opens) and its letters (they pick an option); one clicked leaves them to the
 * shortcuts, like a clicked button. (Not :focus-visible: a key press
 * makes a clicked control match it too.)
 */
export function takesSpace(t: EventTarget | null): boolean {
  if (!(t instanceof HTMLElement) || t === document.body || !focusByKeyboard || t.dataset.space === 'play') return false;
  return t instanceof HTMLButtonElement || t instanceof HTMLSelectElement || t.tagName === 'SUMMARY' || t.getAttribute('role') === 'button' ||
    (t instanceof HTMLInputElement && ['checkbox', 'radio', 'button', 'submit', 'file'].includes(t.type));
}
