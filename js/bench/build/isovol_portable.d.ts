/* tslint:disable */
/* eslint-disable */

/**
 * The editing session: one mesh, its lattice, the correction settings and the last frame.
 */
export class WasmDeformer {
    private constructor();
    free(): void;
    [Symbol.dispose](): void;
    /**
     * Removes every drag and pin.
     */
    clearDrags(): void;
    /**
     * A new lattice at rest from lattice options JSON (`Session::configure`).
     */
    configure(options: string): void;
    /**
     * The corrected lattice of the last update as `.lattice.json` (the user's before).
     */
    correctedLatticeJson(): string;
    /**
     * The corrected control points of the last `update()` (the user's before).
     */
    correctedPoints(): Float64Array;
    /**
     * Testing hook: destroys the WebGPU device (as a lost GPU would), so the next `update()`
     * exercises the fallback to the CPU. No effect on the CPU backend.
     */
    destroyDeviceForTesting(): void;
    /**
     * Drags the rest-surface point nearest to `source` to `target` (each `[x, y, z]`); returns
     * the new constraint's index (move its target with `setDragTarget`).
     */
    drag(source: Float64Array | number[], target: Float64Array | number[]): number;
    /**
     * The deformed mesh in a file format: `glb`, `gltf`, `obj`, `stl`, `ply`, `off`.
     */
    exportMesh(format: string): Uint8Array;
    /**
     * The vertices where the current (corrected) deformation folds (Jacobian determinant ≤ 0),
     * ascending: the last CPU frame's, or checked now by the per-cell bound.
     */
    foldedVertices(): Uint32Array;
    /**
     * From flat arrays: `positions` (x, y, z per vertex), `indices` (three per triangle; empty
     * for a point cloud).
     */
    static fromArrays(positions: Float64Array | number[], indices: Uint32Array | number[], options: string): Promise<any>;
    /**
     * From file bytes (glb, gltf with embedded buffers, obj, stl, ply, off), the format sniffed
     * from the content (`name` helps, e.g. `bunny.stl`). `options` is the JSON of
     * `SessionOptions`: `{dims, basis, degree, knots, margin, preserve, backend}`.
     */
    static fromBytes(bytes: Uint8Array | number[], name: string | null | undefined, options: string): Promise<any>;
    /**
     * The GPU's output buffers as JS objects, `{device, positions, normals, indices,
     * jacobians, vertexCount, indexCount}` (`GPUDevice`, `GPUBuffer`s; layout in `GpuOutputs`), or
     * `undefined` on the CPU backend and while an update runs.
     */
    gpuOutputs(): any;
    /**
     * Triangle indices.
     */
    indices(): Uint32Array;
    /**
     * Testing hook: from the next `update()` on, the WebGPU update kernel moves mesh vertex
     * `vertex` by `offset` × the bounding-box diagonal per pass, so that the frame fails its
     * volume check (`gpu_inaccurate`; `auto` redoes it on the CPU). No effect on the CPU.
     */
    injectGpuFaultForTesting(vertex: number, offset: number): void;
    /**
     * Jacobian determinant of the current (corrected) deformation at each vertex, for fold-over
     * warnings: non-positive means the lattice folds there.
     */
    jacobianDeterminants(): Float32Array;
    /**
     * Lattice dims `[nu, nv, nw]`.
     */
    latticeDims(): Uint32Array;
    /**
     * The user's lattice as `.lattice.json`.
     */
    latticeJson(): string;
    /**
     * The user's control points (x, y, z per node, index `i + nu*(j + nv*k)`).
     */
    latticePoints(): Float64Array;
    /**
     * The rest control points.
     */
    latticeRestPoints(): Float64Array;
    /**
     * Moves the listed nodes by `(dx, dy, dz)`.
     */
    moveNodes(nodes: Uint32Array | number[], dx: number, dy: number, dz: number): void;
    /**
     * Unit vertex normals of the deformed mesh.
     */
    normals(): Float32Array;
    /**
     * Pins the rest-surface point nearest to `point` where the current (deformed) mesh shows
     * it, so later edits keep it there; returns its index among drags and pins.
     */
    pin(point: Float64Array | number[]): number;
    /**
     * Deformed positions in f64.
     */
    positions64(): Float64Array;
    /**
     * Deformed positions after the last `update()` (rest positions before).
     */
    positions(): Float32Array;
    /**
     * Applies a preset (`twist`, `bend` in degrees; `taper`, `squash` factors) along a box
     * axis (`x`, `y`, `z`).
     */
    preset(name: string, axis: string, amount: number): void;
    /**
     * The last update's report as camelCase JSON (`FrameReport`; `null` before the first).
     */
    report(): string;
    /**
     * Puts every control point back at rest and clears drags and pins.
     */
    resetLattice(): void;
    /**
     * Moves the target of drag `index`.
     */
    setDragTarget(index: number, target: Float64Array | number[]): void;
    /**
     * Loads a `.lattice.json` as the user's lattice (`Session::load_lattice_json`).
     */
    setLatticeJson(text: string): void;
    /**
     * Replaces the user's control points.
     */
    setLatticePoints(points: Float64Array | number[]): void;
    /**
     * Axes of the volume correction: `xyz`, `xy`, `z`, ... or `none`.
     */
    setPreserve(axes: string): void;
    /**
     * The volume to keep (`undefined`: the rest volume).
     */
    setReferenceVolume(volume?: number | null): void;
    /**
     * Sets both weight settings: a falloff (`center` `[x, y, z]` and `radius`; no `center`:
     * none) and fixed nodes (one byte per node, non-zero = fixed; empty: none).
     */
    setWeights(center: Float64Array | number[] | null | undefined, radius: number, fixed: Uint8Array | number[]): void;
    /**
     * Deforms by the user's lattice and corrects the volume on the current backend, with the
     * session's fallback to the CPU (`Session::finish_frame`). The session stays usable while
     * the GPU works: edits apply to the next frame; a new lattice structure is refused (`busy`).
     * `readback: false` keeps a WebGPU frame's outputs on the GPU (`gpuOutputs()`), reading
     * back only its 144-byte state (`Session::begin_frame_on_gpu`).
     */
    update(readback?: boolean | null): Promise<any>;
    /**
     * Validation of the mesh as camelCase JSON.
     */
    validation(): string;
    /**
     * Why that backend was chosen (or fallen back to).
     */
    readonly backendReason: string;
    /**
     * `webgpu` or `cpu`.
     */
    readonly backend: string;
    readonly faceCount: number;
    /**
     * Whether `positions()` and `normals()` are the last update's (false after one kept on
     * the GPU).
     */
    readonly positionsCurrent: boolean;
    /**
     * The volume-correction axes, e.g. `xyz` (`none` when off).
     */
    readonly preserve: string;
    /**
     * The volume to keep, or `undefined` for the rest volume.
     */
    readonly referenceVolume: number | undefined;
    readonly vertexCount: number;
}

