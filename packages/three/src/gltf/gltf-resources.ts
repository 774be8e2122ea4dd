/**
 * The files a .gltf names (its buffers, then its images; `data:` URIs are inside it already),
 * read through `read`: each URI once, as written in the JSON (percent-encoded), which is how
 * glTF-Transform's `readJSON` looks resources up. `read` returns null for a file that is not
 * there; those are listed apart, buffers (the model cannot be read without them) from images.
 */
export async function gltfResources(
  json: { buffers?: unknown; images?: unknown },
  read: (uri: string) => Promise<Uint8Array | null>,
): Promise<{ resources: Record<string, Uint8Array<ArrayBuffer>>; missingBuffers: string[]; missingImages: string[] }> {
  const resources: Record<string, Uint8Array<ArrayBuffer>> = {};
  const missing = { buffers: [] as string[], images: [] as string[] };
  for (const kind of ['buffers', 'images'] as const) {
    const list = json[kind];
    for (const e of Array.isArray(list) ? list : []) {
      const uri = (e as { uri?: unknown } | null)?.uri;
      if (typeof uri !== 'string' || uri.startsWith('data:') || uri in resources) continue;
      const bytes = await read(uri);
      if (bytes) resources[uri] = bytes as Uint8Array<ArrayBuffer>;
      else missing[kind].push(uri);
    }
  }
  return { resources, missingBuffers: missing.buffers, missingImages: missing.images };
}
