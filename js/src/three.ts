/**
 * three.js adapter: deform a `BufferGeometry` in place.
 *
 * ```js
 * import { createDeformer } from 'isovol/three';
 * const g = await createDeformer(mesh.geometry, { dims: 6 });
 * g.lattice.preset('bend', 'y', 60);
 * await g.update();   // writes position/normal in place (needsUpdate = true)
 * ```
 *
 * The lattice gizmo — {@link LatticeHelper} (the cage, drawn) and {@link LatticeControls}
 * (its pointer gestures, in the shape of `TransformControls`) — comes from here too.
 *
 * `three` is an optional peer dependency of the package: this module imports it (the helper
 * is an `Object3D`), the core `isovol` module never does.
 *
 * @module
 */

import type { BufferAttribute, BufferGeometry, InterleavedBufferAttribute } from 'three';
import { Deformer, type DeformerOptions, type Lattice } from './index.js';
import { invalidArgument } from './errors.js';
import { GeometryBinding, type NormalsMode } from './geometryBinding.js';

export { GeometryBinding, type NormalsMode } from './geometryBinding.js';
export { IsovolScene, type SceneBindOptions } from './sceneBinding.js';

export { LatticeHelper, type LatticeHelperOptions } from './latticeHelper.js';
export {
  LatticeControls,
  type LatticeAxis,
  type LatticeControlsEventMap,
  type LatticeControlsMode,
  type LatticeControlsOptions,
  type LatticeEditKind,
} from './latticeControls.js';

/** Options of {@link createDeformer}: the deformer's options, plus how to write normals. */
export interface GeometryDeformerOptions extends Omit<DeformerOptions, 'name'> {
  /**
   * What `update()` does with the `normal` attribute: `deformer` (default) writes the
   * deformer's smooth normals (welded vertices share one normal; the attribute is created if
   * missing), `compute` calls `geometry.computeVertexNormals()` (keeps hard edges of split
   * vertices), `none` leaves it alone.
   */
  normals?: NormalsMode;
  /**
   * Vertices closer than this fraction of the bounding-box diagonal are welded into one
   * (default 1e-9: identical positions up to rounding, which closes the trigonometric seams of
   * three's Sphere/Torus/Cylinder/Capsule geometries; 0: bit-identical positions only).
   */
  weldTolerance?: number;
}

type Attribute = BufferAttribute | InterleavedBufferAttribute;

/**
 * A `BufferGeometry` bound to a {@link Deformer}. Vertices with identical positions (up to
 * `weldTolerance`) are welded for the deformer's topology (non-indexed geometry, or split
 * vertices at UV or normal seams, would otherwise be open), and {@link IsovolGeometry.vertexMap} maps each geometry
 * vertex to its welded vertex. Coordinates are the geometry's (local) coordinates.
 */
export class IsovolGeometry {
  /** The geometry written to by {@link IsovolGeometry.update}. */
  readonly geometry: BufferGeometry;
  /** The deformer (drags, pins, weights, volume, export, ...). */
  readonly deformer: Deformer;
  /** For each vertex of the geometry, the index of its welded vertex in the deformer. */
  readonly vertexMap: Uint32Array;
  /** The welded rest positions (x, y, z per deformer vertex, f64): where drags are measured from. */
  readonly restPositions: Float64Array;
  readonly #normals: NormalsMode;
  readonly #binding: GeometryBinding;

  private constructor(geometry: BufferGeometry, deformer: Deformer, map: Uint32Array, rest: Float64Array, normals: NormalsMode) {
    this.geometry = geometry;
    this.deformer = deformer;
    this.vertexMap = map;
    this.restPositions = rest;
    this.#normals = normals;
    this.#binding = new GeometryBinding(geometry, deformer, map);
  }

  /** Same as {@link createDeformer}. */
  static async create(geometry: BufferGeometry, options: GeometryDeformerOptions = {}): Promise<IsovolGeometry> {
    if (geometry === null || typeof geometry !== 'object' || typeof geometry.getAttribute !== 'function') {
      throw invalidArgument('geometry', 'must be a THREE.BufferGeometry');
    }
    const { normals = 'deformer', weldTolerance = 1e-9, ...rest } = options ?? {};
    if (normals !== 'deformer' && normals !== 'compute' && normals !== 'none') {
      throw invalidArgument('options.normals', `\`${String(normals)}\`: use deformer, compute or none`);
    }
    if (typeof weldTolerance !== 'number' || !(weldTolerance >= 0) || !(weldTolerance < 0.1)) {
      throw invalidArgument('options.weldTolerance', `must be a number in [0, 0.1), got ${String(weldTolerance)}`);
    }
    const position = geometry.getAttribute('position') as Attribute | undefined;
    if (position === undefined || position === null) throw invalidArgument('geometry', 'has no position attribute');
    if (position.itemSize !== 3) throw invalidArgument('geometry.position', `itemSize is ${position.itemSize}, not 3`);
    const { positions, map } = weld(position, weldTolerance);
    const indices = triangles(geometry, position.count, map);
    const deformer = await Deformer.create({ positions, indices }, rest);
    return new IsovolGeometry(geometry, deformer, map, positions, normals);
  }

