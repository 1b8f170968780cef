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

import type { AnimationClip, BufferAttribute, BufferGeometry, InterleavedBufferAttribute } from 'three';
import { Deformer, type DeformerOptions, type Lattice, type Take } from './index.js';
import { IsovolError, invalidArgument, toIsovolError } from './errors.js';
import { init, lastPanic, wasm } from './wasm.js';
import { GeometryBinding, type NormalsMode } from './geometryBinding.js';
import {
  checkMesh,
  checkName,
  checkOwnMorphs,
  morphClip,
  removeMorphs,
  takeName,
  writeMorphs,
  type BakeAnimationOptions,
  type BakedMorphs,
} from './bakeAnimation.js';

export { GeometryBinding, type NormalsMode } from './geometryBinding.js';
export { type BakeAnimationOptions } from './bakeAnimation.js';
export { IsovolScene, type SceneBindOptions } from './sceneBinding.js';

export { LatticeHelper, type LatticeHelperOptions } from './latticeHelper.js';
export {
  LatticeControls,
  type LatticeAxis,
  type LatticeControlsEventMap,
  type LatticeControlsMode,
  type LatticeControlsOptions,
  type LatticeEditKind,
  type LatticeTarget,
} from './latticeControls.js';
export { closestOnLine, inRectangle, pointOnTriangle, rayPlane, raycastTriangles, type TriangleHit, type Vec3Like } from './picking.js';
export { LATTICE_GESTURES, type LatticeGesture } from './gestures.js';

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
  #baked: BakedMorphs | null = null;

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
    await init();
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
    this.clearBake();
    // A frame redone on the CPU (fallback) has its positions on the CPU.
    if (this.deformer.report?.exact !== false || !this.#binding.applyOnGpu(renderer, this.#normals === 'deformer')) {
      if (!this.deformer.positionsCurrent) await this.deformer.measure();
      this.apply();
    }
  }

  /**
   * Writes the deformer's current positions (and normals, per the `normals` option) into the
   * geometry's attributes, sets `needsUpdate`, and recomputes bounding box/sphere where the
   * geometry had them. A bake's morph targets are removed first ({@link IsovolGeometry.clearBake}):
   * a deformed base with the bake's deltas on top would draw neither.
   */
  apply(): void {
    this.clearBake();
    this.#binding.apply(this.#normals);
  }

  /**
   * Bakes a take ({@link Deformer.bakeFrames}: every sample solved exactly with the deformer's
   * current settings) into the geometry as three.js morph targets, and returns the
   * `AnimationClip` that plays them — what {@link Deformer.bake} writes into a glb, as three.js
   * objects: `AnimationMixer` plays it, `GLTFExporter` writes it
   * (`exporter.parseAsync(mesh, { binary: true, animations: [clip] })`).
   *
   * Written into the geometry: `position` at the rest pose (in place, `needsUpdate`);
   * `morphAttributes.position`, one `Float32BufferAttribute` per sample of `f32` deltas
   * (sample − rest) through {@link IsovolGeometry.vertexMap}, each named after its sample
   * (`key 2 @ 1.000 s`, `0.500 s`: `mesh.morphTargetDictionary`, and `extras.targetNames` in an
   * exported file); `morphTargetsRelative = true`; normals per the `normals` option —
   * `deformer`: the welded mesh's smooth area-weighted normals per sample (as
   * `deformer.normals()`), `compute`: three's `computeVertexNormals()` per sample (hard edges
   * kept), each with the rest pose's normals as `normal` and the samples' minus them as
   * `morphAttributes.normal`; `none`: no normal morphs. A bounding box/sphere the geometry had
   * is made to cover every sample. With `options.mesh` (the `Mesh` drawing this geometry) its
   * `updateMorphTargets()` is called (influences 0: the rest pose).
   *
   * The clip (named `options.name`, the take's `name` or `"isovol take"`; duration: the last
   * sample's time) has one `NumberKeyframeTrack` `<mesh.uuid>.morphTargetInfluences`
   * (`.morphTargetInfluences` without a mesh: for a mixer rooted at the mesh) over the samples'
   * times, `InterpolateLinear`, weight 1 on sample `k`'s target at its time: between two samples
   * a player draws their linear blend, whose volume error the report bounds
   * (`deformer.bakeReport.worstBlendError`).
   *
   * The bake stays until {@link IsovolGeometry.clearBake}, {@link IsovolGeometry.apply} or
   * {@link IsovolGeometry.update} (which remove it), or the next bake (which replaces it);
   * replacing or removing morph targets calls `geometry.dispose()`, since WebGLRenderer caches
   * them per geometry and target count (it uploads the geometry again at the next draw). A
   * geometry with morph targets of its own is refused (`invalid_argument` naming
   * `geometry.morphAttributes`), as is a `mesh` that does not draw this geometry
   * (`options.mesh`); bad takes throw as {@link Deformer.bake} does, and leave the geometry as it was.
   */
  async bakeAnimation(take: Take | string, options: BakeAnimationOptions = {}): Promise<AnimationClip> {
    if (this.deformer.disposed) throw new IsovolError('disposed', 'the deformer was disposed');
    if (options === null || typeof options !== 'object') throw invalidArgument('options', 'must be an object');
    const { mesh, name, ...bake } = options;
    const host = checkMesh(mesh, this.geometry);
    const clipName = checkName(name);
    checkOwnMorphs(this.geometry, this.#baked);
    const frames = await this.deformer.bakeFrames(take, bake);
    checkOwnMorphs(this.geometry, this.#baked); // again: the bake handed the thread back
    const target = { geometry: this.geometry, vertexMap: this.vertexMap, restPositions: this.restPositions, indices: this.deformer.indices(), normals: this.#normals };
    const previous = this.#baked;
    this.#baked = writeMorphs(target, frames, host);
    if (previous !== null) this.#baked.relative = previous.relative; // what clearBake restores: the value before any bake
    if (previous?.mesh && previous.mesh !== host && previous.mesh.geometry === this.geometry) previous.mesh.updateMorphTargets();
    return morphClip(clipName ?? takeName(take), frames.times, host?.uuid ?? '');
  }

  /**
   * Removes the last {@link IsovolGeometry.bakeAnimation}'s morph targets (only those), restores
   * `morphTargetsRelative`, clears the baked mesh's `morphTargetInfluences` and
   * `morphTargetDictionary`, and recomputes the bounding volumes the geometry has. `position`
   * stays at the rest pose until the next {@link IsovolGeometry.apply}/{@link IsovolGeometry.update}.
   * Does nothing without a bake.
   */
  clearBake(): void {
    const baked = this.#baked;
    if (baked === null) return;
    this.#baked = null;
    removeMorphs(this.geometry, baked);
  }

  /** Whether the geometry holds a bake's morph targets ({@link IsovolGeometry.bakeAnimation}, until {@link IsovolGeometry.clearBake}). */
  get baked(): boolean {
    return this.#baked !== null;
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
 * Welds the geometry's vertices with the Rust weld the file readers use (`weldPositions`:
 * bitwise-equal positions for `tolerance` 0, -0 = 0; else within `tolerance` × the bounding-box
 * diagonal): each vertex maps to its welded vertex, which sits where the first vertex of its
 * cluster does.
 */
function weld(attr: Attribute, tolerance: number): { positions: Float64Array; map: Uint32Array } {
  const count = attr.count;
  const xyz = new Float64Array(count * 3);
  const plain = attr as BufferAttribute;
  if (!('isInterleavedBufferAttribute' in attr && attr.isInterleavedBufferAttribute) && !plain.normalized && plain.array instanceof Float32Array) {
    xyz.set(plain.array.subarray(0, 3 * count));
  } else {
    for (let v = 0; v < count; v++) {
      xyz[3 * v] = attr.getX(v);
      xyz[3 * v + 1] = attr.getY(v);
      xyz[3 * v + 2] = attr.getZ(v);
    }
  }
  let map: Uint32Array;
  try {
    map = wasm().weldPositions(xyz, tolerance);
  } catch (e) {
    throw toIsovolError(e, lastPanic);
  }
  let n = 0;
  for (let v = 0; v < count; v++) if ((map[v] as number) >= n) n = (map[v] as number) + 1;
  const out = new Float64Array(3 * n);
  let next = 0;
  for (let v = 0; v < count && next < n; v++) {
    const w = map[v] as number;
    if (w !== next) continue; // welded vertices are numbered in order of first appearance
    out[3 * w] = xyz[3 * v] as number;
    out[3 * w + 1] = xyz[3 * v + 1] as number;
    out[3 * w + 2] = xyz[3 * v + 2] as number;
    next++;
  }
  return { positions: out, map };
}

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
