// The frame budget: when CPU frames keep taking longer than 33 ms (under 30 frames a second),
// the page says once per mesh what would help: fewer lattice nodes, WebGPU, threads.

import { notice } from './dom.js';
import { app } from './state.js';

/** A frame's budget at 30 frames a second. */
export const FRAME_BUDGET_MS = 33;

/** Frames in a row over the budget before the page says so (the first frame also sets up). */
const SLOW_FRAMES = 3;

/** Lattices of more nodes than this are worth suggesting fewer of. */
const FEW_NODES = 4 * 4 * 4;

let slow = 0;
let told = false;

/** A new mesh: its frames are judged afresh. */
export function resetFrameBudget(): void {
  slow = 0;
  told = false;
}

/** After each frame: counts CPU frames over the budget, and says once what would help. */
export function checkFrameBudget(): void {
  const d = app.deformer;
  const r = app.lastReport;
  if (told || d === null || r === null || d.backend !== 'cpu') return;
  slow = r.frameMs > FRAME_BUDGET_MS ? slow + 1 : 0;
  if (slow < SLOW_FRAMES) return;
  told = true;
  const helps: string[] = [];
  const [nu, nv, nw] = d.lattice.dims;
  if (nu * nv * nw > FEW_NODES) helps.push(`fewer lattice nodes (${nu}×${nv}×${nw} now)`);
  helps.push('navigator' in globalThis && 'gpu' in navigator ? 'a WebGPU adapter (none is usable here)' : 'a browser with WebGPU');
  if (d.threads === 1) {
    helps.push(globalThis.crossOriginIsolated ? 'more than one core' : 'serving the page cross-origin isolated (COOP/COEP headers), so the CPU path runs on every core');
  }
  notice(`Frames take ${r.frameMs.toFixed(0)} ms on the CPU, over the ${FRAME_BUDGET_MS} ms of 30 frames a second. What would help: ${helps.join('; ')}.`, 'warn');
}
