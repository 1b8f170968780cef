/**
 * The screen side of the lattice gizmo: where the lattice, its arrows and the pointer are on the
 * element, and the rays and planes a drag measures along. {@link LatticeControls} owns one; the
 * camera and element are read at each call (an app may swap either).
 *
 * @module
 */

import { Matrix4, Plane, Ray, Raycaster, Vector2, Vector3 } from 'three';
import type { Camera, OrthographicCamera, PerspectiveCamera } from 'three';
import { invalidArgument } from './errors.js';
import type { LatticeHelper } from './latticeHelper.js';
import { closestOnLine, pointOnTriangle, raycastTriangles } from './picking.js';

/** A lattice axis. */
export type Axis = 'x' | 'y' | 'z';

/** How far from an arrow's shaft a pointer still grabs it, in CSS pixels. */
const ARROW_PICK_PX = 7;

/** Unit vectors along the lattice axes (the geometry's coordinates). */
export const AXES: Readonly<Record<Axis, Vector3>> = { x: new Vector3(1, 0, 0), y: new Vector3(0, 1, 0), z: new Vector3(0, 0, 1) };

/** Projections, rays and planes of a gizmo on one element and camera. */
export class GizmoScreen {
  readonly #camera: () => PerspectiveCamera | OrthographicCamera;
  readonly #element: () => HTMLElement;
  readonly #helper: LatticeHelper;
  // Scratch objects of the pointer paths (no allocation per move).
  readonly #raycaster = new Raycaster();
  readonly #ndc = new Vector2();

  constructor(camera: () => PerspectiveCamera | OrthographicCamera, element: () => HTMLElement, helper: LatticeHelper) {
    this.#camera = camera;
    this.#element = element;
    this.#helper = helper;
  }

  /** Geometry (lattice) coordinates → world. */
  matrix(): Matrix4 {
    this.#helper.updateWorldMatrix(true, false);
    return this.#helper.matrixWorld;
  }

  /** The point (`x`, `y`, `z` of nodes, in `points`) drawn within `radius` CSS pixels of the client point, nearest to the eye, or -1. */
  nodeAt(points: ArrayLike<number>, clientX: number, clientY: number, radius: number): number {
    const { x, y } = this.local(clientX, clientY);
    let best = -1;
    let depth = Infinity;
    this.nodesOnScreen(points).forEach((s, n) => {
      if (s !== null && Math.hypot(s.x - x, s.y - y) <= radius && s.z < depth) {
        best = n;
        depth = s.z;
      }
    });
    return best;
  }

  /** Where a point of the geometry's coordinates is drawn, in client (CSS pixel) coordinates; `null` behind the camera. */
  clientPosition(x: number, y: number, z: number): { x: number; y: number } | null {
    const { project, rect } = this.projector();
    const s = project(x, y, z);
    return s === null ? null : { x: rect.left + s.x, y: rect.top + s.y };
  }

  /** The selection's arrow drawn under the client point, or `null` (see `LatticeControls.pickAxis`). */
  arrowAt(clientX: number, clientY: number): Axis | null {
    const arrows = this.arrowsOnScreen();
    if (arrows === null) return null;
    const { x, y } = this.local(clientX, clientY);
    const { center: c } = arrows;
    let best: Axis | null = null;
    let bestDistance = ARROW_PICK_PX;
    for (const a of ['x', 'y', 'z'] as const) {
      const tip = arrows[a];
      if (tip === null) continue;
      // Distance to the drawn shaft, past its first 15 % (near the centre the three meet).
      const dx = tip.x - c.x, dy = tip.y - c.y;
      const l2 = dx * dx + dy * dy;
      const t = l2 > 0 ? Math.max(0, Math.min(1, ((x - c.x) * dx + (y - c.y) * dy) / l2)) : 0;
      const d = Math.hypot(c.x + t * dx - x, c.y + t * dy - y);
      if (t > 0.15 && d < bestDistance) {
        best = a;
        bestDistance = d;
      }
    }
    return best;
  }

