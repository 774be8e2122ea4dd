import { parsePose, SketchExpressError, type Pose } from '@sketch-express/core';

/** One starter pose of assets/poses/index.json (built by tools/starter-poses/build.ts). */
export interface StarterPose {
  id: string;
  name: string;
  group: string;
  /** Applied over the pose there is (only its canvases change): the mouth shapes. */
  layer: boolean;
  pose: Pose;
  /** The pose on the default character. */
  thumbnailUrl: string;
  /** The pose on each bundled character, by character name (the list shows the current one's). */
  thumbnailUrls: Record<string, string>;
}

const MAX_INDEX_BYTES = 1024 * 1024;

/**
 * Reads the starter poses: the index, then every pose file (checked by parsePose). Throws a
 * SketchExpressError naming the file and the problem; a pose that fails fails the whole read, so
 * the library never shows half a set.
 */
export async function readStarterPoses(indexUrl: string, fetcher: typeof fetch = fetch): Promise<StarterPose[]> {
  const get = async (url: string) => {
    const r = await fetcher(url);
    if (!r.ok) throw new SketchExpressError(`${url}: HTTP ${r.status}`);
    const text = await r.text();
    if (text.length > MAX_INDEX_BYTES) throw new SketchExpressError(`${url}: ${text.length} bytes is too large`);
    return text;
  };
  const name = indexUrl.split('/').pop() ?? indexUrl;
  let index: unknown;
  try { index = JSON.parse(await get(indexUrl)); } catch (e) { throw e instanceof SketchExpressError ? e : new SketchExpressError(`${name}: not JSON (${(e as Error).message})`); }
  const list = (index as { poses?: unknown })?.poses;
  if (!Array.isArray(list)) throw new SketchExpressError(`${name}: expected {"poses": [...]}`);
  return Promise.all(list.map(async (e: Record<string, unknown>, i) => {
    for (const k of ['id', 'name', 'group', 'pose', 'thumbnail']) {
      if (typeof e?.[k] !== 'string' || !e[k]) throw new SketchExpressError(`${name}: poses[${i}].${k} should be a non-empty string`);
    }
    const thumbs = e.thumbnails ?? {};
    if (typeof thumbs !== 'object' || Array.isArray(thumbs) || !Object.values(thumbs).every((t) => typeof t === 'string' && t)) {
      throw new SketchExpressError(`${name}: poses[${i}].thumbnails should map character names to image files`);
    }
    const poseUrl = new URL(e.pose as string, indexUrl).href;
    const pose = parsePose(await get(poseUrl), e.pose as string);
    return {
      id: e.id as string, name: e.name as string, group: e.group as string, layer: e.layer === true, pose,
      thumbnailUrl: new URL(e.thumbnail as string, indexUrl).href,
      thumbnailUrls: Object.fromEntries(Object.entries(thumbs as Record<string, string>).map(([c, t]) => [c, new URL(t, indexUrl).href])),
    };
  }));
}

/**
 * The pose library's starter set (expressions and mouth shapes), as a grid of buttons under the
 * saved poses: a click applies one (one undo step), then K keys it on the timeline.
 */
export class StarterPoseList {
  poses: StarterPose[] = [];
  /** Whose thumbnails show (a character name; one without its own gets the default character's). */
  private character = '';
  private readonly images = new Map<StarterPose, HTMLImageElement>();
  /** Thumbnails rendered in the app (imported characters), by character name, then pose id. */
  private readonly rendered = new Map<string, Map<string, string>>();

  /** Keys 1 … 9 apply the mouth shapes (the layer poses, in order): lip sync by hand is key, shape, K. */
  byDigit(digit: number): StarterPose | null {
    return this.poses.filter((p) => p.layer)[digit - 1] ?? null;
  }

  constructor(private readonly host: HTMLElement, private readonly apply: (p: StarterPose) => void) {}

  /** Shows each pose's thumbnail on this character (the default character's when it has none). */
  useCharacter(name: string): void {
    this.character = name;
    for (const [p, img] of this.images) img.src = this.thumbnailFor(p);
  }

  /** Thumbnails rendered on a character that has no files of its own (an import), by pose id. */
  useRendered(name: string, urls: Map<string, string>): void {
    this.rendered.set(name, urls);
    if (name === this.character) this.useCharacter(name);
  }

  private thumbnailFor(p: StarterPose): string {
    return this.rendered.get(this.character)?.get(p.id) ?? p.thumbnailUrls[this.character] ?? p.thumbnailUrl;
  }

  show(poses: StarterPose[]): void {
    this.poses = poses;
    this.images.clear();
    const details = document.createElement('details');
    details.className = 'starter';
    details.id = 'starter-poses';
    details.open = true;
    const summary = document.createElement('summary');
    summary.textContent = 'Starter poses';
    details.append(summary);
    const groups = new Map<string, StarterPose[]>();
    for (const p of poses) groups.set(p.group, [...(groups.get(p.group) ?? []), p]);
    for (const [group, items] of groups) {
      const h = document.createElement('h3');
      h.textContent = group;
      const grid = document.createElement('div');
      grid.className = 'starter-grid';
      grid.setAttribute('role', 'group');
      grid.setAttribute('aria-label', group);
      for (const p of items) {
        const b = document.createElement('button');
        b.type = 'button';
        b.dataset.starter = p.id;
        const digit = p.layer ? this.poses.filter((q) => q.layer).indexOf(p) + 1 : 0;
        if (digit > 0 && digit <= 9) b.setAttribute('aria-keyshortcuts', String(digit));
        b.title = `${p.name}: ${p.layer ? 'the lips and jaw only, over the rest of the face' : 'the whole face'}${digit > 0 && digit <= 9 ? ` — key ${digit}` : ''} (then K keys it at the playhead)`;
        b.setAttribute('aria-label', `Apply the starter pose ${p.name}${p.layer ? ' (lips and jaw)' : ''}`);
        const img = document.createElement('img');
        img.src = this.thumbnailFor(p);
        this.images.set(p, img);
        img.alt = '';
        img.loading = 'lazy';
        img.width = 44;
        img.height = 44;
        const label = document.createElement('span');
        label.textContent = p.name;
        b.append(img, label);
        if (digit > 0 && digit <= 9) {
          const kbd = document.createElement('kbd');
          kbd.textContent = String(digit);
          kbd.setAttribute('aria-hidden', 'true');
          b.append(kbd);
        }
        b.addEventListener('click', () => this.apply(p));
        grid.append(b);
      }
      details.append(h, grid);
    }
    this.host.replaceChildren(details);
  }
}
