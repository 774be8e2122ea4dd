import type { Gaze, Setup, Solver } from '@sketch-express/core';
import { applyBlendshapeWeights, applyGaze, hasGazeShapes } from './apply-blendshape-weights.ts';
import { createModelBlendshapeDriver } from './create-model-blendshape-driver.ts';
import type { Model } from './describe-document.ts';
import { poseModel } from './pose-model.ts';
import { turnEyes } from './turn-eyes.ts';

// Writing a solved pose into a model's document: what `sketch-express solve --out` and the app's
// still export both do, so they write the same file.

/** Fitted weights of a head posed by blendshapes (a skin-point setup), or null for a bone rig. */
export interface FittedBlendshapes {
  shapes: readonly string[];
  fitted: readonly string[];
  weights: Float32Array;
}

/** For a skin-point setup, the blendshape weights that follow the solved joints; null for bones. */
export function fitBlendshapes(model: Model, solver: Solver): FittedBlendshapes | null {
  if (!solver.setup.skinPoints) return null;
  const driver = createModelBlendshapeDriver(model, solver.setup, solver.jointNames);
  driver.update(solver.positions, solver.restPositions);
  return { shapes: driver.shapes, fitted: driver.fitted, weights: driver.weights };
}

/** Writes a solved pose into the model: joint translations for bones, mesh weights for blendshapes. */
export function applyPose(model: Model, solver: Solver, blendshapes: FittedBlendshapes | null): void {
  if (blendshapes) applyBlendshapeWeights(model, blendshapes.shapes, blendshapes.weights);
  else poseModel(model, posedPositions(solver));
}

/**
 * Shows a gaze on the model: its eye blendshapes when it has them, else the setup's eye joints
 * turned; what it used, or null when it has neither.
 */
export function showGaze(model: Model, setup: Setup, gaze: Gaze): 'shapes' | 'eyes' | null {
  if (hasGazeShapes(model)) {
    applyGaze(model, gaze);
    return 'shapes';
  }
  if (setup.eyes) {
    turnEyes(model, setup.eyes, gaze);
    return 'eyes';
  }
  return null;
}

/**
 * A solved pose written into the model (applyPose), with its gaze when given (showGaze): the
 * document is then `sketch-express solve --out`'s file. Returns the fitted weights (null for
 * bones) and how the gaze was shown.
 */
export function applySolvedPose(model: Model, solver: Solver, gaze?: Gaze | null): { blendshapes: FittedBlendshapes | null; gaze: 'shapes' | 'eyes' | null } {
  const blendshapes = fitBlendshapes(model, solver);
  applyPose(model, solver, blendshapes);
  return { blendshapes, gaze: gaze ? showGaze(model, solver.setup, gaze) : null };
}

export function posedPositions(solver: Solver): Record<string, [number, number, number]> {
  const out: Record<string, [number, number, number]> = {};
  solver.jointNames.forEach((n, i) => {
    out[n] = [solver.positions[3 * i], solver.positions[3 * i + 1], solver.positions[3 * i + 2]];
  });
  return out;
}

