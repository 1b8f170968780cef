// Drawing a frame: the overlay (lattice, handles, move widget, pin and drag markers) handed to
// the viewer with the camera, then the viewer's pass; a renderer that lost its device is reopened.

import { input, notice, noticeEl } from './dom.js';
import { surfaceMode, syncNumeric } from './form.js';
import { COLORS, Lines, Points, handleSize, latticeEdges, moveWidget, node } from './overlay.js';
import { selectionCenter, widgetLength } from './picking.js';
import { app } from './state.js';
import { drawSurfaceOverlay, showSurfaceMesh, surf } from './surfaceMode.js';
import { openViewer, showDeformerView } from './view.js';
import type { Viewer } from './viewer.js';

/** The overlay's line segments and points, as the viewer takes them. */
function drawOverlay(): void {
  if (surf.active) return drawSurfaceOverlay();
  if (app.viewer === null || app.deformer === null) return;
  const lines = new Lines();
  const points = new Points();
  if (input('show-lattice').checked && !surfaceMode()) {
    const pts = app.deformer.lattice.points();
    const dims = app.deformer.lattice.dims;
    latticeEdges(lines, pts, dims);
    const size = handleSize(app.deformer.lattice.nodeCount);
    for (let n = 0; n < pts.length / 3; n++) {
      const c = app.selection.has(n) ? COLORS.selected : n === app.hovered ? COLORS.hovered : COLORS.handle;
      points.point(node(pts, n), app.selection.has(n) ? size + 3 : size, c);
    }
    const c = selectionCenter();
    if (c !== null) moveWidget(lines, points, c, widgetLength(c), app.gesture?.kind === 'nodes' && app.gesture.axis >= 0 ? app.gesture.axis : app.axisLock);
  } else if (input('show-lattice').checked) {
    latticeEdges(lines, app.deformer.lattice.correctedPoints(), app.deformer.lattice.dims);
  }
  for (const p of app.pins) {
    // The exact pinned point is constrained; its marker sits on the nearest vertex as shown.
    const i = 3 * p.vertex;
    points.point([app.shown[i] as number, app.shown[i + 1] as number, app.shown[i + 2] as number], 10, COLORS.pin);
  }
  if (app.dragMarker !== null) points.point(app.dragMarker, 12, COLORS.drag);
  app.viewer.setLines(new Float32Array(lines.data));
  app.viewer.setPoints(new Float32Array(points.data));
}

/** Draws on `viewer` (the current one): called when the view or the overlay changed. */
export async function draw(viewer: Viewer): Promise<void> {
  app.redraw = false;
  const t0 = performance.now();
  drawOverlay();
  viewer.setCamera(app.camera);
  try {
    if (viewer.lost) throw new Error('lost');
    if (!viewer.render()) app.redraw = true;
  } catch {
    // On WebGPU the renderer and the volume pipeline share the device: keep the pipeline's
    // notice (it went on on the CPU) and add the renderer's.
    const text = noticeEl.textContent ?? '';
    notice(/continues on the CPU/.test(text) ? `${text} The renderer lost the same device and reopens.` : 'The renderer lost its GPU device; reopening it.', 'warn');
    app.viewer = null;
    viewer.dispose();
    app.viewer = await openViewer();
    if (surf.active) showSurfaceMesh(true);
    else showDeformerView();
    app.redraw = true;
  }
  app.timing.render = performance.now() - t0;
  syncNumeric();
}
