// The frame loop: each animation frame advances the bounce, asks the gizmo for an update of the
// volume pipeline when something changed (LatticeControls runs one at a time and merges the
// asks), then draws if needed. One update itself (`runUpdate`) is the gizmo's target's.

import { bounceFrame } from './bounce.js';
import { playFrame } from './take.js';
import { describeError, notice, noticeEl } from './dom.js';
import { showReadouts } from './readouts.js';
import { checkFrameBudget } from './frameBudget.js';
import { draw } from './render.js';
import { app } from './state.js';
import { surf } from './surfaceMode.js';
import type { Deformer } from 'isovol';

/**
 * Whether this frame can stay on the GPU: WebGPU compute on the viewer's own device, during a
 * gesture or the bounce (nothing then needs the positions on the CPU; when it ends, a read-back
 * frame brings them, the exact volume and the fold flags), with the drawn meshes uploaded.
 */
function staysOnGpu(d: Deformer): boolean {
  const viewer = app.viewer;
  const animating = app.controls?.dragging === true || app.bouncing || app.playing || app.keepOnGpu;
  if (viewer === null || app.view === null || d.backend !== 'webgpu' || !animating) return false;
  const out = d.gpu;
  return out !== null && out.device === viewer.gpuDevice() && app.view.gpuReady(viewer.renderer);
}

/** One update of deformer `d`: deformed positions to the viewer, the report, the fold check, the read-outs. */
export async function runUpdate(d: Deformer): Promise<void> {
  if (d !== app.deformer || surf.active) return;
  await updateBody(d);
  app.updateCount++;
  app.redraw = true;
  app.frameTimes.push(performance.now());
  if (app.frameTimes.length > 60) app.frameTimes.shift();
}

async function updateBody(d: Deformer): Promise<void> {
  const before = d.backend;
  const t0 = performance.now();
  const onGpu = staysOnGpu(d);
  try {
    await d.update({ readback: !onGpu });
  } catch (e) {
    notice(`Update failed: ${describeError(e)}. The last good frame is shown; undo to go back.`, 'error');
    return;
  }
  if (d !== app.deformer) return; // a new mesh was loaded meanwhile
  const t1 = performance.now();
  app.timing.update = t1 - t0;
  // The drawn meshes take the frame through isovol/three: a gather pass into the renderer's
  // vertex buffers on the GPU, or the positions read back and written on the CPU.
  const resident = onGpu && d.report?.exact === false && app.view !== null && app.viewer !== null && app.view.applyOnGpu(app.viewer.renderer);
  if (!resident) {
    if (!d.positionsCurrent) await d.measure();
    if (d !== app.deformer) return;
    app.shown = d.positions();
    app.view?.apply(app.shown);
  }
  app.residentShown = resident;
  const t2 = performance.now();
  app.timing.upload = t2 - t1;
  app.lastReport = d.report;
  if (before === 'webgpu' && d.backend === 'cpu') {
    // Device loss, or a WebGPU frame refused by its own volume/drag check (gpu_inaccurate).
    const why = /refused/.test(d.backendReason)
      ? 'A WebGPU frame failed its volume check and was redone'
      : 'The WebGPU device was lost';
    notice(`${why}: the volume pipeline continues on the CPU (wasm, f64) with the same lattice.`, 'warn');
    noticeEl.title = d.backendReason;
  }
  // Fold-over check: every update counts folds (the GPU's kernel, or the CPU's per-cell bound);
  // the red per-vertex flags come from the same cheap check, only when there are folds.
  const folds = d.report?.folds ?? 0;
  app.foldCount = folds;
  if (!resident) {
    let flags = new Uint8Array(0);
    if (folds > 0) {
      flags = new Uint8Array(d.vertexCount);
      for (const v of d.folded()) flags[v] = 1;
    }
    app.viewer?.setFlags(flags);
  }
  // The check's own time is a stage of the update; the flags' is added.
  const checkMs = d.report?.stageMs?.find(([name]) => name === 'folds')?.[1] ?? 0;
  app.timing.jacobian = checkMs + (performance.now() - t2);
  showReadouts();
  checkFrameBudget();
}

/** One animation frame; schedules the next whatever happens. */
export async function frame(now: number): Promise<void> {
  try {
    await frameBody(now);
  } catch (e) {
    notice(`Frame failed: ${describeError(e)}`, 'error');
  }
  requestAnimationFrame((t) => void frame(t));
}

async function frameBody(now: number): Promise<void> {
  const controls = app.controls;
  const busy = controls?.updating === true;
  if (!busy) {
    bounceFrame(now);
    playFrame(now);
  }
  // The drag or bounce that kept frames on the GPU is over: one read-back frame.
  if (app.residentShown && controls?.dragging !== true && !app.bouncing && !app.playing && !app.keepOnGpu) app.dirty = true;
  // The surface mode owns the viewer's mesh: mesh updates wait until the page is back on the mesh.
  if (app.dirty && !busy && controls !== null && !surf.active) {
    app.dirty = false;
    void controls.update();
  }
  if (app.redraw && app.viewer !== null) await draw(app.viewer);
}
