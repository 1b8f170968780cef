/**
 * One `BufferGeometry` drawn from a {@link Deformer}'s frames: each geometry vertex takes the
 * position (and normal) of one deformer vertex through a vertex map. {@link IsovolGeometry}
 * holds one; {@link IsovolScene} one per mesh of a loaded asset. Writing happens on the CPU
 * ({@link GeometryBinding.apply}) or, for a WebGPU frame kept on the GPU, by a small compute
 * pass that gathers the deformer's output buffers into the renderer's vertex buffers
 * ({@link GeometryBinding.applyOnGpu}).
 *
 * @module
 */

import type { BufferAttribute, BufferGeometry, InterleavedBufferAttribute } from 'three';
import type { Deformer, GpuOutputs } from './index.js';
import { invalidArgument } from './errors.js';

/** What a CPU write does with the `normal` attribute. */
export type NormalsMode = 'deformer' | 'compute' | 'none';

type Attribute = BufferAttribute | InterleavedBufferAttribute;

/** A geometry, the deformer it shows and the map from its vertices to the deformer's. */
export class GeometryBinding {
  /** The geometry written to. */
  readonly geometry: BufferGeometry;
  /** The deformer whose frames it shows (not owned: disposing the binding leaves it). */
  readonly deformer: Deformer;
  /** For each geometry vertex, the deformer vertex it shows. */
  readonly vertexMap: Uint32Array;
  #gpu: GatherPass | undefined;

  constructor(geometry: BufferGeometry, deformer: Deformer, vertexMap: Uint32Array) {
    this.geometry = geometry;
    this.deformer = deformer;
    this.vertexMap = vertexMap;
  }

  /**
   * Writes a frame into the geometry on the CPU: `positions` (default: the deformer's current
   * ones) and, per `normals`, the deformer's smooth normals (`deformer`; pass `deformerNormals`
   * to reuse one read), three's `computeVertexNormals()` (`compute`: keeps the hard edges of
   * split vertices) or nothing. Sets `needsUpdate` and refreshes bounding volumes the geometry had.
   */
  apply(normals: NormalsMode = 'deformer', positions?: Float32Array, deformerNormals?: Float32Array): void {
    const g = this.geometry;
    const map = this.vertexMap;
    const position = g.getAttribute('position') as Attribute;
    scatter(position, positions ?? this.deformer.positions(), map);
    if (normals === 'deformer') {
      let normal = g.getAttribute('normal') as Attribute | undefined;
      if (normal === undefined || normal === null || normal.itemSize !== 3 || normal.count !== position.count) {
        g.computeVertexNormals(); // creates a normal attribute of the geometry's own three
        normal = g.getAttribute('normal') as Attribute;
      }
      scatter(normal, deformerNormals ?? this.deformer.normals(), map);
    } else if (normals === 'compute') {
      g.computeVertexNormals();
    }
    if (g.boundingBox !== null) g.computeBoundingBox();
    if (g.boundingSphere !== null) g.computeBoundingSphere();
  }

  /**
   * Whether {@link GeometryBinding.applyOnGpu} can write the current WebGPU frame into
   * `renderer`'s buffers: the deformer computes on the renderer's device, and the renderer has
   * uploaded the geometry's plain f32 `position` (and, with `normals`, `normal`) attributes.
   */
  gpuReady(renderer: unknown, normals: boolean): boolean {
    return this.#targets(renderer, normals) !== null;
  }

