// The surface mode: a closed B-spline surface (the npm package's `Surface`) edited directly
// instead of a mesh through a lattice. This module holds the surface session (the surface, its
// tessellation on screen, pins, undo steps, the last edit's report) and what it draws; the
// pointer gestures are in surfacePointer.ts, the panel's wiring in surfacePanel.ts.

import { Surface, type SurfaceEditReport, type SurfaceScale, type SurfaceTessellation } from 'isovol';
import { stopBounce } from './bounce.js';
import { raycastTriangles } from 'isovol/three';
import { type Ray, type V3, add, len, scale, sub } from './camera.js';
import { $, describeError, input, notice, select, setText } from './dom.js';
import { History } from './history.js';
import { COLORS, Lines, Points } from './overlay.js';
import { app } from './state.js';
import { syncGizmo } from './gizmo.js';
import { bounds, frameAll, showDeformerView } from './view.js';

/** A point of the surface by its parameters (what edits and pins take). */
export interface SurfacePoint {
  patch: number;
  u: number;
  v: number;
}

/** One undo step: the surface file's text (f64 exact) and the pins. */
interface SurfaceStep {
  json: string;
  pins: SurfacePoint[];
}

/** Segments per knot span of the drawn (and ray-cast) tessellation. */
const SAMPLES = 6;

class SurfaceSession {
  /** The page shows the surface (else the mesh). */
  active = false;
  surface: Surface | null = null;
  name = 'cube';
  /** The volume when the surface was opened: what the read-outs compare with. */
  reference = 0;
  tess: SurfaceTessellation | null = null;
  pins: SurfacePoint[] = [];
  lastReport: SurfaceEditReport | null = null;
  /** The point of the drag in progress or the last one (tests read it). */
  dragged: SurfacePoint | null = null;
  history = new History<SurfaceStep>({ json: '', pins: [] });
  /** Finished opens, successful or not (tests wait on it). */
  loads = 0;
  /** The asynchronous work in flight (open, undo), chained so they apply in order. */
  pending: Promise<void> = Promise.resolve();
}

export const surf = new SurfaceSession();

/** Runs `job` after the queued ones; errors are reported, never left unhandled. */
function queue(job: () => Promise<void>): Promise<void> {
  surf.pending = surf.pending.then(job).catch((e: unknown) => notice(`Surface: ${describeError(e)}`, 'error'));
  return surf.pending;
}

/** The scale picked in the panel. */
export function scaleFromForm(): SurfaceScale {
  const v = select('surface-scale').value;
  if (v.startsWith('level:')) return { level: Number(v.slice(6)) };
  if (v.startsWith('every:')) return { coarseKnots: v as `every:${number}` };
  return 'fine';
}

function extentFromForm(): 'all' | { rings: number } {
  const v = select('surface-extent').value;
  return v === 'all' ? 'all' : { rings: Number(v) };
}

/** Switches the page to the surface (opening the cube the first time) or back to the mesh. */
export async function setSurfaceMode(on: boolean): Promise<void> {
  if (on === surf.active) return;
  if (!on) {
    showModeUi(false);
    if (app.deformer !== null) {
      showDeformerView();
      frameAll();
      app.dirty = true; // one update brings back the fold flags and read-outs
    }
    app.redraw = true;
    return;
  }
  if (surf.surface === null) return openSurface(() => Surface.example('cube'), 'cube');
  await enter();
  showSurfaceMesh(true);
  frameSurface();
}

/** Hands the viewer to the surface: the bounce stops and a mesh update in flight lands first (it would draw over the surface). */
async function enter(): Promise<void> {
  if (surf.active) return;
  stopBounce();
  await app.whenIdle();
  showModeUi(true);
  app.viewer?.setFlags(new Uint8Array(0));
}

function showModeUi(on: boolean): void {
  surf.active = on;
  document.body.classList.toggle('surface', on);
  $('mode-mesh').classList.toggle('on', !on);
  $('mode-surface').classList.toggle('on', on);
  app.gesture = null;
  app.dragMarker = null;
  syncGizmo();
}

