/**
 * The {@link Deformer}: a mesh, its lattice, the correction settings and the last frame.
 *
 * @module
 */

import { init, lastPanic, threads, wasm, type WasmBake, type WasmDeformer } from './wasm.js';
import { lendDevice } from './device.js';
import { IsovolError, callLive, checkAborted, invalidArgument, toIsovolError } from './errors.js';
import { isArrayLike, vec3, float64, uint32, plainObject } from './arguments.js';
import { type Core, LatticeImpl } from './lattice.js';
import type { Vec3, Backend, VolumeScope, PreserveAxes, MeshFormat, DeformerOptions, MeshInput, VolumeSummary, Report, UpdateOptions, GpuOutputs, Validation, WeightOptions, Lattice, Take, BakeReport, BakeOptions, BakedFrames } from './types.js';

/**
 * A mesh, its control lattice, the volume-correction settings (axes, reference volume, drags,
 * pins, weights) and the last result. Create with {@link Deformer.create}; free with
 * {@link Deformer.dispose} (or let the garbage collector do it).
 */
export class Deformer {
  #raw: WasmDeformer | undefined;
  #report: Report | null = null;
  #bakeReport: BakeReport | null = null;
  #inFlight = 0;
  #tail: Promise<unknown> = Promise.resolve();
  readonly #core: Core;

  /** The control lattice. */
  readonly lattice: Lattice;

  private constructor(raw: WasmDeformer) {
    this.#raw = raw;
    this.#core = {
      call: (f) => this.#call(f),
      busy: () => this.#inFlight > 0,
    };
    this.lattice = new LatticeImpl(this.#core);
  }

  /**
   * Creates a deformer from file bytes or arrays (calls {@link init} first if needed). The
   * lattice is fitted around the mesh bounds. With `backend: 'auto'` (default) WebGPU is used
   * when an adapter exists, the f64 CPU path otherwise; see {@link Deformer.backendReason}.
   */
  static async create(mesh: MeshInput, options: DeformerOptions = {}): Promise<Deformer> {
    await init();
    checkAborted();
    const { name, device, ...rest } = plainObject(options, 'options');
    if (name !== undefined && typeof name !== 'string') throw invalidArgument('options.name', 'must be a string');
    const json = JSON.stringify(rest);
    let promise: Promise<unknown>;
    let restore = (): void => undefined;
    try {
      if (device !== undefined && rest.backend !== 'cpu') restore = lendDevice(device);
      if (mesh instanceof Uint8Array) promise = wasm().WasmDeformer.fromBytes(mesh, name, json);
      else if (mesh instanceof ArrayBuffer) promise = wasm().WasmDeformer.fromBytes(new Uint8Array(mesh), name, json);
      else if (mesh instanceof DataView) {
        promise = wasm().WasmDeformer.fromBytes(new Uint8Array(mesh.buffer, mesh.byteOffset, mesh.byteLength), name, json);
      } else if (ArrayBuffer.isView(mesh)) {
        throw invalidArgument(
          'mesh',
          `a ${mesh.constructor.name} is not file bytes: pass a Uint8Array/ArrayBuffer, or { positions, indices }`,
        );
      } else if (mesh !== null && typeof mesh === 'object' && 'positions' in mesh) {
        const positions = float64(mesh.positions, 'positions');
        const indices = mesh.indices === undefined ? new Uint32Array(0) : uint32(mesh.indices, 'indices');
        promise = wasm().WasmDeformer.fromArrays(positions, indices, json);
      } else {
        throw invalidArgument('mesh', 'must be file bytes (Uint8Array | ArrayBuffer) or { positions, indices? }');
      }
    } catch (e) {
      restore();
      throw toIsovolError(e, lastPanic);
    }
    let raw: WasmDeformer;
    try {
      raw = (await promise) as WasmDeformer;
    } catch (e) {
      throw toIsovolError(e, lastPanic);
    } finally {
      restore();
    }
    return new Deformer(raw);
  }

  #call<T>(f: (raw: WasmDeformer) => T): T {
    return callLive(this.#raw, 'Deformer', lastPanic, f);
  }

