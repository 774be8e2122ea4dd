import type { Document, Node } from '@gltf-transform/core';

/**
 * Every skin joint node by name, and the names several joint nodes share (with how many). Of
 * two joints of one name the first in the scene (depth first, children in order) is the one a
 * setup's name means: the one the app's character poses (it looks bones up by name in scene
 * order), so the CLI poses the same node.
 */
export function skinJoints(document: Document): { nodes: Map<string, Node>; duplicates: { joint: string; count: number }[] } {
  const root = document.getRoot();
  const order = new Map<Node, number>();
  (root.getDefaultScene() ?? root.listScenes()[0])?.traverse((n) => { if (!order.has(n)) order.set(n, order.size); });
  const nodes = new Map<string, Node>();
  const all = new Map<string, Set<Node>>();
  const rank = (n: Node) => order.get(n) ?? Infinity;
  for (const skin of root.listSkins()) {
    for (const j of skin.listJoints()) {
      const name = j.getName();
      if (!all.has(name)) all.set(name, new Set());
      all.get(name)!.add(j);
      const had = nodes.get(name);
      if (!had || rank(j) < rank(had)) nodes.set(name, j);
    }
  }
  const duplicates = [...all].filter(([, set]) => set.size > 1).map(([joint, set]) => ({ joint, count: set.size }));
  return { nodes, duplicates };
}