  /**
   * Gathers the deformer's WebGPU output buffers into the renderer's `position` (and, with
   * `normals`, `normal`) buffers on the GPU: no CPU copy. Returns `false` (and writes nothing)
   * where that does not apply (see {@link GeometryBinding.gpuReady}). The geometry's CPU arrays
   * and bounding volumes keep the last CPU-written frame's.
   */
  applyOnGpu(renderer: unknown, normals: boolean): boolean {
    const targets = this.#targets(renderer, normals);
    if (targets === null) return false;
    const { out, positions, normals: normalsBuffer } = targets;
    const device = out.device;
    const n = this.vertexMap.length;
    if (this.#gpu === undefined || this.#gpu.device !== device || this.#gpu.source !== out.positions) {
      this.#gpu?.destroy();
      this.#gpu = gatherPass(device, out, this.vertexMap);
    }
    const g = this.#gpu;
    const groups = Math.ceil(n / 64);
    const encoder = device.createCommandEncoder();
    const pass = encoder.beginComputePass();
    pass.setPipeline(g.pipeline);
    pass.setBindGroup(0, g.positions);
    pass.dispatchWorkgroups(Math.min(groups, 65535), Math.ceil(groups / 65535));
    if (normalsBuffer !== null) {
      pass.setBindGroup(0, g.normals);
      pass.dispatchWorkgroups(Math.min(groups, 65535), Math.ceil(groups / 65535));
    }
    pass.end();
    encoder.copyBufferToBuffer(g.positionsOut, 0, positions, 0, 12 * n);
    if (normalsBuffer !== null) encoder.copyBufferToBuffer(g.normalsOut, 0, normalsBuffer, 0, 12 * n);
    device.queue.submit([encoder.finish()]);
    return true;
  }

  /** Frees the gather pass's GPU buffers (the geometry and the deformer stay). Idempotent. */
  dispose(): void {
    this.#gpu?.destroy();
    this.#gpu = undefined;
  }

  /** The renderer's GPU buffers of `position` (and `normal`) when the GPU path applies. */
  #targets(renderer: unknown, normals: boolean): GpuTargets | null {
    const backend = (renderer as { backend?: ThreeBackend } | null)?.backend;
    if (backend === undefined || backend === null || this.deformer.disposed) return null;
    const out = this.deformer.gpu as GpuOutputs<GpuDevice, GpuBuffer> | null;
    if (out === null || backend.device !== out.device) return null;
    const buffer = (name: string): GpuBuffer | null => {
      const a = this.geometry.getAttribute(name) as Attribute | undefined;
      if (a === undefined || a === null || a.itemSize !== 3 || a.count !== this.vertexMap.length) return null;
      const plain = a as BufferAttribute;
      if (('isInterleavedBufferAttribute' in a && a.isInterleavedBufferAttribute) || !(plain.array instanceof Float32Array) || plain.normalized) return null;
      return backend.get(backend.getBufferAttribute?.(a) ?? a)?.buffer ?? null;
    };
    const positions = buffer('position');
    const normalsBuffer = normals ? buffer('normal') : null;
    if (positions === null || (normals && normalsBuffer === null)) return null;
    return { out, positions, normals: normalsBuffer };
  }
}

// The few WebGPU and three.js WebGPU-backend members the GPU path uses (no @webgpu/types).
type GpuBuffer = object;
type GpuBindGroup = object;
interface GpuDevice {
  createBuffer(d: { size: number; usage: number; mappedAtCreation?: boolean }): GpuBuffer & { getMappedRange(): ArrayBuffer; unmap(): void; destroy(): void };
  createShaderModule(d: { code: string }): object;
  createComputePipeline(d: { layout: 'auto'; compute: { module: object; entryPoint: string } }): { getBindGroupLayout(i: number): object };
  createBindGroup(d: { layout: object; entries: Array<{ binding: number; resource: { buffer: GpuBuffer } }> }): GpuBindGroup;
  createCommandEncoder(): {
    beginComputePass(): {
      setPipeline(p: object): void;
      setBindGroup(i: number, g: GpuBindGroup): void;
      dispatchWorkgroups(x: number, y?: number): void;
      end(): void;
    };
    copyBufferToBuffer(src: GpuBuffer, srcOffset: number, dst: GpuBuffer, dstOffset: number, size: number): void;
    finish(): object;
  };
  queue: { submit(b: object[]): void };
}
interface ThreeBackend {
  device?: unknown;
  get(o: object): { buffer?: GpuBuffer } | undefined;
  getBufferAttribute?(a: object): object;
}
interface GpuTargets {
  out: GpuOutputs<GpuDevice, GpuBuffer>;
  positions: GpuBuffer;
  normals: GpuBuffer | null;
}
interface GatherPass {
  device: GpuDevice;
  source: GpuBuffer;
  pipeline: object;
  positions: GpuBindGroup;
  normals: GpuBindGroup;
  positionsOut: GpuBuffer;
  normalsOut: GpuBuffer;
  destroy(): void;
}

