/**
 * isovol: exact volume-preserving free-form deformation of triangle meshes, in WebAssembly
 * (WebGPU compute where an adapter exists, the f64 CPU corrector otherwise).
 *
 * ```js
 * import { init, Deformer } from 'isovol';
 * await init();
 * const d = await Deformer.create(bytes, { dims: 6, name: 'bunny.off' });
 * d.lattice.preset('twist', 'z', 90);
 * await d.update();
 * d.volume.relativeError; // ~1e-16 on the CPU path
 * ```
 *
 * @module
 */

import { init, lastPanic, threads, wasm, type WasmDeformer } from './wasm.js';
import { lendDevice } from './device.js';
import { IsovolError, callLive, checkAborted, invalidArgument, toIsovolError } from './errors.js';

export { ERROR_CODES, IsovolError } from './errors.js';
export { gpuSupported, init, threads, threadsReason } from './wasm.js';
export type { InitOptions, WasmSource } from './wasm.js';
export { Surface } from './surface.js';
export type {
  SurfaceControlNet,
  SurfaceEditOptions,
  SurfaceEditReport,
  SurfaceExample,
  SurfaceExampleOptions,
  SurfacePatch,
  SurfaceScale,
  SurfaceTarget,
  SurfaceTessellation,
} from './surface.js';
export type { IsovolErrorCode } from './errors.js';

// ---------------------------------------------------------------------------------------------
// Types

/** A point or vector: `[x, y, z]` (any array-like of 3 numbers) or an `{x, y, z}` object (e.g. a `THREE.Vector3`). */
export type Vec3 = ArrayLike<number> | { readonly x: number; readonly y: number; readonly z: number };



/** The backend a deformer runs on. */
export type Backend = 'webgpu' | 'cpu';

/** The backend asked for: `auto` takes WebGPU when an adapter exists, the CPU otherwise. */
export type BackendChoice = 'auto' | Backend;

/**
 * Axes of the volume correction, in pass order (any order and subset of x, y, z), or `none`
 * for a plain FFD.
 */
/** Whose volume is kept: the total, or each object's own. */
export type VolumeScope = 'total' | 'each';

export type PreserveAxes =
  | 'none'
  | 'x' | 'y' | 'z'
  | 'xy' | 'yx' | 'xz' | 'zx' | 'yz' | 'zy'
  | 'xyz' | 'xzy' | 'yxz' | 'yzx' | 'zxy' | 'zyx';

/** A lattice preset: `twist` and `bend` take degrees, `taper` and `squash` factors. */
export type PresetName = 'twist' | 'bend' | 'taper' | 'squash';

/** A box axis of the lattice. */
export type Axis = 'x' | 'y' | 'z';

/** Mesh file formats for {@link Deformer.export} (all of them are also read by {@link Deformer.create}). */
export type MeshFormat = 'glb' | 'gltf' | 'obj' | 'stl' | 'ply' | 'off';

/** Lattice options (all optional; default: 10³ uniform cubic B-spline, margin 0.05). */
export interface LatticeOptions {
  /** Control points per axis, 2..=64: one number or `[nu, nv, nw]`. */
  dims?: number | readonly [number, number, number];
  /** `bspline` (default) or `bernstein` (degree must then be `dims − 1`). */
  basis?: 'bspline' | 'bernstein';
  /** B-spline degree 1..=5, one number or per axis (default 3). */
  degree?: number | readonly [number, number, number];
  /** `uniform` (default) or `clamped` knots. */
  knots?: 'uniform' | 'clamped';
  /** Relative margin of the lattice box around the mesh bounds (default 0.05). */
  margin?: number;
}

