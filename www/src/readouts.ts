// The read-outs: volumes and relative error, backend and adapter, per-stage and per-frame
// times, fps, drag residual, the fold warning. `#status[data-ready]` tells tests a frame is in.

import { threadsReason } from 'isovol';
import { $, setText, statusEl } from './dom.js';
import { app } from './state.js';

function fmtVolume(v: number | undefined): string {
  return v === undefined || !Number.isFinite(v) ? '—' : v.toPrecision(9);
}

/** Writes the last report and the page's timings on the panel. */
export function showReadouts(): void {
  const r = app.lastReport;
  if (r === null || app.deformer === null) return;
  const preserving = app.deformer.preserve !== 'none';
  setText('vol-ref', fmtVolume(r.reference));
  setText('vol-ffd', `${fmtVolume(r.plainFfd)} (${(((r.plainFfd - r.reference) / r.reference) * 100).toFixed(3)} %)`);
  setText('vol-out', `${fmtVolume(r.corrected)}${r.exact ? '' : ' (GPU, f32)'}`);
  const rel = r.relativeError;
  const relEl = $('vol-err');
  relEl.textContent = rel.toExponential(2);
  relEl.dataset['value'] = String(rel);
  relEl.className = preserving ? (rel <= 1e-5 ? 'good' : 'bad') : '';
  setText('preserve-state', preserving ? `on (${app.deformer.preserve})` : 'off');
  const cpu = `CPU (wasm, f64, ${app.deformer.threads === 1 ? '1 thread' : `${app.deformer.threads} threads`})`;
  setText('backend', `${app.deformer.backend === 'webgpu' ? 'WebGPU compute' : cpu} · draws on ${app.viewer?.backend === 'webgpu' ? 'WebGPU' : 'WebGL2'}`);
  $('backend').title = threadsReason();
  setText('adapter', app.viewer?.adapter ?? '');
  const stages = `${r.backend === 'webgpu' ? 'GPU' : 'CPU'} stages (ms): ${r.stageMs?.map(([k, v]) => `${k} ${v.toFixed(2)}`).join(' · ') ?? '—'}`;
  setText('stage-ms', stages);
  setText('frame-ms', `${r.frameMs.toFixed(2)} ms update · ${app.timing.upload.toFixed(2)} ms upload · ${app.timing.render.toFixed(2)} ms draw · ${app.timing.jacobian.toFixed(2)} ms fold check`);
  const fps = app.frameTimes.length > 1 ? (1000 * (app.frameTimes.length - 1)) / ((app.frameTimes.at(-1) as number) - (app.frameTimes[0] as number)) : 0;
  setText('fps', fps > 0 ? `${fps.toFixed(1)} fps` : '');
  setText('residual', r.constraintResidual !== null && r.constraintResidual > 0 ? `drag residual ${(r.constraintResidual / app.restDiagonal).toExponential(1)} × diagonal` : '');
  const fold = $('fold');
  fold.textContent = app.foldCount > 0 ? `⚠ The lattice folds: the Jacobian is ≤ 0 at ${app.foldCount.toLocaleString()} vertices (red). Volume is still exact, but the surface turns inside out there.` : '';
  fold.className = app.foldCount > 0 ? 'show' : '';
  statusEl.dataset['ready'] = '1';
}
