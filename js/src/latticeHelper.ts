/**
 * `LatticeHelper`: draws a deformer's lattice (the cage) in a three.js scene — its nodes as
 * camera-facing discs of a constant size on screen, its edges as lines — and optionally tints
 * the mesh where the deformation folds. Plain meshes and lines only, so it draws the same with
 * `WebGLRenderer` and `WebGPURenderer`.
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
  type Camera,
  CircleGeometry,
  Color,
  type ColorRepresentation,
  InstancedMesh,
  LineBasicMaterial,
  LineSegments,
  Matrix4,
  MeshBasicMaterial,
  Object3D,
  type OrthographicCamera,
  type PerspectiveCamera,
  Quaternion,
  Vector2,
  Vector3,
} from 'three';
import { invalidArgument, IsovolError } from './errors.js';
import { type LatticeTarget, checkTarget as checkLatticeTarget } from './latticeTarget.js';

/** A target whose geometry can carry the fold tint (an `IsovolGeometry`). */
interface TintableTarget extends LatticeTarget {
  readonly geometry: BufferGeometry;
  readonly vertexMap: Uint32Array;
}

const isTintable = (t: LatticeTarget): t is TintableTarget => 'geometry' in t && 'vertexMap' in t;

/** Length of the selection's axis arrows, in CSS pixels. */
const ARROW_PX = 90;

/** Unit vectors along the lattice axes. */
const UNIT = { x: new Vector3(1, 0, 0), y: new Vector3(0, 1, 0), z: new Vector3(0, 0, 1) } as const;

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
  /**
   * The camera the nodes face and are sized for (default: the camera of the last render, so
   * that a moving camera's nodes lag one frame; `LatticeControls` sets its own).
   */
  camera?: PerspectiveCamera | OrthographicCamera;
  /**
   * Draw three arrows along the lattice axes from the selection's centre while nodes are
   * selected (default `true`): `LatticeControls` moves the selection along the arrow dragged.
   */
  showAxes?: boolean;
}

/** The cage of a deformer's lattice (an `IsovolGeometry`'s, or any {@link LatticeTarget}'s), as an `Object3D` (see the module docs). */
export class LatticeHelper extends Object3D {
  override readonly type: string = 'LatticeHelper';
  /** What this draws the lattice of (an `IsovolGeometry`, or any {@link LatticeTarget}). */
  readonly target: LatticeTarget;
  /** The nodes: one camera-facing disc per lattice node, in node order (instance colours: selection, hover). */
  nodes: InstancedMesh<CircleGeometry, MeshBasicMaterial>;
  /** The darker rims behind the node discs (so nodes stay readable over a light mesh). */
  rims: InstancedMesh<CircleGeometry, MeshBasicMaterial>;
  /** The edges between neighbouring nodes. */
  readonly edges: LineSegments<BufferGeometry, LineBasicMaterial>;
  /** The selection's axis arrows (three segments from its centre, one per lattice axis; vertex colours). */
  readonly axes: LineSegments<BufferGeometry, LineBasicMaterial>;
  /** The discs at the arrows' tips (x, y, z; instance colours). */
  readonly axisTips: InstancedMesh<CircleGeometry, MeshBasicMaterial>;
  /** The node drawn in the hover colour, or -1 (set by {@link LatticeControls}). */
  hovered = -1;
  /** Whether the selection's axis arrows are drawn (see {@link LatticeHelperOptions.showAxes}). */
  showAxes: boolean;
  /** The arrow drawn highlighted (the locked or dragged axis; set by {@link LatticeControls}), or `null`. */
  activeAxis: 'x' | 'y' | 'z' | null = null;
  /** Whether folds are tinted (see {@link LatticeHelperOptions.showFolds}); applied by {@link LatticeHelper.update}. */
  showFolds: boolean;
  /** The camera the nodes face and are sized for (`null`: the last render's). */
  camera: PerspectiveCamera | OrthographicCamera | null;
  /** Diameter of a node in CSS pixels. */
  nodeSize: number;
  readonly #color: Color;
  readonly #selected: Color;
  readonly #hover: Color;
  readonly #fold: Color;
  readonly #depthTest: boolean;
  #dims = '';
  /** Node positions in the helper's (the geometry's) coordinates, x, y, z per node. */
  #points = new Float32Array(0);
  /** The last render's camera and viewport height in CSS pixels (learnt in onBeforeRender). */
  #seenCamera: Camera | null = null;
  #viewportHeight = 0;
  /** The geometry's own colours under the fold tint (null: the helper added the attribute). */
  #baseColors: Float32Array | null = null;
  #tinted = false;
  #disposed = false;
  /** The selection's centre in the helper's coordinates (null: nothing selected). */
  #center: Vector3 | null = null;

