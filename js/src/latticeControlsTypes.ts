/**
 * The options and events of `LatticeControls` (what an app passes in and listens to).
 *
 * @module
 */

import type { LatticeHelper, LatticeHelperOptions } from './latticeHelper.js';

/** What a pointer drag does: move lattice nodes, or drag the mesh's surface. */
export type LatticeControlsMode = 'nodes' | 'surface';

/** A lattice axis a drag is locked to (`null`: free in the view plane). */
export type LatticeAxis = 'x' | 'y' | 'z' | null;

/** Options of {@link LatticeControls} (every one has a default). */
export interface LatticeControlsOptions {
  /** The helper to draw into and to take the geometry's world matrix from (default: a new `LatticeHelper(target, helperOptions)`). */
  helper?: LatticeHelper;
  /** Options of the helper made when `helper` is not given. */
  helperOptions?: LatticeHelperOptions;
  /** A three.js `WebGPURenderer` to pass to `target.update({ renderer })` (GPU-resident frames; default: read back). */
  renderer?: unknown;
  /** Keys X, Y, Z (axis lock) and Escape (cancel), listened to on the element's document (default `true`). */
  keyboard?: boolean;
  /** How far from a node's centre a pointer still picks it, in CSS pixels (default: node radius + 4). */
  pickRadius?: number;
}

/** What an edit was, in an `edit-end` event. */
export type LatticeEditKind = 'nodes' | 'surface' | 'pin';

/** The events of {@link LatticeControls}. */
export interface LatticeControlsEventMap {
  /** The geometry or the helper changed (a frame was applied, the selection or hover changed): render. */
  change: object;
  /** A drag (of nodes, the surface, or a selection box) started (`true`) or ended (`false`). */
  'dragging-changed': { value: boolean };
  /** The selection changed; `selection` holds the selected node indices, ascending. */
  select: { selection: Uint32Array };
  /**
   * An edit finished: the lattice's points (x, y, z per node) before and after it — enough for
   * an undo stack (`target.lattice.setPoints(e.before); controls.update()`). For `pin`, before
   * and after are equal (the pin is added to the deformer).
   */
  'edit-end': { kind: LatticeEditKind; before: Float64Array; after: Float64Array };
  /** An update failed (the lattice is kept; `error` is an `IsovolError`). Without a listener it goes to `console.error`. */
  error: { error: unknown };
}