/** Opens what `make` gives (in the surface mode); a failure keeps the current surface. */
export function openSurface(make: () => Promise<Surface>, name: string): Promise<void> {
  return queue(async () => {
    try {
      const next = await make();
      await enter();
      surf.surface?.dispose();
      surf.surface = next;
      surf.name = name.replace(/\.surface\.json$|\.json$/, '') || 'surface';
      surf.reference = next.volume;
      surf.pins = [];
      surf.lastReport = null;
      surf.dragged = null;
      fillScales(next.levels);
      surf.history.reset(step());
      updateSurfaceHistoryButtons();
      notice('');
      showSurfaceMesh(true);
      frameSurface();
    } catch (e) {
      notice(`Could not open ${name}: ${describeError(e)}. The current surface is unchanged.`, 'error');
    } finally {
      surf.loads++;
    }
  });
}

/** The scale options: fine, each multiresolution level the knots allow, two coarse-knot scales. */
function fillScales(levels: number[]): void {
  const sel = select('surface-scale');
  const keep = sel.value;
  const options: Array<[string, string]> = [['fine', 'fine (control points)']];
  for (const l of levels) options.push([`level:${l}`, `level ${l}${l === levels.length - 1 ? ' (fine)' : ''}`]);
  options.push(['every:2', 'every 2nd knot'], ['every:3', 'every 3rd knot']);
  sel.replaceChildren(...options.map(([value, label]) => new Option(label, value)));
  sel.value = options.some(([v]) => v === keep) ? keep : 'fine';
}

/** Tessellates the surface and hands it to the viewer (`fresh`: as a new mesh, else new positions when the topology is the same). */
export function showSurfaceMesh(fresh = false): void {
  if (surf.surface === null) return;
  const t = surf.surface.tessellate(SAMPLES);
  const same = !fresh && surf.tess !== null && surf.tess.indices.length === t.indices.length;
  surf.tess = t;
  if (same) app.viewer?.updateMesh(t.positions, t.normals);
  else app.viewer?.setMesh(t.positions, t.normals, t.indices);
  showSurfaceReadouts();
  app.redraw = true;
}

/** Frames the camera on the surface and its control net. */
export function frameSurface(): void {
  if (surf.tess === null) return;
  const b = bounds(surf.tess.positions);
  app.camera.frame(b.min, b.max);
  app.redraw = true;
}

/** The surface point under `ray`: where the tessellation is hit and its `(patch, u, v)`. */
export function pickSurface(ray: Ray): { point: V3; at: SurfacePoint } | null {
  const t = surf.tess;
  if (t === null) return null;
  const hit = raycastTriangles(ray.origin, ray.dir, t.positions, t.indices);
  if (hit === null) return null;
  // The triangle's corners carry their surface parameters: the barycentric mix of them is the
  // surface point under the cursor (up to the tessellation's flatness).
  const w = [1 - hit.u - hit.v, hit.u, hit.v];
  let u = 0;
  let v = 0;
  for (let k = 0; k < 3; k++) {
    u += (w[k] as number) * (t.triangles.uv[6 * hit.face + 2 * k] as number);
    v += (w[k] as number) * (t.triangles.uv[6 * hit.face + 2 * k + 1] as number);
  }
  return { point: add(ray.origin, scale(ray.dir, hit.t)), at: { patch: t.triangles.patch[hit.face] as number, u, v } };
}

/** Moves `at` by `displacement` with the panel's settings and the pins; redraws. */
export function editSurface(at: SurfacePoint, displacement: V3): SurfaceEditReport | null {
  if (surf.surface === null) return null;
  try {
    surf.lastReport = surf.surface.edit({
      target: at,
      displacement,
      scale: scaleFromForm(),
      extent: extentFromForm(),
      preserve: input('surface-preserve').checked,
      pins: surf.pins,
    });
  } catch (e) {
    // A refused edit changes nothing (the package guarantees it): say why and keep going.
    notice(`Edit refused: ${describeError(e)}`, 'error');
    return null;
  }
  showSurfaceMesh();
  return surf.lastReport;
}

/** Where the surface point `at` is now. */
export function evalSurface(at: SurfacePoint): V3 {
  return surf.surface?.eval(at.patch, at.u, at.v) ?? [NaN, NaN, NaN];
}

/** Pins `at` (held by every later edit) as one undo step. */
export function addPin(at: SurfacePoint): void {
  surf.pins.push(at);
  commitSurface();
  showSurfaceReadouts();
  app.redraw = true;
}

export function clearPins(): void {
  if (surf.pins.length === 0) return;
  surf.pins = [];
  commitSurface();
  showSurfaceReadouts();
  app.redraw = true;
}

function step(): SurfaceStep {
  return { json: surf.surface?.surfaceJSON() ?? '', pins: surf.pins.map((p) => ({ ...p })) };
}

