/** The element with this id; a missing one is a bug in index.html, so it throws. */
export function $(id: string): HTMLElement {
  const el = document.getElementById(id);
  if (!el) throw new Error(`index.html has no element #${id}`);
  return el;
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
