/**
 * A take baked into a three.js geometry ({@link IsovolGeometry.bakeAnimation}): the rest pose
 * as the base, one relative morph target per solved sample (positions, and normals per the
 * geometry's normals mode), and an `AnimationClip` on `morphTargetInfluences` that plays the
 * samples in turn — what `d.bake(take)` writes into a glb, kept as three.js objects, so that
 * `AnimationMixer` plays it and `GLTFExporter` writes it.
 *
 * @module
 */

import {
  AnimationClip,
  BufferAttribute,
  BufferGeometry,
  Float32BufferAttribute,
  InterpolateLinear,
  NumberKeyframeTrack,
  type InterleavedBufferAttribute,
  type Object3D,
} from 'three';
import type { BakedFrames, BakeOptions, Take } from './types.js';
import { invalidArgument } from './errors.js';
import { scatter, type NormalsMode } from './geometryBinding.js';

type Attribute = BufferAttribute | InterleavedBufferAttribute;

/** Options of {@link IsovolGeometry.bakeAnimation}: the bake's own (progress, abort, slices), plus the mesh and the clip's name. */
export interface BakeAnimationOptions extends Omit<BakeOptions, 'format'> {
  /**
   * The `Mesh` (or any object with `geometry` and `updateMorphTargets()`: `Points`, `Line`)
   * drawing this geometry: its `updateMorphTargets()` is called (influences all 0: the rest
   * pose) and the clip's track targets it by `uuid`, so that an `AnimationMixer` rooted at it or
   * at any ancestor plays the clip, and `GLTFExporter` writes it. Without one the track is
   * `.morphTargetInfluences`, relative to the mixer's root (`new AnimationMixer(mesh)`), and
   * `mesh.updateMorphTargets()` is the caller's to call.
   */
  mesh?: Object3D;
  /** The clip's name (default: the take's `name`, else `"isovol take"`). */
  name?: string;
}

/** The members of a `Mesh` (or `Points`, `Line`) that a bake uses. */
export interface MorphHost {
  uuid: string;
  geometry?: unknown;
  morphTargetInfluences?: number[] | undefined;
  morphTargetDictionary?: { [key: string]: number } | undefined;
  updateMorphTargets(): void;
}

/** What a bake wrote into a geometry: told apart from the geometry's own morph targets, and removed by {@link removeMorphs}. */
export interface BakedMorphs {
  position: BufferAttribute[];
  normal: BufferAttribute[] | null;
  /** `morphTargetsRelative` before the bake. */
  relative: boolean;
  /** The mesh the bake updated, if one was given. */
  mesh: MorphHost | null;
}

/** What the geometry side of a bake reads: the geometry, its vertex map and rest pose, the welded triangles. */
export interface BakeTarget {
  geometry: BufferGeometry;
  vertexMap: Uint32Array;
  restPositions: Float64Array;
  /** The deformer's (welded) triangles: what `deformer` normals are computed over. */
  indices: Uint32Array;
  normals: NormalsMode;
}

/** Checks `options.mesh`: an object drawing `geometry` with `updateMorphTargets()` (or nothing). */
export function checkMesh(mesh: unknown, geometry: BufferGeometry): MorphHost | null {
  if (mesh === undefined || mesh === null) return null;
  const m = mesh as Partial<MorphHost>;
  if (typeof mesh !== 'object' || typeof m.updateMorphTargets !== 'function' || typeof m.uuid !== 'string') {
    throw invalidArgument('options.mesh', 'must be the THREE.Mesh (or Points, Line) drawing this geometry');
  }
  if (m.geometry !== geometry) {
    throw invalidArgument('options.mesh', `does not draw this geometry (its geometry is ${describe(m.geometry)})`);
  }
  return m as MorphHost;
}

/** Checks `options.name`. */
export function checkName(name: unknown): string | undefined {
  if (name !== undefined && typeof name !== 'string') throw invalidArgument('options.name', `must be a string, got ${typeof name}`);
  return name;
}

/** Refuses a geometry whose morph targets are not the last bake's (a bake would replace them). */
export function checkOwnMorphs(geometry: BufferGeometry, baked: BakedMorphs | null): void {
  for (const [key, list] of Object.entries(geometry.morphAttributes)) {
    if (!Array.isArray(list) || list.length === 0) continue;
    const ours = key === 'position' ? baked?.position : key === 'normal' ? baked?.normal : undefined;
    if (ours === undefined || ours === null || list.length !== ours.length || list.some((a, i) => a !== ours[i])) {
      throw invalidArgument('geometry.morphAttributes', `has morph targets of its own (\`${key}\`, ${list.length}): a bake would replace them`);
    }
  }
}

