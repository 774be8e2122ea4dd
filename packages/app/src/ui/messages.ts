/**
 * Short messages at the foot of the 3D view (of the screen where the page scrolls): info fades, errors stay until closed
 * (or, shown longer than STALE_MS, until the wizard opens or closes). The same
 * message again (undo after undo) is not stacked: the one showing comes to the front and its
 * time starts over; a new note replaces the plain notes showing (one with a button stays). A
 * message of a topic (the pose file read, the model imported) replaces those of its topic showing,
 * errors too: the good file read after three bad ones leaves one message, not four.
 */
type Action = { label: string; run: () => void } | undefined;

/** How long a message shows before it stays behind when the wizard opens or closes (ms). */
const STALE_MS = 30_000;

export class Messages {
  readonly log: { kind: 'info' | 'error'; text: string; time: number }[] = [];
  private readonly timers = new WeakMap<Element, ReturnType<typeof setTimeout>>();
  private host: HTMLElement;
  constructor(private readonly home: HTMLElement) { this.host = home; }

  /**
   * Shows the messages in `host` from now on (null: back at the foot of the 3D view), with the
   * ones showing: the setup wizard keeps them at the top of its own column, in the flow, where a
   * message fixed over the page would cover the fields under it (an error there is scrolled into
   * view).
   */
  dockIn(host: HTMLElement | null): void {
    const next = host ?? this.home;
    if (next === this.host) return;
    // An error that has been up a while belongs to the screen being left: it does not follow the
    // user into the next one (over the wizard's fields, or back over the 3D view).
    const now = Date.now();
    for (const m of [...this.host.children]) if (now - Number((m as HTMLElement).dataset.shown ?? now) > STALE_MS) m.remove();
    next.append(...this.host.children);
    this.host = next;
  }

  /** Shows a message; returns what takes it away early (a "Reading …" once the reading is done). */
  info(text: string, action?: Action, topic?: string): () => void { return this.show('info', text, action, topic); }
  error(text: string, action?: Action, topic?: string): () => void { return this.show('error', text, action, topic); }

  /** Takes away the messages showing whose text matches (an error that no longer holds). */
  dismiss(match: RegExp): void {
    for (const m of [...this.host.children]) if (match.test(m.firstElementChild?.textContent ?? '')) m.remove();
  }

  private show(kind: 'info' | 'error', text: string, action?: Action, topic?: string): () => void {
    this.log.push({ kind, text, time: Date.now() });
    if (topic) for (const m of [...this.host.children]) if ((m as HTMLElement).dataset.topic === topic) m.remove();
    const same = !action && [...this.host.children].find((m) => m.classList.contains(kind) && m.firstElementChild?.textContent === text && m.querySelectorAll('button').length === 1);
    if (same) {
      (same as HTMLElement).dataset.shown = String(Date.now());
      this.host.append(same);
      if (kind === 'info') this.fade(same, 4000);
      return () => same.remove();
    }
    // A newer note replaces the notes showing (three applied poses were three boxes over the
    // controls); a note with a button (Undo) and every error stay.
    if (kind === 'info') for (const m of [...this.host.querySelectorAll(':scope > .info')]) if (m.querySelectorAll('button').length === 1) m.remove();
    const el = document.createElement('div');
    el.className = `message ${kind}`;
    el.dataset.shown = String(Date.now());
    if (topic) el.dataset.topic = topic;
    el.setAttribute('role', kind === 'error' ? 'alert' : 'status');
    const span = document.createElement('span');
    span.textContent = text;
    el.append(span);
    const close = () => el.remove();
    if (action) {
      const b = document.createElement('button');
      b.type = 'button';
      b.textContent = action.label;
      b.addEventListener('click', () => { action.run(); close(); });
      el.append(b);
    }
    const x = document.createElement('button');
    x.type = 'button';
    x.textContent = '✕';
    x.setAttribute('aria-label', 'Dismiss message');
    x.addEventListener('click', close);
    el.append(x);
    this.host.append(el);
    // (three at most: more would cover the controls on a tablet; the oldest note goes first, an error last)
    while (this.host.children.length > 3) (this.host.querySelector(':scope > .info') ?? this.host.firstElementChild)?.remove();
    // Docked in the page's flow (the wizard), an error may be scrolled away: bring it into sight.
    if (kind === 'error' && this.host !== this.home) el.scrollIntoView({ block: 'nearest' });
    if (kind === 'info') this.fade(el, action ? 9000 : 4000);
    return close;
  }

  private fade(el: Element, ms: number): void {
    clearTimeout(this.timers.get(el));
    this.timers.set(el, setTimeout(() => el.remove(), ms));
  }
}
