// The three.js adapter's weld: the Rust weld it uses (`weldPositions`, the file readers' weld,
// through wasm) against the JavaScript weld it had before, on one seam-split sphere (every face
// with its own three vertices, as flat-shaded or UV-seamed exports store it), exact and with a
// tolerance. Prints a table of medians; both welds' maps are checked to give the same welded
// count. Usage: node bench/weld.mjs [--subdivisions 7] [--runs 5]
import * as THREE from 'three';
import { init } from '../dist/index.js';
import { wasm } from '../dist/wasm.js';
import { icosphere } from '../test/helpers.mjs';

const arg = (name, fallback) => {
  const i = process.argv.indexOf(`--${name}`);
  return i < 0 ? fallback : Number(process.argv[i + 1]);
};
const subdivisions = arg('subdivisions', 7);
const runs = arg('runs', 5);
await init();

const { positions, indices } = icosphere(subdivisions);
const split = new Float32Array(indices.length * 3);
for (let k = 0; k < indices.length; k++) for (let a = 0; a < 3; a++) split[3 * k + a] = positions[3 * indices[k] + a];
const attr = new THREE.BufferAttribute(split, 3);

function rustWeld(attr, tolerance) {
  const xyz = new Float64Array(attr.array);
  return wasm().weldPositions(xyz, tolerance);
}

/**
 * Welds vertices closer than `tolerance` × bounding-box diagonal (Chebyshev distance; 0:
 * identical positions only, -0 = 0): each vertex maps to the first vertex of its cluster, found
 * through a hash grid of cells at least `tolerance` wide (27 neighbouring cells), so it is
 * linear in the vertex count.
 */
function jsWeld(attr, tolerance) {
  const count = attr.count;
  const xyz = new Float64Array(count * 3);
  const lo = [Infinity, Infinity, Infinity];
  const hi = [-Infinity, -Infinity, -Infinity];
  for (let v = 0; v < count; v++) {
    for (let a = 0; a < 3; a++) {
      const c = (a === 0 ? attr.getX(v) : a === 1 ? attr.getY(v) : attr.getZ(v)) + 0;
      xyz[3 * v + a] = c;
      if (c < (lo[a])) lo[a] = c;
      if (c > (hi[a])) hi[a] = c;
    }
  }
  const diagonal = Math.hypot((hi[0]) - (lo[0]), (hi[1]) - (lo[1]), (hi[2]) - (lo[2]));
  const tol = Number.isFinite(diagonal) ? tolerance * diagonal : 0;
  // Exact welding hashes the coordinates' bits; tolerant welding hashes grid cells of size
  // `cell` (>= tol, and coarse enough that cell coordinates stay small integers).
  const cell = tol > 0 ? Math.max(tol, diagonal * 2 ** -20) : 0;
  let cap = 16;
  while (cap < count * 2) cap *= 2;
  const keys = new Float64Array(cap * 3); // the cell (or exact position) of each table slot
  const head = new Int32Array(cap).fill(-1); // first representative in that slot's cell
  const next = new Int32Array(count).fill(-1); // next representative in the same cell
  const out = new Float64Array(count * 3);
  const map = new Uint32Array(count);
  const f = new Float64Array(1);
  const u = new Uint32Array(f.buffer);
  const slot = (x, y, z, insert) => {
    let h = 0x811c9dc5;
    for (const c of [x, y, z]) {
      f[0] = c;
      h = Math.imul(h ^ (u[0]), 0x9e3779b1);
      h = Math.imul(h ^ (u[1]), 0x85ebca77);
    }
    h = (h ^ (h >>> 15)) & (cap - 1);
    for (;;) {
      if (head[h] === -1) return insert ? h : -1;
      if (keys[3 * h] === x && keys[3 * h + 1] === y && keys[3 * h + 2] === z) return h;
      h = (h + 1) & (cap - 1);
    }
  };
  let n = 0;
  for (let v = 0; v < count; v++) {
    const x = xyz[3 * v];
    const y = xyz[3 * v + 1];
    const z = xyz[3 * v + 2];
    const cx = cell > 0 ? Math.floor((x - (lo[0])) / cell) : x;
    const cy = cell > 0 ? Math.floor((y - (lo[1])) / cell) : y;
    const cz = cell > 0 ? Math.floor((z - (lo[2])) / cell) : z;
    let found = -1;
    // The vertex's own cell first (where duplicates are), then its 26 neighbours.
    for (let o = 0; o < (cell > 0 ? 81 : 3) && found < 0; o += 3) {
      const s = slot(cx + (NEIGHBOURS[o]), cy + (NEIGHBOURS[o + 1]), cz + (NEIGHBOURS[o + 2]), false);
      for (let k = s < 0 ? -1 : head[s]; k >= 0; k = next[k]) {
        if (
          Math.abs((out[3 * k]) - x) <= tol &&
          Math.abs((out[3 * k + 1]) - y) <= tol &&
          Math.abs((out[3 * k + 2]) - z) <= tol
        ) {
          found = k;
          break;
        }
      }
    }
    if (found < 0) {
      const s = slot(cx, cy, cz, true);
      keys[3 * s] = cx;
      keys[3 * s + 1] = cy;
      keys[3 * s + 2] = cz;
      next[n] = head[s];
      head[s] = n;
      out[3 * n] = x;
      out[3 * n + 1] = y;
      out[3 * n + 2] = z;
      found = n++;
    }
    map[v] = found;
  }
  return { positions: out.subarray(0, 3 * n), map };
}

/** Cell offsets: (0, 0, 0) first, then the 26 neighbours. */
const NEIGHBOURS = Int8Array.from(
  [[0, 0, 0]].concat(
    [-1, 0, 1].flatMap((x) => [-1, 0, 1].flatMap((y) => [-1, 0, 1].map((z) => [x, y, z]))).filter(([x, y, z]) => x !== 0 || y !== 0 || z !== 0),
  ).flat(),
);


const median = (a) => [...a].sort((x, y) => x - y)[Math.floor(a.length / 2)];
const time = (f) => {
  const t = [];
  let out;
  for (let r = 0; r < runs; r++) {
    const t0 = performance.now();
    out = f();
    t.push(performance.now() - t0);
  }
  return { ms: median(t), out };
};
console.log(`seam-split icosphere: ${attr.count.toLocaleString()} stored vertices, ${(indices.length / 3).toLocaleString()} faces; median of ${runs} runs`);
console.log('');
console.log('| weld | tolerance | welded | JavaScript ms | Rust (wasm) ms | JS / Rust |');
console.log('|---|---:|---:|---:|---:|---:|');
for (const tol of [0, 1e-9]) {
  const js = time(() => jsWeld(attr, tol));
  const rs = time(() => rustWeld(attr, tol));
  const welded = rs.out.reduce((m, w) => Math.max(m, w + 1), 0);
  const jsWelded = js.out.positions.length / 3;
  if (welded !== jsWelded) throw new Error(`the welds disagree: Rust ${welded}, JavaScript ${jsWelded} welded vertices`);
  console.log(`| ${tol === 0 ? 'exact' : 'tolerant'} | ${tol} | ${welded.toLocaleString()} | ${js.ms.toFixed(1)} | ${rs.ms.toFixed(1)} | ${(js.ms / rs.ms).toFixed(2)}× |`);
}
