/**
 * `LatticeControls`: the lattice gizmo's gestures on a three.js canvas, in the shape of
 * `TransformControls`: construct it with the deformed geometry, the camera and the DOM element,
 * listen to its events, `dispose()` it.
 *
 * ```js
 * const target = await createDeformer(mesh.geometry, { dims: 5 });
 * const controls = new LatticeControls(target, camera, renderer.domElement);
 * mesh.add(controls.helper);
 * controls.addEventListener('change', render);
 * controls.addEventListener('dragging-changed', (e) => { orbit.enabled = !e.value; });
 * controls.addEventListener('edit-end', (e) => undoStack.push(e.before));
 * ```
 *
 * Gestures (pointer events: mouse, pen and touch; the primary button) are listed, one row
 * each, in {@link LATTICE_GESTURES} (the README's table). In short: **nodes** mode (default)
 * clicks, Shift-clicks and drags nodes (in the view plane, along a lattice axis locked with
 * keys X, Y, Z, or along the selection's arrow dragged), Ctrl/⌘-drags a selection box, and
 * leaves every other drag to the camera controls; **surface** mode drags a point of the mesh
 * exactly under the pointer (`Deformer.drag`, the paper's point constraint) and Shift-click
 * pins one; Escape cancels a drag, or clears the selection and the axis lock.
 *
 * Each change of the lattice asks for one `update()` of the geometry; while one is in flight
 * the next waits and only the newest lattice is computed (at most one in flight, one queued).
 * Coordinates: the lattice lives in the geometry's coordinates; the helper's world matrix maps
 * them to the scene, so add {@link LatticeControls.helper} as a child of the mesh.
 *
 * @module
 */

import { Controls, Matrix4, Plane, Vector3 } from 'three';
import type { Camera, EventListener as ThreeListener, OrthographicCamera, PerspectiveCamera } from 'three';
import { IsovolError, invalidArgument } from './errors.js';
import { LatticeHelper } from './latticeHelper.js';
import type { LATTICE_GESTURES } from './gestures.js';
import { AXES, type Axis, GizmoScreen, checkCamera, checkElement, lineParameter, typingInto } from './gizmoScreen.js';
import { inRectangle } from './picking.js';
import { type LatticeTarget, checkTarget } from './latticeTarget.js';
import type { LatticeAxis, LatticeControlsEventMap, LatticeControlsMode, LatticeControlsOptions } from './latticeControlsTypes.js';
import { UpdateQueue } from './updateQueue.js';

export type { LatticeTarget } from './latticeTarget.js';

export type {
  LatticeAxis,
  LatticeControlsEventMap,
  LatticeControlsMode,
  LatticeControlsOptions,
  LatticeEditKind,
} from './latticeControlsTypes.js';

type Gesture =
  | { kind: 'nodes'; pointer: number; origin: Float64Array; start: Float64Array; center: Vector3; plane: Plane; hit0: Vector3 | null; axis: Vector3 | null; t0: number; arrow: Axis | null; moved: boolean }
  | { kind: 'surface'; pointer: number; start: Float64Array; index: number; hit: Vector3; plane: Plane; point: [number, number, number]; moved: boolean }
  | { kind: 'box'; pointer: number; x0: number; y0: number; add: boolean; box: HTMLElement | null }
  | { kind: 'click'; pointer: number; x0: number; y0: number };


/**
 * The lattice gizmo's pointer gestures (see the module docs). A three.js `Controls`: `object`
 * is the camera, `domElement` the element listened to, `connect(element)` / `disconnect()`
 * add and remove the listeners, and {@link LatticeControls.getHelper} hands out the cage to
 * add to the scene, as `TransformControls` does. `enabled: false` ignores pointer and key events.
 */
