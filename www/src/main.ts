// The isovol demo page: upload a mesh, deform it with a lattice gizmo, keep its volume.
// Volume math: the `isovol` npm package (WebGPU compute or the f64 CPU corrector in wasm).
// Drawing: `isovol-viewer` (wgpu on WebGPU, or on WebGL2 where WebGPU is missing).

import { Deformer, IsovolError, gpuSupported, init, type MeshFormat, type PresetName, type Report } from 'isovol';
import initViewer, { WasmViewer } from 'isovol-viewer';
import { OrbitCamera, type Ray, type V3, add, len, rayLine, rayPlane, raycastMesh, scale, sub } from './camera.js';
import { History } from './history.js';
import { SAMPLES } from './samples.js';
import { COLORS, Lines, Points, handleSize, latticeEdges, moveWidget, node } from './overlay.js';

// ---------------------------------------------------------------------------------------------
// DOM

const $ = <T extends HTMLElement>(id: string): T => {
  const e = document.getElementById(id);
  if (e === null) throw new Error(`page is missing #${id}`);
  return e as T;
};
const viewport = $<HTMLDivElement>('viewport');
const boxEl = $<HTMLDivElement>('box');
const noticeEl = $<HTMLDivElement>('notice');
const statusEl = $<HTMLDivElement>('status');
const fileInput = $<HTMLInputElement>('file');
const latticeInput = $<HTMLInputElement>('lattice-file');
const input = (id: string): HTMLInputElement => $<HTMLInputElement>(id);
const select = (id: string): HTMLSelectElement => $<HTMLSelectElement>(id);

function setText(id: string, text: string): void {
  $(id).textContent = text;
}

function notice(text: string, kind: 'info' | 'warn' | 'error' = 'info'): void {
  noticeEl.textContent = text;
  noticeEl.className = text === '' ? '' : `show ${kind}`;
}

function describeError(e: unknown): string {
  if (e instanceof IsovolError) return `${e.code}: ${e.message}`;
  return e instanceof Error ? e.message : String(e);
}

// ---------------------------------------------------------------------------------------------
// State

/** A pinned rest-surface point and the rest vertex nearest to it (where its marker is drawn). */
interface Pin {
  source: V3;
  vertex: number;
}

interface Snapshot {
  lattice: string;
  pins: Pin[];
  /** Preservation checkbox and axes, e.g. `on:xz`; falloff slider value. */
  preserve: string;
  falloff: string;
}

const params = new URLSearchParams(location.search);
const camera = new OrbitCamera();
let canvas: HTMLCanvasElement = $<HTMLCanvasElement>('canvas');
let viewer: WasmViewer | null = null;
let deformer: Deformer | null = null;
let meshName = 'bunny';
let rest: Float32Array = new Float32Array(0); // rest positions (drag and pin sources are rest-surface points)
let shown: Float32Array = new Float32Array(0); // positions on screen (ray casts)
let indices: Uint32Array = new Uint32Array(0);
let closed = true;
let restDiagonal = 1; // bounding-box diagonal of the rest mesh (falloff radius and residual units)
let selection = new Set<number>();
let hovered = -1;
let axisLock = -1; // -1 free, 0/1/2: x/y/z
let pins: Pin[] = [];
let dragMarker: V3 | null = null;
let history = new History<Snapshot>({ lattice: '', pins: [], preserve: '', falloff: '' });
let dirty = true; // lattice or settings changed: run an update
let redraw = true; // camera or overlay changed: draw
let updating = false;
let lastReport: Report | null = null;
let foldCount = 0;
let lastFoldCheck = 0;
let bouncing = false;
let bounceBase: Float64Array = new Float64Array(0);
let bounceT0 = 0;
const frameTimes: number[] = [];

/** Timings of the page's own work, per frame (ms). */
const timing = { update: 0, upload: 0, jacobian: 0, render: 0 };

// ---------------------------------------------------------------------------------------------
// Viewer (renderer)

async function openViewer(): Promise<WasmViewer> {
  const wanted = params.get('render') ?? (params.get('backend') === 'cpu' ? 'webgl2' : 'auto');
  const order = wanted === 'webgl2' ? ['webgl2'] : wanted === 'webgpu' ? ['webgpu'] : (await gpuSupported()) ? ['webgpu', 'webgl2'] : ['webgl2'];
  let last: unknown = null;
  for (const backend of order) {
    // A canvas that had one kind of context cannot get another: start each try on a fresh one.
    const fresh = canvas.cloneNode(false) as HTMLCanvasElement;
    canvas.replaceWith(fresh);
    canvas = fresh;
    resizeCanvas();
    try {
      const opened = await WasmViewer.create(canvas, backend);
      attachPointer();
      return opened;
    } catch (e) {
      last = e;
    }
  }
  throw new Error(`no renderer: ${describeError(last)}`);
}

function resizeCanvas(): void {
  const rect = viewport.getBoundingClientRect();
  const dpr = Math.min(window.devicePixelRatio || 1, 2);
  camera.width = Math.max(rect.width, 1);
  camera.height = Math.max(rect.height, 1);
  canvas.width = Math.max(1, Math.round(rect.width * dpr));
  canvas.height = Math.max(1, Math.round(rect.height * dpr));
  viewer?.resize(canvas.width, canvas.height);
  redraw = true;
}

