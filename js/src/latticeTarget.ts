/**
 * The one thing the lattice gizmo needs of what it edits ({@link LatticeTarget}), and its check.
 *
 * @module
 */

import type { Deformer } from './deformer.js';
import { IsovolError, invalidArgument } from './errors.js';
import type { Lattice } from './types.js';

/**
 * What `LatticeControls` and `LatticeHelper` edit: a deformer, its lattice, the rest
 * positions drags are measured from, and how a frame is computed and shown. An
 * `IsovolGeometry` (from `createDeformer`) is one; an app that draws the deformer's frames its
 * own way (an `IsovolScene`, a custom renderer) passes an object of its own.
 */
export interface LatticeTarget {
  /** The deformer (drags, pins, weights). */
  readonly deformer: Deformer;
  /** The deformer's lattice. */
  readonly lattice: Lattice;
  /** The rest positions, x, y, z per deformer vertex: where surface drags and pins are measured from. */
  readonly restPositions: ArrayLike<number>;
  /**
   * Computes a frame from the current lattice and shows it. `LatticeControls` calls it
   * one at a time (never while one is in flight), with `{ renderer }` when it was given one.
   */
  update(options?: { renderer?: unknown }): Promise<void>;
}

/** Throws `invalid_argument` naming `target` unless it is a {@link LatticeTarget}, `disposed` when its deformer was disposed. */
export function checkTarget(target: LatticeTarget): void {
  const t = target as Partial<LatticeTarget> | null;
  if (t === null || typeof t !== 'object' || typeof t.update !== 'function' || !('restPositions' in t) || t.deformer === null || typeof t.deformer !== 'object' || !('lattice' in t)) {
    throw invalidArgument('target', 'must be an IsovolGeometry (from createDeformer in isovol/three) or a LatticeTarget (deformer, lattice, restPositions, update)');
  }
  if (t.deformer.disposed) throw new IsovolError('disposed', 'the deformer was disposed');
}
