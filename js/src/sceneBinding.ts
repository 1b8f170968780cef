/**
 * `IsovolScene`: a deformer's frames drawn on a three.js copy of the same asset. Read the file
 * twice — once into a {@link Deformer} (`Deformer.create(bytes)`: the welded surface, the exact
 * volume, the export that keeps the whole asset) and once with three's loaders (`GLTFLoader`,
 * `OBJLoader`, `PLYLoader`: materials, textures, UVs and vertex colours to draw) — and bind the
 * two:
 *
 * ```js
 * const deformer = await Deformer.create(bytes);
 * const gltf = await new GLTFLoader().parseAsync(bytes.buffer, '');
 * const view = IsovolScene.bind(deformer, gltf.scene);
 * scene.add(view.root);
 * await deformer.update();
 * view.apply();
 * ```
 *
 * Binding copies every mesh under the object into {@link IsovolScene.root} in world space
 * (node transforms baked into the positions, the winding flipped under a mirror, skinned meshes
 * in their bind pose, as the deformer reads them) and matches each vertex to the deformer's
 * rest vertex at the same place. The match is by position, and that is exact for the frame:
 * the deformation is a map of space, so two vertices that start at one point stay at one point.
 * Materials are shared with the loaded object, not copied.
 *
 * @module
 */

import { BufferAttribute, type BufferGeometry, Group, type Material, Mesh, type Object3D } from 'three';
import type { Deformer } from './index.js';
import { IsovolError, invalidArgument } from './errors.js';
import { GeometryBinding, type NormalsMode } from './geometryBinding.js';

/** Options of {@link IsovolScene.bind} (every one has a default). */
export interface SceneBindOptions {
  /**
   * How far a vertex of the loaded object may lie from the deformer's rest vertex it is matched
   * to, as a fraction of the rest bounding-box diagonal (default 1e-6: f32 rounding of the
   * baked node transforms; never below four f32 steps of the largest coordinate).
   */
  tolerance?: number;
  /**
   * Normals of CPU-written frames: `compute` (default: three's `computeVertexNormals`, which
   * keeps the asset's hard edges), `deformer` (the deformer's smooth normals) or `none`. Frames
   * kept on the GPU write the deformer's normals.
   */
  normals?: NormalsMode;
}

/** A loaded three.js object drawn from a deformer's frames (see the module docs). */
export class IsovolScene {
  /** The deformer whose frames are drawn (not owned). */
  readonly deformer: Deformer;
  /** The copies of the loaded meshes, in world space (add it to the scene instead of the loaded object). */
  readonly root: Group;
  /** The copied meshes, in traversal order of the loaded object. */
  readonly meshes: readonly Mesh[];
  /** One binding per mesh: its geometry, and the deformer vertex each of its vertices shows. */
  readonly bindings: readonly GeometryBinding[];
  readonly #normals: NormalsMode;
  #disposed = false;

  private constructor(deformer: Deformer, root: Group, meshes: Mesh[], bindings: GeometryBinding[], normals: NormalsMode) {
    this.deformer = deformer;
    this.root = root;
    this.meshes = meshes;
    this.bindings = bindings;
    this.#normals = normals;
  }

