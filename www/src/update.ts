// The frame loop: each animation frame advances the bounce, runs one update of the volume
// pipeline when something changed (never two at once: \`updating\`), then draws if needed.

import { bounceFrame } from './bounce.js';
import { describeError, notice, noticeEl } from './dom.js';
import { showReadouts } from './readouts.js';
import { draw } from './render.js';
import { app } from './state.js';
import type { Deformer, GpuOutputs } from 'isovol';

/**
 * The viewer's vertex buffers when this frame can stay on the GPU: WebGPU compute on the
 * viewer's own device, during a gesture or the bounce (nothing then needs the positions on the
 * CPU; when it ends, a read-back frame brings them, the exact volume and the fold flags).
 */
function residentTarget(d: Deformer): { positions: GPUBufferLike; normals: GPUBufferLike } | null {
  const viewer = app.viewer;
  const animating = app.gesture !== null || app.bouncing || app.keepOnGpu;
  if (viewer === null || d.backend !== 'webgpu' || !animating) return null;
  const out = d.gpu;
  if (out === null || out.device !== viewer.gpuDevice()) return null;
  return (viewer.meshBuffers() as { positions: GPUBufferLike; normals: GPUBufferLike } | undefined) ?? null;
}

/** The few WebGPU calls the page makes itself (the copy of a frame into the viewer's buffers). */
type GPUBufferLike = object;
interface GPUDeviceLike {
  createCommandEncoder(): {
    copyBufferToBuffer(src: GPUBufferLike, srcOffset: number, dst: GPUBufferLike, dstOffset: number, size: number): void;
    finish(): unknown;
  };
  queue: { submit(buffers: unknown[]): void };
}

/** Copies the deformer's output buffers into the viewer's vertex buffers, on the GPU. */
function copyToViewer(d: Deformer, target: { positions: GPUBufferLike; normals: GPUBufferLike }): void {
  const out = d.gpu as GpuOutputs<GPUDeviceLike, GPUBufferLike>;
  const bytes = 12 * out.vertexCount;
  const encoder = out.device.createCommandEncoder();
  encoder.copyBufferToBuffer(out.positions, 0, target.positions, 0, bytes);
  encoder.copyBufferToBuffer(out.normals, 0, target.normals, 0, bytes);
  out.device.queue.submit([encoder.finish()]);
}

/** One update: deformed positions to the viewer, the report, the fold check, the read-outs. */
async function runUpdate(): Promise<void> {
  if (app.deformer === null) return;
  const d = app.deformer;
  const before = d.backend;
  const t0 = performance.now();
  const target = residentTarget(d);
  try {
    await d.update({ readback: target === null });
  } catch (e) {
    notice(`Update failed: ${describeError(e)}. The last good frame is shown; undo to go back.`, 'error');
    return;
  }
  if (d !== app.deformer) return; // a new mesh was loaded meanwhile
  const t1 = performance.now();
  app.timing.update = t1 - t0;
  const resident = target !== null && d.report?.exact === false;
  if (resident) {
    copyToViewer(d, target);
  } else {
    app.shown = d.positions();
    app.viewer?.updateMesh(app.shown, d.normals());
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
  // Fold-over check: a WebGPU frame counts folds itself; otherwise (CPU, or folds to flag) a
  // Jacobian per vertex costs about as much as a frame, so while dragging or animating it runs
  // at most every 250 ms; after an edit it always runs.
  if (resident) {
    // Per-vertex flags wait for the read-back frame; the count is the GPU's.
    app.foldCount = d.report?.folds ?? 0;
  } else if (d.report?.folds === 0) {
    // The WebGPU frame counted no folds itself: no per-vertex check needed.
    app.foldCount = 0;
    app.viewer?.setFlags(new Uint8Array(0));
    app.lastFoldCheck = performance.now();
    app.timing.jacobian = app.lastFoldCheck - t2;
  } else if ((app.gesture === null && !app.bouncing) || t2 - app.lastFoldCheck > 250) {
    const jac = d.jacobian();
    const flags = new Uint8Array(jac.length);
    let folds = 0;
    for (let i = 0; i < jac.length; i++) {
      if (!((jac[i] as number) > 0)) {
        flags[i] = 1;
        folds++;
      }
    }
    app.foldCount = folds;
    app.viewer?.setFlags(folds > 0 ? flags : new Uint8Array(0));
    app.lastFoldCheck = performance.now();
    app.timing.jacobian = app.lastFoldCheck - t2;
  }
  showReadouts();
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
  if (!app.updating) bounceFrame(now);
  // The gesture or bounce that kept frames on the GPU is over: one read-back frame.
  if (app.residentShown && app.gesture === null && !app.bouncing && !app.keepOnGpu) app.dirty = true;
  if (app.dirty && !app.updating && app.deformer !== null) {
    app.dirty = false;
    app.updating = true;
    try {
      await runUpdate();
      app.updateCount++;
    } finally {
      app.updating = false;
    }
    app.redraw = true;
    app.frameTimes.push(performance.now());
    if (app.frameTimes.length > 60) app.frameTimes.shift();
  }
  if (app.redraw && app.viewer !== null) await draw(app.viewer);
}