/** The clip's default name: the take's `name`, else `"isovol take"`. */
export function takeName(take: Take | string): string {
  let t: unknown = take;
  if (typeof take === 'string') {
    try {
      t = JSON.parse(take);
    } catch {
      t = null; // the bake has parsed it already; not reached for a take that baked
    }
  }
  const name = (t as { name?: unknown } | null)?.name;
  return typeof name === 'string' ? name : 'isovol take';
}

/**
 * Writes a bake into the geometry: `position` (in place) at the rest pose, one relative
 * `position` morph per sample (frame − rest, `f32`, through the vertex map; a coordinate whose
 * `f32` value does not change has delta 0, as the glb writer does) named after the sample,
 * normals per `target.normals` (base = the rest normals of that mode, morphs = the samples'
 * minus them; `none`: no normal morphs), and the bounding box/sphere the geometry had, made to
 * cover every sample (three's own, with relative morphs, is a looser Minkowski sum). Then
 * `mesh.updateMorphTargets()`. Morph targets already there (a previous bake's) are replaced,
 * after `geometry.dispose()` (see {@link hasMorphs}). Returns what was written.
 */
export function writeMorphs(target: BakeTarget, frames: BakedFrames, mesh: MorphHost | null): BakedMorphs {
  const { geometry: g, vertexMap: map, restPositions: rest, indices, normals } = target;
  const n = map.length;
  const welded = rest.length / 3;
  const samples = frames.times.length;
  const position = g.getAttribute('position') as Attribute;
  if (frames.positions.length !== samples * welded * 3) {
    throw invalidArgument('frames', `${frames.positions.length} coordinates for ${samples} samples of ${welded} vertices`);
  }
  scatter(position, Float32Array.from(rest), map); // checks the vertex count
  const base = read(position);

  // Position morphs, and the box of every played frame (base + delta, as a player adds them in f32).
  const lo = [base[0] ?? 0, base[1] ?? 0, base[2] ?? 0];
  const hi = [...lo];
  expand(base, lo, hi);
  const positionMorphs: BufferAttribute[] = [];
  for (let k = 0; k < samples; k++) {
    const frame = frames.positions.subarray(3 * welded * k, 3 * welded * (k + 1));
    const delta = deltas(frame, base, map);
    const a = new Float32BufferAttribute(delta, 3);
    a.name = frames.names[k] ?? String(k);
    positionMorphs.push(a);
    for (let i = 0; i < 3 * n; i += 3) {
      for (let c = 0; c < 3; c++) {
        const p = Math.fround((base[i + c] as number) + (delta[i + c] as number));
        if (p < (lo[c] as number)) lo[c] = p;
        if (p > (hi[c] as number)) hi[c] = p;
      }
    }
  }

  let normalMorphs: BufferAttribute[] | null = null;
  if (normals === 'deformer') {
    const normal = normalAttribute(g, position.count);
    scatter(normal, Float32Array.from(smoothNormals(rest, indices, welded)), map);
    const baseN = read(normal);
    normalMorphs = [];
    for (let k = 0; k < samples; k++) {
      const frame = frames.positions.subarray(3 * welded * k, 3 * welded * (k + 1));
      normalMorphs.push(new Float32BufferAttribute(deltas(smoothNormals(frame, indices, welded), baseN, map), 3));
    }
  } else if (normals === 'compute') {
    g.computeVertexNormals(); // the rest pose's, hard edges kept
    const baseN = read(g.getAttribute('normal') as Attribute);
    // three's own computeVertexNormals on a scratch geometry with the same index, per sample.
    const scratch = new BufferGeometry();
    const p = new Float32Array(3 * n);
    scratch.setAttribute('position', new BufferAttribute(p, 3));
    if (g.index !== null) scratch.setIndex(g.index);
    const identity = new Uint32Array(n).map((_, i) => i);
    normalMorphs = [];
    for (let k = 0; k < samples; k++) {
      const frame = frames.positions.subarray(3 * welded * k, 3 * welded * (k + 1));
      for (let v = 0; v < n; v++) {
        const w = 3 * (map[v] as number);
        p[3 * v] = frame[w] as number;
        p[3 * v + 1] = frame[w + 1] as number;
        p[3 * v + 2] = frame[w + 2] as number;
      }
      scratch.computeVertexNormals();
      const computed = (scratch.getAttribute('normal') as BufferAttribute).array as Float32Array;
      normalMorphs.push(new Float32BufferAttribute(deltas(computed, baseN, identity), 3));
    }
  }
  normalMorphs?.forEach((a, k) => (a.name = frames.names[k] ?? String(k)));

  const relative = g.morphTargetsRelative;
  if (hasMorphs(g)) g.dispose(); // a renderer keeps morph data per geometry and target count: drop it
  g.morphAttributes.position = positionMorphs;
  if (normalMorphs !== null) g.morphAttributes.normal = normalMorphs;
  else delete g.morphAttributes.normal;
  g.morphTargetsRelative = true;

  if (g.boundingBox !== null) {
    g.boundingBox.min.set(lo[0] as number, lo[1] as number, lo[2] as number);
    g.boundingBox.max.set(hi[0] as number, hi[1] as number, hi[2] as number);
  }
  if (g.boundingSphere !== null) {
    const centre = [0, 1, 2].map((c) => 0.5 * ((lo[c] as number) + (hi[c] as number))) as [number, number, number];
    let r2 = farthest(base, null, centre);
    for (const m of positionMorphs) r2 = Math.max(r2, farthest(base, m.array as Float32Array, centre));
    g.boundingSphere.center.set(...centre);
    g.boundingSphere.radius = Math.sqrt(r2);
  }
  mesh?.updateMorphTargets();
  return { position: positionMorphs, normal: normalMorphs, relative, mesh };
}

