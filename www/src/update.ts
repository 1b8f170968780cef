// The frame loop: each animation frame advances the bounce, runs one update of the volume
// pipeline when something changed (never two at once: \`updating\`), then draws if needed.

import { bounceFrame } from './bounce.js';
import { describeError, notice, noticeEl } from './dom.js';
import { showReadouts } from './readouts.js';
import { draw } from './render.js';
import { app } from './state.js';
import { surf } from './surfaceMode.js';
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
  // The surface mode owns the viewer's mesh: mesh updates wait until the page is back on the mesh.
  if (app.dirty && !app.updating && app.deformer !== null && !surf.active) {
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