  /** Where the tip of the selection's `axis` arrow is drawn, in client coordinates; `null` without arrows. */
  arrowTip(axis: Axis): { x: number; y: number } | null {
    const tip = this.arrowsOnScreen()?.[axis] ?? null;
    if (tip === null) return null;
    const rect = this.#element().getBoundingClientRect();
    return { x: rect.left + tip.x, y: rect.top + tip.y };
  }

  /**
   * The surface of `positions`/`indices` (the shown frame, the geometry's coordinates) under the
   * client point: the hit (`point`), the point of `rest` it shows (`source`), the triangle.
   */
  surfaceAt(
    clientX: number,
    clientY: number,
    positions: ArrayLike<number>,
    indices: ArrayLike<number>,
    rest: ArrayLike<number>,
  ): { point: [number, number, number]; source: [number, number, number]; face: number } | null {
    const ray = this.ray(clientX, clientY).applyMatrix4(new Matrix4().copy(this.matrix()).invert());
    const hit = raycastTriangles(ray.origin.toArray(), ray.direction.toArray(), positions, indices);
    if (hit === null) return null;
    const source = pointOnTriangle(hit, indices, rest);
    const p = ray.at(hit.t, new Vector3());
    return { point: [p.x, p.y, p.z], source, face: hit.face };
  }

  /** Lattice axis `axis` in world space (unit), or null. */
  axisWorld(axis: Axis | null): Vector3 | null {
    if (axis === null) return null;
    const m = this.matrix();
    const o = new Vector3().applyMatrix4(m);
    const d = AXES[axis].clone().applyMatrix4(m).sub(o);
    return d.lengthSq() > 0 ? d.normalize() : null;
  }

  /** World length of one unit along lattice axis `axis` (the geometry's scale along it). */
  axisScale(axis: Axis): number {
    const m = this.matrix();
    return AXES[axis].clone().applyMatrix4(m).sub(new Vector3().applyMatrix4(m)).length();
  }

