// The lattice gizmo: isovol/three's LatticeControls (the gestures of LATTICE_GESTURES) and its
// LatticeHelper (the cage and the selection's arrows) on the page's canvas and camera. The
// page's own gestures are the camera's (pointer.ts); everything that edits the lattice or the
// surface is the package's, and each finished edit is one undo step here.

import type { Deformer } from 'isovol';
import { LatticeControls, type LatticeTarget } from 'isovol/three';
import { $, describeError, notice, setText } from './dom.js';
import { applyFalloff, selectionCenter, surfaceMode, syncNumeric } from './form.js';
import { commit } from './snapshots.js';
import { type Pin, app } from './state.js';
import { surf } from './surfaceMode.js';
import { runUpdate } from './update.js';

/** Node size in CSS pixels: smaller for dense lattices so they stay clickable apart. */
function nodeSize(nodeCount: number): number {
  return nodeCount > 4000 ? 6 : nodeCount > 1000 ? 8 : 11;
}

/** The page as the gizmo's target: the deformer, and the page's update (GPU-resident or read back, read-outs, fold flags). */
function pageTarget(d: Deformer): LatticeTarget {
  return {
    deformer: d,
    lattice: d.lattice,
    get restPositions() {
      return app.rest;
    },
    update: () => runUpdate(d),
  };
}

/** Index of the rest vertex nearest to `p` (once per pin: where its marker is drawn). */
function nearestRestVertex(p: readonly number[]): number {
  let best = 0;
  let bd = Infinity;
  for (let i = 0; i < app.rest.length; i += 3) {
    const d = ((app.rest[i] as number) - (p[0] as number)) ** 2 + ((app.rest[i + 1] as number) - (p[1] as number)) ** 2 + ((app.rest[i + 2] as number) - (p[2] as number)) ** 2;
    if (d < bd) {
      bd = d;
      best = i / 3;
    }
  }
  return best;
}

/** The page's pins (with their marker vertices) from the gizmo's. */
export function pinsFromGizmo(): void {
  const pins = app.controls?.pins ?? [];
  const known = new Map(app.pins.map((p) => [p.source.join(','), p]));
  app.pins = pins.map((s): Pin => known.get(s.join(',')) ?? { source: [s[0], s[1], s[2]], vertex: nearestRestVertex(s) });
}

function axisReadout(): void {
  const a = app.controls?.axis ?? null;
  setText('axis-lock', a === null ? 'free (view plane)' : `locked to ${a.toUpperCase()}`);
}

/** Makes the gizmo for the current deformer (or moves it onto a new canvas and camera), and shows it. */
export function attachGizmo(): void {
  const viewer = app.viewer;
  const d = app.deformer;
  if (viewer === null || d === null) return;
  let controls = app.controls;
  if (controls !== null && controls.target.deformer !== d) {
    controls.dispose();
    controls = null;
  }
  if (controls === null) {
    controls = new LatticeControls(pageTarget(d), viewer.camera, app.canvas, { helperOptions: { nodeSize: nodeSize(d.lattice.nodeCount) } });
    wire(controls);
    app.controls = controls;
  } else {
    controls.camera = viewer.camera;
    controls.connect(app.canvas);
  }
  syncGizmo();
  viewer.setGizmo(controls.helper);
}

/** The gizmo's mode, visibility and size from the panel (after a mode switch, a new lattice, the lattice checkbox). */
export function syncGizmo(): void {
  const controls = app.controls;
  if (controls === null || app.deformer === null) return;
  controls.enabled = !surf.active;
  controls.mode = surfaceMode() ? 'surface' : 'nodes';
  controls.helper.visible = !surf.active && (document.getElementById('show-lattice') as HTMLInputElement).checked;
  controls.helper.nodeSize = nodeSize(app.deformer.lattice.nodeCount);
  controls.helper.update();
  app.redraw = true;
}

function wire(controls: LatticeControls): void {
  controls.addEventListener('change', () => {
    axisReadout();
    $('box-mode').classList.toggle('on', controls.boxSelect);
    app.redraw = true;
  });
  controls.addEventListener('select', () => {
    syncNumeric();
    app.redraw = true;
  });
  controls.addEventListener('dragging-changed', (e) => {
    $('box-mode').classList.toggle('on', controls.boxSelect);
    if (!e.value) {
      app.redraw = true;
      return;
    }
    // The falloff weights centre on what is dragged: the grabbed surface point, else the selection.
    const kind = controls.dragKind;
    if (kind === 'surface' || kind === 'nodes') {
      app.falloffCenter = controls.dragPoint ?? selectionCenter();
      applyFalloff();
    }
  });
  controls.addEventListener('edit-end', () => {
    pinsFromGizmo();
    commit();
    syncNumeric();
  });
  controls.addEventListener('error', (e) => {
    notice(`Update failed: ${describeError(e.error)}. The last good frame is shown; undo to go back.`, 'error');
  });
}