/**
 * Removes a bake's morph attributes (and only those), restores `morphTargetsRelative`, clears
 * the baked mesh's `morphTargetInfluences`/`morphTargetDictionary` (where it still draws the
 * geometry) and recomputes the bounding volumes the geometry has, after `geometry.dispose()`
 * (see {@link hasMorphs}). `position` stays at rest.
 */
export function removeMorphs(g: BufferGeometry, baked: BakedMorphs): void {
  if (hasMorphs(g)) g.dispose(); // see writeMorphs: a later bake of as many samples would draw these
  if (g.morphAttributes.position === baked.position) delete g.morphAttributes.position;
  if (baked.normal !== null && g.morphAttributes.normal === baked.normal) delete g.morphAttributes.normal;
  g.morphTargetsRelative = baked.relative;
  const mesh = baked.mesh;
  if (mesh !== null && mesh.geometry === g) {
    mesh.morphTargetInfluences = undefined;
    mesh.morphTargetDictionary = undefined;
    mesh.updateMorphTargets();
  }
  if (g.boundingBox !== null) g.computeBoundingBox();
  if (g.boundingSphere !== null) g.computeBoundingSphere();
}

/**
 * The clip that plays a bake: one `NumberKeyframeTrack` `${node}.morphTargetInfluences` over the
 * samples' times, `InterpolateLinear`, whose value at sample `k` is 1 on target `k` and 0 on the
 * others (the glb writer's weights sampler); duration: the last sample's time.
 */
export function morphClip(name: string, times: Float64Array, node: string): AnimationClip {
  const s = times.length;
  const values = new Float32Array(s * s);
  for (let k = 0; k < s; k++) values[k * s + k] = 1;
  const track = new NumberKeyframeTrack(`${node}.morphTargetInfluences`, times, values, InterpolateLinear);
  return new AnimationClip(name, s > 0 ? (times[s - 1] as number) : 0, [track]);
}

/**
 * Unit vertex normals of the welded mesh as the Rust side computes them (`vertex_normals`):
 * the normalised sum of the incident faces' area-weighted normals (`(b − a) × (c − a)`), `+z`
 * for a vertex with no faces or a zero sum; in f64.
 */
