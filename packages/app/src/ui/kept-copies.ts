import { deleteValue, listKeys, readValue } from '../state/storage.ts';
import { safeFileName, saveBlob } from './dom.ts';

/** What the app keeps apart in IndexedDB rather than lose, by key prefix (longest first). */
const KINDS: { prefix: string; label: string; session: boolean }[] = [
  { prefix: 'corrupt-animation-', label: 'Unreadable animation', session: false },
  { prefix: 'corrupt-audio-', label: 'Unreadable sound', session: false },
  { prefix: 'corrupt-unload-', label: 'Unreadable copy of the last changes', session: false },
  { prefix: 'corrupt-', label: 'Unreadable session', session: true },
  { prefix: 'conflict-', label: 'Work from another tab', session: true },
  { prefix: 'replaced-', label: 'Session replaced by an opened copy', session: true },
];

/** A kept copy: its key, what it is (a whole session or not), when it was kept (from the key; NaN when the key has no time). */
export interface KeptCopy { key: string; label: string; session: boolean; time: number }

/** The kept copies in the store, newest first. */
export async function listKeptCopies(): Promise<KeptCopy[]> {
  const out: KeptCopy[] = [];
  for (const key of await listKeys()) {
    const kind = KINDS.find((k) => key.startsWith(k.prefix));
    if (kind) out.push({ key, label: kind.label, session: kind.session, time: Date.parse(key.slice(kind.prefix.length)) });
  }
  return out.sort((a, b) => (b.time || 0) - (a.time || 0));
}

export interface KeptCopiesHost {
  /** A one-line summary of a stored session ("Ava · 2 poses · 3 keys"); throws why it is no session the app can open. */
  describeSession(raw: unknown): string;
  /** Opens the kept session `key` in place of the current one (which is kept in turn). */
  open(key: string, raw: unknown): Promise<void>;
  error(text: string): void;
}

/**
 * The "Kept copies" dialog: every record the app set aside instead of losing it (a session
 * another tab's save would have overwritten, an unreadable session, animation or sound, a
 * session replaced by opening a copy), newest first. Each one can be downloaded as JSON and
 * deleted (a second click confirms); a readable session can be opened in place of the current
 * one, which is then kept in turn.
 */
export class KeptCopies {
  constructor(private readonly dialog: HTMLDialogElement, private readonly list: HTMLElement, private readonly host: KeptCopiesHost) {}

  /** How many copies are kept (0 when the store cannot be read). */
  async count(): Promise<number> {
    try { return (await listKeptCopies()).length; } catch { return 0; }
  }

  async show(): Promise<void> {
    await this.render();
    if (!this.dialog.open) this.dialog.showModal();
  }

  private async render(): Promise<void> {
    let copies: KeptCopy[];
    try {
      copies = await listKeptCopies();
    } catch (e) {
      this.host.error(`The kept copies could not be read (${(e as Error).message}).`);
      return;
    }
    this.list.replaceChildren();
    if (!copies.length) {
      const li = document.createElement('li');
      li.className = 'kept-empty';
      li.textContent = 'None: nothing was ever set aside in this browser.';
      this.list.append(li);
      return;
    }
    for (const c of copies) this.list.append(await this.row(c));
  }

  private async row(c: KeptCopy): Promise<HTMLLIElement> {
    const li = document.createElement('li');
    li.className = 'kept-copy';
    let raw: unknown;
    let about: string;
    let openable = false;
    try {
      raw = await readValue(c.key);
      if (c.session) {
        about = this.host.describeSession(raw);
        openable = true;
      } else {
        about = 'Download it to look at it or to load it again.';
      }
    } catch (e) {
      about = `Cannot be opened: ${(e as Error).message}.`;
    }
    const title = document.createElement('b');
    title.textContent = c.label;
    const when = document.createElement('span');
    when.className = 'kept-when';
    when.textContent = Number.isFinite(c.time) ? new Date(c.time).toLocaleString() : c.key;
    const what = document.createElement('span');
    what.className = 'kept-about';
    what.textContent = about;
    const buttons = document.createElement('span');
    buttons.className = 'kept-buttons';
    const mk = (label: string, aria: string, run: (b: HTMLButtonElement) => void) => {
      const b = document.createElement('button');
      b.type = 'button';
      b.textContent = label;
      b.setAttribute('aria-label', `${aria}: ${c.label}, ${when.textContent}`);
      b.addEventListener('click', () => run(b));
      buttons.append(b);
      return b;
    };
    if (openable) mk('Open', 'Open instead of the current session', () => { void this.host.open(c.key, raw); });
    mk('Download', 'Download as JSON', () => this.download(c, raw));
    mk('Delete', 'Delete for good', (b) => {
      if (b.dataset.armed !== 'true') {
        b.dataset.armed = 'true';
        b.textContent = 'Delete for good?';
        setTimeout(() => { if (b.isConnected) { b.dataset.armed = ''; b.textContent = 'Delete'; } }, 4000);
        return;
      }
      void deleteValue(c.key).then(() => this.render(), (e) => this.host.error(`The copy could not be deleted (${(e as Error).message}).`));
    });
    li.append(title, ' ', when, document.createElement('br'), what, buttons);
    return li;
  }

  private download(c: KeptCopy, raw: unknown): void {
    // A sound keeps its bytes: it downloads as the file it was.
    const sound = raw as { bytes?: unknown; name?: unknown; type?: unknown } | null;
    if (sound && sound.bytes instanceof ArrayBuffer) {
      const name = typeof sound.name === 'string' && sound.name ? sound.name : `sketch-express-${c.key}`;
      saveBlob(new Blob([sound.bytes], { type: typeof sound.type === 'string' ? sound.type : '' }), safeFileName(name, 'sound'));
      return;
    }
    let text: string;
    try {
      text = JSON.stringify(raw, null, 1) ?? 'null';
    } catch (e) {
      this.host.error(`This copy cannot be written as JSON (${(e as Error).message}).`);
      return;
    }
    saveBlob(new Blob([text], { type: 'application/json' }), `sketch-express-${safeFileName(c.key, 'kept')}.json`);
  }
}
