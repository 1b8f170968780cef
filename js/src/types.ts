/**
 * The package's types: options, the frame report, the validation, the lattice interface.
 *
 * @module
 */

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

/** One preset of a take's key, applied to the take's lattice points. */
export interface TakePreset {
  preset: PresetName;
  axis: Axis;
  /** Degrees (twist, bend) or a factor (taper, squash). */
  amount: number;
}

/**
 * One key of a {@link Take}: a time and, at most one of, the control points (every node,
 * world space) or presets applied in order to the take's lattice; neither: the lattice as it is.
 */
export interface TakeKey {
  /** Seconds from the start, ≥ 0, increasing from key to key. */
  time: number;
  points?: Array<[number, number, number]>;
  presets?: TakePreset[];
}

/** A take (`.take.json`, version 1): a deformation over time, baked by {@link Deformer.bake}. */
export interface Take {
  format: 'isovol.take';
  version: 1;
  /** The animation's name in the baked file (default `"isovol take"`). */
  name?: string;
  /** In-between samples per second, 0–1000 (default 30; 0: the keys only). */
  rate?: number;
  /** The worst relative volume error a player's linear blend of two neighbouring samples may have (default 1e-4): intervals that miss by more are halved; 0: none. */
  tolerance?: number;
  /** The lattice the keys pose; default: the deformer's current lattice. */
  lattice?: LatticeFile;
  keys: TakeKey[];
}

/** Options of {@link Deformer.bakeAsync} and {@link Deformer.bakeFrames}. */
export interface BakeOptions {
  /** The file: `glb` (default) or `gltf` ({@link Deformer.bakeAsync} only). */
  format?: 'glb' | 'gltf';
  /** Called after each slice with the samples solved and planned (the plan grows while intervals are refined; at the end both are equal). */
  onProgress?: (progress: BakeProgress) => void;
  /** Aborts the bake: the promise rejects with the signal's reason. */
  signal?: AbortSignal;
  /** Milliseconds of solving between two hand-backs of the thread (default 30; 0: one sample each). */
  sliceMs?: number;
}

/** How far a bake is. */
export interface BakeProgress {
  solved: number;
  planned: number;
}

/** A take's solved samples, before any file is written ({@link Deformer.bakeFrames}). */
export interface BakedFrames {
  /** Every sample's x, y, z per deformer vertex, sample after sample (`samples × vertexCount × 3`). */
  positions: Float32Array;
  /** Each sample's time, seconds, increasing. */
  times: Float64Array;
  /** Each sample's name (`key 2 @ 1.000 s`, or `0.500 s` between keys). */
  names: string[];
  /** What was measured (`writeMs` and `bytes` are 0: nothing was written). */
  report: BakeReport;
}

/** What {@link Deformer.bake} measured (volumes from the solved positions, errors relative to the reference volume). */
export interface BakeReport {
  keys: number;
  /** Frames solved and written, one morph target each (keys, the rate's in-betweens, refinements). */
  samples: number;
  /** Each sample's time, seconds. */
  times: number[];
  referenceVolume: number;
  /** The worst relative volume error of a sample. */
  worstSampleError: number;
  /** The worst relative volume error of a player's linear blend between two neighbouring samples. */
  worstBlendError: number;
  /** When that blend plays, seconds. */
  worstBlendTime: number;
  /** Samples whose corrected lattice folds somewhere. */
  foldedSamples: number;
  solveMs: number;
  measureMs: number;
  writeMs: number;
  /** Size of the file. */
  bytes: number;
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
