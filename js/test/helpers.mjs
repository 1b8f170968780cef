// Shared test helpers: a JS icosphere, file loading, approximate comparisons.
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';

/** The repository's bunny (OFF bytes). */
export const bunnyBytes = () => readFileSync(new URL('../../assets/bunny.off', import.meta.url));

/**
 * A unit icosphere: `subdivisions` midpoint splits of an icosahedron, vertices on the sphere,
 * indexed, counter-clockwise seen from outside (positive volume).
 */
export function icosphere(subdivisions = 2) {
  const t = (1 + Math.sqrt(5)) / 2;
  const verts = [
    [-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0],
    [0, -1, t], [0, 1, t], [0, -1, -t], [0, 1, -t],
    [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1],
  ].map(normalize);
  let faces = [
    [0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11],
    [1, 5, 9], [5, 11, 4], [11, 10, 2], [10, 7, 6], [7, 1, 8],
    [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8], [3, 8, 9],
    [4, 9, 5], [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1],
  ];
  for (let s = 0; s < subdivisions; s++) {
    const cache = new Map();
    const mid = (a, b) => {
      const key = a < b ? `${a},${b}` : `${b},${a}`;
      let m = cache.get(key);
      if (m === undefined) {
        const [p, q] = [verts[a], verts[b]];
        m = verts.push(normalize([(p[0] + q[0]) / 2, (p[1] + q[1]) / 2, (p[2] + q[2]) / 2])) - 1;
        cache.set(key, m);
      }
      return m;
    };
    faces = faces.flatMap(([a, b, c]) => {
      const [ab, bc, ca] = [mid(a, b), mid(b, c), mid(c, a)];
      return [[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]];
    });
  }
  return { positions: Float64Array.from(verts.flat()), indices: Uint32Array.from(faces.flat()) };
}

function normalize([x, y, z]) {
  const l = Math.hypot(x, y, z);
  return [x / l, y / l, z / l];
}

/** Asserts `fn` throws an IsovolError with `code` (and, optionally, a message matching `re`). */
export function throwsCode(fn, code, re) {
  assert.throws(fn, (e) => {
    assert.equal(e.name, 'IsovolError', `expected an IsovolError, got ${e}`);
    assert.equal(e.code, code, `expected code ${code}, got ${e.code}: ${e.message}`);
    if (re) assert.match(e.message, re);
    return true;
  });
}

/** The async version of {@link throwsCode}. */
export async function rejectsCode(promise, code, re) {
  await assert.rejects(promise, (e) => {
    assert.equal(e.name, 'IsovolError', `expected an IsovolError, got ${e}`);
    assert.equal(e.code, code, `expected code ${code}, got ${e.code}: ${e.message}`);
    if (re) assert.match(e.message, re);
    return true;
  });
}

/** Largest |a[i] - b[i]|. */
export function maxDiff(a, b) {
  assert.equal(a.length, b.length);
  let m = 0;
  for (let i = 0; i < a.length; i++) m = Math.max(m, Math.abs(a[i] - b[i]));
  return m;
}

/** Vertex `v` of a flat xyz array. */
export const vertex = (p, v) => [p[3 * v], p[3 * v + 1], p[3 * v + 2]];

export const dist = (a, b) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);

/** Signed volume of a triangle mesh (flat xyz positions, three indices per face), measured here
 * in f64 about the vertices' mean (divergence theorem), independently of the package. */
export function volumeOf(positions, indices) {
  const n = positions.length / 3;
  const c = [0, 0, 0];
  for (let i = 0; i < positions.length; i++) c[i % 3] += positions[i] / n;
  let sum = 0;
  for (let t = 0; t < indices.length; t += 3) {
    const [a, b, d] = [indices[t], indices[t + 1], indices[t + 2]].map((i) => [
      positions[3 * i] - c[0], positions[3 * i + 1] - c[1], positions[3 * i + 2] - c[2],
    ]);
    sum += a[0] * (b[1] * d[2] - b[2] * d[1]) - a[1] * (b[0] * d[2] - b[2] * d[0]) + a[2] * (b[0] * d[1] - b[1] * d[0]);
  }
  return sum / 6;
}

/** Relative volume error of a deformer's last output, measured from its f64 positions against
 * `reference` (default: the volume it was asked to keep). */
export function measuredError(d, reference = d.volume.reference) {
  return Math.abs(volumeOf(d.positions64(), d.indices()) - reference) / Math.abs(reference);
}
