// The isovol demo page: upload a mesh, deform it with a lattice gizmo, keep its volume.
// Volume math: the `isovol` npm package (WebGPU compute or the f64 CPU corrector in wasm).
// Drawing: `isovol-viewer` (wgpu on WebGPU, or on WebGL2 where WebGPU is missing).

import { Deformer, init, type MeshFormat, type Report } from 'isovol';
import initViewer from 'isovol-viewer';
import { type V3, len, sub } from './camera.js';
import { SAMPLES } from './samples.js';
import { node } from './overlay.js';
import { startBounce, stopBounce } from './bounce.js';
import { $, viewport, noticeEl, statusEl, fileInput, latticeInput, input, select, params, setText, notice, describeError } from './dom.js';
import { latticeOptionsFromForm, applyPreserve, applyFalloff, syncLatticeForm } from './form.js';
import { onKey } from './keys.js';
import { selectionCenter, widgetLength } from './picking.js';
import { onPresetInput, onPresetChange, onPresetKind } from './presets.js';
import { snapshot, commit, restore, reapplyPins, updateHistoryButtons } from './snapshots.js';
import { app } from './state.js';
import { frame } from './update.js';
import { openViewer, resizeCanvas, frameAll, bounds } from './view.js';

// ---------------------------------------------------------------------------------------------
// Loading

type MeshSource = Uint8Array | { positions: Float64Array; indices: Uint32Array };

async function loadMesh(bytes: MeshSource, name: string): Promise<void> {
  const t0 = performance.now();
  const backend = params.get('backend') === 'cpu' ? 'cpu' : 'auto';
  // Build the new deformer first: if the file is bad the current mesh and edits stay.
  const next = await Deformer.create(bytes, { ...latticeOptionsFromForm(), backend, ...(bytes instanceof Uint8Array ? { name } : {}) });
  stopBounce();
  await app.quiesce();
  const old = app.deformer;
  app.deformer = next;
  old?.dispose();
  app.meshName = name.replace(/\.[^.]*$/, '') || 'mesh';
  const v = next.validation;
  app.closed = v.closed;
  app.rest = next.positions();
  app.shown = app.rest;
  app.indices = next.indices();
  const restBounds = bounds(app.rest);
  app.restDiagonal = len(sub(restBounds.max, restBounds.min));
  app.pins = [];
  app.selection.clear();
  app.dragMarker = null;
  app.viewer?.setMesh(app.rest, next.normals(), app.indices);
  frameAll();
  setText('mesh-name', name);
  setText('counts', `${v.vertices.toLocaleString()} vertices · ${v.faces.toLocaleString()} faces · ${v.shells} shell${v.shells === 1 ? '' : 's'}`);
  const preserveBox = input('preserve');
  preserveBox.disabled = !app.closed;
  if (!app.closed) {
    preserveBox.checked = false;
    const why: string[] = [];
    if (v.boundaryEdges > 0) why.push(`${v.boundaryEdges} boundary edges (open)`);
    if (v.nonManifoldEdges > 0) why.push(`${v.nonManifoldEdges} non-manifold edges`);
    if (v.inconsistentEdges > 0) why.push(`${v.inconsistentEdges} inconsistently oriented edges`);
    if (v.faces === 0) why.push('no faces (a point cloud)');
    notice(
      `${name} is not a closed, consistently oriented surface: ${why.join(', ') || 'see validation'}. ` +
        'It encloses no well-defined volume, so volume preservation is off; plain FFD still works.',
      'warn',
    );
  } else {
    preserveBox.checked = true;
    const onCpu = next.backend === 'cpu' && backend === 'auto';
    notice(onCpu ? 'No WebGPU adapter here: the volume pipeline runs on the CPU (wasm, f64).' : '');
    noticeEl.title = onCpu ? next.backendReason : '';
  }
  applyPreserve();
  applyFalloff();
  onPresetKind(); // the slider starts at the neutral amount for the new lattice
  app.history.reset(snapshot());
  updateHistoryButtons();
  setText('load-ms', `${(performance.now() - t0).toFixed(0)} ms to load`);
  app.dirty = true;
  app.redraw = true;
}

async function fetchBytes(url: string): Promise<Uint8Array> {
  const res = await fetch(url);
  if (!res.ok) throw new Error(`${url}: HTTP ${res.status}`);
  return new Uint8Array(await res.arrayBuffer());
}