export function smoothNormals(positions: ArrayLike<number>, indices: Uint32Array, vertices: number): Float64Array {
  const acc = new Float64Array(3 * vertices);
  for (let t = 0; t + 2 < indices.length; t += 3) {
    const a = 3 * (indices[t] as number);
    const b = 3 * (indices[t + 1] as number);
    const c = 3 * (indices[t + 2] as number);
    const ax = positions[a] as number, ay = positions[a + 1] as number, az = positions[a + 2] as number;
    const ux = (positions[b] as number) - ax, uy = (positions[b + 1] as number) - ay, uz = (positions[b + 2] as number) - az;
    const vx = (positions[c] as number) - ax, vy = (positions[c + 1] as number) - ay, vz = (positions[c + 2] as number) - az;
    const fx = uy * vz - vy * uz;
    const fy = uz * vx - vz * ux;
    const fz = ux * vy - vx * uy;
    for (const i of [a, b, c]) {
      acc[i] = (acc[i] as number) + fx;
      acc[i + 1] = (acc[i + 1] as number) + fy;
      acc[i + 2] = (acc[i + 2] as number) + fz;
    }
  }
  for (let i = 0; i < acc.length; i += 3) {
    const x = acc[i] as number, y = acc[i + 1] as number, z = acc[i + 2] as number;
    const r = 1 / Math.sqrt(x * x + y * y + z * z);
    if (Number.isFinite(r) && r > 0) {
      acc[i] = x * r;
      acc[i + 1] = y * r;
      acc[i + 2] = z * r;
    } else {
      acc[i] = 0;
      acc[i + 1] = 0;
      acc[i + 2] = 1;
    }
  }
  return acc;
}

/** `values` (per welded vertex, through `map`) minus `base` (per geometry vertex) as f32; 0 where the f32 value is unchanged. */
function deltas(values: ArrayLike<number>, base: Float32Array, map: Uint32Array): Float32Array {
  const out = new Float32Array(base.length);
  for (let v = 0; v < map.length; v++) {
    const w = 3 * (map[v] as number);
    for (let c = 0; c < 3; c++) {
      const f = Math.fround(values[w + c] as number);
      const b = base[3 * v + c] as number;
      out[3 * v + c] = f === b ? 0 : f - b;
    }
  }
  return out;
}

/** An attribute's values as stored (x, y, z per vertex, f32; normalized and interleaved ones read through getX). */
function read(a: Attribute): Float32Array {
  const out = new Float32Array(3 * a.count);
  for (let v = 0; v < a.count; v++) {
    out[3 * v] = a.getX(v);
    out[3 * v + 1] = a.getY(v);
    out[3 * v + 2] = a.getZ(v);
  }
  return out;
}

/** The geometry's `normal` attribute, created (by the geometry's own three) where missing or misshapen. */
function normalAttribute(g: BufferGeometry, count: number): Attribute {
  const normal = g.getAttribute('normal') as Attribute | undefined;
  if (normal !== undefined && normal !== null && normal.itemSize === 3 && normal.count === count) return normal;
  g.computeVertexNormals();
  return g.getAttribute('normal') as Attribute;
}

/**
 * Whether the geometry has morph attributes. WebGLRenderer keeps a geometry's morph targets in a
 * texture cached per geometry and rebuilt only when the target count changes, until the
 * geometry's `dispose` event; so replacing or removing them calls `geometry.dispose()` (the
 * renderer uploads everything again at the next draw).
 */
function hasMorphs(g: BufferGeometry): boolean {
  return Object.values(g.morphAttributes).some((list) => Array.isArray(list) && list.length > 0);
}

/** Grows [lo, hi] by flat x, y, z points. */
function expand(points: Float32Array, lo: number[], hi: number[]): void {
  for (let i = 0; i < points.length; i += 3) {
    for (let c = 0; c < 3; c++) {
      const p = points[i + c] as number;
      if (p < (lo[c] as number)) lo[c] = p;
      if (p > (hi[c] as number)) hi[c] = p;
    }
  }
}

/** The largest squared distance from `centre` of base (+ delta) as played. */
function farthest(base: Float32Array, delta: Float32Array | null, centre: [number, number, number]): number {
  let r2 = 0;
  for (let i = 0; i < base.length; i += 3) {
    let d2 = 0;
    for (let c = 0; c < 3; c++) {
      const p = delta === null ? (base[i + c] as number) : Math.fround((base[i + c] as number) + (delta[i + c] as number));
      d2 += (p - (centre[c] as number)) ** 2;
    }
    if (d2 > r2) r2 = d2;
  }
  return r2;
}

function describe(x: unknown): string {
  if (x === undefined || x === null) return String(x);
  const t = (x as { type?: unknown }).type;
  return typeof t === 'string' ? `a ${t}` : typeof x;
}
