// The view: the renderer on the canvas (WebGPU, else WebGL2; `?render=` or `?backend=cpu`
// choose), the canvas's size, the deformer's drawn meshes, and framing the camera on the mesh
// and lattice.

import { gpuSupported } from 'isovol';
import type { IsovolScene } from 'isovol/three';
import { Viewer, type DrawnPart } from './viewer.js';
import type { V3 } from './camera.js';
import { describeError, params, viewport } from './dom.js';
import { attachGizmo } from './gizmo.js';
import { attachPointer } from './pointer.js';
import { app } from './state.js';

/** The kind of context the current canvas holds (a canvas keeps its first kind). */
let canvasKind: 'webgpu' | 'webgl2' | null = null;

/**
 * Opens a renderer (the first backend in order that works). A WebGPU canvas is reused for a
 * new WebGPU renderer (its context takes the new device), so a drag survives a lost device;
 * any other try starts on a fresh canvas.
 */
export async function openViewer(): Promise<Viewer> {
  const wanted = params.get('render') ?? (params.get('backend') === 'cpu' ? 'webgl2' : 'auto');
  const order = wanted === 'webgl2' ? ['webgl2'] : wanted === 'webgpu' ? ['webgpu'] : (await gpuSupported()) ? ['webgpu', 'webgl2'] : ['webgl2'];
  let last: unknown = null;
  for (const backend of order) {
    if (!(backend === 'webgpu' && canvasKind === 'webgpu')) {
      // A canvas that had one kind of context cannot get another (nor a lost WebGL one back).
      const fresh = app.canvas.cloneNode(false) as HTMLCanvasElement;
      app.canvas.replaceWith(fresh);
      app.canvas = fresh;
      canvasKind = null;
      attachPointer();
      app.controls?.connect(fresh);
    }
    resizeCanvas();
    try {
      const opened = await Viewer.create(app.canvas, backend as 'webgpu' | 'webgl2');
      canvasKind = opened.backend;
      opened.resize(app.canvas.width, app.canvas.height);
      return opened;
    } catch (e) {
      last = e;
      canvasKind = backend as 'webgpu' | 'webgl2';
    }
  }
  throw new Error(`no renderer: ${describeError(last)}`);
}

/** The drawn meshes of a bound asset, with the deformer vertex each vertex shows (fold flags). */
export function drawnParts(view: IsovolScene): DrawnPart[] {
  return view.meshes.map((mesh, i) => ({ mesh, map: view.bindings[i]!.vertexMap }));
}

/** Hands the deformer's drawn meshes and the lattice gizmo to the viewer (after a load, the surface mode, a new viewer). */
export function showDeformerView(): void {
  if (app.viewer !== null && app.view !== null) app.viewer.setContent(app.view.root, drawnParts(app.view));
  attachGizmo();
  app.redraw = true;
}

/** Fits the canvas (device pixels, at most 2× CSS) and the camera to the viewport. */
export function resizeCanvas(): void {
  const rect = viewport.getBoundingClientRect();
  const dpr = Math.min(window.devicePixelRatio || 1, 2);
  app.camera.width = Math.max(rect.width, 1);
  app.camera.height = Math.max(rect.height, 1);
  app.canvas.width = Math.max(1, Math.round(rect.width * dpr));
  app.canvas.height = Math.max(1, Math.round(rect.height * dpr));
  app.viewer?.resize(app.canvas.width, app.canvas.height);
  app.redraw = true;
}

/** Frames the mesh and its lattice (the handles must be reachable). */
export function frameAll(): void {
  const a = bounds(app.shown);
  const b = app.deformer !== null ? bounds(app.deformer.lattice.points()) : a;
  const min: V3 = [0, 0, 0];
  const max: V3 = [0, 0, 0];
  for (let i = 0; i < 3; i++) {
    // The lattice of a uniform B-spline reaches well past the mesh: meet halfway.
    min[i] = Math.min(a.min[i] as number, 0.5 * ((a.min[i] as number) + (b.min[i] as number)));
    max[i] = Math.max(a.max[i] as number, 0.5 * ((a.max[i] as number) + (b.max[i] as number)));
  }
  app.camera.frame(min, max);
}

/** Axis-aligned bounds of packed xyz positions (a unit box around the origin when empty). */
export function bounds(p: ArrayLike<number>): { min: V3; max: V3 } {
  const min: V3 = [Infinity, Infinity, Infinity];
  const max: V3 = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < p.length; i += 3) {
    for (let a = 0; a < 3; a++) {
      const x = p[i + a] as number;
      if (x < min[a]!) min[a] = x;
      if (x > max[a]!) max[a] = x;
    }
  }
  if (!Number.isFinite(min[0])) return { min: [-1, -1, -1], max: [1, 1, 1] };
  return { min, max };
}