/** Options of {@link Deformer.create}. Unknown keys are refused (`invalid_argument`). */
export interface DeformerOptions extends LatticeOptions {
  /**
   * Axes to preserve the volume along. Default: `xyz` for a closed mesh, `none` for an open
   * mesh or point cloud; asking for any axis on an open mesh throws `not_closed`.
   */
  preserve?: PreserveAxes;
  /** Default `auto`. `webgpu` throws `gpu_unavailable` where there is no adapter. */
  backend?: BackendChoice;
  /**
   * Whose volume is kept when the mesh has several objects (vertex-connected components):
   * `total` (default: the sum; objects may trade volume; every backend) or `each` (every object
   * its own; those frames run on the CPU, and with `backend: 'webgpu'` an update throws
   * `invalid_argument` naming `volume`).
   */
  volume?: VolumeScope;
  /** A file name for bytes input, as a format hint (`bunny.stl`); the content is sniffed first. */
  name?: string;
  /**
   * For bytes input: the weld tolerance, relative to the bounding-box diagonal. Vertices a file
   * stores apart only because their attributes differ (UV seams, hard normals, material
   * splits) are one vertex of the surface the deformer sees; exports keep the file's own
   * vertices. Default `0`: bitwise-equal positions weld (per glTF mesh instance); at most 0.1.
   */
  weld?: number;
  /**
   * The application's `GPUDevice` (e.g. three.js WebGPURenderer's) for the WebGPU pipeline, so
   * that compute and drawing share one device and {@link Deformer.gpu}'s buffers bind in the
   * application's pipelines. Without it the package requests a device of its own.
   */
  device?: unknown;
}

/** A mesh as arrays: `positions` x, y, z per vertex; `indices` three per triangle (omit for a point cloud). */
export interface MeshArrays {
  positions: Float32Array | Float64Array | ArrayLike<number>;
  indices?: Uint32Array | ArrayLike<number>;
}

/** What {@link Deformer.create} takes: file bytes (glb, gltf with embedded buffers, obj, stl, ply, off) or arrays. */
export type MeshInput = Uint8Array | ArrayBuffer | DataView | MeshArrays;

/** The volumes of the last update. */
export interface VolumeSummary {
  /** The volume kept: the rest volume, or {@link Deformer.referenceVolume}. */
  reference: number;
  /** Volume after the plain (uncorrected) FFD. */
  plainFfd: number;
  /** Volume after the correction. */
  corrected: number;
  /** `|corrected − reference| / |reference|`. */
  relativeError: number;
}

/** Everything the last update measured. */
export interface Report extends VolumeSummary {
  /** The backend that computed this frame. */
  backend: Backend;
  /** Volume of the undeformed mesh. */
  rest: number;
  /** Largest distance of a drag/pin point from its target; `null` when not measured (an update kept on the GPU). */
  constraintResidual: number | null;
  /**
   * Whether the volumes and the residual are f64 measurements of the output positions (every
   * CPU update and every read-back WebGPU update); `false` after `update({ readback: false })`,
   * whose volumes are the GPU's own f32 reduction.
   */
  exact: boolean;
  /** Vertices where the corrected deformation folds (Jacobian determinant ≤ 0), counted every update (on the GPU by its fold-check kernel, on the CPU by a per-cell bound); {@link Deformer.folded} lists them. */
  folds: number | null;
  /** Wall time of the frame in milliseconds. */
  frameMs: number;
  /** Milliseconds per stage: GPU timestamp queries on WebGPU (where the adapter has them), the corrector's own clock on the CPU. */
  stageMs?: Array<[string, number]>;
}

/** Options of {@link Deformer.update}. */
export interface UpdateOptions {
  /**
   * Read the WebGPU frame's positions and normals back to the CPU (default `true`). With
   * `false` they stay in {@link Deformer.gpu}'s buffers for drawing, only the GPU's 144-byte
   * frame state is mapped, the report holds the GPU's f32 volume (`exact: false`; a volume past
   * the f32 bound is still refused) and {@link Deformer.positions} keep the last read-back
   * frame's until {@link Deformer.measure}. No effect on the CPU backend.
   */
  readback?: boolean;
}

/**
 * The WebGPU frame's outputs, for drawing with no read-back. `positions` and `normals` hold
 * three `f32` per vertex (a `float32x3` attribute, 12-byte stride) in world space and the
 * mesh's vertex order, usage `STORAGE | VERTEX | COPY_SRC`; `indices` is the `u32` triangle
 * list, usage `INDEX | STORAGE | COPY_SRC`. Every update writes them (before the first they
 * hold the rest mesh). Draw with `device`; the buffers belong to the deformer (valid until it
 * is disposed, re-embedded by a new lattice structure, or falls back to the CPU).
 */
