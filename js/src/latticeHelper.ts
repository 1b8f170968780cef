/**
 * `LatticeHelper`: draws a deformer's lattice (the cage) in a three.js scene — its nodes as
 * round points of a constant size on screen, its edges as lines — and optionally tints the mesh
 * where the deformation folds.
 *
 * Add it as a child of the deformed mesh, so that it shares the geometry's coordinates:
 *
 * ```js
 * const target = await createDeformer(mesh.geometry, { dims: 5 });
 * const helper = new LatticeHelper(target);
 * mesh.add(helper);
 * // after each `await target.update()`: helper.update()
 * ```
 *
 * {@link LatticeControls} keeps it up to date (and sets `hovered`); on its own, call
 * {@link LatticeHelper.update} after changing the lattice. Nodes are drawn at the lattice's
 * points as set by the user (`lattice.points()`), the handles one drags; the corrected lattice
 * that actually deforms the mesh moves a little from them to keep the volume.
 *
 * @module
 */

import {
  BufferAttribute,
  BufferGeometry,
  Color,
  type ColorRepresentation,
  DataTexture,
  LineBasicMaterial,
  LineSegments,
  Object3D,
  Points,
  PointsMaterial,
} from 'three';
import { IsovolError, invalidArgument } from './errors.js';
import type { IsovolGeometry } from './three.js';

/** Options of {@link LatticeHelper} (every one has a default). */
export interface LatticeHelperOptions {
  /** Diameter of a node in CSS pixels (default 10). */
  nodeSize?: number;
  /** Colour of the nodes and edges (default `0x7fa8ff`). */
  color?: ColorRepresentation;
  /** Colour of selected nodes (default `0xffb020`). */
  selectedColor?: ColorRepresentation;
  /** Colour of the hovered node when it is not selected (default `0xffffff`). */
  hoverColor?: ColorRepresentation;
  /** Opacity of the edges (default 0.45). */
  edgeOpacity?: number;
  /**
   * Tint the mesh's vertices where the deformation folds (Jacobian determinant ≤ 0) through the
   * geometry's `color` attribute (default `false`). The mesh's material needs
   * `vertexColors: true`; an existing `color` attribute is kept and tinted over.
   */
  showFolds?: boolean;
  /** The fold tint (default `0xff3344`). */
  foldColor?: ColorRepresentation;
  /** Whether nodes and edges are hidden behind the mesh (default `false`: always on top). */
  depthTest?: boolean;
}

/** The cage of an {@link IsovolGeometry}'s lattice, as an `Object3D` (see the module docs). */
export class LatticeHelper extends Object3D {
  override readonly type: string = 'LatticeHelper';
  /** The deformed geometry whose lattice this draws. */
  readonly target: IsovolGeometry;
  /** The nodes (one point per lattice node, in node order). */
  readonly nodes: Points<BufferGeometry, PointsMaterial>;
  /** The edges between neighbouring nodes. */
  readonly edges: LineSegments<BufferGeometry, LineBasicMaterial>;
  /** The node drawn in the hover colour, or -1 (set by {@link LatticeControls}). */
  hovered = -1;
  /** Whether folds are tinted (see {@link LatticeHelperOptions.showFolds}); applied by {@link LatticeHelper.update}. */
  showFolds: boolean;
  /** Diameter of a node in CSS pixels. */
  get nodeSize(): number {
    return this.nodes.material.size;
  }
  set nodeSize(px: number) {
    this.nodes.material.size = checkSize(px);
  }
  readonly #color: Color;
  readonly #selected: Color;
  readonly #hover: Color;
  readonly #fold: Color;
  #dims = '';
  /** The geometry's own colours under the fold tint (null: the helper added the attribute). */
  #baseColors: Float32Array | null = null;
  #tinted = false;
  #disposed = false;