/** Loads what `produce` makes; on failure says so and keeps the current mesh and edits. */
async function loadFrom(label: string, name: string, produce: () => Promise<MeshSource> | MeshSource): Promise<void> {
  try {
    notice(`Loading ${label}…`);
    await loadMesh(await produce(), name);
  } catch (e) {
    notice(`Could not load ${label}: ${describeError(e)}. The current mesh is unchanged.`, 'error');
  } finally {
    app.loadsDone++;
  }
}

function loadFile(file: File): Promise<void> {
  return loadFrom(file.name, file.name, async () => new Uint8Array(await file.arrayBuffer()));
}

function loadSample(key: string): Promise<void> {
  if (key === 'bunny') return loadFrom('bunny.off', 'bunny.off', () => fetchBytes('assets/bunny.off'));
  const sample = SAMPLES[key];
  if (sample === undefined) return loadFrom(key, key, () => Promise.reject(new Error(`no sample \`${key}\``)));
  return loadFrom(sample.label, key, () => sample.make());
}

// ---------------------------------------------------------------------------------------------
// Output

function download(bytes: Uint8Array | string, name: string, type: string): void {
  const blob = new Blob([bytes as BlobPart], { type });
  const a = document.createElement('a');
  a.href = URL.createObjectURL(blob);
  a.download = name;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 10_000);
}

async function exportMesh(format: MeshFormat): Promise<void> {
  if (app.deformer === null) return;
  await app.whenIdle();
  try {
    download(app.deformer.export(format), `${app.meshName}-deformed.${format}`, 'application/octet-stream');
  } catch (e) {
    notice(`Export failed: ${describeError(e)}`, 'error');
  }
}

async function loadLatticeFile(file: File): Promise<void> {
  if (app.deformer === null) return;
  try {
    const text = await file.text();
    stopBounce();
    await app.quiesce();
    app.deformer.lattice.load(text);
    app.selection.clear();
    app.pins = [];
    reapplyPins();
    syncLatticeForm();
    commit();
    app.dirty = true;
    notice(`Loaded lattice ${file.name}.`);
  } catch (e) {
    notice(`Could not load lattice ${file.name}: ${describeError(e)}. The current lattice is unchanged.`, 'error');
  }
}

// ---------------------------------------------------------------------------------------------
// Wiring

function wire(): void {
  window.addEventListener('resize', resizeCanvas);
  window.addEventListener('keydown', onKey);
  fileInput.addEventListener('change', () => {
    const f = fileInput.files?.[0];
    if (f !== undefined) void loadFile(f);
    fileInput.value = '';
  });
  latticeInput.addEventListener('change', () => {
    const f = latticeInput.files?.[0];
    if (f !== undefined) void loadLatticeFile(f);
    latticeInput.value = '';
  });
  viewport.addEventListener('dragover', (e) => {
    e.preventDefault();
    viewport.classList.add('dropping');
  });
  viewport.addEventListener('dragleave', () => viewport.classList.remove('dropping'));
  viewport.addEventListener('drop', (e) => {
    e.preventDefault();
    viewport.classList.remove('dropping');
    const f = e.dataTransfer?.files[0];
    if (f === undefined) return;
    if (f.name.endsWith('.lattice.json')) void loadLatticeFile(f);
    else void loadFile(f);
  });
  for (const id of ['preserve', 'axis-x', 'axis-y', 'axis-z']) input(id).addEventListener('change', () => {
    applyPreserve();
    commit();
  });
  input('falloff').addEventListener('input', applyFalloff);
  input('falloff').addEventListener('change', commit);
  input('show-lattice').addEventListener('change', () => (app.redraw = true));
  select('mode').addEventListener('change', () => {
    app.selection.clear();
    app.redraw = true;
  });
  $('box-mode').addEventListener('click', () => {
    app.boxMode = !app.boxMode;
    $('box-mode').classList.toggle('on', app.boxMode);
  });
  $('undo').addEventListener('click', () => void restore(app.history.undo()));
  $('redo').addEventListener('click', () => void restore(app.history.redo()));
  $('reset').addEventListener('click', () => {
    if (app.deformer === null) return;
    stopBounce();
    app.deformer.lattice.reset();
    app.pins = [];
    commit();
    app.dirty = true;
  });
  $('apply-lattice').addEventListener('click', async () => {
    if (app.deformer === null) return;
    stopBounce();
    await app.quiesce();
    try {
      app.deformer.lattice.configure(latticeOptionsFromForm());
      app.selection.clear();
      app.pins = [];
      applyFalloff();
      commit();
      app.dirty = true;
      notice('');
    } catch (e) {
      notice(`Lattice not changed: ${describeError(e)}`, 'error');
    }
  });
  select('preset').addEventListener('change', onPresetKind);
  input('preset-amount').addEventListener('input', onPresetInput);
  input('preset-amount').addEventListener('change', onPresetChange);
  $('bounce').addEventListener('click', () => (app.bouncing ? stopBounce() : startBounce()));
  for (const a of ['x', 'y', 'z']) {
    input(`num-${a}`).addEventListener('change', () => {
      const c = selectionCenter();
      if (c === null || app.deformer === null) return;
      const v = Number(input(`num-${a}`).value);
      if (!Number.isFinite(v)) return;
      const delta: V3 = [0, 0, 0];
      delta['xyz'.indexOf(a)] = v - (c['xyz'.indexOf(a)] as number);
      app.deformer.lattice.move(delta, Uint32Array.from(app.selection));
      commit();
      app.dirty = true;
    });
  }
  for (const f of ['glb', 'obj', 'stl', 'ply'] as const) $(`export-${f}`).addEventListener('click', () => void exportMesh(f));
  $('export-lattice').addEventListener('click', () => {
    if (app.deformer !== null) download(app.deformer.lattice.userJSON(), `${app.meshName}.lattice.json`, 'application/json');
  });
  $('load-lattice').addEventListener('click', () => latticeInput.click());
  $('open').addEventListener('click', () => fileInput.click());
  select('sample').addEventListener('change', () => {
    const key = select('sample').value;
    select('sample').value = '';
    if (key !== '') void loadSample(key);
  });
  onPresetKind();
}

