// The isovol demo page: upload a mesh, deform it with a lattice gizmo, keep its volume.
// A second mode edits closed B-spline surfaces directly (surfaceMode.ts).
// Volume math: the `isovol` npm package (WebGPU compute or the f64 CPU corrector in wasm).
// Drawing: three.js (WebGPURenderer on the deformer's device, or WebGLRenderer where WebGPU is
// missing); the asset's meshes are bound to the deformer by `isovol/three`.
// The page's state is one object (state.ts); this module wires the parts and starts the page.

import { init } from 'isovol';
import { describeError, notice, params, statusEl } from './dom.js';
import { onKey } from './keys.js';
import { fetchBytes, loadMesh } from './load.js';
import { wirePanel } from './panel.js';
import { app } from './state.js';
import { wireSurfacePanel } from './surfacePanel.js';
import { installTestHooks } from './testHooks.js';
import { frame } from './update.js';
import { openViewer, resizeCanvas } from './view.js';

// The hooks exist only on a page opened for tests (`?test`), not on the page users get.
if (params.has('test')) installTestHooks();

async function main(): Promise<void> {
  window.addEventListener('resize', resizeCanvas);
  window.addEventListener('keydown', onKey);
  wirePanel();
  wireSurfacePanel();
  try {
    // `?threads=N` picks the CPU corrector's threads; by default the package takes every core
    // where this page is cross-origin isolated (the demo server sends COOP/COEP), one otherwise.
    const threads = params.has('threads') ? Number(params.get('threads')) : 'auto';
    await init({ threads });
    app.viewer = await openViewer();
    resizeCanvas();
    const url = params.get('mesh') ?? 'assets/bunny.off';
    await loadMesh(await fetchBytes(url), url.split('/').pop() ?? url);
  } catch (e) {
    notice(`The demo could not start: ${describeError(e)}`, 'error');
    statusEl.dataset['ready'] = 'error';
    return;
  }
  requestAnimationFrame((t) => void frame(t));
}

void main();