// ---------------------------------------------------------------------------------------------
// Loading

function latticeOptionsFromForm(): { dims: [number, number, number]; basis: 'bspline' | 'bernstein'; degree?: number; knots: 'uniform' | 'clamped' } {
  const dims: [number, number, number] = [
    Number(input('dim-u').value),
    Number(input('dim-v').value),
    Number(input('dim-w').value),
  ];
  const basis = select('basis').value;
  const knots = select('knots').value === 'clamped' ? 'clamped' : 'uniform';
  if (basis === 'bernstein') return { dims, basis: 'bernstein', knots };
  return { dims, basis: 'bspline', degree: Number(basis.replace('bspline', '')), knots };
}

type MeshSource = Uint8Array | { positions: Float64Array; indices: Uint32Array };

async function loadMesh(bytes: MeshSource, name: string): Promise<void> {
  const t0 = performance.now();
  const backend = params.get('backend') === 'cpu' ? 'cpu' : 'auto';
  // Build the new deformer first: if the file is bad the current mesh and edits stay.
  const next = await Deformer.create(bytes, { ...latticeOptionsFromForm(), backend, ...(bytes instanceof Uint8Array ? { name } : {}) });
  stopBounce();
  await quiesce();
  const old = deformer;
  deformer = next;
  old?.dispose();
  meshName = name.replace(/\.[^.]*$/, '') || 'mesh';
  const v = next.validation;
  closed = v.closed;
  rest = next.positions();
  shown = rest;
  indices = next.indices();
  const restBounds = bounds(rest);
  restDiagonal = len(sub(restBounds.max, restBounds.min));
  pins = [];
  selection.clear();
  dragMarker = null;
  viewer?.setMesh(rest, next.normals(), indices);
  frameAll();
  setText('mesh-name', name);
  setText('counts', `${v.vertices.toLocaleString()} vertices · ${v.faces.toLocaleString()} faces · ${v.shells} shell${v.shells === 1 ? '' : 's'}`);
  const preserveBox = input('preserve');
  preserveBox.disabled = !closed;
  if (!closed) {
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
  history.reset(snapshot());
  updateHistoryButtons();
  setText('load-ms', `${(performance.now() - t0).toFixed(0)} ms to load`);
  dirty = true;
  redraw = true;
}

/** Frames the mesh and its lattice (the handles must be reachable). */
function frameAll(): void {
  const a = bounds(shown);
  const b = deformer !== null ? bounds(deformer.lattice.points()) : a;
  const min: V3 = [0, 0, 0];
  const max: V3 = [0, 0, 0];
  for (let i = 0; i < 3; i++) {
    // The lattice of a uniform B-spline reaches well past the mesh: meet halfway.
    min[i] = Math.min(a.min[i] as number, 0.5 * ((a.min[i] as number) + (b.min[i] as number)));
    max[i] = Math.max(a.max[i] as number, 0.5 * ((a.max[i] as number) + (b.max[i] as number)));
  }
  camera.frame(min, max);
}

function bounds(p: ArrayLike<number>): { min: V3; max: V3 } {
  const min: V3 = [Infinity, Infinity, Infinity];
  const max: V3 = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < p.length; i += 3) {
    for (let a = 0; a < 3; a++) {
      const x = p[i + a] as number;
      if (x < min[a]!) min[a] = x;
      if (x > max[a]!) max[a] = x;
    }
  }
  if (!Number.isFinite(min[0])) return { min: [-1, -1, -1], max: [1, 1, 1] };
  return { min, max };
}

/** Finished loads, successful or not (tests wait on it). */
let loadsDone = 0;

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
    loadsDone++;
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
// Edits, history

function preserveState(): string {
  return `${input('preserve').checked ? 'on' : 'off'}:${['x', 'y', 'z'].filter((a) => input(`axis-${a}`).checked).join('')}`;
}

function snapshot(): Snapshot {
  return {
    lattice: deformer?.lattice.userJSON() ?? '',
    pins: pins.map((p) => ({ source: [...p.source] as V3, vertex: p.vertex })),
    preserve: preserveState(),
    falloff: input('falloff').value,
  };
}

function commit(): void {
  if (deformer === null) return;
  history.commit(
    snapshot(),
    (a, b) => a.lattice === b.lattice && a.preserve === b.preserve && a.falloff === b.falloff && JSON.stringify(a.pins) === JSON.stringify(b.pins),
  );
  updateHistoryButtons();
}

/** Waits out the update in flight: structural changes (load, configure, a new mesh) need it. */
async function quiesce(): Promise<void> {
  while (updating) await new Promise((r) => setTimeout(r, 2));
}

