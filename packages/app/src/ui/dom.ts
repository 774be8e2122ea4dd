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