export interface GpuOutputs<Device = unknown, Buffer = unknown> {
  /** The `GPUDevice` the buffers live on. */
  device: Device;
  /** `GPUBuffer`: world positions. */
  positions: Buffer;
  /** `GPUBuffer`: unit world normals. */
  normals: Buffer;
  /** `GPUBuffer`: triangle indices. */
  indices: Buffer;
  /** `GPUBuffer`: the fold check, the Jacobian determinant per vertex, one `f32` each (≤ 0: folded), usage `STORAGE | VERTEX | COPY_SRC`. */
  jacobians: Buffer;
  vertexCount: number;
  indexCount: number;
}

/** Mesh validation (counts of what makes a mesh unfit for volume preservation). */
export interface Validation {
  vertices: number;
  faces: number;
  edges: number;
  /** Edges used by exactly one face. */
  boundaryEdges: number;
  /** Edges used by three or more faces. */
  nonManifoldEdges: number;
  /** Edges whose two faces traverse them in the same direction. */
  inconsistentEdges: number;
  /** Faces with a repeated index or zero area. */
  degenerateFaces: number;
  nonFiniteVertices: number;
  unreferencedVertices: number;
  /** Edge-connected components. */
  shells: number;
  /** Signed enclosed volume (`null` with a non-finite coordinate). */
  signedVolume: number | null;
  /** Closed and consistently oriented: volume preservation is possible. */
  closed: boolean;
}

/** Options of {@link Deformer.weights}. */
export interface WeightOptions {
  /** Local correction: node weights `exp(distance / radius)` from `center`, so far nodes barely move. */
  falloff?: { center: Vec3; radius: number } | null;
  /** Nodes the correction must not move: one entry per lattice node (truthy = fixed). */
  fixed?: Uint8Array | ArrayLike<boolean | number> | null;
}

/** A `.lattice.json` file, parsed: world-space control points, node `(i, j, k)` at `i + nu * (j + nv * k)`. */
export interface LatticeFile {
  basis: 'bspline' | 'bernstein';
  degree: [number, number, number];
  /** B-splines only. */
  knots?: 'uniform' | 'clamped';
  dims: [number, number, number];
  frame: { origin: [number, number, number]; axes: [[number, number, number], [number, number, number], [number, number, number]]; size: [number, number, number] };
  points: Array<[number, number, number]>;
}

/**
 * The deformer's control lattice. Node `(i, j, k)` is stored at `i + nu * (j + nv * k)`;
 * point arrays are flat `x, y, z` per node, in world space.
 */
export interface Lattice {
  /** `[nu, nv, nw]`. */
  readonly dims: [number, number, number];
  /** `nu * nv * nw`. */
  readonly nodeCount: number;
  /** A copy of the user's control points (what you edit). */
  points(): Float64Array;
  /** The rest control points. */
  restPoints(): Float64Array;
  /** The corrected control points of the last update (the user's before the first). */
  correctedPoints(): Float64Array;
  /** Replaces the user's control points (`3 * nodeCount` numbers). */
  setPoints(points: Float64Array | ArrayLike<number>): void;
  /** Selects nodes (indices) for {@link Lattice.move}; `select([])` clears the selection. */
  select(nodes: Uint32Array | ArrayLike<number> | Iterable<number>): this;
  /** The selected nodes (a copy). */
  readonly selection: Uint32Array;
  /** Moves `nodes` (default: the selection) by `delta`. */
  move(delta: Vec3, nodes?: Uint32Array | ArrayLike<number>): void;
  /** Applies a preset along a box axis (twist/bend in degrees, taper/squash factors). */
  preset(name: PresetName, axis: Axis, amount: number): void;
  /** Puts every control point back at rest and removes every drag and pin. */
  reset(): void;
  /**
   * The user's lattice (what you edit) as a parsed `.lattice.json`, so that
   * `JSON.stringify(d.lattice)` writes a lattice file and `load()` takes it back bit-exactly.
   */
  toJSON(): LatticeFile;
  /** The user's lattice as `.lattice.json` text. */
  userJSON(): string;
  /** The corrected lattice of the last update (the one that produced the output; the user's before) as `.lattice.json` text. */
  correctedJSON(): string;
  /**
   * Loads a `.lattice.json` (text or parsed object) as the user's lattice. If its box, dims,
   * basis or degree differ, the mesh is re-embedded and the fixed nodes are dropped (they name
   * nodes of the old lattice); drags and pins stay (they name points of the mesh).
   */
  load(json: string | object): void;
  /**
   * Replaces the lattice by a new one at rest; drops the fixed nodes and (if the dims change)
   * the selection; drags and pins stay.
   */
  configure(options: LatticeOptions): void;
  /** The node index of `(i, j, k)`. */
  index(i: number, j: number, k: number): number;
  /** The `[i, j, k]` of node `n`. */
  ijk(n: number): [number, number, number];
}

