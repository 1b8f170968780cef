// Pointer gestures on the canvas: orbit / pan / zoom, select, box-select, drag handles (free
// in the view plane, along a locked axis or a widget arrow), drag and pin the surface. In the
// B-spline surface mode the surface gestures are surfacePointer.ts's; the camera ones stay here.

import { stopBounce } from './bounce.js';
import { type V3, add, rayLine, rayPlane, scale, sub } from './camera.js';
import { $, boxEl } from './dom.js';
import { applyFalloff, surfaceMode, syncNumeric } from './form.js';
import { node } from './overlay.js';
import { hitSurface, nearestRestVertex, pickNode, pickWidgetAxis, selectionCenter } from './picking.js';
import { commit, reapplyPins } from './snapshots.js';
import { app } from './state.js';
import { surf } from './surfaceMode.js';
import { surfacePointerDown, surfacePointerMove, surfacePointerUp } from './surfacePointer.js';

/** The event's position in CSS pixels from the canvas's top left. */
function local(e: PointerEvent | WheelEvent | MouseEvent): [number, number] {
  const r = app.canvas.getBoundingClientRect();
  return [e.clientX - r.left, e.clientY - r.top];
}

function onPointerDown(e: PointerEvent): void {
  if (surf.active) {
    app.canvas.setPointerCapture(e.pointerId);
    const [x, y] = local(e);
    surfacePointerDown(e, x, y);
    return;
  }
  if (app.deformer === null) return;
  app.canvas.setPointerCapture(e.pointerId);
  const [x, y] = local(e);
  stopBounce();
  if (e.button === 2 || e.button === 1 || (e.button === 0 && e.shiftKey && !e.ctrlKey && pickNode(x, y) < 0 && !surfaceMode())) {
    app.gesture = { kind: 'pan', x, y, moved: false };
    return;
  }
  if (e.button !== 0) return;
  if (e.ctrlKey || e.metaKey || app.boxMode) {
    app.gesture = { kind: 'box', x0: x, y0: y, x, y, add: e.shiftKey };
    return;
  }
  const ray = app.camera.ray(x, y);
  if (surfaceMode()) {
    const hit = hitSurface(ray);
    if (hit === null) {
      app.gesture = { kind: 'orbit', x, y, moved: false };
      return;
    }
    if (e.shiftKey) {
      app.pins.push({ source: hit.source, vertex: nearestRestVertex(hit.source) });
      app.deformer.pin(hit.source);
      commit();
      app.dirty = true;
      return;
    }
    app.falloffCenter = hit.point;
    applyFalloff();
    const index = app.deformer.drag(hit.source, hit.point);
    app.dragMarker = hit.point;
    app.gesture = { kind: 'surface', index, source: hit.source, hit: hit.point, plane: app.camera.back(), moved: false };
    return;
  }
  let axis = pickWidgetAxis(x, y);
  const n = axis >= 0 ? -1 : pickNode(x, y);
  if (axis < 0 && n < 0) {
    app.gesture = { kind: 'orbit', x, y, moved: false };
    return;
  }
  if (n >= 0) {
    if (e.shiftKey) {
      if (app.selection.has(n)) app.selection.delete(n);
      else app.selection.add(n);
    } else if (!app.selection.has(n)) {
      app.selection = new Set([n]);
    }
    axis = app.axisLock;
  }
  if (app.selection.size === 0) return;
  const center = selectionCenter() as V3;
  app.falloffCenter = center;
  applyFalloff();
  const plane = app.camera.back();
  app.gesture = {
    kind: 'nodes',
    start: app.deformer.lattice.points(),
    center,
    plane,
    hit0: rayPlane(ray, center, plane),
    t0: axis >= 0 ? rayLine(ray, center, unit(axis)) : null,
    axis,
    moved: false,
  };
  syncNumeric();
  app.redraw = true;
}

function unit(a: number): V3 {
  const u: V3 = [0, 0, 0];
  u[a] = 1;
  return u;
}

