import { serializeAnimation, type Pose } from '@sketch-express/core';
import type { App } from './app.ts';
import type { BlendshapeChoice } from './three/export-glb.ts';
import type { SetupWizard } from './ui/setup-wizard.ts';
import { toBytes } from './three/import-model.ts';

/** `window.sketchExpress`: the documented automation API (see DEVELOPERS.md). */
export interface SketchExpressApi {
  ready: Promise<void>;
  /** Resolves once every bundled character is in the retargeting view (they join after `ready`). */
  castReady: Promise<void>;
  getCanvases(): { id: string; label: string; rect: { x: number; y: number; width: number; height: number }; jointNames: string[] }[];
  getJointPositions(characterName?: string): Record<string, [number, number, number]>;
  /** The part of the drawing window shown (drawing-window px), its zoom, and whether it follows the selected canvas. */
  getDrawingView(): { x: number; y: number; width: number; height: number; zoom: number; following: boolean };
  /** A head posed by blendshapes: its fitted morph weights by name ({} for a bone rig). */
  getBlendshapeWeights(characterName?: string): Record<string, number>;
  /** The eye blendshape weights (eyeLook*) a character shows for the gaze ({} without eye shapes). */
  getGazeWeights(characterName?: string): Record<string, number>;
  /** A rig without eye shapes: how far its eye joints (`<eyes>`) are turned from rest, degrees ({} without). */
  getEyeTurns(characterName?: string): Record<string, number>;
  /** Sets the gaze pad ([x, y] in [-1, 1], null: straight ahead) as one undoable edit. */
  setGaze(gaze: [number, number] | null): void;
  getPose(): Pose;
  loadPose(json: unknown): Promise<void>;
  getCharacters(): string[];
  getCharacter(): string;
  setCharacter(name: string): Promise<void>;
  undo(): void;
  redo(): void;
  save(): Promise<void>;
  stats(): { readyMs: number; castMs: number; handlerMs: number[]; frameMs: number[] };
  messages(): { kind: string; text: string }[];
  diagnostics(): { collided: string[]; limited: string[]; held: Record<string, { index: number; x: number; y: number; by: 'limit' | 'collision' }[]>; warnings: string[] };
  // Import and setup wizard (ui/setup-wizard.ts).
  importModel(bytes: ArrayBuffer | Uint8Array | number[] | string, fileName: string): Promise<string>;
  getSetup(): string;
  loadSetup(xml: string, fileName?: string): Promise<void>;
  openSetup(): void;
  closeSetup(): void;
  setupJointScreenPoint(jointName: string): { x: number; y: number } | null;
  /** While the wizard is open: each joint's limit box on a canvas, [x0, y0, x1, y1] in canvas px (as drawn); [] when none. */
  setupLimitBoxes(canvasId: string): number[][];
  setupPickableJoints(): string[];
  // Timeline (ui/timeline.ts); times in seconds.
  addKey(timeSec?: number): Promise<void>;
  getAnimation(): unknown;
  /** Resolves to a note on canvases carried over from another rig or skipped ('' if none). */
  loadAnimation(json: unknown): Promise<string>;
  setTime(timeSec: number): Promise<void>;
  getTime(): number;
  play(): void;
  pause(): void;
  isPlaying(): boolean;
  exportGlb(options?: { blendshapes?: BlendshapeChoice }): Promise<{ url: string; byteLength: number; clip: string; fps: number; samples: number; durationSec: number; channels: string[]; morphTargets: string[]; still?: boolean }>;
  /**
   * Renders the animation to a video as Export (Video; `cast`: Video, cast) does, without downloading it: a Blob URL,
   * the file's type and codecs, frames, size. Rejects when there are no keys.
   */
  exportVideo(options?: { cast?: boolean }): Promise<{ url: string; byteLength: number; mimeType: string; extension: string; videoCodec: string; audioCodec: string | null; frames: number; fps: number; durationSec: number; width: number; height: number }>;
  // Starter poses of the pose library (ui/starter-poses.ts, assets/poses).
  /** Resolves to the starter poses once shown: id, name, group, and whether it applies as a layer (lips and jaw only). */
  getStarterPoses(): Promise<{ id: string; name: string; group: string; layer: boolean }[]>;
  /** Applies a starter pose by id, as a click on it does (one undo step). */
  applyStarterPose(id: string): Promise<void>;
  // The sound under the timeline (ui/audio-track.ts).
  /** The sound now (null: none); `heardSec` is where the playing sound is, `lastScrubSec` where the last scrub snippet started. */
  getAudio(): { name: string; durationSec: number; startSec: number; playing: boolean; muted: boolean; heardSec: number | null; lastScrubSec: number | null } | null;
  /** Loads a sound file's bytes (rejects, keeping the sound there was, when they are not a sound). */
  loadAudio(bytes: ArrayBuffer | Uint8Array | number[] | string, fileName: string): Promise<void>;
  removeAudio(): Promise<void>;
  /** The sound strip's Lip sync: keys the jaw and lips from the sound's loudness; resolves to the number of keys (0: a message says why). */
  lipSync(): Promise<number>;
}