export class LatticeControls extends Controls<LatticeControlsEventMap, PerspectiveCamera | OrthographicCamera> {
  /** The deformed geometry. */
  readonly target: LatticeTarget;
  /** The camera the element shows (`object`; perspective or orthographic; the helper's nodes face it). */
  get camera(): PerspectiveCamera | OrthographicCamera {
    return this.object;
  }
  set camera(camera: PerspectiveCamera | OrthographicCamera) {
    this.object = checkCamera(camera);
    this.helper.camera = this.object;
  }
  /** The cage drawn for these controls (also {@link LatticeControls.getHelper}; add it as a child of the mesh). */
  readonly helper: LatticeHelper;
  /** What a drag does (default `nodes`). */
  mode: LatticeControlsMode = 'nodes';
  /** The lattice axis node and surface drags are locked to (default `null`: the view plane). */
  axis: LatticeAxis = null;
  /** When `true`, a drag from empty space selects by box (then it resets to `false`). */
  boxSelect = false;
  readonly #renderer: unknown;
  readonly #pickRadius: number | undefined;
  readonly #ownsHelper: boolean;
  readonly #keyboard: boolean;
  readonly #listeners: Array<[EventTarget, string, EventListener, AddEventListenerOptions | boolean]> = [];
  /** The element's `touch-action` before {@link LatticeControls.connect} set it (restored on disconnect). */
  #touchAction: string | null = null;
  #errorListeners = 0;
  /** Projections, rays and planes on the element and camera. */
  readonly #screen: GizmoScreen;
  /** The one update in flight (and the one more wanted). */
  readonly #updates: UpdateQueue;
  // Scratch matrix of the pointer paths (no allocation per move).
  readonly #inverse = new Matrix4();
  #gesture: Gesture | null = null;
  /** The last pointer position of a gesture (client pixels), to re-anchor a drag on an axis key. */
  #pointer = { x: 0, y: 0 };
  #pins: Array<[number, number, number]> = [];
  /** A surface drag is being turned into a lattice edit: no new gesture until it is. */
  #settling = false;
  #disposed = false;

  constructor(target: LatticeTarget, camera: Camera, domElement: HTMLElement, options: LatticeControlsOptions = {}) {
    super(checkCamera(camera), checkElement(domElement));
    checkTarget(target);
    const o = options ?? {};
    if (typeof o !== 'object') throw invalidArgument('options', 'must be an object');
    if (o.pickRadius !== undefined && (typeof o.pickRadius !== 'number' || !(o.pickRadius > 0))) {
      throw invalidArgument('options.pickRadius', `must be a positive number of pixels, got ${String(o.pickRadius)}`);
    }
    if (o.helper !== undefined && !(o.helper instanceof LatticeHelper)) throw invalidArgument('options.helper', 'must be a LatticeHelper');
    if (o.helper !== undefined && o.helper.target !== target) throw invalidArgument('options.helper', 'draws another target');
    this.target = target;
    this.#ownsHelper = o.helper === undefined;
    this.helper = o.helper ?? new LatticeHelper(target, { ...o.helperOptions, camera: this.object });
    this.helper.camera = this.object;
    this.#screen = new GizmoScreen(() => this.object, () => this.domElement as HTMLElement, this.helper);
    this.#updates = new UpdateQueue(() => this.#updateOnce(), () => !this.#disposed && !this.target.deformer.disposed);
    this.#renderer = o.renderer;
    this.#pickRadius = o.pickRadius;
    this.#keyboard = o.keyboard !== false;
    this.connect(domElement);
  }

  /** The cage these controls draw into (add it to the scene, as `TransformControls.getHelper()`). */
  getHelper(): LatticeHelper {
    return this.helper;
  }