async function restore(s: Snapshot | null): Promise<void> {
  if (s === null || deformer === null) return;
  stopBounce();
  await quiesce();
  const before = deformer.lattice.dims.join('x');
  deformer.lattice.load(s.lattice);
  if (deformer.lattice.dims.join('x') !== before) selection.clear();
  pins = s.pins.map((p) => ({ source: [...p.source] as V3, vertex: p.vertex }));
  reapplyPins();
  const [on, axes] = s.preserve.split(':') as [string, string];
  input('preserve').checked = on === 'on' && closed;
  for (const a of ['x', 'y', 'z']) input(`axis-${a}`).checked = axes.includes(a);
  applyPreserve();
  input('falloff').value = s.falloff;
  applyFalloff();
  syncLatticeForm();
  dirty = true;
  updateHistoryButtons();
}

function reapplyPins(): void {
  if (deformer === null) return;
  deformer.clearDrags();
  // Pins are kept where the current output shows them; after an undo the output is the one of
  // the restored lattice, so re-pin from their rest points' targets recorded at pin time.
  for (const p of pins) deformer.pin(p.source);
}

function updateHistoryButtons(): void {
  $<HTMLButtonElement>('undo').disabled = !history.canUndo;
  $<HTMLButtonElement>('redo').disabled = !history.canRedo;
}

function applyPreserve(): void {
  if (deformer === null) return;
  const on = input('preserve').checked && closed;
  const axes = ['x', 'y', 'z'].filter((a) => input(`axis-${a}`).checked).join('');
  try {
    deformer.preserve = (on && axes !== '' ? axes : 'none') as never;
  } catch (e) {
    notice(describeError(e), 'error');
  }
  dirty = true;
}


let falloffCenter: V3 | null = null;
function applyFalloff(): void {
  if (deformer === null) return;
  const r = Number(input('falloff').value);
  setText('falloff-value', r > 0 ? `${r.toFixed(2)} × diagonal` : 'off (global)');
  if (r > 0) {
    const c = falloffCenter ?? selectionCenter() ?? camera.target;
    deformer.weights({ falloff: { center: c, radius: r * restDiagonal } });
  } else {
    deformer.weights({});
  }
  dirty = true;
}

function selectionCenter(): V3 | null {
  if (deformer === null || selection.size === 0) return null;
  const pts = deformer.lattice.points();
  let c: V3 = [0, 0, 0];
  for (const n of selection) c = add(c, node(pts, n));
  return scale(c, 1 / selection.size);
}

function syncNumeric(): void {
  const c = selectionCenter();
  for (const [a, id] of ['x', 'y', 'z'].entries()) {
    const el = input(`num-${id}`);
    el.disabled = c === null;
    if (document.activeElement !== el) el.value = c === null ? '' : (c[a] as number).toPrecision(6);
  }
  setText('selection', selection.size === 0 ? 'no control points selected' : `${selection.size} control point${selection.size === 1 ? '' : 's'} selected`);
}

function syncLatticeForm(): void {
  if (deformer === null) return;
  const [u, v, w] = deformer.lattice.dims;
  input('dim-u').value = String(u);
  input('dim-v').value = String(v);
  input('dim-w').value = String(w);
}

// ---------------------------------------------------------------------------------------------
// Pointer: orbit / pan / zoom, select, box-select, drag handles, drag the surface

type Gesture =
  | { kind: 'orbit' | 'pan'; x: number; y: number; moved: boolean }
  | { kind: 'box'; x0: number; y0: number; x: number; y: number; add: boolean }
  | { kind: 'nodes'; start: Float64Array; center: V3; plane: V3; hit0: V3 | null; t0: number | null; axis: number; moved: boolean }
  | { kind: 'surface'; index: number; source: V3; hit: V3; plane: V3; moved: boolean };

let gesture: Gesture | null = null;
let boxMode = false;

function local(e: PointerEvent | WheelEvent | MouseEvent): [number, number] {
  const r = canvas.getBoundingClientRect();
  return [e.clientX - r.left, e.clientY - r.top];
}

function pickNode(x: number, y: number): number {
  if (deformer === null || !input('show-lattice').checked) return -1;
  const pts = deformer.lattice.points();
  const vp = camera.viewProj();
  const radius = handleSize(deformer.lattice.nodeCount) / 2 + 3;
  let best = -1;
  let bestDepth = Infinity;
  for (let n = 0; n < pts.length / 3; n++) {
    const [px, py, w] = camera.project(node(pts, n), vp);
    if (w <= 0) continue;
    const d = Math.hypot(px - x, py - y);
    // The nearest to the eye among those under the cursor.
    if (d <= radius && w < bestDepth) {
      best = n;
      bestDepth = w;
    }
  }
  return best;
}

function widgetLength(center: V3): number {
  // A constant ~90 px on screen.
  const w = camera.project(center)[2];
  return (90 * 2 * Math.tan(camera.fovY / 2) * Math.max(w, 1e-9)) / camera.height;
}

function pickWidgetAxis(x: number, y: number): number {
  const c = selectionCenter();
  if (c === null) return -1;
  const l = widgetLength(c);
  const [cx, cy] = camera.project(c);
  for (let a = 0; a < 3; a++) {
    const tip: V3 = [...c];
    tip[a] = (tip[a] as number) + l;
    const [tx, ty] = camera.project(tip);
    // Distance to the projected segment.
    const dx = tx - cx, dy = ty - cy;
    const L2 = dx * dx + dy * dy;
    const t = L2 > 0 ? Math.max(0, Math.min(1, ((x - cx) * dx + (y - cy) * dy) / L2)) : 0;
    if (Math.hypot(cx + t * dx - x, cy + t * dy - y) < 7 && t > 0.15) return a;
  }
  return -1;
}

