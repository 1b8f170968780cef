/**
 * Closed B-spline surfaces edited under a volume constraint (Sauvage, Hahmann, Bonneau, Elber
 * 2008): drag a surface point or a control point at a chosen scale — the fine control points,
 * a uniform multiresolution level, or a coarse knot sub-sequence — while the finer details and
 * the enclosed volume stay.
 *
 * ```js
 * import { Surface } from 'isovol';
 * const s = await Surface.example('cube');                 // the paper's 6 bicubic 15×15 patches
 * const r = s.edit({ target: { patch: 'top', u: 0.7, v: 0.8 }, displacement: [0.2, 0.2, 0.9] });
 * r.relativeError;                                         // ~1e-16, measured from the result
 * ```
 *
 * @module
 */

import { IsovolError, callLive, checkAborted, invalidArgument, toIsovolError } from './errors.js';
import type { MeshFormat, Vec3 } from './index.js';
import type * as SurfaceGlue from './surface-wasm/isovol_surface.js';
import { resolveSource, surfaceWasmSource } from './wasm.js';

type WasmSurface = SurfaceGlue.WasmSurface;
type SurfaceModule = typeof SurfaceGlue;

// The surface editor is its own module, fetched on the first Surface call only.
let surfaceGlue: SurfaceModule | undefined;
let surfaceReady: Promise<SurfaceModule> | undefined;
const lastPanic = (): string | undefined => surfaceGlue?.lastPanic();

async function loadSurfaceModule(): Promise<SurfaceModule> {
  const source = await resolveSource(
    surfaceWasmSource ?? new URL('./surface-wasm/isovol_surface_bg.wasm', import.meta.url),
  );
  const module = await import('./surface-wasm/isovol_surface.js');
  try {
    await module.default({ module_or_path: source as never });
  } catch (e) {
    throw new IsovolError('io', `could not load isovol's surface WebAssembly: ${(e as Error)?.message ?? e}`, {
      cause: e,
    });
  }
  module.installPanicHook();
  surfaceGlue = module;
  return module;
}

/** Loads the surface editor's module once. */
function surfaceModule(): Promise<SurfaceModule> {
  surfaceReady ??= loadSurfaceModule().catch((e: unknown) => {
    surfaceReady = undefined;
    throw toIsovolError(e);
  });
  return surfaceReady;
}

/** The built-in example surfaces. */
export type SurfaceExample = 'cube' | 'sphere' | 'vase';

/** Options of {@link Surface.example}. */
export interface SurfaceExampleOptions {
  /** Control points per patch side of `cube` and `sphere` (default 15; `sphere` at 66 has 25,352 points). */
  n?: number;
  /** B-spline degree of `cube` and `sphere` (1..=5, default 3). */
  degree?: number;
}

/** One patch of a surface. */
export interface SurfacePatch {
  /** Its name in the file (`top`, `front`, …), or `null`. */
  name: string | null;
  /** `[p_u, p_v]`. */
  degree: [number, number];
  /** Control points `[m_u, m_v]`. */
  size: [number, number];
}

/**
 * The scale of an edit: `'fine'` (the control points themselves), `{ level }` (uniform
 * multiresolution level, 0 the coarsest; see {@link Surface.levels}), or `{ coarseKnots }`
 * (two-scale: `'every:K'` keeps every K-th distinct interior knot, an array keeps the listed
 * interior knot values). Details finer than the scale are preserved.
 */
export type SurfaceScale = 'fine' | { level: number } | { coarseKnots: `every:${number}` | readonly number[] };

/** What an edit moves: a surface point, or a control point of the scale (coarse index, or node `(i, j)` of a patch's net). */
export type SurfaceTarget =
  | { patch: number | string; u: number; v: number }
  | { controlPoint: number | { patch: number | string; i: number; j: number } };

/** Options of {@link Surface.edit}. */
export interface SurfaceEditOptions {
  target: SurfaceTarget;
  /** How far the target moves. */
  displacement: Vec3;
  /** Default `'fine'`. */
  scale?: SurfaceScale;
  /** The free control points: `'all'` (default) or `{ rings }` of neighbours around the target. */
  extent?: 'all' | { rings: number };
  /** Keep the enclosed volume (default `true`). */
  preserve?: boolean;
  /**
   * Surface points held exactly where they are while the target moves (at most 64): each
   * axis pass solves the least-norm move under the volume, target and pin constraints (a
   * small Gram system), so the volume stays exact too.
   */
  pins?: ReadonlyArray<{ patch: number | string; u: number; v: number }>;
}

