/** What fileKind calls text that starts as JSON. */
export const JSON_KIND = 'JSON';

/** Whether text starts as a setup's XML (after an XML declaration and comments): a setup picked where a pose, an animation or a model goes. */
export function looksLikeSetupXml(text: string): boolean {
  return /^\s*(<\?xml[^>]*>\s*)?(<!--[\s\S]*?-->\s*)*<sketchExpressSetup\b/.test(text.slice(0, 512));
}

/**
 * What a file looks like from its first characters, said as "this is …": a PNG, a GLB, a WAV, a
 * setup's XML, other XML, JSON (JSON_KIND), UTF-16 text, binary data; null for plain text that is
 * none of these (a CSV, say). Readers refuse, naming it, what they cannot read — a model picked
 * where a setup goes, an animation where a face capture goes.
 */
export function fileKind(text: string): string | null {
  const head = text.slice(0, 512);
  // UTF-16 (PowerShell 5's `>`, Notepad's "Unicode"): its byte-order mark read as UTF-8 is two
  // replacement characters; without one, every other byte of ASCII text is 0.
  if (head.startsWith('\uFFFD\uFFFD') && /^\uFFFD\uFFFD(\u0000.|.\u0000)/.test(head)) return 'UTF-16 text (save it as UTF-8)';
  if (/^(?:[\x20-\x7E]\u0000){4}|^(?:\u0000[\x20-\x7E]){4}/.test(head)) return 'UTF-16 text (save it as UTF-8)';
  if (head.startsWith('\uFFFDPNG') || head.startsWith('\x89PNG')) return 'a PNG image';
  if (head.startsWith('glTF')) return 'a GLB model';
  if (head.startsWith('RIFF')) return 'a RIFF file (a WAV sound?)';
  if (head.startsWith('%PDF')) return 'a PDF document';
  // (text, but not JSON: a setup picked where a pose or an animation goes)
  if (looksLikeSetupXml(head)) return 'a setup (XML)';
  if (/^\s*<(\?xml|!DOCTYPE|[A-Za-z])/.test(head)) return 'an XML or HTML file';
  if (head.startsWith('PK\u0003\u0004')) return 'a ZIP archive';
  if (head.startsWith('\uFFFD\uFFFD\uFFFD') || head.startsWith('\xFF\xD8\xFF')) return 'a JPEG image or other binary data';
  if (/^\uFEFF?\s*[{[]/.test(head)) return JSON_KIND;
  // eslint-disable-next-line no-control-regex -- control characters are what marks binary data
  return /[\u0000-\u0008\u000E-\u001F]/.test(head) ? 'binary data' : null;
}