// ---------------------------------------------------------------------------------------------
// Argument conversion (only what the wasm boundary would otherwise hide)

function isArrayLike(a: unknown): a is ArrayLike<unknown> {
  return (
    a !== null &&
    typeof a === 'object' &&
    typeof (a as { length?: unknown }).length === 'number'
  );
}

/** `[x, y, z]` or `{x, y, z}` as a Float64Array of 3 (finiteness is checked on the Rust side). */
function vec3(v: Vec3, name: string): Float64Array {
  if (isArrayLike(v)) {
    if (v.length !== 3) throw invalidArgument(name, `must be [x, y, z], got ${v.length} numbers`);
    return Float64Array.of(Number(v[0]), Number(v[1]), Number(v[2]));
  }
  if (v !== null && typeof v === 'object' && 'x' in v && 'y' in v && 'z' in v) {
    return Float64Array.of(Number(v.x), Number(v.y), Number(v.z));
  }
  throw invalidArgument(name, 'must be [x, y, z] or an {x, y, z} object');
}

function float64(a: unknown, name: string): Float64Array {
  if (a instanceof Float64Array) return a;
  if (isArrayLike(a)) return Float64Array.from(a as ArrayLike<number>, Number);
  throw invalidArgument(name, 'must be a Float64Array, Float32Array or an array of numbers');
}

/** Indices as a Uint32Array; a plain array must hold non-negative integers (a cast would wrap them). */
function uint32(a: unknown, name: string): Uint32Array {
  if (a instanceof Uint32Array) return a;
  let items: ArrayLike<unknown>;
  if (isArrayLike(a)) items = a;
  else if (a !== null && typeof a === 'object' && Symbol.iterator in a) items = Array.from(a as Iterable<unknown>);
  else throw invalidArgument(name, 'must be a Uint32Array or an array of non-negative integers');
  const out = new Uint32Array(items.length);
  for (let i = 0; i < items.length; i++) {
    const x = items[i];
    if (typeof x !== 'number' || !Number.isInteger(x) || x < 0 || x > 0xffffffff) {
      throw invalidArgument(name, `entry ${i} (${String(x)}) is not a non-negative integer`);
    }
    out[i] = x;
  }
  return out;
}

function plainObject(o: unknown, name: string): Record<string, unknown> {
  if (o === undefined || o === null) return {};
  if (typeof o !== 'object' || Array.isArray(o)) throw invalidArgument(name, 'must be an object');
  return o as Record<string, unknown>;
}

// ---------------------------------------------------------------------------------------------
// Deformer

/** Internal handle shared by a Deformer and its Lattice. */
interface Core {
  call<T>(f: (raw: WasmDeformer) => T): T;
  busy(): boolean;
}

/**
 * A mesh, its control lattice, the volume-correction settings (axes, reference volume, drags,
 * pins, weights) and the last result. Create with {@link Deformer.create}; free with
 * {@link Deformer.dispose} (or let the garbage collector do it).
 */
export class Deformer {
  #raw: WasmDeformer | undefined;
  #report: Report | null = null;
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

// ---------------------------------------------------------------------------------------------
// Lattice

class LatticeImpl implements Lattice {
  readonly #core: Core;
  #dims: [number, number, number] | undefined;
  #selection = new Uint32Array(0);

  constructor(core: Core) {
    this.#core = core;
  }

  #dimsNow(): [number, number, number] {
    if (this.#dims === undefined) {
      const d = this.#core.call((r) => r.latticeDims());
      this.#dims = [d[0] as number, d[1] as number, d[2] as number];
    } else {
      this.#core.call(() => undefined);
    }
    return this.#dims;
  }