declare global {
  interface Window { sketchExpress: SketchExpressApi }
}

export function installTestApi(app: App, wizard: SetupWizard): void {
  let lastVideoUrl = '';
  window.sketchExpress = {
    ready: app.ready,
    castReady: app.castReady,
    getCanvases: () => app.canvasesInfo(),
    getJointPositions: (name) => app.jointPositions(name),
    getDrawingView: () => app.drawingView(),
    getBlendshapeWeights: (name) => app.blendshapeWeights(name),
    getGazeWeights: (name) => app.gazeWeights(name),
    setGaze: (g) => app.setGaze(g, false),
    getEyeTurns: (name) => app.eyeTurns(name),
    getPose: () => app.getPose(),
    loadPose: async (json) => { app.loadPose(typeof json === 'string' ? json : structuredClone(json)); },
    getCharacters: () => app.characterNames(),
    getCharacter: () => app.mainName,
    setCharacter: (name) => app.setCharacter(name),
    undo: () => app.undo(),
    redo: () => app.redo(),
    save: async () => { await Promise.all([app.saveNow(), app.timeline.flushPrefs()]); },
    stats: () => ({ readyMs: app.readyTimeMs, castMs: app.castTimeMs, handlerMs: [...app.handlerMs], frameMs: [...app.frameMs] }),
    diagnostics: () => app.diagnostics(),
    messages: () => app.messages.log.map(({ kind, text }) => ({ kind, text })),
    importModel: (bytes, fileName) => wizard.importBytes(toBytes(bytes), fileName),
    getSetup: () => wizard.setupXml(),
    loadSetup: async (xml, fileName) => { wizard.loadSetupXml(xml, fileName); },
    openSetup: () => wizard.show(),
    closeSetup: () => wizard.hide(),
    setupJointScreenPoint: (name) => wizard.jointScreenPoint(name),
    setupLimitBoxes: (id) => {
      const b = app.drawingLimitBoxes(id);
      return b ? Array.from({ length: b.length / 4 }, (_, i) => Array.from(b.subarray(4 * i, 4 * i + 4))) : [];
    },
    setupPickableJoints: () => wizard.pickableJoints(),
    addKey: async (t) => { app.timeline.addKey(t); },
    getAnimation: () => JSON.parse(serializeAnimation(app.timeline.fileAnimation())),
    loadAnimation: async (json) => app.timeline.load(typeof json === 'string' ? json : structuredClone(json)),
    setTime: async (t) => { app.timeline.pause(); app.timeline.setTime(t, false); },
    getTime: () => app.timeline.timeSec,
    play: () => app.timeline.play(),
    pause: () => app.timeline.pause(),
    isPlaying: () => app.timeline.playing,
    getStarterPoses: async () => {
      await app.starterReady;
      return app.starterPoses.poses.map(({ id, name, group, layer }) => ({ id, name, group, layer }));
    },
    applyStarterPose: async (id) => {
      await app.starterReady;
      const p = app.starterPoses.poses.find((s) => s.id === id);
      if (!p) throw new Error(`no starter pose "${id}"; known: ${app.starterPoses.poses.map((s) => s.id).join(', ')}`);
      app.applyStarter(p);
    },
    getAudio: () => {
      const a = app.timeline.audio;
      if (!a.loaded) return null;
      return {
        name: a.name, durationSec: a.durationSec, startSec: a.startSec, playing: a.playing, muted: a.muted, heardSec: a.clockSec(),
        lastScrubSec: Number.isNaN(a.lastSnippetSec) ? null : a.lastSnippetSec,
      };
    },
    loadAudio: async (bytes, fileName) => {
      const b = toBytes(bytes);
      await app.timeline.loadAudio(b.buffer.slice(b.byteOffset, b.byteOffset + b.byteLength) as ArrayBuffer, fileName);
    },
    removeAudio: () => app.timeline.removeAudio(),
    lipSync: async () => { await app.starterReady; return app.timeline.lipSync(); },
    exportGlb: async (o) => {
      const { bytes, ...r } = await app.timeline.exportGlb(o?.blendshapes);
      return { ...r, byteLength: bytes.byteLength };
    },
    exportVideo: async (o) => {
      const { bytes, ...r } = await app.timeline.exportVideo(o?.cast === true);
      // (the Blob URL lives until the next video export: only automation needs one)
      if (lastVideoUrl) URL.revokeObjectURL(lastVideoUrl);
      lastVideoUrl = URL.createObjectURL(new Blob([bytes as BlobPart], { type: r.mimeType }));
      return { ...r, url: lastVideoUrl, byteLength: bytes.byteLength };
    },
  };
}