function hitSurface(ray: Ray): { point: V3; source: V3 } | null {
  const hit = raycastMesh(ray, shown, indices);
  if (hit === null) return null;
  const point = add(ray.origin, scale(ray.dir, hit.t));
  const w = [1 - hit.u - hit.v, hit.u, hit.v];
  let source: V3 = [0, 0, 0];
  for (let k = 0; k < 3; k++) {
    const i = (indices[3 * hit.face + k] as number) * 3;
    source = add(source, scale([rest[i] as number, rest[i + 1] as number, rest[i + 2] as number], w[k] as number));
  }
  return { point, source };
}

function onPointerDown(e: PointerEvent): void {
  if (deformer === null) return;
  canvas.setPointerCapture(e.pointerId);
  const [x, y] = local(e);
  stopBounce();
  if (e.button === 2 || e.button === 1 || (e.button === 0 && e.shiftKey && !e.ctrlKey && pickNode(x, y) < 0 && !surfaceMode())) {
    gesture = { kind: 'pan', x, y, moved: false };
    return;
  }
  if (e.button !== 0) return;
  if (e.ctrlKey || e.metaKey || boxMode) {
    gesture = { kind: 'box', x0: x, y0: y, x, y, add: e.shiftKey };
    return;
  }
  const ray = camera.ray(x, y);
  if (surfaceMode()) {
    const hit = hitSurface(ray);
    if (hit === null) {
      gesture = { kind: 'orbit', x, y, moved: false };
      return;
    }
    if (e.shiftKey) {
      pins.push({ source: hit.source, vertex: nearestRestVertex(hit.source) });
      deformer.pin(hit.source);
      commit();
      dirty = true;
      return;
    }
    falloffCenter = hit.point;
    applyFalloff();
    const index = deformer.drag(hit.source, hit.point);
    dragMarker = hit.point;
    gesture = { kind: 'surface', index, source: hit.source, hit: hit.point, plane: camera.back(), moved: false };
    return;
  }
  let axis = pickWidgetAxis(x, y);
  const n = axis >= 0 ? -1 : pickNode(x, y);
  if (axis < 0 && n < 0) {
    gesture = { kind: 'orbit', x, y, moved: false };
    return;
  }
  if (n >= 0) {
    if (e.shiftKey) {
      if (selection.has(n)) selection.delete(n);
      else selection.add(n);
    } else if (!selection.has(n)) {
      selection = new Set([n]);
    }
    axis = axisLock;
  }
  if (selection.size === 0) return;
  const center = selectionCenter() as V3;
  falloffCenter = center;
  applyFalloff();
  const plane = camera.back();
  gesture = {
    kind: 'nodes',
    start: deformer.lattice.points(),
    center,
    plane,
    hit0: rayPlane(ray, center, plane),
    t0: axis >= 0 ? rayLine(ray, center, unit(axis)) : null,
    axis,
    moved: false,
  };
  syncNumeric();
  redraw = true;
}

function unit(a: number): V3 {
  const u: V3 = [0, 0, 0];
  u[a] = 1;
  return u;
}

function onPointerMove(e: PointerEvent): void {
  const [x, y] = local(e);
  if (gesture === null) {
    const h = surfaceMode() ? -1 : pickNode(x, y);
    if (h !== hovered) {
      hovered = h;
      redraw = true;
    }
    return;
  }
  if (deformer === null) return;
  const g = gesture;
  switch (g.kind) {
    case 'orbit':
    case 'pan': {
      if (g.kind === 'orbit') camera.orbit(x - g.x, y - g.y);
      else camera.pan(x - g.x, y - g.y);
      g.x = x;
      g.y = y;
      g.moved = true;
      redraw = true;
      break;
    }
    case 'box': {
      g.x = x;
      g.y = y;
      const [l, t] = [Math.min(g.x0, x), Math.min(g.y0, y)];
      Object.assign(boxEl.style, { display: 'block', left: `${l}px`, top: `${t}px`, width: `${Math.abs(x - g.x0)}px`, height: `${Math.abs(y - g.y0)}px` });
      break;
    }
    case 'nodes': {
      const ray = camera.ray(x, y);
      let delta: V3 | null = null;
      if (g.axis >= 0 && g.t0 !== null) {
        const t = rayLine(ray, g.center, unit(g.axis));
        if (t !== null) delta = scale(unit(g.axis), t - g.t0);
      } else if (g.hit0 !== null) {
        const p = rayPlane(ray, g.center, g.plane);
        if (p !== null) delta = sub(p, g.hit0);
      }
      if (delta === null) break;
      const pts = g.start.slice();
      for (const n of selection) {
        for (let a = 0; a < 3; a++) pts[3 * n + a] = (pts[3 * n + a] as number) + (delta[a] as number);
      }
      deformer.lattice.setPoints(pts);
      g.moved = true;
      dirty = true;
      break;
    }
    case 'surface': {
      const p = rayPlane(camera.ray(x, y), g.hit, g.plane);
      if (p === null) break;
      let target = p;
      if (axisLock >= 0) target = add(g.hit, scale(unit(axisLock), (p[axisLock] as number) - (g.hit[axisLock] as number)));
      deformer.setDragTarget(g.index, target);
      dragMarker = target;
      g.moved = true;
      dirty = true;
      break;
    }
  }
}

