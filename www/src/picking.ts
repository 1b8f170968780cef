// What is under the cursor, in CSS pixels: lattice handles, the move widget's arrows, the shown
// surface (mapped back to the rest surface), and the selection's centre they are measured from.

import { type Ray, type V3, add, raycastMesh, scale } from './camera.js';
import { input } from './dom.js';
import { handleSize, node } from './overlay.js';
import { app } from './state.js';

/** Centre of the selected control points (null without a selection). */
export function selectionCenter(): V3 | null {
  if (app.deformer === null || app.selection.size === 0) return null;
  const pts = app.deformer.lattice.points();
  let c: V3 = [0, 0, 0];
  for (const n of app.selection) c = add(c, node(pts, n));
  return scale(c, 1 / app.selection.size);
}

/** Length of the move widget's arrows at `center`, in world units. */
export function widgetLength(center: V3): number {
  // A constant ~90 px on screen.
  const w = app.camera.project(center)[2];
  return (90 * 2 * Math.tan(app.camera.fovY / 2) * Math.max(w, 1e-9)) / app.camera.height;
}

/** The lattice node whose handle is under (x, y), or -1 (none, or the lattice hidden). */
export function pickNode(x: number, y: number): number {
  if (app.deformer === null || !input('show-lattice').checked) return -1;
  const pts = app.deformer.lattice.points();
  const vp = app.camera.viewProj();
  const radius = handleSize(app.deformer.lattice.nodeCount) / 2 + 3;
  let best = -1;
  let bestDepth = Infinity;
  for (let n = 0; n < pts.length / 3; n++) {
    const [px, py, w] = app.camera.project(node(pts, n), vp);
    if (w <= 0) continue;
    const d = Math.hypot(px - x, py - y);
    // The nearest to the eye among those under the cursor.
    if (d <= radius && w < bestDepth) {
      best = n;
      bestDepth = w;
    }
  }
  return best;
}

/** The move widget's arrow under (x, y): 0/1/2 for x/y/z, or -1. */
export function pickWidgetAxis(x: number, y: number): number {
  const c = selectionCenter();
  if (c === null) return -1;
  const l = widgetLength(c);
  const [cx, cy] = app.camera.project(c);
  for (let a = 0; a < 3; a++) {
    const tip: V3 = [...c];
    tip[a] = (tip[a] as number) + l;
    const [tx, ty] = app.camera.project(tip);
    // Distance to the projected segment.
    const dx = tx - cx, dy = ty - cy;
    const L2 = dx * dx + dy * dy;
    const t = L2 > 0 ? Math.max(0, Math.min(1, ((x - cx) * dx + (y - cy) * dy) / L2)) : 0;
    if (Math.hypot(cx + t * dx - x, cy + t * dy - y) < 7 && t > 0.15) return a;
  }
  return -1;
}

/** The shown surface under `ray`: the hit point and the rest-surface point it came from. */
export function hitSurface(ray: Ray): { point: V3; source: V3 } | null {
  const hit = raycastMesh(ray, app.shown, app.indices);
  if (hit === null) return null;
  const point = add(ray.origin, scale(ray.dir, hit.t));
  const w = [1 - hit.u - hit.v, hit.u, hit.v];
  let source: V3 = [0, 0, 0];
  for (let k = 0; k < 3; k++) {
    const i = (app.indices[3 * hit.face + k] as number) * 3;
    source = add(source, scale([app.rest[i] as number, app.rest[i + 1] as number, app.rest[i + 2] as number], w[k] as number));
  }
  return { point, source };
}

/** Index of the rest vertex nearest to `p` (once per pin, not per frame). */
export function nearestRestVertex(p: V3): number {
  let best = 0;
  let bd = Infinity;
  for (let i = 0; i < app.rest.length; i += 3) {
    const d = ((app.rest[i] as number) - p[0]) ** 2 + ((app.rest[i + 1] as number) - p[1]) ** 2 + ((app.rest[i + 2] as number) - p[2]) ** 2;
    if (d < bd) {
      bd = d;
      best = i / 3;
    }
  }
  return best;
}