  /**
   * Binds `object` (a loaded asset: every `Mesh` under it) to `deformer`, which must still be at
   * rest (no update run yet). Throws `invalid_argument` naming `object` when a vertex lies
   * farther than the tolerance from every rest vertex of the deformer (the object is not the
   * file the deformer read), or when the object holds no mesh.
   */
  static bind(deformer: Deformer, object: Object3D, options: SceneBindOptions = {}): IsovolScene {
    if (deformer === null || typeof deformer !== 'object' || typeof deformer.positions !== 'function') {
      throw invalidArgument('deformer', 'must be a Deformer');
    }
    if (deformer.disposed) throw new IsovolError('disposed', 'the deformer was disposed');
    if (deformer.report !== null) throw invalidArgument('deformer', 'has run an update: bind it at rest, where its positions are the rest positions');
    if (object === null || typeof object !== 'object' || typeof (object as Object3D).traverse !== 'function') {
      throw invalidArgument('object', 'must be a THREE.Object3D');
    }
    const { tolerance = 1e-6, normals = 'compute' } = options ?? {};
    if (typeof tolerance !== 'number' || !(tolerance >= 0) || !(tolerance < 0.1)) {
      throw invalidArgument('options.tolerance', `must be a number in [0, 0.1), got ${String(tolerance)}`);
    }
    if (normals !== 'deformer' && normals !== 'compute' && normals !== 'none') {
      throw invalidArgument('options.normals', `\`${String(normals)}\`: use deformer, compute or none`);
    }
    object.updateWorldMatrix(true, true);
    const sources: Mesh[] = [];
    object.traverse((o) => {
      if ((o as Mesh).isMesh === true && (o as Mesh).geometry?.getAttribute('position') !== undefined) sources.push(o as Mesh);
    });
    if (sources.length === 0) throw invalidArgument('object', 'holds no mesh with positions');
    const matcher = new RestMatcher(deformer.positions(), tolerance);
    const root = new Group();
    root.name = object.name;
    const meshes: Mesh[] = [];
    const bindings: GeometryBinding[] = [];
    for (const [i, source] of sources.entries()) {
      const geometry = worldGeometry(source);
      const map = matcher.match(geometry.getAttribute('position') as BufferAttribute, `object: mesh ${i} (\`${source.name}\`)`);
      const mesh = new Mesh(geometry, source.material as Material | Material[]);
      mesh.name = source.name;
      mesh.castShadow = source.castShadow;
      mesh.receiveShadow = source.receiveShadow;
      mesh.renderOrder = source.renderOrder;
      mesh.visible = source.visible;
      root.add(mesh);
      meshes.push(mesh);
      bindings.push(new GeometryBinding(geometry, deformer, map));
    }
    return new IsovolScene(deformer, root, meshes, bindings, normals);
  }