  /**
   * Listens to `element` (and, with `keyboard`, its document), leaving the one listened to
   * before. Sets the element's `touch-action` to `none` when it had none, so that touch drags
   * reach the gizmo; {@link LatticeControls.disconnect} restores it.
   */
  override connect(element: HTMLElement | SVGElement): void {
    if (this.#disposed) throw new IsovolError('disposed', 'the LatticeControls were disposed');
    const el = checkElement(element as HTMLElement);
    this.disconnect();
    super.connect(el);
    this.#listen(el, 'pointerdown', (e) => this.#onPointerDown(e as PointerEvent), { capture: true });
    this.#listen(el, 'pointermove', (e) => this.#onPointerMove(e as PointerEvent));
    this.#listen(el, 'pointerup', (e) => this.#onPointerUp(e as PointerEvent));
    this.#listen(el, 'pointercancel', (e) => this.#onPointerUp(e as PointerEvent));
    this.#listen(el, 'pointerleave', () => this.#hover(-1));
    if (this.#keyboard) {
      const doc = el.ownerDocument as Document | null | undefined;
      if (doc !== null && doc !== undefined && typeof doc.addEventListener === 'function') {
        this.#listen(doc, 'keydown', (e) => this.#onKeyDown(e as KeyboardEvent));
      }
    }
    if (el.style !== undefined && el.style.touchAction === '') {
      this.#touchAction = el.style.touchAction;
      el.style.touchAction = 'none';
    }
  }

  /** Removes every listener {@link LatticeControls.connect} added (a drag in progress is cancelled) and restores `touch-action`. */
  override disconnect(): void {
    if (this.#listeners.length === 0 && this.#touchAction === null) return;
    this.#endGesture(false);
    for (const [t, type, f, opts] of this.#listeners) t.removeEventListener(type, f, opts);
    this.#listeners.length = 0;
    const el = this.domElement as HTMLElement | null;
    if (this.#touchAction !== null && el?.style !== undefined) el.style.touchAction = this.#touchAction;
    this.#touchAction = null;
  }

  // The `error` listeners are counted (an error without one goes to the console).
  override addEventListener<T extends Extract<keyof LatticeControlsEventMap, string>>(
    type: T,
    listener: ThreeListener<LatticeControlsEventMap[T], T, this>,
  ): void {
    if (type === 'error' && !this.hasEventListener(type, listener)) this.#errorListeners++;
    super.addEventListener(type, listener);
  }

  override removeEventListener<T extends Extract<keyof LatticeControlsEventMap, string>>(
    type: T,
    listener: ThreeListener<LatticeControlsEventMap[T], T, this>,
  ): void {
    if (type === 'error' && this.hasEventListener(type, listener)) this.#errorListeners--;
    super.removeEventListener(type, listener);
  }

  /** Whether a drag (nodes, surface or box) is in progress. */
  get dragging(): boolean {
    const g = this.#gesture;
    return g !== null && g.kind !== 'click';
  }

  /** The selected node indices, ascending (the lattice's own selection). */
  get selection(): Uint32Array {
    this.#check();
    return this.target.lattice.selection;
  }

  /** Selects `nodes` (replacing the selection), redraws the helper, and sends `select` and `change`. */
  select(nodes: Uint32Array | ArrayLike<number> | Iterable<number>): void {
    this.#check();
    this.target.lattice.select(nodes);
    this.target.lattice.select(ascending(this.target.lattice.selection));
    this.#selectionChanged();
  }

  /** The pinned surface points (rest coordinates, as given to `Deformer.pin`). */
  get pins(): ReadonlyArray<readonly [number, number, number]> {
    return this.#pins;
  }

  /** Removes every pin (and drag) and updates. */
  clearPins(): Promise<void> {
    return this.setPins([]);
  }

  /**
   * Replaces the pins with `points` (rest coordinates, as {@link LatticeControls.pins} gives
   * them: an undo step's), drops any drag, and updates.
   */
  setPins(points: ReadonlyArray<readonly [number, number, number]>): Promise<void> {
    this.#check();
    if (this.#gesture?.kind === 'surface') this.#endGesture(true);
    if (!Array.isArray(points)) throw invalidArgument('points', 'must be an array of [x, y, z] rest points');
    const pins = points.map((p, i) => {
      if (!Array.isArray(p) || p.length !== 3 || !p.every((c) => typeof c === 'number' && Number.isFinite(c))) {
        throw invalidArgument(`points[${i}]`, 'must be [x, y, z] with finite numbers');
      }
      return [p[0], p[1], p[2]] as [number, number, number];
    });
    this.target.deformer.clearDrags();
    for (const p of pins) this.target.deformer.pin(p);
    this.#pins = pins;
    return this.update();
  }

  /** Whether an update is in flight or queued. */
  get updating(): boolean {
    return this.#updates.busy;
  }

  /** Resolves when no update is in flight or queued (without asking for one). */
  idle(): Promise<void> {
    return this.#updates.idle();
  }

  /** What the drag in progress moves: `nodes`, `surface` or a selection `box`; `null` without one. */
  get dragKind(): 'nodes' | 'surface' | 'box' | null {
    const g = this.#gesture;
    return g === null || g.kind === 'click' ? null : g.kind;
  }

  /** During a surface drag, where the grabbed surface point is pulled to (the geometry's coordinates); `null` otherwise. */
  get dragPoint(): [number, number, number] | null {
    const g = this.#gesture;
    return g !== null && g.kind === 'surface' ? [...g.point] : null;
  }

  /**
   * Asks for an update of the geometry from the current lattice (after changing it yourself,
   * e.g. an undo): at most one runs at a time, and calls while one runs are merged into one
   * more. Resolves when the geometry shows the lattice as it was at the call (errors go to the
   * `error` event).
   */
  override update(): Promise<void> {
    this.#check();
    return this.#updates.ask();
  }

  /** The lattice node drawn under the client point (`clientX`, `clientY`), nearest to the eye, or -1. */
  pickNode(clientX: number, clientY: number): number {
    this.#check();
    if (!this.helper.visible) return -1;
    return this.#screen.nodeAt(this.target.lattice.points(), clientX, clientY, this.#pickRadius ?? this.helper.nodeSize / 2 + 4);
  }

  /** Where node `n` is drawn, in client (CSS pixel) coordinates; `null` behind the camera. */
  nodeClientPosition(n: number): { x: number; y: number } | null {
    this.#check();
    const pts = this.target.lattice.points();
    if (!Number.isInteger(n) || n < 0 || 3 * n >= pts.length) throw invalidArgument('n', `${n} is not a node index (lattice has ${pts.length / 3})`);
    return this.#screen.clientPosition(pts[3 * n] as number, pts[3 * n + 1] as number, pts[3 * n + 2] as number);
  }

  /**
   * The selection's axis arrow under the client point (`x`, `y` or `z`: a drag there moves the
   * selection along that lattice axis only), or `null`. Arrows are drawn while nodes are
   * selected and the helper's `showAxes` is on.
   */
  pickAxis(clientX: number, clientY: number): Axis | null {
    this.#check();
    return this.#screen.arrowAt(clientX, clientY);
  }

  /** Where the tip of the selection's `axis` arrow is drawn, in client (CSS pixel) coordinates; `null` without arrows. */
  axisHandleClientPosition(axis: Axis): { x: number; y: number } | null {
    this.#check();
    if (axis !== 'x' && axis !== 'y' && axis !== 'z') throw invalidArgument('axis', `\`${String(axis)}\`: use x, y or z`);
    return this.#screen.arrowTip(axis);
  }

  /**
   * The mesh's surface under the client point: the hit in the geometry's coordinates (`point`),
   * the rest-surface point it shows (`source`), and the triangle; `null` for none. Uses the last
   * read-back positions.
   */
  pickSurface(clientX: number, clientY: number): { point: [number, number, number]; source: [number, number, number]; face: number } | null {
    this.#check();
    return this.#screen.surfaceAt(clientX, clientY, this.target.deformer.positions(), this.target.deformer.indices(), this.target.restPositions);
  }

  /** Removes every listener it added, ends a drag, and disposes the helper it made. Idempotent; later calls throw `disposed`. */
  override dispose(): void {
    if (this.#disposed) return;
    this.disconnect();
    this.#disposed = true;
    if (this.#ownsHelper) this.helper.dispose();
  }

  // ---- events ---------------------------------------------------------------------------

  #listen(t: EventTarget, type: string, f: EventListener, opts: AddEventListenerOptions | boolean = false): void {
    t.addEventListener(type, f, opts);
    this.#listeners.push([t, type, f, opts]);
  }

  #live(): boolean {
    return !this.#disposed && this.enabled && !this.target.deformer.disposed;
  }

  #onPointerDown(e: PointerEvent): void {
    if (!this.#live() || this.#settling || (this.#gesture !== null && this.#gesture.kind !== 'click') || e.button !== 0) return;
    this.#pointer = { x: e.clientX, y: e.clientY };
    const shift = e.shiftKey;
    const box = e.ctrlKey || e.metaKey || this.boxSelect;
    if (this.mode === 'surface') {
      const hit = this.pickSurface(e.clientX, e.clientY);
      if (hit === null) return;
      if (shift) {
        this.target.deformer.pin(hit.source);
        this.#pins.push(hit.source);
        const points = this.target.lattice.points();
        void this.update();
        this.dispatchEvent({ type: 'edit-end', kind: 'pin', before: points, after: points.slice() });
        return;
      }
      const m = this.#screen.matrix();
      const hitWorld = new Vector3(...hit.point).applyMatrix4(m);
      const index = this.target.deformer.drag(hit.source, hit.point);
      this.#start(e, { kind: 'surface', pointer: e.pointerId, start: this.target.lattice.points(), index, hit: hitWorld, plane: this.#screen.viewPlane(hitWorld), point: hit.point, moved: false });
      return;
    }
    if (!this.helper.visible) return;
    const arrow = this.pickAxis(e.clientX, e.clientY);
    if (arrow !== null) {
      const anchor = this.#anchor(e.clientX, e.clientY, arrow);
      this.#start(e, { kind: 'nodes', pointer: e.pointerId, origin: anchor.start, ...anchor, arrow, moved: false });
      this.#showActiveAxis();
      return;
    }
    const n = this.pickNode(e.clientX, e.clientY);
    if (n < 0) {
      const { x, y } = this.#screen.local(e.clientX, e.clientY);
      if (box) {
        this.boxSelect = false;
        this.#start(e, { kind: 'box', pointer: e.pointerId, x0: x, y0: y, add: shift, box: null });
      } else if (!shift) {
        // Shift-drag on empty space is the camera's (OrbitControls pans); a plain click clears.
        this.#gesture = { kind: 'click', pointer: e.pointerId, x0: x, y0: y };
      }
      return;
    }
    const lattice = this.target.lattice;
    const selected = new Set(lattice.selection);
    if (shift) {
      if (selected.has(n)) selected.delete(n);
      else selected.add(n);
      lattice.select(ascending(selected));
      this.#selectionChanged();
      if (!selected.has(n)) return;
    } else if (!selected.has(n)) {
      lattice.select([n]);
      this.#selectionChanged();
    }
    const anchor = this.#anchor(e.clientX, e.clientY, null);
    this.#start(e, { kind: 'nodes', pointer: e.pointerId, origin: anchor.start, ...anchor, arrow: null, moved: false });
  }

  /** Where a node drag measures from: the lattice now, the selection's centre, the pointer's hit on its plane or axis (the arrow's, else the locked one). */
  #anchor(clientX: number, clientY: number, arrow: Axis | null): { start: Float64Array; center: Vector3; plane: Plane; hit0: Vector3 | null; axis: Vector3 | null; t0: number } {
    const start = this.target.lattice.points();
    const sel = this.target.lattice.selection;
    const center = new Vector3();
    for (const i of sel) center.add(new Vector3(start[3 * i], start[3 * i + 1], start[3 * i + 2]));
    center.divideScalar(Math.max(sel.length, 1)).applyMatrix4(this.#screen.matrix());
    const plane = this.#screen.viewPlane(center);
    const ray = this.#screen.ray(clientX, clientY);
    const axis = this.#screen.axisWorld(arrow ?? this.axis);
    return { start, center, plane, hit0: ray.intersectPlane(plane, new Vector3()), axis, t0: axis === null ? 0 : lineParameter(ray, center, axis) };
  }

  #onPointerMove(e: PointerEvent): void {
    if (this.#disposed || this.target.deformer.disposed) return;
    const g = this.#gesture;
    if (g === null) {
      if (this.enabled && this.mode === 'nodes' && e.buttons === 0) this.#hover(this.pickNode(e.clientX, e.clientY));
      return;
    }
    if (e.pointerId !== g.pointer) return;
    this.#pointer = { x: e.clientX, y: e.clientY };
    if (!this.enabled) {
      this.#endGesture(true);
      return;
    }
    const ray = this.#screen.ray(e.clientX, e.clientY);
    switch (g.kind) {
      case 'click':
        break;
      case 'box': {
        const { x, y } = this.#screen.local(e.clientX, e.clientY);
        g.box ??= this.#screen.boxElement();
        if (g.box !== null) {
          const rect = this.#screen.element().getBoundingClientRect();
          Object.assign(g.box.style, {
            display: 'block',
            left: `${rect.left + Math.min(g.x0, x)}px`,
            top: `${rect.top + Math.min(g.y0, y)}px`,
            width: `${Math.abs(x - g.x0)}px`,
            height: `${Math.abs(y - g.y0)}px`,
          });
        }
        break;
      }
      case 'nodes': {
        let d: Vector3 | null = null;
        const along = g.arrow ?? this.axis;
        if (g.axis !== null && along !== null) {
          // Along the arrow's or the locked axis, in the geometry's coordinates exactly (the other two stay).
          const t = lineParameter(ray, g.center, g.axis);
          const scale = this.#screen.axisScale(along);
          if (Number.isFinite(t) && Number.isFinite(g.t0) && scale > 0) d = AXES[along].clone().multiplyScalar((t - g.t0) / scale);
        } else if (g.hit0 !== null) {
          const p = ray.intersectPlane(g.plane, new Vector3());
          if (p !== null) {
            // The world-space move, in the geometry's coordinates.
            const inv = this.#inverse.copy(this.#screen.matrix()).invert();
            const a = g.center.clone().applyMatrix4(inv);
            d = g.center.clone().add(p.sub(g.hit0)).applyMatrix4(inv).sub(a);
          }
        }
        if (d === null) break;
        const pts = g.start.slice();
        for (const n of this.target.lattice.selection) {
          pts[3 * n] = (pts[3 * n] as number) + d.x;
          pts[3 * n + 1] = (pts[3 * n + 1] as number) + d.y;
          pts[3 * n + 2] = (pts[3 * n + 2] as number) + d.z;
        }
        this.target.lattice.setPoints(pts);
        g.moved = true;
        void this.update();
        break;
      }
      case 'surface': {
        const axis = this.#screen.axisWorld(this.axis);
        let p: Vector3 | null;
        if (axis !== null) {
          const t = lineParameter(ray, g.hit, axis);
          p = Number.isFinite(t) ? g.hit.clone().addScaledVector(axis, t) : null;
        } else {
          p = ray.intersectPlane(g.plane, new Vector3());
        }
        if (p === null) break;
        p.applyMatrix4(this.#inverse.copy(this.#screen.matrix()).invert());
        g.point = [p.x, p.y, p.z];
        this.target.deformer.setDragTarget(g.index, g.point);
        g.moved = true;
        void this.update();
        break;
      }
    }
  }

  #onPointerUp(e: PointerEvent): void {
    const g = this.#gesture;
    if (g === null || e.pointerId !== g.pointer) return;
    if (this.#disposed || this.target.deformer.disposed) {
      this.#gesture = null;
      return;
    }
    if (g.kind === 'click') {
      this.#gesture = null;
      const { x, y } = this.#screen.local(e.clientX, e.clientY);
      // A click (not a camera drag) on empty space clears the selection (a Shift-click keeps it: no gesture).
      if (Math.hypot(x - g.x0, y - g.y0) < 4 && this.target.lattice.selection.length > 0) this.select([]);
      return;
    }
    if (g.kind === 'box') {
      const { x, y } = this.#screen.local(e.clientX, e.clientY);
      const chosen = new Set(g.add ? this.target.lattice.selection : []);
      const screen = this.#screen.nodesOnScreen(this.target.lattice.points()).flatMap((s) => (s === null ? [Number.NaN, Number.NaN] : [s.x, s.y]));
      for (const n of inRectangle(screen, g.x0, g.y0, x, y)) chosen.add(n);
      this.target.lattice.select(ascending(chosen));
      this.#endGesture(false);
      this.#selectionChanged();
      return;
    }
    this.#endGesture(false);
  }

  #onKeyDown(e: KeyboardEvent): void {
    if (!this.#live()) return;
    if (typingInto(e.target)) return;
    if (e.ctrlKey || e.metaKey || e.altKey) return;
    const k = e.key.toLowerCase();
    if (k === 'x' || k === 'y' || k === 'z') {
      this.axis = this.axis === k ? null : k;
      const g = this.#gesture;
      // A node drag re-anchors on the new constraint (from where the nodes are now).
      if (g !== null && g.kind === 'nodes') Object.assign(g, this.#anchor(this.#pointer.x, this.#pointer.y, g.arrow));
      this.#showActiveAxis();
      this.dispatchEvent({ type: 'change' });
    } else if (k === 'escape') {
      // During a drag Escape cancels it; otherwise it clears the selection and the axis lock.
      if (this.dragging) {
        this.#endGesture(true);
        return;
      }
      const had = this.axis !== null;
      this.axis = null;
      this.#showActiveAxis();
      if (this.target.lattice.selection.length > 0) this.select([]);
      else if (had) this.dispatchEvent({ type: 'change' });
    }
  }

  // ---- gestures ---------------------------------------------------------------------------

  #start(e: PointerEvent, g: Gesture): void {
    this.#gesture = g;
    try {
      this.#screen.element().setPointerCapture?.(e.pointerId);
    } catch {
      // A synthetic or already released pointer: the drag works without capture.
    }
    this.dispatchEvent({ type: 'dragging-changed', value: true });
  }

  /** Ends the gesture: `cancel` puts the lattice back (and drops a surface drag). */
  #endGesture(cancel: boolean): void {
    const g = this.#gesture;
    if (g === null) return;
    this.#gesture = null;
    if (g.kind === 'click') return;
    try {
      this.#screen.element().releasePointerCapture?.(g.pointer);
    } catch {
      // Not captured.
    }
    const live = !this.#disposed && !this.target.deformer.disposed;
    if (g.kind === 'box') {
      g.box?.remove();
    } else if (live && g.kind === 'nodes') {
      if (g.arrow !== null) this.#showActiveAxis();
      if (cancel && g.moved) {
        this.target.lattice.setPoints(g.origin);
        void this.update();
      } else if (g.moved) {
        this.dispatchEvent({ type: 'edit-end', kind: 'nodes', before: g.origin, after: this.target.lattice.points() });
      }
    } else if (live && g.kind === 'surface') {
      void this.#finishSurfaceDrag(g.start, g.moved && !cancel);
    }
    this.dispatchEvent({ type: 'dragging-changed', value: false });
  }

  /** A surface drag becomes a lattice edit: the corrected lattice that met it is kept, the pins are re-made. */
  async #finishSurfaceDrag(before: Float64Array, keep: boolean): Promise<void> {
    this.#settling = true;
    try {
      await this.update();
      if (this.#disposed || this.target.deformer.disposed) return;
      const lattice = this.target.lattice;
      if (keep) lattice.setPoints(lattice.correctedPoints());
      this.target.deformer.clearDrags();
      for (const p of this.#pins) this.target.deformer.pin(p);
      if (!keep) lattice.setPoints(before);
      await this.update();
      if (keep) this.dispatchEvent({ type: 'edit-end', kind: 'surface', before, after: lattice.points() });
    } finally {
      this.#settling = false;
    }
  }

  /** One update of the target, then the helper and a `change`; a failure goes to `error`. */
  async #updateOnce(): Promise<void> {
    try {
      await (this.#renderer === undefined ? this.target.update() : this.target.update({ renderer: this.#renderer }));
    } catch (error) {
      // Never silent: to the app's `error` listener, else to the console.
      if (!this.#hasErrorListener()) console.error('isovol LatticeControls: update failed', error);
      this.dispatchEvent({ type: 'error', error });
    }
    if (this.#disposed || this.target.deformer.disposed) return;
    this.helper.update();
    this.dispatchEvent({ type: 'change' });
  }

  #hasErrorListener(): boolean {
    return this.#errorListeners > 0;
  }

  #selectionChanged(): void {
    this.helper.updateHighlights();
    this.dispatchEvent({ type: 'select', selection: this.target.lattice.selection });
    this.dispatchEvent({ type: 'change' });
  }

  #hover(n: number): void {
    if (this.#disposed || n === this.helper.hovered || this.target.deformer.disposed) return;
    this.helper.hovered = n;
    this.helper.updateHighlights();
    this.dispatchEvent({ type: 'change' });
  }

  // ---- geometry ---------------------------------------------------------------------------

  #check(): void {
    if (this.#disposed) throw new IsovolError('disposed', 'the LatticeControls were disposed');
    if (this.target.deformer.disposed) throw new IsovolError('disposed', 'the deformer was disposed');
  }

  /** The axis the helper highlights: the dragged arrow's, else the locked one. */
  #showActiveAxis(): void {
    const g = this.#gesture;
    const active = g !== null && g.kind === 'nodes' && g.arrow !== null ? g.arrow : this.axis;
    if (this.helper.activeAxis !== active) {
      this.helper.activeAxis = active;
      this.helper.updateHighlights();
    }
  }

}

function ascending(nodes: Iterable<number>): Uint32Array {
  return Uint32Array.from(new Set(nodes)).sort();
}