/**
 * Installs the panic hook (idempotent; called by `init()`).
 */
export function installPanicHook(): void;

/**
 * The message of the last panic, if any.
 */
export function lastPanic(): string | undefined;

/**
 * Whether this environment exposes WebGPU (`navigator.gpu`). An adapter may still be missing.
 */
export function webgpuExposed(): boolean;

export type InitInput = RequestInfo | URL | Response | BufferSource | WebAssembly.Module;

export interface InitOutput {
    readonly memory: WebAssembly.Memory;
    readonly __wbg_wasmdeformer_free: (a: number, b: number) => void;
    readonly installPanicHook: () => void;
    readonly lastPanic: () => [number, number];
    readonly wasmdeformer_backend: (a: number) => [number, number];
    readonly wasmdeformer_backendReason: (a: number) => [number, number];
    readonly wasmdeformer_clearDrags: (a: number) => void;
    readonly wasmdeformer_configure: (a: number, b: number, c: number) => [number, number];
    readonly wasmdeformer_correctedLatticeJson: (a: number) => [number, number];
    readonly wasmdeformer_correctedPoints: (a: number) => any;
    readonly wasmdeformer_destroyDeviceForTesting: (a: number) => void;
    readonly wasmdeformer_drag: (a: number, b: number, c: number, d: number, e: number) => [number, number, number];
    readonly wasmdeformer_exportMesh: (a: number, b: number, c: number) => [number, number, number];
    readonly wasmdeformer_faceCount: (a: number) => number;
    readonly wasmdeformer_foldedVertices: (a: number) => [number, number, number];
    readonly wasmdeformer_fromArrays: (a: number, b: number, c: number, d: number, e: number, f: number) => any;
    readonly wasmdeformer_fromBytes: (a: number, b: number, c: number, d: number, e: number, f: number) => any;
    readonly wasmdeformer_gpuOutputs: (a: number) => any;
    readonly wasmdeformer_indices: (a: number) => any;
    readonly wasmdeformer_injectGpuFaultForTesting: (a: number, b: number, c: number) => void;
    readonly wasmdeformer_jacobianDeterminants: (a: number) => any;
    readonly wasmdeformer_latticeDims: (a: number) => any;
    readonly wasmdeformer_latticeJson: (a: number) => [number, number];
    readonly wasmdeformer_latticePoints: (a: number) => any;
    readonly wasmdeformer_latticeRestPoints: (a: number) => any;
    readonly wasmdeformer_moveNodes: (a: number, b: number, c: number, d: number, e: number, f: number) => [number, number];
    readonly wasmdeformer_normals: (a: number) => any;
    readonly wasmdeformer_pin: (a: number, b: number, c: number) => [number, number, number];
    readonly wasmdeformer_positions: (a: number) => any;
    readonly wasmdeformer_positions64: (a: number) => any;
    readonly wasmdeformer_positionsCurrent: (a: number) => number;
    readonly wasmdeformer_preserve: (a: number) => [number, number];
    readonly wasmdeformer_preset: (a: number, b: number, c: number, d: number, e: number, f: number) => [number, number];
    readonly wasmdeformer_referenceVolume: (a: number) => [number, number];
    readonly wasmdeformer_report: (a: number) => [number, number, number, number];
    readonly wasmdeformer_resetLattice: (a: number) => void;
    readonly wasmdeformer_setDragTarget: (a: number, b: number, c: number, d: number) => [number, number];
    readonly wasmdeformer_setLatticeJson: (a: number, b: number, c: number) => [number, number];
    readonly wasmdeformer_setLatticePoints: (a: number, b: number, c: number) => [number, number];
    readonly wasmdeformer_setPreserve: (a: number, b: number, c: number) => [number, number];
    readonly wasmdeformer_setReferenceVolume: (a: number, b: number, c: number) => [number, number];
    readonly wasmdeformer_setWeights: (a: number, b: number, c: number, d: number, e: number, f: number) => [number, number];
    readonly wasmdeformer_update: (a: number, b: number) => any;
    readonly wasmdeformer_validation: (a: number) => [number, number, number, number];
    readonly wasmdeformer_vertexCount: (a: number) => number;
    readonly webgpuExposed: () => number;
    readonly wasm_bindgen__convert__closures_____invoke__h062effbacccbd3e1: (a: number, b: number, c: any, d: any) => void;
    readonly wasm_bindgen__convert__closures_____invoke__h28c22642f9dc8dc8: (a: number, b: number, c: any) => [number, number];
    readonly wasm_bindgen__convert__closures_____invoke__h28c22642f9dc8dc8_49: (a: number, b: number, c: any) => [number, number];
    readonly wasm_bindgen__convert__closures_____invoke__h28c22642f9dc8dc8_50: (a: number, b: number, c: any) => [number, number];
    readonly wasm_bindgen__convert__closures_____invoke__h3e841ea9315ca04f: (a: number, b: number, c: any) => [number, number];
    readonly wasm_bindgen__convert__closures_____invoke__h1f05f78a1affb9ab: (a: number, b: number, c: any) => void;
    readonly wasm_bindgen__convert__closures_____invoke__h1f05f78a1affb9ab_48: (a: number, b: number, c: any) => void;
    readonly __wbindgen_malloc: (a: number, b: number) => number;
    readonly __wbindgen_realloc: (a: number, b: number, c: number, d: number) => number;
    readonly __wbindgen_free: (a: number, b: number, c: number) => void;
    readonly __wbindgen_exn_store: (a: number) => void;
    readonly __externref_table_alloc: () => number;
    readonly __wbindgen_externrefs: WebAssembly.Table;
    readonly __wbindgen_destroy_closure: (a: number, b: number) => void;
    readonly __externref_table_dealloc: (a: number) => void;
    readonly __wbindgen_start: () => void;
}

export type SyncInitInput = BufferSource | WebAssembly.Module;

/**
 * Instantiates the given `module`, which can either be bytes or
 * a precompiled `WebAssembly.Module`.
 *
 * @param {{ module: SyncInitInput }} module - Passing `SyncInitInput` directly is deprecated.
 *
 * @returns {InitOutput}
 */
export function initSync(module: { module: SyncInitInput } | SyncInitInput): InitOutput;

/**
 * If `module_or_path` is {RequestInfo} or {URL}, makes a request and
 * for everything else, calls `WebAssembly.instantiate` directly.
 *
 * @param {{ module_or_path: InitInput | Promise<InitInput> }} module_or_path - Passing `InitInput` directly is deprecated.
 *
 * @returns {Promise<InitOutput>}
 */
export default function __wbg_init (module_or_path?: { module_or_path: InitInput | Promise<InitInput> } | InitInput | Promise<InitInput>): Promise<InitOutput>;