  constructor(target: IsovolGeometry, options: LatticeHelperOptions = {}) {
    super();
    checkTarget(target);
    const o = options ?? {};
    if (typeof o !== 'object') throw invalidArgument('options', 'must be an object');
    const opacity = o.edgeOpacity ?? 0.45;
    if (typeof opacity !== 'number' || !(opacity >= 0 && opacity <= 1)) {
      throw invalidArgument('options.edgeOpacity', `must be a number in [0, 1], got ${String(opacity)}`);
    }
    const depthTest = o.depthTest ?? false;
    this.name = 'LatticeHelper';
    this.target = target;
    this.#color = color(o.color ?? 0x7fa8ff, 'options.color');
    this.#selected = color(o.selectedColor ?? 0xffb020, 'options.selectedColor');
    this.#hover = color(o.hoverColor ?? 0xffffff, 'options.hoverColor');
    this.#fold = color(o.foldColor ?? 0xff3344, 'options.foldColor');
    this.showFolds = o.showFolds === true;
    this.nodes = new Points(
      new BufferGeometry(),
      new PointsMaterial({
        size: checkSize(o.nodeSize ?? 10),
        sizeAttenuation: false,
        vertexColors: true,
        map: disc(),
        alphaTest: 0.5,
        depthTest,
        depthWrite: depthTest,
      }),
    );
    this.edges = new LineSegments(
      new BufferGeometry(),
      new LineBasicMaterial({ color: this.#color, transparent: true, opacity, depthTest, depthWrite: false }),
    );
    for (const part of [this.edges, this.nodes]) {
      // The cage moves with every edit: its bounds would always be stale.
      part.frustumCulled = false;
      // Drawn after the mesh, so that without a depth test it stays on top.
      part.renderOrder = depthTest ? 0 : 1000;
      this.add(part);
    }
    this.nodes.name = 'LatticeHelper.nodes';
    this.edges.name = 'LatticeHelper.edges';
    this.update();
  }

  /**
   * Re-reads the lattice (points, selection; the edges too when its dimensions changed) and,
   * with `showFolds`, the folded vertices. Throws `disposed` after the deformer was disposed.
   */
  update(): void {
    if (this.#disposed) throw new IsovolError('disposed', 'the LatticeHelper was disposed');
    checkTarget(this.target);
    const lattice = this.target.lattice;
    const points = lattice.points();
    const n = lattice.nodeCount;
    const dims = lattice.dims.join('x');
    const g = this.nodes.geometry;
    if (dims !== this.#dims) {
      this.#dims = dims;
      g.setAttribute('position', new BufferAttribute(new Float32Array(3 * n), 3));
      g.setAttribute('color', new BufferAttribute(new Float32Array(3 * n), 3));
      const e = this.edges.geometry;
      e.setAttribute('position', g.getAttribute('position'));
      e.setIndex(new BufferAttribute(edgeIndex(lattice.dims), 1));
    }
    const position = g.getAttribute('position') as BufferAttribute;
    (position.array as Float32Array).set(points);
    position.needsUpdate = true;
    const colours = g.getAttribute('color') as BufferAttribute;
    const c = colours.array as Float32Array;
    for (let i = 0; i < n; i++) this.#color.toArray(c, 3 * i);
    if (this.hovered >= 0 && this.hovered < n) this.#hover.toArray(c, 3 * this.hovered);
    // A selected node keeps the selection colour under the pointer (it is what a drag moves).
    for (const i of lattice.selection) if (i < n) this.#selected.toArray(c, 3 * i);
    colours.needsUpdate = true;
    this.#tintFolds();
  }

  /** Writes (or clears) the fold tint in the geometry's `color` attribute. */
  #tintFolds(): void {
    const geometry = this.target.geometry;
    if (!this.showFolds) {
      if (this.#tinted) this.#restoreColors();
      return;
    }
    const map = this.target.vertexMap;
    const count = map.length;
    let attr = geometry.getAttribute('color') as BufferAttribute | undefined;
    if (!this.#tinted) {
      if (attr !== undefined && attr !== null && attr.itemSize >= 3 && attr.count === count) {
        this.#baseColors = new Float32Array(3 * count);
        for (let v = 0; v < count; v++) {
          this.#baseColors[3 * v] = attr.getX(v);
          this.#baseColors[3 * v + 1] = attr.getY(v);
          this.#baseColors[3 * v + 2] = attr.getZ(v);
        }
      } else {
        this.#baseColors = null;
        attr = new BufferAttribute(new Float32Array(3 * count).fill(1), 3);
        geometry.setAttribute('color', attr);
      }
      this.#tinted = true;
    }
    const out = attr as BufferAttribute;
    const folded = new Uint8Array(this.target.deformer.vertexCount);
    for (const w of this.target.deformer.folded()) folded[w] = 1;
    const base = this.#baseColors;
    for (let v = 0; v < count; v++) {
      if (folded[map[v] as number] === 1) out.setXYZ(v, this.#fold.r, this.#fold.g, this.#fold.b);
      else if (base === null) out.setXYZ(v, 1, 1, 1);
      else out.setXYZ(v, base[3 * v] as number, base[3 * v + 1] as number, base[3 * v + 2] as number);
    }
    out.needsUpdate = true;
  }

  #restoreColors(): void {
    const geometry = this.target.geometry;
    const base = this.#baseColors;
    if (base === null) {
      geometry.deleteAttribute('color');
    } else {
      const attr = geometry.getAttribute('color') as BufferAttribute | undefined;
      if (attr !== undefined && attr !== null && attr.count * 3 === base.length) {
        for (let v = 0; v < attr.count; v++) attr.setXYZ(v, base[3 * v] as number, base[3 * v + 1] as number, base[3 * v + 2] as number);
        attr.needsUpdate = true;
      }
    }
    this.#baseColors = null;
    this.#tinted = false;
  }

  /** Frees the helper's geometries, materials and texture, removes the fold tint, and detaches it from its parent. Idempotent. */
  override dispose(): void {
    if (this.#disposed) return;
    this.#disposed = true;
    if (this.#tinted) this.#restoreColors();
    this.nodes.geometry.dispose();
    this.nodes.material.map?.dispose();
    this.nodes.material.dispose();
    this.edges.geometry.dispose();
    this.edges.material.dispose();
    this.removeFromParent();
    // three ≥ r1xx sends a `dispose` event from Object3D.dispose (older ones have none).
    (Object3D.prototype as { dispose?: () => void }).dispose?.call(this);
  }
}

function checkTarget(target: IsovolGeometry): void {
  if (target === null || typeof target !== 'object' || !('deformer' in target) || !('vertexMap' in target)) {
    throw invalidArgument('target', 'must be an IsovolGeometry (from createDeformer in isovol/three)');
  }
  if (target.deformer.disposed) throw new IsovolError('disposed', 'the deformer was disposed');
}

function checkSize(px: unknown): number {
  if (typeof px !== 'number' || !(px > 0 && px <= 256)) throw invalidArgument('nodeSize', `must be a number of pixels in (0, 256], got ${String(px)}`);
  return px;
}

function color(c: ColorRepresentation, name: string): Color {
  if (c === null || c === undefined || (typeof c !== 'number' && typeof c !== 'string' && !(typeof c === 'object' && 'r' in c))) {
    throw invalidArgument(name, 'must be a three.js ColorRepresentation (a number, CSS string or Color)');
  }
  return new Color(c);
}

/** The index pairs of neighbouring nodes along u, v and w (node `i + nu (j + nv k)`). */
export function edgeIndex([nu, nv, nw]: readonly [number, number, number]): Uint32Array {
  const pairs: number[] = [];
  const id = (i: number, j: number, k: number): number => i + nu * (j + nv * k);
  for (let k = 0; k < nw; k++) {
    for (let j = 0; j < nv; j++) {
      for (let i = 0; i < nu; i++) {
        if (i + 1 < nu) pairs.push(id(i, j, k), id(i + 1, j, k));
        if (j + 1 < nv) pairs.push(id(i, j, k), id(i, j + 1, k));
        if (k + 1 < nw) pairs.push(id(i, j, k), id(i, j, k + 1));
      }
    }
  }
  return Uint32Array.from(pairs);
}

/** A white disc on transparent, so that points are round (alpha-tested at 0.5). */
function disc(): DataTexture {
  const s = 32;
  const data = new Uint8Array(4 * s * s);
  for (let y = 0; y < s; y++) {
    for (let x = 0; x < s; x++) {
      const r = Math.hypot(x + 0.5 - s / 2, y + 0.5 - s / 2) / (s / 2);
      const o = 4 * (y * s + x);
      // A darker rim, so nodes stay readable over a light mesh.
      const shade = r > 0.78 ? 90 : 255;
      data[o] = data[o + 1] = data[o + 2] = shade;
      data[o + 3] = r <= 1 ? 255 : 0;
    }
  }
  const t = new DataTexture(data, s, s);
  t.needsUpdate = true;
  return t;
}
