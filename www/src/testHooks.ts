// Hooks for the end-to-end tests (and the console) as `window.isovolDemo`: read-outs and
// geometry in numbers, and a wait for the pending update. main.ts installs them only on a page
// opened with `?test`.

import { threads, type Report } from 'isovol';
import { stopBounce } from './bounce.js';
import { noticeEl } from './dom.js';
import { node } from './overlay.js';
import { app } from './state.js';
import { type SurfacePoint, controlNetPointCount, evalSurface, pickSurface, surf } from './surfaceMode.js';

const testHooks = {
  whenIdle: (): Promise<void> => app.whenIdle(),
  report: (): Report | null => app.deformer?.report ?? null,
  backend: (): string => app.deformer?.backend ?? '',
  renderer: (): string => app.viewer?.backend ?? '',
  threads: (): number => threads(),
  nodeCount: (): number => app.deformer?.lattice.nodeCount ?? 0,
  /** CSS-pixel position of lattice node `n` relative to the page. */
  nodeOnPage: (n: number): [number, number] => {
    const r = app.canvas.getBoundingClientRect();
    const p = app.camera.project(node(app.deformer!.lattice.points(), n));
    return [p[0] + r.left, p[1] + r.top];
  },
  /** CSS-pixel position of the tip of the selection's arrow along `axis` (0, 1, 2; null without a selection). */
  widgetTipOnPage: (axis: number): [number, number] | null => {
    const p = app.controls?.axisHandleClientPosition((['x', 'y', 'z'] as const)[axis]!) ?? null;
    return p === null ? null : [p.x, p.y];
  },
  /** The orbit camera: yaw, pitch, target (x, y, z), distance. */
  cameraPose: (): [number, number, number[], number] => [app.camera.yaw, app.camera.pitch, [...app.camera.target], app.camera.distance],
  pinCount: (): number => app.pins.length,
  loadsDone: (): number => app.loadsDone,
  diagonal: (): number => app.restDiagonal,
  latticePoints: (): number[] => Array.from(app.deformer?.lattice.points() ?? []),
  selection: (): number[] => [...(app.deformer?.lattice.selection ?? [])],
  folds: (): number => app.foldCount,
  /** Folded vertices counted from one Jacobian determinant per vertex (independent of the page's check). */
  jacobianFolds: (): number => Array.from(app.deformer?.jacobian() ?? []).filter((j) => !(j > 0)).length,
  notice: (): string => noticeEl.textContent ?? '',
  counts: (): [number, number] => [app.deformer?.vertexCount ?? 0, app.deformer?.faceCount ?? 0],
  /**
   * Times `frames` squash-and-stretch frames, one at a time: from the lattice change to the
   * drawn frame (update + upload + fold check + draw), with the page's per-stage times;
   * `onGpu` keeps them on the GPU (WebGPU: copied to the viewer, no read-back) as the bounce
   * and gestures do.
   */
  /** Updates run since the page opened. */
  updates: (): number => app.updateCount,
  /** Whether the deformer computes on the viewer's GPU device (WebGPU, one device). */
  sharedDevice: (): boolean => {
    const out = app.deformer?.gpu;
    return out !== null && out !== undefined && out.device === app.viewer?.gpuDevice();
  },
  /** Whether the frame on screen was copied on the GPU (no read-back). */
  resident: (): boolean => app.residentShown,
  async bounceTimes(
    frames: number,
    onGpu = false,
  ): Promise<Array<{ total: number; update: number; upload: number; jacobian: number; render: number }>> {
    stopBounce();
    await app.whenIdle();
    app.keepOnGpu = onGpu;
    const d = app.deformer;
    if (d === null) return [];
    const base = d.lattice.points();
    const out: Array<{ total: number; update: number; upload: number; jacobian: number; render: number }> = [];
    for (let i = 0; i < frames && d === app.deformer; i++) {
      d.lattice.setPoints(base);
      d.lattice.preset('squash', 'y', 1 - 0.3 * Math.abs(Math.sin((Math.PI * (i + 1)) / 6)));
      app.dirty = true;
      const t0 = performance.now();
      await app.whenIdle();
      out.push({ total: performance.now() - t0, ...app.timing });
    }
    app.keepOnGpu = false;
    if (d === app.deformer) d.lattice.setPoints(base);
    app.dirty = true;
    await app.whenIdle();
    return out;
  },

  // The surface mode.
  surfaceMode: (): boolean => surf.active,
  /** Resolves when the surface's opens and undo steps in flight are done and a frame is drawn. */
  surfaceIdle: async (): Promise<void> => {
    await surf.pending;
    while (app.redraw) await new Promise((r) => setTimeout(r, 5));
  },
  surfaceLoads: (): number => surf.loads,
  /** The exact enclosed volume now (`Surface.volume`). */
  surfaceVolume: (): number => surf.surface?.volume ?? NaN,
  surfaceReference: (): number => surf.reference,
  surfaceReport: () => surf.lastReport,
  surfaceJSON: (): string => surf.surface?.surfaceJSON() ?? '',
  surfaceEval: (p: SurfacePoint): [number, number, number] => evalSurface(p),
  /** CSS-pixel position of the surface point `p` relative to the page. */
  surfacePointOnPage: (p: SurfacePoint): [number, number] => {
    const r = app.canvas.getBoundingClientRect();
    const q = app.camera.project(evalSurface(p));
    return [q[0] + r.left, q[1] + r.top];
  },
  /** The surface point under page position (x, y), as a pointer-down there would grab it. */
  surfacePick: (x: number, y: number): SurfacePoint | null => {
    const r = app.canvas.getBoundingClientRect();
    return pickSurface(app.camera.ray(x - r.left, y - r.top))?.at ?? null;
  },
  /** The point of the drag in progress or the last one. */
  surfaceDragged: (): SurfacePoint | null => surf.dragged,
  surfacePins: (): SurfacePoint[] => surf.pins.map((p) => ({ ...p })),
  /** Drawn points of the chosen scale's control net. */
  surfaceNetPoints: (): number => controlNetPointCount(),
};

export function installTestHooks(): void {
  (window as unknown as { isovolDemo: typeof testHooks }).isovolDemo = testHooks;
}
