// Loading a mesh (a file, a sample, a URL) into a new deformer, and its drawn copy (three's
// loaders, bound by isovol/three). The new ones are built before the current ones go, so a file
// that fails to load leaves the mesh and its edits as they were.

import { Deformer } from 'isovol';
import { IsovolScene } from 'isovol/three';
import { BufferAttribute, BufferGeometry, Mesh } from 'three';
import { type Companions, drawnByLoaders, loadAsset } from './assets.js';
import { stopBounce } from './bounce.js';
import { len, sub } from './camera.js';
import { describeError, input, notice, noticeEl, params, setText } from './dom.js';
import { applyFalloff, applyPreserve, latticeOptionsFromForm } from './form.js';
import { onPresetKind } from './presets.js';
import { SAMPLES } from './samples.js';
import { snapshot, updateHistoryButtons } from './snapshots.js';
import { clearTake } from './take.js';
import { resetFrameBudget } from './frameBudget.js';
import { app } from './state.js';
import { bounds, frameAll, showDeformerView } from './view.js';
import { PLAIN } from './viewer.js';

/** A mesh file's bytes, or generated positions and triangles (the samples). */
type MeshSource = Uint8Array | { positions: Float64Array; indices: Uint32Array };

/**
 * The deformer drawn: the file as three's loaders read it (materials, textures) where they
 * can, else the deformer's own mesh. `note` says why a file is drawn plain.
 */
async function drawnView(d: Deformer, source: MeshSource, name: string, companions: Companions): Promise<{ view: IsovolScene; note: string }> {
  let note = '';
  if (source instanceof Uint8Array && drawnByLoaders(name)) {
    try {
      return { view: IsovolScene.bind(d, await loadAsset(source, name, companions)), note };
    } catch (e) {
      note = ` three.js could not draw ${name} as loaded (${describeError(e)}); it is drawn plain.`;
    }
  }
  const g = new BufferGeometry();
  g.setAttribute('position', new BufferAttribute(d.positions(), 3));
  g.setAttribute('normal', new BufferAttribute(d.normals(), 3));
  g.setIndex(new BufferAttribute(d.indices(), 1));
  const mesh = new Mesh(g, PLAIN);
  mesh.frustumCulled = false;
  const view = IsovolScene.bind(d, mesh, { tolerance: 0, normals: 'deformer' });
  g.dispose();
  return { view, note };
}

/** Replaces the mesh: a new deformer, lattice from the form, fresh history, the view framed. */
export async function loadMesh(bytes: MeshSource, name: string, companions: Companions = new Map()): Promise<void> {
  const t0 = performance.now();
  const backend = params.get('backend') === 'cpu' ? 'cpu' : 'auto';
  // Build the new deformer first: if the file is bad the current mesh and edits stay.
  // On WebGPU the deformer computes on the viewer's device, so frames go to the screen by a
  // GPU-side copy (see update.ts).
  const device = backend === 'auto' && app.viewer?.backend === 'webgpu' ? app.viewer.gpuDevice() : undefined;
  const next = await Deformer.create(bytes, {
    ...latticeOptionsFromForm(),
    backend,
    ...(bytes instanceof Uint8Array ? { name } : {}),
    ...(device !== undefined ? { device } : {}),
  });
  let drawn: { view: IsovolScene; note: string };
  try {
    drawn = await drawnView(next, bytes, name, companions);
  } catch (e) {
    next.dispose();
    throw e;
  }
  for (const m of drawn.view.meshes) m.frustumCulled = false; // frames kept on the GPU move them past their CPU bounds
  stopBounce();
  await app.quiesce();
  const old = app.deformer;
  const oldView = app.view;
  app.deformer = next;
  app.view = drawn.view;
  oldView?.dispose();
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
  app.dragMarker = null;
  showDeformerView();
  frameAll();
  setText('mesh-name', name);
  // A file that splits vertices at UV seams or hard edges is welded into one surface; say so.
  const stored = next.storedVertexCount;
  const welded = stored === v.vertices ? '' : ` (${stored.toLocaleString()} stored, welded at seams)`;
  setText('counts', `${v.vertices.toLocaleString()} vertices${welded} · ${v.faces.toLocaleString()} faces · ${v.shells} shell${v.shells === 1 ? '' : 's'}`);
  // Each object its own volume: only a choice when there are several; a new mesh starts on total.
  const eachBox = input('volume-each');
  eachBox.disabled = next.objectCount < 2;
  eachBox.checked = false;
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
    notice(`${onCpu ? 'No WebGPU adapter here: the volume pipeline runs on the CPU (wasm, f64).' : ''}${drawn.note}`.trim(), drawn.note !== '' ? 'warn' : undefined);
    noticeEl.title = onCpu ? next.backendReason : '';
  }
  applyPreserve();
  applyFalloff();
  onPresetKind(); // the slider starts at the neutral amount for the new lattice
  app.history.reset(snapshot());
  clearTake();
  resetFrameBudget();
  updateHistoryButtons();
  setText('load-ms', `${(performance.now() - t0).toFixed(0)} ms to load`);
  app.dirty = true;
  app.redraw = true;
}

export async function fetchBytes(url: string): Promise<Uint8Array> {
  const res = await fetch(url);
  if (!res.ok) throw new Error(`${url}: HTTP ${res.status}`);
  return new Uint8Array(await res.arrayBuffer());
}

/** Loads what `produce` makes; on failure says so and keeps the current mesh and edits. */
async function loadFrom(label: string, name: string, produce: () => Promise<MeshSource> | MeshSource, companions: Companions = new Map()): Promise<void> {
  try {
    notice(`Loading ${label}…`);
    await loadMesh(await produce(), name, companions);
  } catch (e) {
    notice(`Could not load ${label}: ${describeError(e)}. The current mesh is unchanged.`, 'error');
  } finally {
    app.loadsDone++;
  }
}

/** The file to deform among those picked or dropped together (the others are what it refers to). */
export function meshFile(files: File[]): File | undefined {
  return files.find((f) => /\.(glb|gltf|obj|stl|ply|off)$/i.test(f.name)) ?? files[0];
}

/** A file picked or dropped, with the files picked or dropped beside it (.bin, .mtl, textures). */
export async function loadFile(file: File, beside: File[] = []): Promise<void> {
  const companions: Companions = new Map();
  for (const f of beside) if (f !== file) companions.set(f.name, new Uint8Array(await f.arrayBuffer()));
  return loadFrom(file.name, file.name, async () => new Uint8Array(await file.arrayBuffer()), companions);
}

/** A *Sample…* entry: the bunny again, or one generated on the page. */
export function loadSample(key: string): Promise<void> {
  if (key === 'bunny') return loadFrom('bunny.off', 'bunny.off', () => fetchBytes('assets/bunny.off'));
  const sample = SAMPLES[key];
  if (sample === undefined) return loadFrom(key, key, () => Promise.reject(new Error(`no sample \`${key}\``)));
  return loadFrom(sample.label, key, () => sample.make());
}