  #structural(): void {
    if (this.#core.busy()) {
      throw new IsovolError('busy', 'an update() is in flight: await it before changing the lattice structure');
    }
  }

  #changed(): void {
    this.#dims = undefined;
    this.#selection = new Uint32Array(0);
  }

  get dims(): [number, number, number] {
    const d = this.#dimsNow();
    return [d[0], d[1], d[2]];
  }

  get nodeCount(): number {
    const d = this.#dimsNow();
    return d[0] * d[1] * d[2];
  }

  points(): Float64Array {
    return this.#core.call((r) => r.latticePoints());
  }

  restPoints(): Float64Array {
    return this.#core.call((r) => r.latticeRestPoints());
  }

  correctedPoints(): Float64Array {
    return this.#core.call((r) => r.correctedPoints());
  }

  setPoints(points: Float64Array | ArrayLike<number>): void {
    this.#core.call((r) => r.setLatticePoints(float64(points, 'points')));
  }

  select(nodes: Uint32Array | ArrayLike<number> | Iterable<number>): this {
    const n = this.nodeCount;
    const sel = Uint32Array.from(uint32(nodes, 'nodes'));
    const bad = sel.findIndex((k) => k >= n);
    if (bad >= 0) throw invalidArgument('nodes', `node ${sel[bad]} is out of range (lattice has ${n})`);
    this.#selection = sel;
    return this;
  }

  get selection(): Uint32Array {
    this.#core.call(() => undefined);
    return this.#selection.slice();
  }

  move(delta: Vec3, nodes?: Uint32Array | ArrayLike<number>): void {
    this.#core.call((r) => {
      const d = vec3(delta, 'delta');
      const list = nodes === undefined ? this.#selection : uint32(nodes, 'nodes');
      r.moveNodes(list, d[0] as number, d[1] as number, d[2] as number);
    });
  }

  preset(name: PresetName, axis: Axis, amount: number): void {
    this.#core.call((r) => {
      if (typeof name !== 'string') throw invalidArgument('preset', 'must be twist, bend, taper or squash');
      if (typeof axis !== 'string') throw invalidArgument('axis', 'must be x, y or z');
      if (typeof amount !== 'number') throw invalidArgument('amount', 'must be a number');
      r.preset(name, axis, amount);
    });
  }

  reset(): void {
    this.#core.call((r) => r.resetLattice());
  }

  toJSON(): LatticeFile {
    return this.#core.call((r) => JSON.parse(r.latticeJson()) as LatticeFile);
  }

  userJSON(): string {
    return this.#core.call((r) => r.latticeJson());
  }

  correctedJSON(): string {
    return this.#core.call((r) => r.correctedLatticeJson());
  }

  load(json: string | object): void {
    this.#core.call((r) => {
      this.#structural();
      let text: string;
      if (typeof json === 'string') text = json;
      else if (json !== null && typeof json === 'object') text = JSON.stringify(json);
      else throw invalidArgument('json', 'must be .lattice.json text or a parsed object');
      const before = this.#dims;
      r.setLatticeJson(text);
      this.#dims = undefined;
      const d = this.#dimsNow();
      if (before === undefined || before.some((x, i) => x !== d[i])) this.#selection = new Uint32Array(0);
    });
  }

  configure(options: LatticeOptions): void {
    this.#core.call((r) => {
      this.#structural();
      r.configure(JSON.stringify(plainObject(options, 'options')));
      this.#changed();
    });
  }

  index(i: number, j: number, k: number): number {
    const [nu, nv, nw] = this.#dimsNow();
    const check = (x: number, n: number, name: string): void => {
      if (!Number.isInteger(x) || x < 0 || x >= n) throw invalidArgument(name, `${x} is not in 0..${n - 1}`);
    };
    check(i, nu, 'i');
    check(j, nv, 'j');
    check(k, nw, 'k');
    return i + nu * (j + nv * k);
  }

  ijk(n: number): [number, number, number] {
    const [nu, nv, nw] = this.#dimsNow();
    if (!Number.isInteger(n) || n < 0 || n >= nu * nv * nw) {
      throw invalidArgument('n', `${n} is not a node index (lattice has ${nu * nv * nw})`);
    }
    return [n % nu, Math.floor(n / nu) % nv, Math.floor(n / (nu * nv))];
  }
}