function onPointerUp(e: PointerEvent): void {
  const g = gesture;
  gesture = null;
  if (g === null || deformer === null) return;
  const [x, y] = local(e);
  if (g.kind === 'orbit' && !g.moved && !e.shiftKey) {
    if (selection.size > 0) {
      selection.clear();
      redraw = true;
    }
  } else if (g.kind === 'box') {
    boxEl.style.display = 'none';
    const [l, r] = [Math.min(g.x0, x), Math.max(g.x0, x)];
    const [t, b] = [Math.min(g.y0, y), Math.max(g.y0, y)];
    if (!g.add) selection.clear();
    const pts = deformer.lattice.points();
    const vp = camera.viewProj();
    for (let n = 0; n < pts.length / 3; n++) {
      const [px, py, w] = camera.project(node(pts, n), vp);
      if (w > 0 && px >= l && px <= r && py >= t && py <= b) selection.add(n);
    }
    boxMode = false;
    $('box-mode').classList.remove('on');
    redraw = true;
  } else if (g.kind === 'nodes' && g.moved) {
    commit();
  } else if (g.kind === 'surface') {
    void finishSurfaceDrag(g.moved);
  }
  syncNumeric();
}

/** A surface drag becomes a lattice edit: the corrected lattice that met it is kept. */
async function finishSurfaceDrag(moved: boolean): Promise<void> {
  if (deformer === null) return;
  await whenIdle();
  if (moved) deformer.lattice.setPoints(deformer.lattice.correctedPoints());
  dragMarker = null;
  reapplyPins();
  commit();
  dirty = true;
}

function surfaceMode(): boolean {
  return select('mode').value === 'surface';
}

function onWheel(e: WheelEvent): void {
  e.preventDefault();
  camera.zoom(e.deltaY * (e.deltaMode === 1 ? 30 : 1));
  redraw = true;
}

function attachPointer(): void {
  canvas.addEventListener('pointerdown', onPointerDown);
  canvas.addEventListener('pointermove', onPointerMove);
  canvas.addEventListener('pointerup', onPointerUp);
  canvas.addEventListener('pointercancel', onPointerUp);
  canvas.addEventListener('wheel', onWheel, { passive: false });
  canvas.addEventListener('contextmenu', (e) => e.preventDefault());
}

function onKey(e: KeyboardEvent): void {
  const target = e.target as HTMLElement | null;
  if (target !== null && (target.tagName === 'INPUT' || target.tagName === 'SELECT') && (target as HTMLInputElement).type !== 'checkbox' && (target as HTMLInputElement).type !== 'range') return;
  const k = e.key.toLowerCase();
  if ((e.ctrlKey || e.metaKey) && k === 'z') {
    e.preventDefault();
    void restore(e.shiftKey ? history.redo() : history.undo());
  } else if ((e.ctrlKey || e.metaKey) && k === 'y') {
    e.preventDefault();
    void restore(history.redo());
  } else if (k === 'x' || k === 'y' || k === 'z') {
    const a = 'xyz'.indexOf(k);
    axisLock = axisLock === a ? -1 : a;
    setText('axis-lock', axisLock < 0 ? 'free (view plane)' : `locked to ${k.toUpperCase()}`);
    redraw = true;
  } else if (k === 'escape') {
    axisLock = -1;
    setText('axis-lock', 'free (view plane)');
    selection.clear();
    syncNumeric();
    redraw = true;
  } else if (k === 'a' && (e.ctrlKey || e.metaKey) && deformer !== null) {
    e.preventDefault();
    selection = new Set(Array.from({ length: deformer.lattice.nodeCount }, (_, i) => i));
    syncNumeric();
    redraw = true;
  } else if (k === 'f') {
    frameAll();
    redraw = true;
  }
}

// ---------------------------------------------------------------------------------------------
// Presets and the bouncing animation

// Slider moves re-apply the preset to the points it started from (points only: a structural
// `load` would have to wait for the update in flight).
let presetBase: Float64Array | null = null;
function onPresetInput(): void {
  if (deformer === null) return;
  stopBounce();
  presetBase ??= deformer.lattice.points();
  const name = select('preset').value as PresetName;
  const amount = Number(input('preset-amount').value);
  setText('preset-value', presetLabel(name, amount));
  deformer.lattice.setPoints(presetBase);
  deformer.lattice.preset(name, select('preset-axis').value as 'x' | 'y' | 'z', amount);
  dirty = true;
}

function onPresetChange(): void {
  presetBase = null;
  commit();
}