  /** Threads the CPU corrector runs on (the same for every deformer; see {@link threads}). */
  get threads(): number {
    return this.#call(() => threads());
  }

  /** The backend in use: `webgpu` or `cpu` (switches to `cpu` if the WebGPU device is lost during an update). */
  get backend(): Backend {
    return this.#call((r) => r.backend as Backend);
  }

  /** Why {@link Deformer.backend} was chosen or fallen back to. */
  get backendReason(): string {
    return this.#call((r) => r.backendReason);
  }

  /** Number of surface vertices (after welding: see {@link DeformerOptions.weld}). */
  get vertexCount(): number {
    return this.#call((r) => r.vertexCount);
  }

  /** Number of vertices as the file stores them (before welding); `vertexCount` for arrays. */
  get storedVertexCount(): number {
    return this.#call((r) => r.storedVertexCount);
  }

  /** Number of triangles. */
  get faceCount(): number {
    return this.#call((r) => r.faceCount);
  }

  /** Validation of the input mesh. */
  get validation(): Validation {
    return this.#call((r) => JSON.parse(r.validation()) as Validation);
  }

  /** Whether {@link Deformer.dispose} was called. */
  get disposed(): boolean {
    return this.#raw === undefined;
  }

  /**
   * Drags the rest-surface point nearest to `source` so that the output puts it exactly at
   * `target` (keeping the volume); returns the drag's index (shared with pins).
   */
  drag(source: Vec3, target: Vec3): number {
    return this.#call((r) => r.drag(vec3(source, 'source'), vec3(target, 'target')));
  }