/** What an edit did, measured from its result. */
export interface SurfaceEditReport {
  /** Exact volume before the edit. */
  volumeBefore: number;
  /** Exact volume after it (the trilinear form of the moved control points). */
  volumeAfter: number;
  /** `|after − before| / |before|`. */
  relativeError: number;
  /** Where the target was asked to go (`null` for a two-scale control point, which has no position). */
  target: [number, number, number] | null;
  /** Where it is now, evaluated on the result. */
  reached: [number, number, number] | null;
  /** `|reached − target|`. */
  reachError: number;
  /** The largest distance a pin moved (evaluated on the surface before and after; 0 without pins). */
  pinError: number;
  /** Level edits: the largest change of a detail coefficient (they should not change); `null` otherwise. */
  maxDetailChange: number | null;
  /** Free coarse control points. */
  freePoints: number;
  /** Fine control points that moved. */
  movedPoints: number;
  /** Milliseconds per stage: setup (0 when the scale was used before), prepare, gradient, solve, apply, measure. */
  stageMs: Array<[string, number]>;
}

/** A triangle mesh of the surface, for drawing and picking. */
export interface SurfaceTessellation {
  positions: Float32Array;
  normals: Float32Array;
  indices: Uint32Array;
  /** Per triangle: its patch and the `(u, v)` of its three corners (6 numbers), so a hit at barycentric `b` is the surface point `(patch[t], Σ b_k uv_k)`. */
  triangles: { patch: Uint32Array; uv: Float64Array };
}

/** A control net to draw. */
export interface SurfaceControlNet {
  /** x, y, z per coarse control point (NaN where an index is unused). */
  points: Float64Array;
  /** Pairs of point indices. */
  edges: Uint32Array;
  /** `true`: the control points (fine) or coarse control polyhedron (level); `false`: two-scale, where the points are the surface at each coarse basis function's Greville abscissae. */
  exact: boolean;
}

function vec3(v: Vec3, name: string): [number, number, number] {
  let a: [number, number, number];
  if (v !== null && typeof v === 'object' && 'x' in v) a = [Number(v.x), Number(v.y), Number(v.z)];
  else if (v !== null && typeof v === 'object' && typeof (v as ArrayLike<number>).length === 'number') {
    const l = v as ArrayLike<number>;
    if (l.length !== 3) throw invalidArgument(name, `must be [x, y, z], got ${l.length} numbers`);
    a = [Number(l[0]), Number(l[1]), Number(l[2])];
  } else throw invalidArgument(name, 'must be [x, y, z] or an {x, y, z} object');
  if (!a.every(Number.isFinite)) throw invalidArgument(name, `must be finite, got [${a.join(', ')}]`);
  return a;
}

function scaleJson(scale: SurfaceScale | undefined): string {
  return JSON.stringify(scale ?? 'fine');
}

/**
 * A closed B-spline surface being edited. Create with {@link Surface.load} or
 * {@link Surface.example}; free with {@link Surface.dispose}.
 */
export class Surface {
  #raw: WasmSurface | undefined;

  private constructor(raw: WasmSurface) {
    this.#raw = raw;
  }

  /** Parses `.surface.json` (text or UTF-8 bytes); the surface must be closed. */
  static async load(json: string | Uint8Array | ArrayBuffer): Promise<Surface> {
    const glue = await surfaceModule();
    let text: string;
    if (typeof json === 'string') text = json;
    else if (json instanceof Uint8Array || json instanceof ArrayBuffer) text = new TextDecoder().decode(json);
    else throw invalidArgument('json', 'must be .surface.json text or its bytes');
    return Surface.#wrap(() => glue.WasmSurface.fromJson(text));
  }

  /** A built-in example: `cube` (the paper's unit cube), `sphere` (its points pushed onto a sphere), `vase`. */
  static async example(name: SurfaceExample, options: SurfaceExampleOptions = {}): Promise<Surface> {
    const glue = await surfaceModule();
    if (typeof name !== 'string') throw invalidArgument('name', "must be 'cube', 'sphere' or 'vase'");
    return Surface.#wrap(() => glue.WasmSurface.example(name, JSON.stringify(options ?? {})));
  }

