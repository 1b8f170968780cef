// The frame loop: each animation frame advances the bounce, runs one update of the volume
// pipeline when something changed (never two at once: \`updating\`), then draws if needed.

import { bounceFrame } from './bounce.js';
import { describeError, notice, noticeEl } from './dom.js';
import { showReadouts } from './readouts.js';
import { draw } from './render.js';
import { app } from './state.js';

/** One update: deformed positions to the viewer, the report, the fold check, the read-outs. */
async function runUpdate(): Promise<void> {
  if (app.deformer === null) return;
  const d = app.deformer;
  const before = d.backend;
  const t0 = performance.now();
  try {
    await d.update();
  } catch (e) {
    notice(`Update failed: ${describeError(e)}. The last good frame is shown; undo to go back.`, 'error');
    return;
  }
  if (d !== app.deformer) return; // a new mesh was loaded meanwhile
  const t1 = performance.now();
  app.timing.update = t1 - t0;
  app.shown = d.positions();
  app.viewer?.updateMesh(app.shown, d.normals());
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
  if (d.report?.folds === 0) {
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
  if (app.dirty && !app.updating && app.deformer !== null) {
    app.dirty = false;
    app.updating = true;
    try {
      await runUpdate();
    } finally {
      app.updating = false;
    }
    app.redraw = true;
    app.frameTimes.push(performance.now());
    if (app.frameTimes.length > 60) app.frameTimes.shift();
  }
  if (app.redraw && app.viewer !== null) await draw(app.viewer);
}