  /** The deformer's lattice. */
  get lattice(): Lattice {
    return this.deformer.lattice;
  }

  /**
   * Runs {@link Deformer.update} and writes the result into the geometry. By default the
   * positions come back to the CPU and {@link IsovolGeometry.apply} writes them. With
   * `{ renderer }`, a three.js `WebGPURenderer` whose device the deformer computes on (create
   * it with `{ device: renderer.backend.device }`) and which has drawn this geometry once, the
   * frame stays on the GPU: a small compute pass gathers the welded vertices into the geometry's
   * vertex order and a GPU-side copy writes them into the renderer's `position` / `normal`
   * buffers — no CPU copy, nothing mapped but the frame state. The geometry's CPU arrays and
   * bounding volumes then keep the last read-back frame's (disable frustum culling for large
   * deformations, or run `update()` without a renderer to bring them up to date). Where the GPU
   * path does not apply (the CPU backend, another device, attributes not yet uploaded,
   * interleaved or non-f32 attributes, `normals: 'compute'`) it reads back as without one.
   */
  async update(options: GeometryUpdateOptions = {}): Promise<void> {
    const renderer = options.renderer;
    const onGpu = renderer !== undefined && this.#normals !== 'compute' && this.#binding.gpuReady(renderer, this.#normals === 'deformer');
    if (!onGpu) {
      await this.deformer.update();
      this.apply();
      return;
    }
    await this.deformer.update({ readback: false });
    // A frame redone on the CPU (fallback) has its positions on the CPU.
    if (this.deformer.report?.exact !== false || !this.#binding.applyOnGpu(renderer, this.#normals === 'deformer')) {
      if (!this.deformer.positionsCurrent) await this.deformer.measure();
      this.apply();
    }
  }

  /**
   * Writes the deformer's current positions (and normals, per the `normals` option) into the
   * geometry's attributes, sets `needsUpdate`, and recomputes bounding box/sphere where the
   * geometry had them.
   */
  apply(): void {
    this.#binding.apply(this.#normals);
  }

  /** Frees the deformer and the GPU gather pass (the geometry stays as it is, and is the caller's to dispose). */
  dispose(): void {
    this.#binding.dispose();
    this.deformer.dispose();
  }
}

/** Options of {@link IsovolGeometry.update}. */
export interface GeometryUpdateOptions {
  /** A three.js `WebGPURenderer` drawing this geometry on the deformer's device: the frame goes to its buffers on the GPU. */
  renderer?: unknown;
}

/**
 * Wraps a `BufferGeometry` (indexed or not) in a deformer: see {@link IsovolGeometry}.
 * `update()` writes `position` and `normal` in place.
 */
export function createDeformer(geometry: BufferGeometry, options?: GeometryDeformerOptions): Promise<IsovolGeometry> {
  return IsovolGeometry.create(geometry, options);
}

/**
 * Welds vertices closer than `tolerance` × bounding-box diagonal (Chebyshev distance; 0:
 * identical positions only, -0 = 0): each vertex maps to the first vertex of its cluster, found
 * through a hash grid of cells at least `tolerance` wide (27 neighbouring cells), so it is
 * linear in the vertex count.
 */