  static #wrap(make: () => WasmSurface): Surface {
    checkAborted();
    try {
      return new Surface(make());
    } catch (e) {
      throw toIsovolError(e, lastPanic);
    }
  }

  #call<T>(f: (raw: WasmSurface) => T): T {
    return callLive(this.#raw, 'Surface', lastPanic, f);
  }

  /** The exact enclosed volume now. */
  get volume(): number {
    return this.#call((r) => r.volume());
  }

  /** The patches. */
  get patches(): SurfacePatch[] {
    return this.#call((r) => JSON.parse(r.patches()) as SurfacePatch[]);
  }

  /** Control points referenced by the patches. */
  get pointCount(): number {
    return this.#call((r) => r.pointCount());
  }

  /** The uniform multiresolution levels available (`[0, 1, …, n]`, n the fine level); empty for knots that are not uniform with `p·2^n` spans. */
  get levels(): number[] {
    const n = this.#call((r) => r.levels());
    return n === undefined ? [] : Array.from({ length: n + 1 }, (_, k) => k);
  }

  /** A closed triangle mesh with `samplesPerSpan` (1..=256) segments per knot span. */
  tessellate(samplesPerSpan = 4): SurfaceTessellation {
    return this.#call((r) => {
      const o = r.tessellate(samplesPerSpan) as {
        positions: Float32Array; normals: Float32Array; indices: Uint32Array; patch: Uint32Array; uv: Float64Array;
      };
      return { positions: o.positions, normals: o.normals, indices: o.indices, triangles: { patch: o.patch, uv: o.uv } };
    });
  }

  /** The control net of a scale, to draw. */
  controlNet(scale: SurfaceScale = 'fine'): SurfaceControlNet {
    return this.#call((r) => r.controlNet(scaleJson(scale)) as SurfaceControlNet);
  }

  /** The surface point `S_patch(u, v)`. */
  eval(patch: number, u: number, v: number): [number, number, number] {
    return this.#call((r) => Array.from(r.eval(patch, u, v)) as [number, number, number]);
  }

  /** The fine control points (x, y, z per point). */
  points(): Float64Array {
    return this.#call((r) => r.points());
  }

  /**
   * Moves the target by `displacement` with the paper's closed forms, one pass per axis, and
   * measures the result: the volume is recomputed from the moved control points, the target
   * evaluated on the new surface. On an error the surface is unchanged.
   */
  edit(options: SurfaceEditOptions): SurfaceEditReport {
    if (options === null || typeof options !== 'object') throw invalidArgument('options', 'must be an object');
    const { target, displacement, scale, extent, preserve, pins, ...unknown } = options;
    const extra = Object.keys(unknown);
    if (extra.length > 0) throw invalidArgument(`options.${extra[0]}`, 'is not an option of edit()');
    const request = {
      target,
      displacement: vec3(displacement, 'displacement'),
      scale: scale ?? 'fine',
      extent: extent ?? 'all',
      preserve: preserve ?? true,
      pins: pins ?? [],
    };
    return this.#call((r) => JSON.parse(r.edit(JSON.stringify(request))) as SurfaceEditReport);
  }

  /** The surface now as a `.surface.json` object (so `JSON.stringify(s)` writes a surface file). */
  toJSON(): Record<string, unknown> {
    return JSON.parse(this.surfaceJSON()) as Record<string, unknown>;
  }

  /** `.surface.json` text of the surface now (f64 values round-trip exactly). */
  surfaceJSON(): string {
    return this.#call((r) => r.toJson());
  }

  /** A tessellation as mesh file bytes. */
  export(format: MeshFormat, samplesPerSpan = 4): Uint8Array {
    return this.#call((r) => r.exportMesh(format, samplesPerSpan));
  }

  /** Whether {@link Surface.dispose} was called. */
  get disposed(): boolean {
    return this.#raw === undefined;
  }

  /** Frees the wasm object (idempotent); later use throws `disposed`. */
  dispose(): void {
    this.#raw?.free();
    this.#raw = undefined;
  }
}
