import type { Canvas, JointLimit, Setup } from './setup.ts';

/** Writes a setup as XML that parseSetup reads back to an equal Setup. Automatic values are omitted. */
export function serializeSetup(setup: Setup): string {
  const lines = ['<?xml version="1.0" encoding="UTF-8"?>'];
  lines.push(`<sketchExpressSetup version="1"${setup.name ? ` name="${esc(setup.name)}"` : ''}>`);
  lines.push(`  <drawingWindow width="${setup.drawingWindow.width}" height="${setup.drawingWindow.height}"/>`);
  if (setup.skinMesh) lines.push(`  <skin mesh="${esc(setup.skinMesh)}"/>`);
  if (setup.eyes) lines.push(`  <eyes left="${esc(setup.eyes.left)}" right="${esc(setup.eyes.right)}"/>`);
  for (const c of setup.canvases) {
    lines.push(`  <canvas ${canvasAttributes(c)}>`);
    for (const j of c.jointNames) {
      const v = setup.skinPoints?.[j];
      lines.push(`    <joint name="${esc(j)}"${v === undefined ? '' : ` vertex="${v}"`}/>`);
    }
    for (const m of c.colliders) lines.push(`    <collider mesh="${esc(m)}"/>`);
    if (c.limit) lines.push(`    <limit${limitAttributes(c.limit)}/>`);
    lines.push('  </canvas>');
  }
  lines.push('</sketchExpressSetup>', '');
  return lines.join('\n');
}

function canvasAttributes(c: Canvas): string {
  const a: [string, string | number][] = [
    ['id', c.id],
    ['label', c.label],
    ['x', c.x],
    ['y', c.y],
    ['width', c.width],
    ['height', c.height],
    ['dx', c.dx],
    ['dy', c.dy],
    ['z', c.z],
    ['collisions', c.collisions ? 'on' : 'off'],
  ];
  if (c.collisionDistance !== null) a.push(['collisionDistance', c.collisionDistance]);
  if (c.collisionHeight !== null) a.push(['collisionHeight', c.collisionHeight]);
  a.push(['selfCollision', c.selfCollision ? 'on' : 'off']);
  if (c.rayHeight !== null) a.push(['rayHeight', c.rayHeight]);
  if (c.mirror) a.push(['mirror', c.mirror]);
  if (c.stopAt) a.push(['stopAt', c.stopAt]);
  if (c.slideGap != null) a.push(['slideGap', c.slideGap]);
  return a.map(([k, v]) => `${k}="${esc(String(v))}"`).join(' ');
}

function limitAttributes(l: JointLimit): string {
  let a = '';
  if (l.x) a += ` x="${l.x[0]} ${l.x[1]}"`;
  if (l.y) a += ` y="${l.y[0]} ${l.y[1]}"`;
  if (l.soft) a += ` soft="${l.soft}"`;
  if (l.spacing) a += ` spacing="${l.spacing}"`;
  return a;
}

function esc(s: string): string {
  return s.replace(/&/g, '&amp;').replace(/</g, '&lt;').replace(/>/g, '&gt;').replace(/"/g, '&quot;');
}
