/**
 * The gizmo's geometry on flat arrays: which triangle a ray hits, the rest-surface point a hit
 * shows, where a ray comes closest to a line, where it meets a plane. {@link LatticeControls}
 * picks and drags with these, and so can an app's own gestures (a B-spline surface's
 * tessellation, a custom tool): points and directions are `[x, y, z]` (any array-like), in
 * whatever one frame of coordinates the caller uses for all of them.
 *
 * @module
 */

/** An `[x, y, z]` point or direction. */
export type Vec3Like = ArrayLike<number>;

/** A triangle hit by a ray: the triangle, the distance along the ray, and the barycentric weights of its second and third corners. */
export interface TriangleHit {
  /** Index of the triangle (`indices[3 face ..]`). */
  face: number;
  /** The hit is `origin + t dir`. */
  t: number;
  /** Weight of the triangle's second corner (the first has `1 - u - v`). */
  u: number;
  /** Weight of the triangle's third corner. */
  v: number;
}

/**
 * The nearest triangle in front of the ray (`t > 0`), hit from either side (Möller–Trumbore),
 * or `null`. `positions` holds x, y, z per vertex, `indices` three vertices per triangle.
 */
export function raycastTriangles(origin: Vec3Like, dir: Vec3Like, positions: ArrayLike<number>, indices: ArrayLike<number>): TriangleHit | null {
  const ox = origin[0] as number, oy = origin[1] as number, oz = origin[2] as number;
  const dx = dir[0] as number, dy = dir[1] as number, dz = dir[2] as number;
  let best: TriangleHit | null = null;
  const p = positions;
  for (let f = 0; 3 * f + 2 < indices.length; f++) {
    const a = 3 * (indices[3 * f] as number);
    const b = 3 * (indices[3 * f + 1] as number);
    const c = 3 * (indices[3 * f + 2] as number);
    const ax = p[a] as number, ay = p[a + 1] as number, az = p[a + 2] as number;
    const e1x = (p[b] as number) - ax, e1y = (p[b + 1] as number) - ay, e1z = (p[b + 2] as number) - az;
    const e2x = (p[c] as number) - ax, e2y = (p[c + 1] as number) - ay, e2z = (p[c + 2] as number) - az;
    const px = dy * e2z - dz * e2y, py = dz * e2x - dx * e2z, pz = dx * e2y - dy * e2x;
    const det = e1x * px + e1y * py + e1z * pz;
    // Edge-on (or degenerate) triangles: no single hit point.
    if (!(Math.abs(det) > 1e-300)) continue;
    const inv = 1 / det;
    const tx = ox - ax, ty = oy - ay, tz = oz - az;
    const u = (tx * px + ty * py + tz * pz) * inv;
    if (u < 0 || u > 1) continue;
    const qx = ty * e1z - tz * e1y, qy = tz * e1x - tx * e1z, qz = tx * e1y - ty * e1x;
    const v = (dx * qx + dy * qy + dz * qz) * inv;
    if (v < 0 || u + v > 1) continue;
    const t = (e2x * qx + e2y * qy + e2z * qz) * inv;
    if (t > 0 && (best === null || t < best.t)) best = { face: f, t, u, v };
  }
  return best;
}

/**
 * The point of `positions` (x, y, z per vertex) that a hit on triangle `hit.face` of `indices`
 * shows, by the hit's barycentric weights: with the rest positions, the rest-surface point
 * under the pointer (what a drag or a pin grabs, as the deformed surface shows it).
 */
export function pointOnTriangle(hit: TriangleHit, indices: ArrayLike<number>, positions: ArrayLike<number>): [number, number, number] {
  const w = [1 - hit.u - hit.v, hit.u, hit.v];
  const out: [number, number, number] = [0, 0, 0];
  for (let k = 0; k < 3; k++) {
    const i = 3 * (indices[3 * hit.face + k] as number);
    for (let a = 0; a < 3; a++) out[a] = (out[a] as number) + (w[k] as number) * (positions[i + a] as number);
  }
  return out;
}

/**
 * The parameter `t` of the point `lineOrigin + t lineDir` (`lineDir` a unit vector) closest to
 * the ray `origin + s dir` (`dir` a unit vector): how far along a locked axis a pointer is.
 * `NaN` when the two are parallel.
 */
export function closestOnLine(origin: Vec3Like, dir: Vec3Like, lineOrigin: Vec3Like, lineDir: Vec3Like): number {
  const w = [(lineOrigin[0] as number) - (origin[0] as number), (lineOrigin[1] as number) - (origin[1] as number), (lineOrigin[2] as number) - (origin[2] as number)];
  const dot = (a: Vec3Like, b: Vec3Like): number => (a[0] as number) * (b[0] as number) + (a[1] as number) * (b[1] as number) + (a[2] as number) * (b[2] as number);
  const b = dot(lineDir, dir);
  const d = dot(lineDir, w);
  const e = dot(dir, w);
  const denom = 1 - b * b;
  if (Math.abs(denom) < 1e-9) return Number.NaN;
  return (b * e - d) / denom;
}

/** Where the ray `origin + t dir` meets the plane through `point` with normal `normal` (`t ≥ 0`), or `null`. */
export function rayPlane(origin: Vec3Like, dir: Vec3Like, point: Vec3Like, normal: Vec3Like): [number, number, number] | null {
  const n0 = normal[0] as number, n1 = normal[1] as number, n2 = normal[2] as number;
  const denom = (dir[0] as number) * n0 + (dir[1] as number) * n1 + (dir[2] as number) * n2;
  if (Math.abs(denom) < 1e-12) return null;
  const t = (((point[0] as number) - (origin[0] as number)) * n0 + ((point[1] as number) - (origin[1] as number)) * n1 + ((point[2] as number) - (origin[2] as number)) * n2) / denom;
  if (!(t >= 0)) return null;
  return [(origin[0] as number) + t * (dir[0] as number), (origin[1] as number) + t * (dir[1] as number), (origin[2] as number) + t * (dir[2] as number)];
}

/**
 * The indices of `points` (projected x, y per point, `NaN` for one not drawn) inside the
 * screen rectangle from (`x0`, `y0`) to (`x1`, `y1`), corners in any order: a box selection.
 */
export function inRectangle(points: ArrayLike<number>, x0: number, y0: number, x1: number, y1: number): number[] {
  const [l, r] = [Math.min(x0, x1), Math.max(x0, x1)];
  const [t, b] = [Math.min(y0, y1), Math.max(y0, y1)];
  const out: number[] = [];
  for (let n = 0; 2 * n + 1 < points.length; n++) {
    const x = points[2 * n] as number;
    const y = points[2 * n + 1] as number;
    if (x >= l && x <= r && y >= t && y <= b) out.push(n);
  }
  return out;
}