function onPointerMove(e: PointerEvent): void {
  const [x, y] = local(e);
  if (surf.active && (surfacePointerMove(x, y) || app.gesture === null)) return;
  if (app.gesture === null) {
    const h = surfaceMode() ? -1 : pickNode(x, y);
    if (h !== app.hovered) {
      app.hovered = h;
      app.redraw = true;
    }
    return;
  }
  if (app.deformer === null) return;
  const g = app.gesture;
  switch (g.kind) {
    case 'orbit':
    case 'pan': {
      if (g.kind === 'orbit') app.camera.orbit(x - g.x, y - g.y);
      else app.camera.pan(x - g.x, y - g.y);
      g.x = x;
      g.y = y;
      g.moved = true;
      app.redraw = true;
      break;
    }
    case 'box': {
      g.x = x;
      g.y = y;
      const [l, t] = [Math.min(g.x0, x), Math.min(g.y0, y)];
      Object.assign(boxEl.style, { display: 'block', left: `${l}px`, top: `${t}px`, width: `${Math.abs(x - g.x0)}px`, height: `${Math.abs(y - g.y0)}px` });
      break;
    }
    case 'nodes': {
      const ray = app.camera.ray(x, y);
      let delta: V3 | null = null;
      if (g.axis >= 0 && g.t0 !== null) {
        const t = rayLine(ray, g.center, unit(g.axis));
        if (t !== null) delta = scale(unit(g.axis), t - g.t0);
      } else if (g.hit0 !== null) {
        const p = rayPlane(ray, g.center, g.plane);
        if (p !== null) delta = sub(p, g.hit0);
      }
      if (delta === null) break;
      const pts = g.start.slice();
      for (const n of app.selection) {
        for (let a = 0; a < 3; a++) pts[3 * n + a] = (pts[3 * n + a] as number) + (delta[a] as number);
      }
      app.deformer.lattice.setPoints(pts);
      g.moved = true;
      app.dirty = true;
      break;
    }
    case 'surface': {
      const p = rayPlane(app.camera.ray(x, y), g.hit, g.plane);
      if (p === null) break;
      let target = p;
      if (app.axisLock >= 0) target = add(g.hit, scale(unit(app.axisLock), (p[app.axisLock] as number) - (g.hit[app.axisLock] as number)));
      app.deformer.setDragTarget(g.index, target);
      app.dragMarker = target;
      g.moved = true;
      app.dirty = true;
      break;
    }
  }
}

function onPointerUp(e: PointerEvent): void {
  if (surf.active && surfacePointerUp()) return;
  const g = app.gesture;
  app.gesture = null;
  if (g === null || app.deformer === null) return;
  const [x, y] = local(e);
  if (g.kind === 'orbit' && !g.moved && !e.shiftKey) {
    if (app.selection.size > 0) {
      app.selection.clear();
      app.redraw = true;
    }
  } else if (g.kind === 'box') {
    boxEl.style.display = 'none';
    const [l, r] = [Math.min(g.x0, x), Math.max(g.x0, x)];
    const [t, b] = [Math.min(g.y0, y), Math.max(g.y0, y)];
    if (!g.add) app.selection.clear();
    const pts = app.deformer.lattice.points();
    const vp = app.camera.viewProj();
    for (let n = 0; n < pts.length / 3; n++) {
      const [px, py, w] = app.camera.project(node(pts, n), vp);
      if (w > 0 && px >= l && px <= r && py >= t && py <= b) app.selection.add(n);
    }
    app.boxMode = false;
    $('box-mode').classList.remove('on');
    app.redraw = true;
  } else if (g.kind === 'nodes' && g.moved) {
    commit();
  } else if (g.kind === 'surface') {
    void finishSurfaceDrag(g.moved);
  }
  syncNumeric();
}

/** A surface drag becomes a lattice edit: the corrected lattice that met it is kept. */
async function finishSurfaceDrag(moved: boolean): Promise<void> {
  if (app.deformer === null) return;
  await app.whenIdle();
  if (moved) app.deformer.lattice.setPoints(app.deformer.lattice.correctedPoints());
  app.dragMarker = null;
  reapplyPins();
  commit();
  app.dirty = true;
}

function onWheel(e: WheelEvent): void {
  e.preventDefault();
  app.camera.zoom(e.deltaY * (e.deltaMode === 1 ? 30 : 1));
  app.redraw = true;
}

/** Listens on the current canvas (called for each canvas a renderer is opened on). */
export function attachPointer(): void {
  app.canvas.addEventListener('pointerdown', onPointerDown);
  app.canvas.addEventListener('pointermove', onPointerMove);
  app.canvas.addEventListener('pointerup', onPointerUp);
  app.canvas.addEventListener('pointercancel', onPointerUp);
  app.canvas.addEventListener('wheel', onWheel, { passive: false });
  app.canvas.addEventListener('contextmenu', (e) => e.preventDefault());
}