  /**
   * Writes the deformer's current frame into every mesh on the CPU (one read of the positions;
   * pass `positions` when they were just read).
   */
  apply(positions?: Float32Array): void {
    this.#check();
    positions ??= this.deformer.positions();
    const normals = this.#normals === 'deformer' ? this.deformer.normals() : undefined;
    for (const b of this.bindings) b.apply(this.#normals, positions, normals);
  }

  /** Whether {@link IsovolScene.applyOnGpu} applies to every mesh (see {@link GeometryBinding.gpuReady}). */
  gpuReady(renderer: unknown): boolean {
    return !this.#disposed && this.bindings.every((b) => b.gpuReady(renderer, true));
  }

  /**
   * Writes the current WebGPU frame into the renderer's buffers of every mesh on the GPU;
   * `false` (nothing written) unless {@link IsovolScene.gpuReady}.
   */
  applyOnGpu(renderer: unknown): boolean {
    if (!this.gpuReady(renderer)) return false;
    for (const b of this.bindings) b.applyOnGpu(renderer, true);
    return true;
  }

  /** Frees the copied geometries and the GPU gather passes (the deformer and the materials stay). Idempotent. */
  dispose(): void {
    if (this.#disposed) return;
    this.#disposed = true;
    for (const b of this.bindings) {
      b.dispose();
      b.geometry.dispose();
    }
    this.root.removeFromParent();
  }

  #check(): void {
    if (this.#disposed) throw new IsovolError('disposed', 'the IsovolScene was disposed');
    if (this.deformer.disposed) throw new IsovolError('disposed', 'the deformer was disposed');
  }
}

/**
 * A copy of `mesh`'s geometry in world space: the world matrix baked in (a skinned mesh keeps
 * its bind-pose positions, as glTF places skinned meshes), the triangles' winding flipped where
 * the matrix mirrors, so that front faces stay front faces with an identity transform.
 */
function worldGeometry(mesh: Mesh): BufferGeometry {
  const g = mesh.geometry.clone();
  const skinned = (mesh as { isSkinnedMesh?: boolean }).isSkinnedMesh === true;
  if (skinned) {
    g.deleteAttribute('skinIndex');
    g.deleteAttribute('skinWeight');
    return g;
  }
  g.applyMatrix4(mesh.matrixWorld);
  if (mesh.matrixWorld.determinant() < 0) {
    const count = (g.getAttribute('position') as BufferAttribute).count;
    let index = g.index;
    if (index === null) {
      const flat = count > 65535 ? new Uint32Array(count) : new Uint16Array(count);
      for (let v = 0; v < count; v++) flat[v] = v;
      index = new BufferAttribute(flat, 1);
      g.setIndex(index);
    }
    for (let t = 0; t + 2 < index.count; t += 3) {
      const b = index.getX(t + 1);
      index.setX(t + 1, index.getX(t + 2));
      index.setX(t + 2, b);
    }
    index.needsUpdate = true;
  }
  return g;
}

/**
 * Finds, for a point, the nearest rest vertex within the tolerance: a hash grid of cells at
 * least the tolerance wide (the point's cell and its 26 neighbours), linear in the counts.
 */
class RestMatcher {
  readonly #rest: Float32Array;
  readonly #lo: [number, number, number];
  readonly #cell: number;
  readonly #tol: number;
  readonly #mask: number;
  readonly #start: Uint32Array;
  readonly #items: Uint32Array;

  constructor(rest: Float32Array, tolerance: number) {
    this.#rest = rest;
    const n = rest.length / 3;
    const lo: [number, number, number] = [Infinity, Infinity, Infinity];
    const hi = [-Infinity, -Infinity, -Infinity];
    for (let v = 0; v < n; v++) {
      for (let a = 0; a < 3; a++) {
        const c = rest[3 * v + a] as number;
        if (c < lo[a]!) lo[a] = c;
        if (c > hi[a]!) hi[a] = c;
      }
    }
    const diagonal = n === 0 ? 0 : Math.hypot(hi[0]! - lo[0], hi[1]! - lo[1], hi[2]! - lo[2]);
    this.#lo = n === 0 ? [0, 0, 0] : lo;
    // Never below a few f32 steps of the largest coordinate: both sides are rounded to f32.
    const magnitude = n === 0 ? 0 : Math.max(...lo.map(Math.abs), ...hi.map(Math.abs));
    this.#tol = Math.max(tolerance * diagonal, magnitude * 2 ** -21);
    // Cells coarse enough that their coordinates stay small integers.
    this.#cell = Math.max(this.#tol, diagonal * 2 ** -20, Number.MIN_VALUE);
    let buckets = 16;
    while (buckets < 2 * n) buckets *= 2;
    this.#mask = buckets - 1;
    const start = new Uint32Array(buckets + 1);
    const key = new Uint32Array(n);
    for (let v = 0; v < n; v++) {
      key[v] = this.#bucket(this.#coord(rest[3 * v] as number, 0), this.#coord(rest[3 * v + 1] as number, 1), this.#coord(rest[3 * v + 2] as number, 2));
      start[(key[v] as number) + 1]!++;
    }
    for (let b = 0; b < buckets; b++) start[b + 1]! += start[b] as number;
    const fill = start.slice(0, buckets);
    const items = new Uint32Array(n);
    for (let v = 0; v < n; v++) items[fill[key[v] as number]!++] = v;
    this.#start = start;
    this.#items = items;
  }

  #coord(x: number, axis: number): number {
    return Math.floor((x - this.#lo[axis]!) / this.#cell);
  }

  #bucket(cx: number, cy: number, cz: number): number {
    return (Math.imul(cx, 73856093) ^ Math.imul(cy, 19349663) ^ Math.imul(cz, 83492791)) & this.#mask;
  }

  /** The rest vertex of each of `positions`' vertices; `what` names them in the error. */
  match(positions: BufferAttribute, what: string): Uint32Array {
    const out = new Uint32Array(positions.count);
    const rest = this.#rest;
    const tol = this.#tol;
    for (let v = 0; v < positions.count; v++) {
      const x = positions.getX(v);
      const y = positions.getY(v);
      const z = positions.getZ(v);
      const cx = this.#coord(x, 0);
      const cy = this.#coord(y, 1);
      const cz = this.#coord(z, 2);
      let best = -1;
      let bestD = Infinity;
      for (let dz = -1; dz <= 1; dz++) {
        for (let dy = -1; dy <= 1; dy++) {
          for (let dx = -1; dx <= 1; dx++) {
            const b = this.#bucket(cx + dx, cy + dy, cz + dz);
            for (let k = this.#start[b] as number; k < (this.#start[b + 1] as number); k++) {
              const w = this.#items[k] as number;
              const ex = Math.abs((rest[3 * w] as number) - x);
              const ey = Math.abs((rest[3 * w + 1] as number) - y);
              const ez = Math.abs((rest[3 * w + 2] as number) - z);
              if (ex > tol || ey > tol || ez > tol) continue;
              const d = ex * ex + ey * ey + ez * ez;
              if (d < bestD) {
                bestD = d;
                best = w;
              }
            }
          }
        }
      }
      if (best < 0) {
        throw invalidArgument(what, `vertex ${v} at (${x}, ${y}, ${z}) is on none of the deformer's rest vertices (tolerance ${tol.toExponential(2)}): is it the file the deformer read?`);
      }
      out[v] = best;
    }
    return out;
  }
}