  /** The selection's arrows on the element (centre and tips, element pixels), as the helper draws them; null without. */
  arrowsOnScreen(): { center: Vector3; x: Vector3 | null; y: Vector3 | null; z: Vector3 | null } | null {
    if (!this.#helper.visible) return null;
    const rect = this.#element().getBoundingClientRect();
    const arrows = this.#helper.arrows(rect.height);
    if (arrows === null) return null;
    const { project } = this.projector();
    const at = (p: Vector3): Vector3 | null => project(p.x, p.y, p.z);
    const center = at(arrows.center);
    if (center === null) return null;
    return { center, x: at(arrows.x), y: at(arrows.y), z: at(arrows.z) };
  }

  /** The plane through `p` facing the camera. */
  viewPlane(p: Vector3): Plane {
    this.#camera().updateMatrixWorld();
    const n = this.#camera().getWorldDirection(new Vector3());
    return new Plane().setFromNormalAndCoplanarPoint(n, p);
  }

  local(clientX: number, clientY: number): { x: number; y: number } {
    const r = this.#element().getBoundingClientRect();
    return { x: clientX - r.left, y: clientY - r.top };
  }

  /** The world-space ray through a client point. */
  ray(clientX: number, clientY: number): Ray {
    const r = this.#element().getBoundingClientRect();
    const ndc = this.#ndc.set(((clientX - r.left) / Math.max(r.width, 1)) * 2 - 1, -((clientY - r.top) / Math.max(r.height, 1)) * 2 + 1);
    this.#camera().updateMatrixWorld();
    this.#raycaster.setFromCamera(ndc, this.#camera());
    return this.#raycaster.ray.clone();
  }

  /**
   * Maps points in the geometry's coordinates to element pixels (x, y) and NDC depth (z); null
   * behind the camera or past its far plane. The camera, the matrices and the element's rect
   * (`rect`) are read once, for every point projected with it.
   */
  projector(): { project: (x: number, y: number, z: number) => Vector3 | null; rect: DOMRect } {
    const toWorld = this.matrix();
    this.#camera().updateMatrixWorld();
    const { matrixWorldInverse: toView, projectionMatrix: projection } = this.#camera();
    const perspective = (this.#camera() as PerspectiveCamera).isPerspectiveCamera === true;
    const rect = this.#element().getBoundingClientRect();
    const v = new Vector3();
    const project = (x: number, y: number, z: number): Vector3 | null => {
      v.set(x, y, z).applyMatrix4(toWorld).applyMatrix4(toView);
      if (perspective && v.z >= 0) return null;
      v.applyMatrix4(projection);
      if (!(v.z >= -1 && v.z <= 1)) return null;
      return new Vector3(((v.x + 1) / 2) * rect.width, ((1 - v.y) / 2) * rect.height, v.z);
    };
    return { project, rect };
  }

  /** The element listened to (the constructor and `connect` checked it). */
  element(): HTMLElement {
    return this.#element();
  }

  /** Points (x, y, z each, the geometry's coordinates) through one {@link GizmoScreen.projector}, in order. */
  nodesOnScreen(pts: ArrayLike<number>): Array<Vector3 | null> {
    const { project } = this.projector();
    return Array.from({ length: pts.length / 3 }, (_, n) => project(pts[3 * n] as number, pts[3 * n + 1] as number, pts[3 * n + 2] as number));
  }

  boxElement(): HTMLElement | null {
    const doc = this.#element().ownerDocument as Document | null | undefined;
    if (doc === null || doc === undefined || typeof doc.createElement !== 'function' || doc.body === null) return null;
    const el = doc.createElement('div');
    el.className = 'isovol-selection-box';
    Object.assign(el.style, {
      position: 'fixed',
      pointerEvents: 'none',
      border: '1px dashed #ffb020',
      background: 'rgba(255, 176, 32, 0.08)',
      zIndex: '10',
      display: 'none',
    });
    doc.body.appendChild(el);
    return el;
  }
}

/** Input types whose focus takes no typed letters (the gizmo's keys still apply over them). */
const KEYLESS_INPUTS = new Set(['checkbox', 'radio', 'range', 'button', 'submit', 'reset', 'color', 'file', 'image']);

/** Whether a key event goes to a field that takes typing (text, a select's letter search, editable content). */
export function typingInto(target: EventTarget | null): boolean {
  const el = target as { tagName?: string; type?: string; isContentEditable?: boolean } | null;
  if (el === null || typeof el !== 'object') return false;
  if (el.tagName === 'TEXTAREA' || el.tagName === 'SELECT' || el.isContentEditable === true) return true;
  return el.tagName === 'INPUT' && !KEYLESS_INPUTS.has(String(el.type ?? 'text').toLowerCase());
}

export function checkElement(domElement: HTMLElement): HTMLElement {
  if (
    domElement === null ||
    typeof domElement !== 'object' ||
    (domElement as { nodeType?: unknown }).nodeType !== 1 ||
    typeof domElement.addEventListener !== 'function' ||
    typeof domElement.getBoundingClientRect !== 'function'
  ) {
    throw invalidArgument('domElement', 'must be a DOM element (e.g. renderer.domElement)');
  }
  return domElement;
}

export function checkCamera(camera: Camera): PerspectiveCamera | OrthographicCamera {
  const c = camera as Partial<PerspectiveCamera & OrthographicCamera> | null;
  if (c === null || typeof c !== 'object' || (c.isPerspectiveCamera !== true && c.isOrthographicCamera !== true)) {
    const kind = c !== null && typeof c === 'object' ? String((c as { type?: unknown }).type ?? c.constructor?.name) : String(c);
    throw invalidArgument('camera', `must be a PerspectiveCamera or an OrthographicCamera, got ${kind}`);
  }
  return camera as PerspectiveCamera | OrthographicCamera;
}

/** The parameter along the line `origin + t dir` of its point closest to the ray (NaN when parallel). */
export function lineParameter(ray: Ray, origin: Vector3, dir: Vector3): number {
  return closestOnLine(ray.origin.toArray(), ray.direction.toArray(), origin.toArray(), dir.toArray());
}