/** Records the surface now as an undo step (unless nothing changed). */
export function commitSurface(): void {
  surf.history.commit(step(), (a, b) => a.json === b.json && JSON.stringify(a.pins) === JSON.stringify(b.pins));
  updateSurfaceHistoryButtons();
}

/** Undo (`redo` false) or redo: the step's surface is loaded back from its exact text. */
export function surfaceUndo(redo: boolean): Promise<void> {
  return queue(async () => {
    const s = redo ? surf.history.redo() : surf.history.undo();
    updateSurfaceHistoryButtons();
    if (s === null) return;
    const next = await Surface.load(s.json);
    surf.surface?.dispose();
    surf.surface = next;
    surf.pins = s.pins.map((p) => ({ ...p }));
    showSurfaceMesh();
  });
}

function updateSurfaceHistoryButtons(): void {
  $<HTMLButtonElement>('surface-undo').disabled = !surf.history.canUndo;
  $<HTMLButtonElement>('surface-redo').disabled = !surf.history.canRedo;
}

/** Non-NaN points of the current scale's control net (NaN marks unused coarse indices). */
export function controlNetPointCount(): number {
  const pts = surf.surface?.controlNet(scaleFromForm()).points ?? new Float64Array(0);
  let n = 0;
  for (let i = 0; i < pts.length; i += 3) if (!Number.isNaN(pts[i])) n++;
  return n;
}

/** The overlay of the surface mode: the control net of the chosen scale, the pins, the drag. */
export function drawSurfaceOverlay(): void {
  if (app.viewer === null || surf.surface === null) return;
  const lines = new Lines();
  const points = new Points();
  const net = surf.surface.controlNet(scaleFromForm());
  const p = net.points;
  const at = (i: number): V3 => [p[3 * i] as number, p[3 * i + 1] as number, p[3 * i + 2] as number];
  for (let e = 0; e < net.edges.length; e += 2) {
    const a = at(net.edges[e] as number);
    const b = at(net.edges[e + 1] as number);
    if (!Number.isNaN(a[0]) && !Number.isNaN(b[0])) lines.segment(a, b, COLORS.edge);
  }
  const size = p.length / 3 > 4000 ? 4 : 6;
  for (let i = 0; i < p.length / 3; i++) if (!Number.isNaN(p[3 * i])) points.point(at(i), size, COLORS.handle);
  for (const pin of surf.pins) points.point(evalSurface(pin), 11, COLORS.pin);
  if (app.dragMarker !== null) points.point(app.dragMarker, 12, COLORS.drag);
  app.viewer.setLines(new Float32Array(lines.data));
  app.viewer.setPoints(new Float32Array(points.data));
}

function fmt(v: number): string {
  return Number.isFinite(v) ? v.toPrecision(12) : '—';
}

/** The surface read-outs: volumes against the opening one, the last edit's errors and time. */
export function showSurfaceReadouts(): void {
  if (surf.surface === null) return;
  const volume = surf.surface.volume;
  const rel = Math.abs(volume - surf.reference) / Math.abs(surf.reference);
  setText('surface-name', surf.name);
  setText('surface-counts', `${surf.surface.patches.length} patches · ${surf.surface.pointCount.toLocaleString()} control points`);
  setText('surf-vol-ref', fmt(surf.reference));
  setText('surf-vol', fmt(volume));
  const errEl = $('surf-err');
  errEl.textContent = rel.toExponential(2);
  errEl.dataset['value'] = String(rel);
  errEl.className = input('surface-preserve').checked ? (rel <= 1e-12 ? 'good' : 'bad') : '';
  const r = surf.lastReport;
  setText('surf-reach', r === null ? '—' : `${r.reachError.toExponential(2)} (${(r.reachError / diagonal()).toExponential(1)} × diagonal)`);
  setText('surf-pins', `${surf.pins.length}${r !== null && surf.pins.length > 0 ? ` (moved ≤ ${r.pinError.toExponential(1)})` : ''}`);
  setText('surf-ms', r === null ? '—' : `${r.stageMs.reduce((a, [, v]) => a + v, 0).toFixed(2)} ms · ${r.movedPoints} points moved`);
}

/** The drawn surface's bounding-box diagonal (read-out units). */
function diagonal(): number {
  if (surf.tess === null) return 1;
  const b = bounds(surf.tess.positions);
  return len(sub(b.max, b.min)) || 1;
}