/** Hooks for the end-to-end tests (and the console): read-outs and geometry in numbers. */
const testHooks = {
  whenIdle: (): Promise<void> => app.whenIdle(),
  report: (): Report | null => app.deformer?.report ?? null,
  backend: (): string => app.deformer?.backend ?? '',
  renderer: (): string => app.viewer?.backend ?? '',
  nodeCount: (): number => app.deformer?.lattice.nodeCount ?? 0,
  /** CSS-pixel position of lattice node `n` relative to the page. */
  nodeOnPage: (n: number): [number, number] => {
    const r = app.canvas.getBoundingClientRect();
    const p = app.camera.project(node(app.deformer!.lattice.points(), n));
    return [p[0] + r.left, p[1] + r.top];
  },
  /** CSS-pixel position of the move widget's arrow tip along `axis` (null without a selection). */
  widgetTipOnPage: (axis: number): [number, number] | null => {
    const c = selectionCenter();
    if (c === null) return null;
    const tip: V3 = [...c];
    tip[axis] = (tip[axis] as number) + widgetLength(c);
    const r = app.canvas.getBoundingClientRect();
    const p = app.camera.project(tip);
    return [p[0] + r.left, p[1] + r.top];
  },
  pinCount: (): number => app.pins.length,
  loadsDone: (): number => app.loadsDone,
  diagonal: (): number => app.restDiagonal,
  latticePoints: (): number[] => Array.from(app.deformer?.lattice.points() ?? []),
  selection: (): number[] => [...app.selection],
  folds: (): number => app.foldCount,
  notice: (): string => noticeEl.textContent ?? '',
  counts: (): [number, number] => [app.deformer?.vertexCount ?? 0, app.deformer?.faceCount ?? 0],
  /**
   * Times `frames` squash-and-stretch frames, one at a time: from the lattice change to the
   * drawn frame (update + upload + fold check + draw), with the page's per-stage times.
   */
  async bounceTimes(frames: number): Promise<Array<{ total: number; update: number; upload: number; jacobian: number; render: number }>> {
    stopBounce();
    await app.whenIdle();
    const d = app.deformer;
    if (d === null) return [];
    const base = d.lattice.points();
    const out: Array<{ total: number; update: number; upload: number; jacobian: number; render: number }> = [];
    for (let i = 0; i < frames && d === app.deformer; i++) {
      d.lattice.setPoints(base);
      d.lattice.preset('squash', 'y', 1 - 0.3 * Math.abs(Math.sin((Math.PI * (i + 1)) / 6)));
      app.lastFoldCheck = 0;
      app.dirty = true;
      const t0 = performance.now();
      await app.whenIdle();
      out.push({ total: performance.now() - t0, ...app.timing });
    }
    if (d === app.deformer) d.lattice.setPoints(base);
    app.dirty = true;
    await app.whenIdle();
    return out;
  },
};
// The hooks exist only on a page opened for tests (`?test`), not on the page users get.
if (params.has('test')) {
  (window as unknown as { isovolDemo: typeof testHooks }).isovolDemo = testHooks;
}

async function main(): Promise<void> {
  wire();
  try {
    await Promise.all([init(), initViewer()]);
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