  constructor(target: LatticeTarget, options: LatticeHelperOptions = {}) {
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
    if (this.showFolds && !isTintable(target)) throw invalidArgument('options.showFolds', 'tints an IsovolGeometry only (this target has no geometry to tint)');
    this.showAxes = o.showAxes !== false;
    this.nodeSize = checkSize(o.nodeSize ?? 10);
    this.camera = o.camera ?? null;
    if (this.camera !== null) checkCamera(this.camera);
    this.#depthTest = depthTest;
    this.edges = new LineSegments(
      new BufferGeometry(),
      new LineBasicMaterial({ color: this.#color, transparent: true, opacity, depthTest, depthWrite: false }),
    );
    this.edges.frustumCulled = false;
    this.edges.raycast = () => undefined;
    // Drawn after the mesh, so that without a depth test it stays on top.
    this.edges.renderOrder = depthTest ? 0 : 1000;
    this.edges.name = 'LatticeHelper.edges';
    this.add(this.edges);
    this.axes = new LineSegments(
      new BufferGeometry()
        .setAttribute('position', new BufferAttribute(new Float32Array(18), 3))
        .setAttribute('color', new BufferAttribute(new Float32Array(18), 3)),
      new LineBasicMaterial({ vertexColors: true, depthTest: false, depthWrite: false, transparent: true }),
    );
    this.axes.frustumCulled = false;
    this.axes.raycast = () => undefined;
    this.axes.renderOrder = 1003;
    this.axes.name = 'LatticeHelper.axes';
    this.axes.visible = false;
    this.add(this.axes);
    this.axisTips = new InstancedMesh(new CircleGeometry(0.5, 16), new MeshBasicMaterial({ depthTest: false, depthWrite: false, transparent: true }), 3);
    this.axisTips.frustumCulled = false;
    this.axisTips.raycast = () => undefined;
    this.axisTips.renderOrder = 1004;
    this.axisTips.name = 'LatticeHelper.axisTips';
    this.axisTips.visible = false;
    this.add(this.axisTips);
    [this.rims, this.nodes] = this.#discs(0);
    this.update();
  }

  /** The rim and fill discs for `n` nodes (fresh meshes, added to the helper). */
  #discs(n: number): [InstancedMesh<CircleGeometry, MeshBasicMaterial>, InstancedMesh<CircleGeometry, MeshBasicMaterial>] {
    const make = (radius: number, color: Color | null, order: number, name: string): InstancedMesh<CircleGeometry, MeshBasicMaterial> => {
      const m = new InstancedMesh(
        new CircleGeometry(radius, 20),
        new MeshBasicMaterial({ color: color ?? 0xffffff, depthTest: this.#depthTest, depthWrite: false, transparent: !this.#depthTest }),
        n,
      );
      m.frustumCulled = false;
      // An app's own raycasts over the scene should not hit the gizmo (the controls pick nodes on screen).
      m.raycast = () => undefined;
      m.renderOrder = (this.#depthTest ? 0 : 1000) + order;
      m.name = name;
      // The camera and viewport of this render, for the next layout when no camera is set.
      m.onBeforeRender = (renderer, _scene, camera) => {
        this.#seenCamera = camera;
        // CSS pixels: the canvas's own height where it is in a page (a drawing buffer of another
        // resolution than the canvas leaves it so), else the renderer's size.
        const r = renderer as { getSize?: (v: Vector2) => Vector2; domElement?: { clientHeight?: number } };
        const css = r.domElement?.clientHeight;
        const size = typeof css === 'number' && css > 0 ? css : r.getSize?.(new Vector2()).y;
        if (size !== undefined && size > 0) this.#viewportHeight = size;
      };
      this.add(m);
      return m;
    };
    return [make(0.5, RIM, 1, 'LatticeHelper.rims'), make(0.36, null, 2, 'LatticeHelper.nodes')];
  }

  /**
   * Places the node discs for the camera: each faces it and is `nodeSize` CSS pixels wide at
   * its depth. Runs from `updateMatrixWorld` (every render); `viewportHeight` is the drawing's
   * height in CSS pixels (default: what the last render used).
   */
  layout(viewportHeight = this.#viewportHeight): void {
    const camera = (this.camera ?? this.#seenCamera) as (PerspectiveCamera & OrthographicCamera) | null;
    const n = this.#points.length / 3;
    if (camera === null || n === 0 || this.nodes.count !== n) return;
    const height = viewportHeight > 0 ? viewportHeight : 600;
    camera.updateMatrixWorld();
    const toLocal = new Matrix4().copy(this.matrixWorld).invert();
    const facing = new Quaternion();
    camera.getWorldQuaternion(facing);
    const world = new Vector3();
    const view = new Vector3();
    const scale = new Vector3();
    const m = new Matrix4();
    const perspective = camera.isPerspectiveCamera === true;
    const tanHalf = perspective ? Math.tan((camera.fov * Math.PI) / 360) / (camera.zoom || 1) : 0;
    const orthoSpan = perspective ? 0 : (camera.top - camera.bottom) / (camera.zoom || 1);
    for (let i = 0; i < n; i++) {
      world.set(this.#points[3 * i] as number, this.#points[3 * i + 1] as number, this.#points[3 * i + 2] as number).applyMatrix4(this.matrixWorld);
      // World units per CSS pixel at the node's depth.
      const perPixel = perspective ? (2 * Math.max(-view.copy(world).applyMatrix4(camera.matrixWorldInverse).z, 0) * tanHalf) / height : orthoSpan / height;
      const s = Math.max(this.nodeSize * perPixel, 1e-30);
      m.compose(world, facing, scale.set(s, s, s)).premultiply(toLocal);
      this.nodes.setMatrixAt(i, m);
      this.rims.setMatrixAt(i, m);
    }
    this.nodes.instanceMatrix.needsUpdate = true;
    this.rims.instanceMatrix.needsUpdate = true;
    this.#layoutArrows(height);
  }

  /**
   * The selection's axis arrows as drawn for a viewport `viewportHeight` CSS pixels high: the
   * centre and the three tips, in the helper's (the geometry's) coordinates; `null` while
   * nothing is selected, `showAxes` is off, or no camera is known yet.
   */
  arrows(viewportHeight = this.#viewportHeight): { center: Vector3; x: Vector3; y: Vector3; z: Vector3 } | null {
    const camera = (this.camera ?? this.#seenCamera) as (PerspectiveCamera & OrthographicCamera) | null;
    const c = this.#center;
    if (!this.showAxes || c === null || camera === null) return null;
    const height = viewportHeight > 0 ? viewportHeight : 600;
    this.updateWorldMatrix(true, false);
    camera.updateMatrixWorld();
    const world = c.clone().applyMatrix4(this.matrixWorld);
    const perspective = camera.isPerspectiveCamera === true;
    const perPixel = perspective
      ? (2 * Math.max(-world.clone().applyMatrix4(camera.matrixWorldInverse).z, 0) * Math.tan((camera.fov * Math.PI) / 360)) / (camera.zoom || 1) / height
      : (camera.top - camera.bottom) / (camera.zoom || 1) / height;
    const toLocal = new Matrix4().copy(this.matrixWorld).invert();
    const origin = new Vector3().applyMatrix4(this.matrixWorld);
    const tip = (u: Vector3): Vector3 => {
      // A constant length on screen along the lattice axis as the scene shows it.
      const d = u.clone().applyMatrix4(this.matrixWorld).sub(origin);
      if (d.lengthSq() === 0) return c.clone();
      return world.clone().addScaledVector(d.normalize(), ARROW_PX * perPixel).applyMatrix4(toLocal);
    };
    return { center: c.clone(), x: tip(UNIT.x), y: tip(UNIT.y), z: tip(UNIT.z) };
  }

  #layoutArrows(height: number): void {
    const arrows = this.arrows(height);
    this.axes.visible = arrows !== null;
    this.axisTips.visible = arrows !== null;
    if (arrows === null) return;
    const p = this.axes.geometry.getAttribute('position') as BufferAttribute;
    const camera = (this.camera ?? this.#seenCamera) as Camera;
    const facing = camera.getWorldQuaternion(new Quaternion());
    const toLocal = new Matrix4().copy(this.matrixWorld).invert();
    const m = new Matrix4();
    const world = new Vector3();
    const size = new Vector3();
    const centerWorld = arrows.center.clone().applyMatrix4(this.matrixWorld);
    const perPixel = centerWorld.distanceTo(arrows.x.clone().applyMatrix4(this.matrixWorld)) / ARROW_PX;
    for (const [i, a] of (['x', 'y', 'z'] as const).entries()) {
      const t = arrows[a];
      p.setXYZ(2 * i, arrows.center.x, arrows.center.y, arrows.center.z);
      p.setXYZ(2 * i + 1, t.x, t.y, t.z);
      // The tip disc: 12 CSS pixels across, facing the camera (sized in the scene's units).
      world.copy(t).applyMatrix4(this.matrixWorld);
      const s = Math.max(12 * perPixel, 1e-30);
      m.compose(world, facing, size.set(s, s, s)).premultiply(toLocal);
      this.axisTips.setMatrixAt(i, m);
    }
    p.needsUpdate = true;
    this.axisTips.instanceMatrix.needsUpdate = true;
  }

  override updateMatrixWorld(force?: boolean): void {
    super.updateMatrixWorld(force);
    if (!this.#disposed) this.layout();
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
    if (dims !== this.#dims) {
      this.#dims = dims;
      for (const m of [this.rims, this.nodes]) {
        m.removeFromParent();
        m.geometry.dispose();
        m.material.dispose();
        m.dispose();
      }
      [this.rims, this.nodes] = this.#discs(n);
      this.#points = new Float32Array(3 * n);
      const e = this.edges.geometry;
      e.setAttribute('position', new BufferAttribute(this.#points, 3));
      e.setIndex(new BufferAttribute(edgeIndex(lattice.dims), 1));
    }
    this.#points.set(points);
    (this.edges.geometry.getAttribute('position') as BufferAttribute).needsUpdate = true;
    this.#highlight();
    this.layout();
    this.#tintFolds();
  }

  /**
   * Re-reads only the selection and {@link LatticeHelper.hovered} (no lattice points, no fold
   * check): what a click or a hover changes.
   */
  updateHighlights(): void {
    if (this.#disposed) throw new IsovolError('disposed', 'the LatticeHelper was disposed');
    checkTarget(this.target);
    this.#highlight();
    // The arrows follow the selection now; `update()` lays them out with the nodes.
    this.#layoutArrows(this.#viewportHeight);
  }

  /** Node colours: the selection's, the hovered node's, the rest plain; the arrows' centre and colours. */
  #highlight(): void {
    this.#arrowsFromSelection();
    const n = this.nodes.count;
    for (let i = 0; i < n; i++) this.nodes.setColorAt(i, this.#color);
    if (this.hovered >= 0 && this.hovered < n) this.nodes.setColorAt(this.hovered, this.#hover);
    // A selected node keeps the selection colour under the pointer (it is what a drag moves).
    for (const i of this.target.lattice.selection) if (i < n) this.nodes.setColorAt(i, this.#selected);
    if (this.nodes.instanceColor !== null) this.nodes.instanceColor.needsUpdate = true;
  }

  /** The selection's centre (from the drawn points) and the arrows' colours (the active one highlighted). */
  #arrowsFromSelection(): void {
    const sel = this.target.lattice.selection;
    const n = this.#points.length / 3;
    let count = 0;
    const c = new Vector3();
    for (const i of sel) {
      if (i >= n) continue;
      c.x += this.#points[3 * i] as number;
      c.y += this.#points[3 * i + 1] as number;
      c.z += this.#points[3 * i + 2] as number;
      count++;
    }
    this.#center = count > 0 ? c.divideScalar(count) : null;
    const colors = this.axes.geometry.getAttribute('color') as BufferAttribute;
    for (const [i, a] of (['x', 'y', 'z'] as const).entries()) {
      const k = a === this.activeAxis ? ACTIVE_AXIS : (AXIS_COLORS[a] as Color);
      colors.setXYZ(2 * i, k.r, k.g, k.b);
      colors.setXYZ(2 * i + 1, k.r, k.g, k.b);
      this.axisTips.setColorAt(i, k);
    }
    colors.needsUpdate = true;
    if (this.axisTips.instanceColor !== null) this.axisTips.instanceColor.needsUpdate = true;
  }

  /** Writes (or clears) the fold tint in the geometry's `color` attribute. */
  #tintFolds(): void {
    if (!isTintable(this.target)) return;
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
    if (!isTintable(this.target)) return;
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
    for (const m of [this.rims, this.nodes]) {
      m.geometry.dispose();
      m.material.dispose();
      m.dispose();
    }
    this.edges.geometry.dispose();
    this.edges.material.dispose();
    this.axes.geometry.dispose();
    this.axes.material.dispose();
    this.axisTips.geometry.dispose();
    this.axisTips.material.dispose();
    this.axisTips.dispose();
    this.removeFromParent();
    // three ≥ r1xx sends a `dispose` event from Object3D.dispose (older ones have none).
    (Object3D.prototype as { dispose?: () => void }).dispose?.call(this);
  }
}

function checkTarget(target: LatticeTarget): void {
  checkLatticeTarget(target);
}

function checkSize(px: unknown): number {
  if (typeof px !== 'number' || !(px > 0 && px <= 256)) throw invalidArgument('nodeSize', `must be a number of pixels in (0, 256], got ${String(px)}`);
  return px;
}

function checkCamera(camera: unknown): void {
  const c = camera as { isPerspectiveCamera?: boolean; isOrthographicCamera?: boolean } | null;
  if (c === null || typeof c !== 'object' || (c.isPerspectiveCamera !== true && c.isOrthographicCamera !== true)) {
    throw invalidArgument('options.camera', 'must be a PerspectiveCamera or an OrthographicCamera');
  }
}

/** The rim colour of the node discs. */
const RIM = new Color(0x1a1c22);

/** The arrows' colours (x red, y green, z blue, as three's AxesHelper) and the active arrow's. */
const AXIS_COLORS = { x: new Color(0xf24d4d), y: new Color(0x59e659), z: new Color(0x598cff) };
const ACTIVE_AXIS = new Color(0xffff4d);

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