function weld(attr: Attribute, tolerance: number): { positions: Float64Array; map: Uint32Array } {
  const count = attr.count;
  const xyz = new Float64Array(count * 3);
  const lo = [Infinity, Infinity, Infinity];
  const hi = [-Infinity, -Infinity, -Infinity];
  for (let v = 0; v < count; v++) {
    for (let a = 0; a < 3; a++) {
      const c = (a === 0 ? attr.getX(v) : a === 1 ? attr.getY(v) : attr.getZ(v)) + 0;
      xyz[3 * v + a] = c;
      if (c < (lo[a] as number)) lo[a] = c;
      if (c > (hi[a] as number)) hi[a] = c;
    }
  }
  const diagonal = Math.hypot((hi[0] as number) - (lo[0] as number), (hi[1] as number) - (lo[1] as number), (hi[2] as number) - (lo[2] as number));
  const tol = Number.isFinite(diagonal) ? tolerance * diagonal : 0;
  // Exact welding hashes the coordinates' bits; tolerant welding hashes grid cells of size
  // `cell` (>= tol, and coarse enough that cell coordinates stay small integers).
  const cell = tol > 0 ? Math.max(tol, diagonal * 2 ** -20) : 0;
  let cap = 16;
  while (cap < count * 2) cap *= 2;
  const keys = new Float64Array(cap * 3); // the cell (or exact position) of each table slot
  const head = new Int32Array(cap).fill(-1); // first representative in that slot's cell
  const next = new Int32Array(count).fill(-1); // next representative in the same cell
  const out = new Float64Array(count * 3);
  const map = new Uint32Array(count);
  const f = new Float64Array(1);
  const u = new Uint32Array(f.buffer);
  const slot = (x: number, y: number, z: number, insert: boolean): number => {
    let h = 0x811c9dc5;
    for (const c of [x, y, z]) {
      f[0] = c;
      h = Math.imul(h ^ (u[0] as number), 0x9e3779b1);
      h = Math.imul(h ^ (u[1] as number), 0x85ebca77);
    }
    h = (h ^ (h >>> 15)) & (cap - 1);
    for (;;) {
      if (head[h] === -1) return insert ? h : -1;
      if (keys[3 * h] === x && keys[3 * h + 1] === y && keys[3 * h + 2] === z) return h;
      h = (h + 1) & (cap - 1);
    }
  };
  let n = 0;
  for (let v = 0; v < count; v++) {
    const x = xyz[3 * v] as number;
    const y = xyz[3 * v + 1] as number;
    const z = xyz[3 * v + 2] as number;
    const cx = cell > 0 ? Math.floor((x - (lo[0] as number)) / cell) : x;
    const cy = cell > 0 ? Math.floor((y - (lo[1] as number)) / cell) : y;
    const cz = cell > 0 ? Math.floor((z - (lo[2] as number)) / cell) : z;
    let found = -1;
    // The vertex's own cell first (where duplicates are), then its 26 neighbours.
    for (let o = 0; o < (cell > 0 ? 81 : 3) && found < 0; o += 3) {
      const s = slot(cx + (NEIGHBOURS[o] as number), cy + (NEIGHBOURS[o + 1] as number), cz + (NEIGHBOURS[o + 2] as number), false);
      for (let k = s < 0 ? -1 : (head[s] as number); k >= 0; k = next[k] as number) {
        if (
          Math.abs((out[3 * k] as number) - x) <= tol &&
          Math.abs((out[3 * k + 1] as number) - y) <= tol &&
          Math.abs((out[3 * k + 2] as number) - z) <= tol
        ) {
          found = k;
          break;
        }
      }
    }
    if (found < 0) {
      const s = slot(cx, cy, cz, true);
      keys[3 * s] = cx;
      keys[3 * s + 1] = cy;
      keys[3 * s + 2] = cz;
      next[n] = head[s] as number;
      head[s] = n;
      out[3 * n] = x;
      out[3 * n + 1] = y;
      out[3 * n + 2] = z;
      found = n++;
    }
    map[v] = found;
  }
  return { positions: out.subarray(0, 3 * n), map };
}

/** Cell offsets: (0, 0, 0) first, then the 26 neighbours. */
const NEIGHBOURS = Int8Array.from(
  [[0, 0, 0]].concat(
    [-1, 0, 1].flatMap((x) => [-1, 0, 1].flatMap((y) => [-1, 0, 1].map((z) => [x, y, z]))).filter(([x, y, z]) => x !== 0 || y !== 0 || z !== 0),
  ).flat(),
);

/** The welded triangles (faces that collapse under welding are dropped: they enclose nothing). */
function triangles(g: BufferGeometry, count: number, map: Uint32Array): Uint32Array {
  const index = g.index;
  const m = index === null ? count : index.count;
  if (m % 3 !== 0) {
    throw invalidArgument(index === null ? 'geometry.position' : 'geometry.index', `${m} vertices/indices is not a whole number of triangles`);
  }
  const out = new Uint32Array(m);
  let t = 0;
  for (let f = 0; f < m; f += 3) {
    const a = index === null ? f : index.getX(f);
    const b = index === null ? f + 1 : index.getX(f + 1);
    const c = index === null ? f + 2 : index.getX(f + 2);
    if (!(a < count && b < count && c < count && a >= 0 && b >= 0 && c >= 0)) {
      throw invalidArgument('geometry.index', `triangle ${f / 3} refers to a vertex past ${count - 1}`);
    }
    const A = map[a] as number;
    const B = map[b] as number;
    const C = map[c] as number;
    if (A === B || B === C || A === C) continue;
    out[t++] = A;
    out[t++] = B;
    out[t++] = C;
  }
  return out.subarray(0, t);
}
