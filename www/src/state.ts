// The page's one state object: everything the page remembers between events lives on `app`,
// so each module reads and writes the same fields instead of keeping its own variables. The
// B-spline surface mode keeps its session beside it (`surf`, surfaceMode.ts).

import type { Deformer, Report } from 'isovol';
import type { IsovolScene, LatticeControls } from 'isovol/three';
import { OrbitCamera, type V3 } from './camera.js';
import { $ } from './dom.js';
import { History } from './history.js';
import type { Viewer } from './viewer.js';

/** A pinned rest-surface point and the rest vertex nearest to it (where its marker is drawn). */
export interface Pin {
  source: V3;
  vertex: number;
}

/** One undo step. */
export interface Snapshot {
  lattice: string;
  pins: Pin[];
  /** Preservation checkbox and axes, e.g. `on:xz`; falloff slider value. */
  preserve: string;
  falloff: string;
}

/** The camera gesture in progress, from pointer-down to pointer-up (the gizmo's are its own). */
export interface Gesture {
  kind: 'orbit' | 'pan';
  x: number;
  y: number;
  moved: boolean;
}

export class AppState {
  // Renderer and volume pipeline.
  readonly camera = new OrbitCamera();
  /** Replaced whenever a renderer is (re)opened: a canvas keeps its first kind of context. */
  canvas: HTMLCanvasElement;
  viewer: Viewer | null = null;
  deformer: Deformer | null = null;
  /** What the viewer draws of the deformer: the loaded asset's meshes (or its own mesh), bound to its frames. */
  view: IsovolScene | null = null;
  /** The lattice gizmo (isovol/three) on the deformer: gestures, selection, pins, and the one update in flight. */
  controls: LatticeControls | null = null;

  // The mesh.
  meshName = 'bunny';
  rest: Float32Array = new Float32Array(0); // rest positions (drag and pin sources are rest-surface points)
  shown: Float32Array = new Float32Array(0); // positions on screen (ray casts)
  indices: Uint32Array = new Uint32Array(0);
  closed = true;
  restDiagonal = 1; // bounding-box diagonal of the rest mesh (falloff radius and residual units)
  /** Finished loads, successful or not (tests wait on it). */
  loadsDone = 0;

  // Editing (the selection, the axis lock and the drag are the gizmo's).
  /** The gizmo's pins, with the rest vertex each marker is drawn at. */
  pins: Pin[] = [];
  /** The surface mode's dragged point (the B-spline surface's drag). */
  dragMarker: V3 | null = null;
  history = new History<Snapshot>({ lattice: '', pins: [], preserve: '', falloff: '' });
  gesture: Gesture | null = null;
  /** Where the falloff weights are centred: the last drag's point (else the selection, the view). */
  falloffCenter: V3 | null = null;
  /** The points a preset slider started from (null between slides). */
  presetBase: Float64Array | null = null;

  // The frame loop.
  dirty = true; // lattice or settings changed: run an update
  redraw = true; // camera or overlay changed: draw
  lastReport: Report | null = null;
  foldCount = 0;
  /** The frame on screen was copied on the GPU: `shown` and the fold flags are an older frame's. */
  residentShown = false;
  /** Keep frames on the GPU even without a gesture or the bounce (the frame-time test hook). */
  keepOnGpu = false;
  /** Updates run since the page opened. */
  updateCount = 0;

  // The bouncing animation, and a take's playback (take.ts).
  bouncing = false;
  playing = false;
  bounceBase: Float64Array = new Float64Array(0);
  bounceT0 = 0;
  readonly frameTimes: number[] = [];

  /** Timings of the page's own work, per frame (ms). */
  readonly timing = { update: 0, upload: 0, jacobian: 0, render: 0 };

  constructor(canvas: HTMLCanvasElement) {
    this.canvas = canvas;
  }

  /** Waits out the update in flight: structural changes (load, configure, a new mesh) need it. */
  quiesce(): Promise<void> {
    return this.controls?.idle() ?? Promise.resolve();
  }

  /** Resolves when no update is pending (the tests and the surface mode's entry use it). */
  async whenIdle(): Promise<void> {
    // A frame kept on the GPU is followed by a read-back one once the drag or bounce ends.
    const settling = (): boolean => this.residentShown && this.controls?.dragging !== true && !this.bouncing && !this.playing && !this.keepOnGpu;
    while (this.dirty || this.controls?.updating === true || settling()) await new Promise((r) => setTimeout(r, 5));
  }
}

export const app = new AppState($<HTMLCanvasElement>('canvas'));