const presetRanges: Record<PresetName, [number, number, number, number]> = {
  // min, max, step, neutral
  twist: [-180, 180, 1, 0],
  bend: [-120, 120, 1, 0],
  taper: [0.2, 2, 0.01, 1],
  squash: [0.3, 2.5, 0.01, 1],
};

function presetLabel(name: PresetName, amount: number): string {
  return name === 'twist' || name === 'bend' ? `${amount.toFixed(0)}°` : `× ${amount.toFixed(2)}`;
}

function onPresetKind(): void {
  const name = select('preset').value as PresetName;
  const [min, max, step, neutral] = presetRanges[name];
  const el = input('preset-amount');
  Object.assign(el, { min: String(min), max: String(max), step: String(step) });
  el.value = String(neutral);
  presetBase = null;
  setText('preset-value', presetLabel(name, neutral));
}

function startBounce(): void {
  if (deformer === null) return;
  bouncing = true;
  bounceBase = deformer.lattice.points();
  bounceT0 = performance.now();
  frameTimes.length = 0;
  $('bounce').classList.add('on');
}

function stopBounce(): void {
  if (!bouncing || deformer === null) return;
  bouncing = false;
  deformer.lattice.setPoints(bounceBase);
  $('bounce').classList.remove('on');
  dirty = true;
}

function bounceFrame(now: number): void {
  if (!bouncing || deformer === null) return;
  // Squash and stretch along y with a bounce's rhythm: |sin| keeps the contact phase short.
  const t = (now - bounceT0) / 1000;
  const s = 1 - 0.35 * Math.abs(Math.sin(Math.PI * 1.2 * t)) + 0.12;
  deformer.lattice.setPoints(bounceBase);
  deformer.lattice.preset('squash', 'y', s);
  dirty = true;
}

// ---------------------------------------------------------------------------------------------
// Frame loop

function drawOverlay(): void {
  if (viewer === null || deformer === null) return;
  const lines = new Lines();
  const points = new Points();
  if (input('show-lattice').checked && !surfaceMode()) {
    const pts = deformer.lattice.points();
    const dims = deformer.lattice.dims;
    latticeEdges(lines, pts, dims);
    const size = handleSize(deformer.lattice.nodeCount);
    for (let n = 0; n < pts.length / 3; n++) {
      const c = selection.has(n) ? COLORS.selected : n === hovered ? COLORS.hovered : COLORS.handle;
      points.point(node(pts, n), selection.has(n) ? size + 3 : size, c);
    }
    const c = selectionCenter();
    if (c !== null) moveWidget(lines, points, c, widgetLength(c), gesture?.kind === 'nodes' && gesture.axis >= 0 ? gesture.axis : axisLock);
  } else if (input('show-lattice').checked) {
    latticeEdges(lines, deformer.lattice.correctedPoints(), deformer.lattice.dims);
  }
  for (const p of pins) {
    // The exact pinned point is constrained; its marker sits on the nearest vertex as shown.
    const i = 3 * p.vertex;
    points.point([shown[i] as number, shown[i + 1] as number, shown[i + 2] as number], 10, COLORS.pin);
  }
  if (dragMarker !== null) points.point(dragMarker, 12, COLORS.drag);
  viewer.setLines(new Float32Array(lines.data));
  viewer.setPoints(new Float32Array(points.data));
}

/** Index of the rest vertex nearest to `p` (once per pin, not per frame). */
function nearestRestVertex(p: V3): number {
  let best = 0;
  let bd = Infinity;
  for (let i = 0; i < rest.length; i += 3) {
    const d = ((rest[i] as number) - p[0]) ** 2 + ((rest[i + 1] as number) - p[1]) ** 2 + ((rest[i + 2] as number) - p[2]) ** 2;
    if (d < bd) {
      bd = d;
      best = i / 3;
    }
  }
  return best;
}

async function runUpdate(): Promise<void> {
  if (deformer === null) return;
  const d = deformer;
  const before = d.backend;
  const t0 = performance.now();
  try {
    await d.update();
  } catch (e) {
    notice(`Update failed: ${describeError(e)}. The last good frame is shown; undo to go back.`, 'error');
    return;
  }
  if (d !== deformer) return; // a new mesh was loaded meanwhile
  const t1 = performance.now();
  timing.update = t1 - t0;
  shown = d.positions();
  viewer?.updateMesh(shown, d.normals());
  const t2 = performance.now();
  timing.upload = t2 - t1;
  lastReport = d.report;
  if (before === 'webgpu' && d.backend === 'cpu') {
    // Device loss, or a WebGPU frame refused by its own volume/drag check (gpu_inaccurate).
    const why = /refused/.test(d.backendReason)
      ? 'A WebGPU frame failed its volume check and was redone'
      : 'The WebGPU device was lost';
    notice(`${why}: the volume pipeline continues on the CPU (wasm, f64) with the same lattice.`, 'warn');
    noticeEl.title = d.backendReason;
  }
  // Fold-over check: a Jacobian per vertex costs about as much as a frame, so while dragging
  // or animating it runs at most every 250 ms; after an edit it always runs.
  if ((gesture === null && !bouncing) || t2 - lastFoldCheck > 250) {
    const jac = d.jacobian();
    const flags = new Uint8Array(jac.length);
    let folds = 0;
    for (let i = 0; i < jac.length; i++) {
      if (!((jac[i] as number) > 0)) {
        flags[i] = 1;
        folds++;
      }
    }
    foldCount = folds;
    viewer?.setFlags(folds > 0 ? flags : new Uint8Array(0));
    lastFoldCheck = performance.now();
    timing.jacobian = lastFoldCheck - t2;
  }
  showReadouts();
}