  /** Moves the target of drag (or pin) `index`. */
  setDragTarget(index: number, target: Vec3): void {
    this.#call((r) => {
      if (!Number.isInteger(index) || index < 0) throw invalidArgument('index', `${index} is not a drag index`);
      r.setDragTarget(index, vec3(target, 'target'));
    });
  }

  /**
   * Pins the rest-surface point nearest to `point` where the current output shows it, so later
   * edits keep it in place; returns its index among drags and pins.
   */
  pin(point: Vec3): number {
    return this.#call((r) => r.pin(vec3(point, 'point')));
  }

  /** Removes every drag and pin. */
  clearDrags(): void {
    this.#call((r) => r.clearDrags());
  }

  /**
   * Sets the correction's node weights: an exponential `falloff` around a center (the
   * correction stays local), `fixed` nodes (never moved by the correction), both, or neither
   * (`weights()` or `weights({})`: uniform). Each call replaces both settings.
   */
  weights(options: WeightOptions = {}): void {
    this.#call((r) => {
      const { falloff, fixed } = options;
      let center: Float64Array | undefined;
      if (falloff !== undefined && falloff !== null) {
        center = vec3(falloff.center, 'falloff.center');
        if (typeof falloff.radius !== 'number' || !(falloff.radius > 0) || !Number.isFinite(falloff.radius)) {
          throw invalidArgument('falloff.radius', `must be a positive finite number, got ${String(falloff.radius)}`);
        }
      }
      let mask: Uint8Array = new Uint8Array(0);
      if (fixed !== undefined && fixed !== null) {
        if (fixed instanceof Uint8Array) mask = fixed;
        else if (isArrayLike(fixed)) mask = Uint8Array.from(fixed as ArrayLike<unknown>, (x) => (x ? 1 : 0));
        else throw invalidArgument('fixed', 'must be a Uint8Array or an array of booleans, one per lattice node');
        if (mask.length === 0) throw invalidArgument('fixed', 'is empty; pass null to free every node');
      }
      r.setWeights(center, center === undefined ? 0 : (falloff as { radius: number }).radius, mask);
    });
  }

  /** The axes the correction preserves the volume along (`none`: a plain FFD). */
  get preserve(): PreserveAxes {
    return this.#call((r) => r.preserve as PreserveAxes);
  }

  set preserve(axes: PreserveAxes) {
    this.#call((r) => {
      if (typeof axes !== 'string') throw invalidArgument('preserve', 'must be a string such as "xyz" or "none"');
      r.setPreserve(axes);
    });
  }

  /** Whose volume is kept when the mesh has several objects (see {@link DeformerOptions.volume}). */
  get volumeScope(): VolumeScope {
    return this.#call((r) => r.volumeScope as VolumeScope);
  }

  set volumeScope(scope: VolumeScope) {
    this.#call((r) => {
      if (scope !== 'total' && scope !== 'each') throw invalidArgument('volumeScope', `must be 'total' or 'each', got ${String(scope)}`);
      r.setVolumeScope(scope);
    });
  }

  /** Objects of the mesh (vertex-connected components): what `volumeScope: 'each'` keeps one by one. */
  get objectCount(): number {
    return this.#call((r) => r.objectCount);
  }

  /** The volume to keep; `undefined` (default) keeps the rest volume. */
  get referenceVolume(): number | undefined {
    return this.#call((r) => r.referenceVolume);
  }

  set referenceVolume(volume: number | undefined) {
    this.#call((r) => {
      if (volume !== undefined && volume !== null && typeof volume !== 'number') {
        throw invalidArgument('referenceVolume', 'must be a number or undefined');
      }
      r.setReferenceVolume(volume ?? undefined);
    });
  }

  /**
   * Deforms by the lattice and corrects the volume on the current backend. Updates run one at
   * a time (a second call waits for the first). If the WebGPU device is lost, or (with
   * `backend: 'auto'`) a WebGPU frame fails its own check — its volume or a drag, measured in
   * f64 from its positions, past the f32 bound (`gpu_inaccurate`) — the frame is redone on the
   * CPU and the deformer stays there (see {@link Deformer.backendReason}); the lattice, drags
   * and settings are kept. With `backend: 'webgpu'` an inaccurate frame throws
   * `gpu_inaccurate` instead.
   */
  update(options: UpdateOptions = {}): Promise<void> {
    let readback: boolean;
    try {
      this.#call(() => undefined);
      const o = plainObject(options, 'options');
      for (const k of Object.keys(o)) if (k !== 'readback') throw invalidArgument(`options.${k}`, 'unknown option (known: readback)');
      if (o.readback !== undefined && typeof o.readback !== 'boolean') throw invalidArgument('options.readback', 'must be a boolean');
      readback = o.readback !== false;
    } catch (e) {
      return Promise.reject(e);
    }
    this.#inFlight++;
    const run = async (): Promise<void> => {
      const promise = this.#call((r) => r.update(readback));
      try {
        await promise;
      } catch (e) {
        throw toIsovolError(e, lastPanic);
      }
      this.#report = this.#call((r) => JSON.parse(r.report()) as Report | null);
    };
    const p = this.#tail.then(run, run).finally(() => {
      this.#inFlight--;
    });
    this.#tail = p.catch(() => undefined);
    return p;
  }

  /**
   * Measures the current lattice exactly: runs an update that reads the positions back (f64
   * volume and drag residual from them, `exact: true`) and returns its volumes. After
   * `update({ readback: false })` this brings {@link Deformer.positions} up to date.
   */
  async measure(): Promise<VolumeSummary> {
    await this.update({ readback: true });
    return this.volume as VolumeSummary;
  }

  /**
   * The WebGPU frame's output buffers for drawing with no read-back (see {@link GpuOutputs}),
   * or `null` on the CPU backend and while an update is in flight.
   */
  get gpu(): GpuOutputs | null {
    return this.#call((r) => (r.gpuOutputs() as GpuOutputs | undefined) ?? null);
  }

  /** Whether {@link Deformer.positions} and {@link Deformer.normals} are the last update's (`false` after `update({ readback: false })`). */
  get positionsCurrent(): boolean {
    return this.#call((r) => r.positionsCurrent);
  }

  /**
   * Testing hook: from the next update on, the WebGPU pipeline moves mesh vertex `vertex` by
   * `offset` × the bounding-box diagonal per pass, so that its frames fail their volume check.
   * No effect on the CPU backend.
   * @internal
   */
  injectGpuFaultForTesting(vertex: number, offset: number): void {
    this.#call((r) => r.injectGpuFaultForTesting(vertex, offset));
  }

  /**
   * Testing hook: makes the Rust side panic. The call throws `internal` with the panic's
   * message, and the wasm instance is unusable afterwards (every later call throws too).
   * @internal
   */
  panicForTesting(): void {
    this.#call((r) => r.panicForTesting());
  }

  /** Deformed positions of the last update (rest positions before), x, y, z per vertex. */
  positions(): Float32Array {
    return this.#call((r) => r.positions());
  }

  /** The same in f64 (the CPU path's full precision). */
  positions64(): Float64Array {
    return this.#call((r) => r.positions64());
  }

  /** Unit vertex normals of the output. */
  normals(): Float32Array {
    return this.#call((r) => r.normals());
  }

  /** Triangle indices (three per face). */
  indices(): Uint32Array {
    return this.#call((r) => r.indices());
  }

  /** The volumes of the last update (`null` before the first). */
  get volume(): VolumeSummary | null {
    this.#call(() => undefined);
    const r = this.#report;
    if (r === null) return null;
    return { reference: r.reference, plainFfd: r.plainFfd, corrected: r.corrected, relativeError: r.relativeError };
  }

  /** Everything the last update measured (`null` before the first). */
  get report(): Report | null {
    this.#call(() => undefined);
    return this.#report === null ? null : { ...this.#report };
  }

  /**
   * The output mesh as a file: glb, gltf (embedded buffer), obj, stl, ply or off (obj, ply, off
   * keep f64). A deformer made from file bytes writes the file's own vertex layout; from a glTF,
   * as glb/gltf, the whole document with only positions, normals and tangents rewritten (nodes,
   * materials, textures, UVs, colours, skins, animations and extensions kept).
   */
  export(format: MeshFormat): Uint8Array {
    return this.#call((r) => {
      if (typeof format !== 'string') throw invalidArgument('format', 'must be glb, gltf, obj, stl, ply or off');
      return r.exportMesh(format);
    });
  }

  /**
   * Bakes a take into a glTF animation and returns the file: the deformer's asset (for a glTF,
   * its whole document, as {@link Deformer.export} keeps it) with one morph target per sample,
   * each solved exactly with the current settings (preserved axes, volume scope, weights, drags
   * and pins), and an animation on the morph weights that plays them (three's `GLTFLoader` +
   * `AnimationMixer`, Blender, Babylon.js). A take without a `lattice` poses the current one.
   * What was measured is {@link Deformer.bakeReport}. Bad takes throw `IsovolError` naming the
   * key and field (`keys[2].time`), and nothing is returned. Runs on the CPU, synchronously:
   * {@link Deformer.bakeAsync} does the same without holding the thread, with progress.
   */
  bake(take: Take | string, format: 'glb' | 'gltf' = 'glb'): Uint8Array {
    checkBakeFormat(format);
    const bake = this.#beginBake(take);
    try {
      while (bake.step());
      return this.#finishBake(bake, format);
    } catch (e) {
      throw toIsovolError(e, lastPanic);
    } finally {
      freeQuietly(bake);
    }
  }

  /**
   * {@link Deformer.bake}, a few samples at a time: between slices of about `sliceMs` (default
   * 30 ms) it hands the thread back (a page stays responsive) and calls `onProgress`. The take
   * is baked with the settings and lattice as they are when it is called; edits made while it
   * runs do not change it. An aborted `signal` rejects with the signal's reason and frees the
   * bake.
   */
  async bakeAsync(take: Take | string, options: BakeOptions = {}): Promise<Uint8Array> {
    const { format = 'glb', ...rest } = plainObject(options, 'options') as BakeOptions;
    checkBakeFormat(format);
    return this.#runBake(take, rest, (bake) => this.#finishBake(bake, format));
  }

  /**
   * Solves a take as {@link Deformer.bakeAsync} does, without writing a file: every sample's
   * positions (x, y, z per deformer vertex, `f32`, sample after sample), times and target
   * names, and the report (with `writeMs` and `bytes` 0). `isovol/three` builds morph
   * attributes and an `AnimationClip` from them.
   */
  async bakeFrames(take: Take | string, options: Omit<BakeOptions, 'format'> = {}): Promise<BakedFrames> {
    return this.#runBake(take, plainObject(options, 'options') as BakeOptions, (bake) => {
      const [positions, times, names, report] = bake.frames() as [Float32Array, Float64Array, string[], string];
      const r = JSON.parse(report) as BakeReport;
      this.#bakeReport = r;
      return { positions, times, names, report: { ...r, times: [...r.times] } };
    });
  }

  #beginBake(take: Take | string): WasmBake {
    return this.#call((r) => {
      const text = typeof take === 'string' ? take : JSON.stringify(take);
      if (typeof text !== 'string') throw invalidArgument('take', 'must be a take object or its JSON text');
      return r.beginBake(text);
    });
  }

  #finishBake(bake: WasmBake, format: 'glb' | 'gltf'): Uint8Array {
    const [bytes, report] = bake.finish(format) as [Uint8Array, string];
    this.#bakeReport = JSON.parse(report) as BakeReport;
    return bytes;
  }

  async #runBake<T>(take: Take | string, options: BakeOptions, end: (bake: WasmBake) => T): Promise<T> {
    const { onProgress, signal, sliceMs = 30 } = options;
    if (onProgress !== undefined && typeof onProgress !== 'function') throw invalidArgument('options.onProgress', 'must be a function');
    if (!(typeof sliceMs === 'number' && sliceMs >= 0)) throw invalidArgument('options.sliceMs', 'must be a number ≥ 0');
    signal?.throwIfAborted();
    const bake = this.#beginBake(take);
    try {
      const progress = (): void => {
        if (onProgress === undefined) return;
        const p = bake.progress();
        onProgress({ solved: p[0] ?? 0, planned: p[1] ?? 0 });
      };
      for (let more = true; more;) {
        const start = performance.now();
        do more = bake.step(); while (more && performance.now() - start < sliceMs);
        progress();
        if (more) {
          await new Promise((resolve) => setTimeout(resolve, 0));
          signal?.throwIfAborted();
          checkAborted();
        }
      }
      return end(bake);
    } catch (e) {
      if (signal?.aborted && e === signal.reason) throw e;
      throw toIsovolError(e, lastPanic);
    } finally {
      freeQuietly(bake);
    }
  }

  /** What the last {@link Deformer.bake}, {@link Deformer.bakeAsync} or {@link Deformer.bakeFrames} measured (`null` before one). */
  get bakeReport(): BakeReport | null {
    this.#call(() => undefined);
    return this.#bakeReport === null ? null : { ...this.#bakeReport, times: [...this.#bakeReport.times] };
  }

  /** The vertices where the current deformation folds (Jacobian determinant ≤ 0), ascending: what a CPU update found, or checked now per lattice cell (per vertex only where the cell's bound cannot decide: cheap). */
  folded(): Uint32Array {
    return this.#call((r) => r.foldedVertices());
  }

  /** Jacobian determinant of the current deformation at each vertex (≤ 0: the lattice folds there); one evaluation per vertex, so about as costly as an update ({@link Deformer.folded} is the cheap check). */
  jacobian(): Float32Array {
    return this.#call((r) => r.jacobianDeterminants());
  }

  /** Frees the wasm memory. Idempotent; any later use throws `IsovolError` with code `disposed`. */
  dispose(): void {
    const raw = this.#raw;
    this.#raw = undefined;
    if (raw !== undefined && typeof raw.free === 'function') {
      try {
        raw.free();
      } catch (e) {
        throw toIsovolError(e, lastPanic);
      }
    }
  }
}

/** Frees a bake's wasm memory (it may already be freed, or the instance aborted). */
function freeQuietly(bake: WasmBake): void {
  try {
    bake.free();
  } catch {
    // Nothing left to free.
  }
}

function checkBakeFormat(format: unknown): void {
  if (format !== 'glb' && format !== 'gltf') {
    throw new IsovolError('unsupported_format', `\`${String(format)}\`: a take is baked to glb or gltf`);
  }
}