/** Geometry vertex `v` takes deformer vertex `map[v]`'s three floats. */
const GATHER_WGSL = `
@group(0) @binding(0) var<storage, read> src: array<f32>;
@group(0) @binding(1) var<storage, read> map: array<u32>;
@group(0) @binding(2) var<storage, read_write> dst: array<f32>;
@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) n: vec3<u32>) {
  let v = id.x + id.y * n.x * 64u;
  if (v >= arrayLength(&map)) { return; }
  let w = map[v];
  dst[3u * v] = src[3u * w];
  dst[3u * v + 1u] = src[3u * w + 1u];
  dst[3u * v + 2u] = src[3u * w + 2u];
}`;

// GPUBufferUsage STORAGE | COPY_SRC and STORAGE | COPY_DST as numbers, so that this module
// loads where WebGPU is missing.
const STORAGE_COPY_SRC = 0x80 | 0x04;
const STORAGE_COPY_DST = 0x80 | 0x08;

/** The gather pipeline and its buffers for one deformer output (rebuilt when the outputs change). */
function gatherPass(device: GpuDevice, out: GpuOutputs<GpuDevice, GpuBuffer>, vertexMap: Uint32Array): GatherPass {
  const module = device.createShaderModule({ code: GATHER_WGSL });
  const pipeline = device.createComputePipeline({ layout: 'auto', compute: { module, entryPoint: 'main' } });
  const map = device.createBuffer({ size: Math.max(4, vertexMap.byteLength), usage: STORAGE_COPY_DST, mappedAtCreation: true });
  new Uint32Array(map.getMappedRange()).set(vertexMap);
  map.unmap();
  const size = Math.max(16, 12 * vertexMap.length);
  const positionsOut = device.createBuffer({ size, usage: STORAGE_COPY_SRC });
  const normalsOut = device.createBuffer({ size, usage: STORAGE_COPY_SRC });
  const group = (src: GpuBuffer, dst: GpuBuffer): GpuBindGroup =>
    device.createBindGroup({
      layout: pipeline.getBindGroupLayout(0),
      entries: [
        { binding: 0, resource: { buffer: src } },
        { binding: 1, resource: { buffer: map } },
        { binding: 2, resource: { buffer: dst } },
      ],
    });
  return {
    device,
    source: out.positions,
    pipeline,
    positions: group(out.positions, positionsOut),
    normals: group(out.normals, normalsOut),
    positionsOut,
    normalsOut,
    destroy: () => {
      map.destroy();
      positionsOut.destroy();
      normalsOut.destroy();
    },
  };
}

/** Writes per-deformer-vertex vectors to every geometry vertex (`needsUpdate` set). */
export function scatter(attr: Attribute, values: Float32Array, map: Uint32Array): void {
  const n = map.length;
  if (attr.count !== n) {
    throw invalidArgument('geometry', `its vertex count changed (${attr.count}, was ${n})`);
  }
  const plain = attr as BufferAttribute;
  if (!('isInterleavedBufferAttribute' in attr && attr.isInterleavedBufferAttribute) && plain.array instanceof Float32Array && !plain.normalized) {
    const a = plain.array;
    for (let v = 0; v < n; v++) {
      const w = 3 * (map[v] as number);
      a[3 * v] = values[w] as number;
      a[3 * v + 1] = values[w + 1] as number;
      a[3 * v + 2] = values[w + 2] as number;
    }
  } else {
    for (let v = 0; v < n; v++) {
      const w = 3 * (map[v] as number);
      attr.setXYZ(v, values[w] as number, values[w + 1] as number, values[w + 2] as number);
    }
  }
  attr.needsUpdate = true;
}