function fmtVolume(v: number | undefined): string {
  return v === undefined || !Number.isFinite(v) ? '—' : v.toPrecision(9);
}

function showReadouts(): void {
  const r = lastReport;
  if (r === null || deformer === null) return;
  const preserving = deformer.preserve !== 'none';
  setText('vol-ref', fmtVolume(r.reference));
  setText('vol-ffd', `${fmtVolume(r.plainFfd)} (${(((r.plainFfd - r.reference) / r.reference) * 100).toFixed(3)} %)`);
  setText('vol-out', fmtVolume(r.corrected));
  const rel = r.relativeError;
  const relEl = $('vol-err');
  relEl.textContent = rel.toExponential(2);
  relEl.dataset['value'] = String(rel);
  relEl.className = preserving ? (rel <= 1e-5 ? 'good' : 'bad') : '';
  setText('preserve-state', preserving ? `on (${deformer.preserve})` : 'off');
  setText('backend', `${deformer.backend === 'webgpu' ? 'WebGPU compute' : 'CPU (wasm, f64)'} · draws on ${viewer?.backend === 'webgpu' ? 'WebGPU' : 'WebGL2'}`);
  setText('adapter', viewer?.adapter ?? '');
  const stages = `${r.backend === 'webgpu' ? 'GPU' : 'CPU'} stages (ms): ${r.stageMs?.map(([k, v]) => `${k} ${v.toFixed(2)}`).join(' · ') ?? '—'}`;
  setText('stage-ms', stages);
  setText('frame-ms', `${r.frameMs.toFixed(2)} ms update · ${timing.upload.toFixed(2)} ms upload · ${timing.render.toFixed(2)} ms draw · ${timing.jacobian.toFixed(2)} ms fold check`);
  const fps = frameTimes.length > 1 ? (1000 * (frameTimes.length - 1)) / ((frameTimes.at(-1) as number) - (frameTimes[0] as number)) : 0;
  setText('fps', fps > 0 ? `${fps.toFixed(1)} fps` : '');
  setText('residual', r.constraintResidual > 0 ? `drag residual ${(r.constraintResidual / restDiagonal).toExponential(1)} × diagonal` : '');
  const fold = $('fold');
  fold.textContent = foldCount > 0 ? `⚠ The lattice folds: the Jacobian is ≤ 0 at ${foldCount.toLocaleString()} vertices (red). Volume is still exact, but the surface turns inside out there.` : '';
  fold.className = foldCount > 0 ? 'show' : '';
  statusEl.dataset['ready'] = '1';
}

async function frame(now: number): Promise<void> {
  try {
    await frameBody(now);
  } catch (e) {
    notice(`Frame failed: ${describeError(e)}`, 'error');
  }
  requestAnimationFrame((t) => void frame(t));
}

async function frameBody(now: number): Promise<void> {
  if (!updating) bounceFrame(now);
  if (dirty && !updating && deformer !== null) {
    dirty = false;
    updating = true;
    try {
      await runUpdate();
    } finally {
      updating = false;
    }
    redraw = true;
    frameTimes.push(performance.now());
    if (frameTimes.length > 60) frameTimes.shift();
  }
  if (redraw && viewer !== null) {
    redraw = false;
    const t0 = performance.now();
    drawOverlay();
    const vp = camera.viewProj();
    viewer.setCamera(Float32Array.from(vp), Float32Array.from(camera.eye()));
    try {
      if (viewer.lost) throw new Error('lost');
      if (!viewer.render()) redraw = true;
    } catch {
      notice('The renderer lost its GPU device; reopening it.', 'warn');
      viewer = null;
      viewer = await openViewer();
      if (deformer !== null) viewer.setMesh(shown, deformer.normals(), indices);
      redraw = true;
    }
    timing.render = performance.now() - t0;
    syncNumeric();
  }
}

/** Resolves when no update is pending (tests and the surface drag use it). */
async function whenIdle(): Promise<void> {
  while (dirty || updating) await new Promise((r) => setTimeout(r, 5));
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
  if (deformer === null) return;
  await whenIdle();
  try {
    download(deformer.export(format), `${meshName}-deformed.${format}`, 'application/octet-stream');
  } catch (e) {
    notice(`Export failed: ${describeError(e)}`, 'error');
  }
}

