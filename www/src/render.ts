// Drawing a frame: the overlay (pin and drag markers; the lattice is the gizmo's helper in the
// scene) handed to the viewer with the camera, then the viewer's pass; a renderer that lost its
// device is reopened.

import { notice, noticeEl } from './dom.js';
import { syncNumeric } from './form.js';
import { COLORS, Lines, Points } from './overlay.js';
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
  for (const p of app.pins) {
    // The exact pinned point is constrained; its marker sits on the nearest vertex as shown.
    const i = 3 * p.vertex;
    points.point([app.shown[i] as number, app.shown[i + 1] as number, app.shown[i + 2] as number], 10, COLORS.pin);
  }
  const dragged = app.controls?.dragPoint ?? null;
  if (dragged !== null) points.point(dragged, 12, COLORS.drag);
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
