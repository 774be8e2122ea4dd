import type { Pose } from '@sketch-express/core';
import type { App } from './app.ts';

/** `window.sketchExpress`: the documented automation API (see DEVELOPERS.md). */
export interface SketchExpressApi {
  ready: Promise<void>;
  getCanvases(): { id: string; label: string; rect: { x: number; y: number; width: number; height: number }; jointNames: string[] }[];
  getJointPositions(characterName?: string): Record<string, [number, number, number]>;
  getPose(): Pose;
  loadPose(json: unknown): Promise<void>;
  getCharacters(): string[];
  getCharacter(): string;
  setCharacter(name: string): Promise<void>;
  undo(): void;
  redo(): void;
  save(): Promise<void>;
  stats(): { readyMs: number; handlerMs: number[]; frameMs: number[] };
  messages(): { kind: string; text: string }[];
  diagnostics(): { collided: string[]; warnings: string[] };
}

declare global {
  interface Window { sketchExpress: SketchExpressApi }
}

export function installTestApi(app: App): void {
  window.sketchExpress = {
    ready: app.ready,
    getCanvases: () => app.canvasesInfo(),
    getJointPositions: (name) => app.jointPositions(name),
    getPose: () => app.getPose(),
    loadPose: async (json) => { app.loadPose(typeof json === 'string' ? json : structuredClone(json)); },
    getCharacters: () => app.characterNames(),
    getCharacter: () => app.mainName,
    setCharacter: (name) => app.setCharacter(name),
    undo: () => app.undo(),
    redo: () => app.redo(),
    save: async () => { await app.saveNow(); },
    stats: () => ({ readyMs: app.readyTimeMs, handlerMs: [...app.handlerMs], frameMs: [...app.frameMs] }),
    diagnostics: () => app.diagnostics(),
    messages: () => app.messages.log.map(({ kind, text }) => ({ kind, text })),
  };
}
