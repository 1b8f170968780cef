// The camera's pointer gestures on the canvas: orbit (drag from empty space), pan (right or
// middle drag, or Shift-drag from empty space, as OrbitControls does) and zoom (wheel). The
// lattice gizmo (gizmo.ts: isovol/three's LatticeControls) listens on the same canvas first and
// takes what is its own — nodes, arrows, the box, the surface; in the B-spline surface mode the
// surface gestures are surfacePointer.ts's.

import { stopBounce } from './bounce.js';
import { app } from './state.js';
import { surf } from './surfaceMode.js';
import { surfacePointerDown, surfacePointerMove, surfacePointerUp } from './surfacePointer.js';

/** The event's position in CSS pixels from the canvas's top left. */
function local(e: PointerEvent | WheelEvent | MouseEvent): [number, number] {
  const r = app.canvas.getBoundingClientRect();
  return [e.clientX - r.left, e.clientY - r.top];
}

/** Before the gizmo sees a press: the bounce stops (the gizmo drags from the lattice at rest) and its camera is the one drawn. */
function beforeGizmo(): void {
  stopBounce();
  app.viewer?.setCamera(app.camera);
}

function onPointerDown(e: PointerEvent): void {
  if (surf.active) {
    app.canvas.setPointerCapture(e.pointerId);
    const [x, y] = local(e);
    surfacePointerDown(e, x, y);
    return;
  }
  const controls = app.controls;
  // The gizmo took the press (a drag of nodes, an arrow, the surface, or a box).
  if (app.deformer === null || controls === null || controls.dragging) return;
  const [x, y] = local(e);
  if (e.button === 2 || e.button === 1 || (e.button === 0 && e.shiftKey)) {
    app.canvas.setPointerCapture(e.pointerId);
    app.gesture = { kind: 'pan', x, y, moved: false };
    return;
  }
  if (e.button !== 0 || e.ctrlKey || e.metaKey) return;
  // In the surface-drag mode a press on the mesh is the gizmo's even when it starts no drag.
  if (controls.mode === 'surface' && controls.pickSurface(e.clientX, e.clientY) !== null) return;
  app.canvas.setPointerCapture(e.pointerId);
  app.gesture = { kind: 'orbit', x, y, moved: false };
}

function onPointerMove(e: PointerEvent): void {
  const [x, y] = local(e);
  if (surf.active && (surfacePointerMove(x, y) || app.gesture === null)) return;
  const g = app.gesture;
  if (g === null) return;
  if (g.kind === 'orbit') app.camera.orbit(x - g.x, y - g.y);
  else app.camera.pan(x - g.x, y - g.y);
  g.x = x;
  g.y = y;
  g.moved = true;
  app.redraw = true;
}

function onPointerUp(): void {
  if (surf.active && surfacePointerUp()) return;
  app.gesture = null;
}

function onWheel(e: WheelEvent): void {
  e.preventDefault();
  app.camera.zoom(e.deltaY * (e.deltaMode === 1 ? 30 : 1));
  app.redraw = true;
}

/** Listens on the current canvas (called for each canvas a renderer is opened on, before the gizmo connects to it). */
export function attachPointer(): void {
  app.canvas.addEventListener('pointerdown', beforeGizmo, { capture: true });
  app.canvas.addEventListener('pointerdown', onPointerDown);
  app.canvas.addEventListener('pointermove', onPointerMove);
  app.canvas.addEventListener('pointerup', onPointerUp);
  app.canvas.addEventListener('pointercancel', onPointerUp);
  app.canvas.addEventListener('wheel', onWheel, { passive: false });
  app.canvas.addEventListener('contextmenu', (e) => e.preventDefault());
}