async function loadLatticeFile(file: File): Promise<void> {
  if (deformer === null) return;
  try {
    const text = await file.text();
    stopBounce();
    await quiesce();
    deformer.lattice.load(text);
    selection.clear();
    pins = [];
    reapplyPins();
    syncLatticeForm();
    commit();
    dirty = true;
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
  input('show-lattice').addEventListener('change', () => (redraw = true));
  select('mode').addEventListener('change', () => {
    selection.clear();
    redraw = true;
  });
  $('box-mode').addEventListener('click', () => {
    boxMode = !boxMode;
    $('box-mode').classList.toggle('on', boxMode);
  });
  $('undo').addEventListener('click', () => void restore(history.undo()));
  $('redo').addEventListener('click', () => void restore(history.redo()));
  $('reset').addEventListener('click', () => {
    if (deformer === null) return;
    stopBounce();
    deformer.lattice.reset();
    pins = [];
    commit();
    dirty = true;
  });
  $('apply-lattice').addEventListener('click', async () => {
    if (deformer === null) return;
    stopBounce();
    await quiesce();
    try {
      deformer.lattice.configure(latticeOptionsFromForm());
      selection.clear();
      pins = [];
      applyFalloff();
      commit();
      dirty = true;
      notice('');
    } catch (e) {
      notice(`Lattice not changed: ${describeError(e)}`, 'error');
    }
  });
  select('preset').addEventListener('change', onPresetKind);
  input('preset-amount').addEventListener('input', onPresetInput);
  input('preset-amount').addEventListener('change', onPresetChange);
  $('bounce').addEventListener('click', () => (bouncing ? stopBounce() : startBounce()));
  for (const a of ['x', 'y', 'z']) {
    input(`num-${a}`).addEventListener('change', () => {
      const c = selectionCenter();
      if (c === null || deformer === null) return;
      const v = Number(input(`num-${a}`).value);
      if (!Number.isFinite(v)) return;
      const delta: V3 = [0, 0, 0];
      delta['xyz'.indexOf(a)] = v - (c['xyz'.indexOf(a)] as number);
      deformer.lattice.move(delta, Uint32Array.from(selection));
      commit();
      dirty = true;
    });
  }
  for (const f of ['glb', 'obj', 'stl', 'ply'] as const) $(`export-${f}`).addEventListener('click', () => void exportMesh(f));
  $('export-lattice').addEventListener('click', () => {
    if (deformer !== null) download(deformer.lattice.userJSON(), `${meshName}.lattice.json`, 'application/json');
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
  whenIdle,
  report: (): Report | null => deformer?.report ?? null,
  backend: (): string => deformer?.backend ?? '',
  renderer: (): string => viewer?.backend ?? '',
  nodeCount: (): number => deformer?.lattice.nodeCount ?? 0,
  /** CSS-pixel position of lattice node `n` relative to the page. */
  nodeOnPage: (n: number): [number, number] => {
    const r = canvas.getBoundingClientRect();
    const p = camera.project(node(deformer!.lattice.points(), n));
    return [p[0] + r.left, p[1] + r.top];
  },
  /** CSS-pixel position of the move widget's arrow tip along `axis` (null without a selection). */
  widgetTipOnPage: (axis: number): [number, number] | null => {
    const c = selectionCenter();
    if (c === null) return null;
    const tip: V3 = [...c];
    tip[axis] = (tip[axis] as number) + widgetLength(c);
    const r = canvas.getBoundingClientRect();
    const p = camera.project(tip);
    return [p[0] + r.left, p[1] + r.top];
  },
  pinCount: (): number => pins.length,
  loadsDone: (): number => loadsDone,
  diagonal: (): number => restDiagonal,
  latticePoints: (): number[] => Array.from(deformer?.lattice.points() ?? []),
  selection: (): number[] => [...selection],
  folds: (): number => foldCount,
  notice: (): string => noticeEl.textContent ?? '',
  counts: (): [number, number] => [deformer?.vertexCount ?? 0, deformer?.faceCount ?? 0],
  /**
   * Times `frames` squash-and-stretch frames, one at a time: from the lattice change to the
   * drawn frame (update + upload + fold check + draw), with the page's per-stage times.
   */
  async bounceTimes(frames: number): Promise<Array<{ total: number; update: number; upload: number; jacobian: number; render: number }>> {
    stopBounce();
    await whenIdle();
    const d = deformer;
    if (d === null) return [];
    const base = d.lattice.points();
    const out: Array<{ total: number; update: number; upload: number; jacobian: number; render: number }> = [];
    for (let i = 0; i < frames && d === deformer; i++) {
      d.lattice.setPoints(base);
      d.lattice.preset('squash', 'y', 1 - 0.3 * Math.abs(Math.sin((Math.PI * (i + 1)) / 6)));
      lastFoldCheck = 0;
      dirty = true;
      const t0 = performance.now();
      await whenIdle();
      out.push({ total: performance.now() - t0, ...timing });
    }
    if (d === deformer) d.lattice.setPoints(base);
    dirty = true;
    await whenIdle();
    return out;
  },
};
// The hooks exist only on a page opened for tests (`?test`), not on the page users get.
if (new URLSearchParams(location.search).has('test')) {
  (window as unknown as { isovolDemo: typeof testHooks }).isovolDemo = testHooks;
}

async function main(): Promise<void> {
  wire();
  try {
    await Promise.all([init(), initViewer()]);
    viewer = await openViewer();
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
