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
export { Deformer } from './deformer.js';
export type {
  Vec3,
  Backend,
  BackendChoice,
  VolumeScope,
  PreserveAxes,
  PresetName,
  Axis,
  MeshFormat,
  LatticeOptions,
  DeformerOptions,
  MeshArrays,
  MeshInput,
  VolumeSummary,
  Report,
  UpdateOptions,
  GpuOutputs,
  Validation,
  WeightOptions,
  LatticeFile,
  Lattice,
  Take,
  TakeKey,
  TakePreset,
  BakeReport,
  BakeOptions,
  BakeProgress,
  BakedFrames,
} from './types.js';
