// Pointer gestures of the surface mode: a drag on the surface moves the grabbed surface point so
// that it follows the cursor exactly (in the view plane through where it was grabbed),
// shift-click pins a point, and anything off the surface orbits / pans as in the mesh mode.

import { rayPlane } from 'isovol/three';
import { type V3, sub } from './camera.js';
import { app } from './state.js';
import { type SurfacePoint, addPin, commitSurface, editSurface, evalSurface, pickSurface, surf } from './surfaceMode.js';

interface SurfaceDrag {
  at: SurfacePoint;
  /** The view plane through the grabbed point (its normal and a point on it). */
  normal: V3;
  through: V3;
  moved: boolean;
}

let drag: SurfaceDrag | null = null;

/** Pointer down in the surface mode at (x, y) CSS pixels. */
export function surfacePointerDown(e: PointerEvent, x: number, y: number): void {
  if (e.button === 2 || e.button === 1) {
    app.gesture = { kind: 'pan', x, y, moved: false };
    return;
  }
  if (e.button !== 0) return;
  const hit = pickSurface(app.camera.ray(x, y));
  if (hit === null) {
    app.gesture = { kind: e.shiftKey ? 'pan' : 'orbit', x, y, moved: false };
    return;
  }
  if (e.shiftKey) {
    addPin(hit.at);
    return;
  }
  // The plane goes through the surface point itself, not the tessellation's hit, so the first
  // move already puts the exact point under the cursor.
  const through = evalSurface(hit.at);
  drag = { at: hit.at, normal: app.camera.back(), through, moved: false };
  surf.dragged = hit.at;
  app.dragMarker = through;
  app.redraw = true;
}

/** Pointer move; false when no surface drag is in progress (the camera gestures take it). */
export function surfacePointerMove(x: number, y: number): boolean {
  if (drag === null) return false;
  const ray = app.camera.ray(x, y);
  const goal = rayPlane(ray.origin, ray.dir, drag.through, drag.normal);
  if (goal === null) return true;
  // Each move asks for the whole way from where the point is now, so it lands on the cursor
  // whatever the earlier moves reached.
  if (editSurface(drag.at, sub(goal, evalSurface(drag.at))) !== null) {
    drag.moved = true;
    app.dragMarker = goal;
  }
  return true;
}

/** Pointer up; false when no surface drag was in progress. */
export function surfacePointerUp(): boolean {
  if (drag === null) return false;
  if (drag.moved) commitSurface();
  drag = null;
  app.dragMarker = null;
  app.redraw = true;
  return true;
}
