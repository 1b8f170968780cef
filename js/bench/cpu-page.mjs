// The CPU corrector in the browser (see cpu.mjs): the bench job of `isovol bench` — a mesh
// subdivided twice (1-to-4, midpoints shared), a fitted 10³ uniform cubic lattice, squash 0.7
// and twist 60° about z, xyz correction — timed per `update()`. `?wasm=URL` picks the module,
// `?threads=N` the threaded build on N threads (the page is then served cross-origin isolated).
const params = new URL(location.href).searchParams;
const post = (body) => fetch('/result', { method: 'POST', body: JSON.stringify(body) });

/** Vertices and triangles of an OFF file. */
function parseOff(text) {
  const words = text.replace(/#[^\n]*/g, ' ').split(/\s+/).filter(Boolean);
  let i = words[0] === 'OFF' ? 1 : 0;
  const [nv, nf] = [Number(words[i]), Number(words[i + 1])];
  i += 3;
  const positions = new Float64Array(3 * nv);
  for (let k = 0; k < 3 * nv; k++) positions[k] = Number(words[i++]);
  const indices = [];
  for (let f = 0; f < nf; f++) {
    const n = Number(words[i++]);
    const face = words.slice(i, i + n).map(Number);
    i += n;
    for (let k = 1; k + 1 < n; k++) indices.push(face[0], face[k], face[k + 1]);
  }
  return { positions, indices: Uint32Array.from(indices) };
}

/** Midpoint (1-to-4) subdivision, each edge's midpoint shared by its two faces. */
function subdivide({ positions, indices }) {
  const p = Array.from(positions);
  const mid = new Map();
  const at = (a, b) => {
    const key = a < b ? a * 0x100000000 + b : b * 0x100000000 + a;
    let m = mid.get(key);
    if (m === undefined) {
      m = p.length / 3;
      for (let c = 0; c < 3; c++) p.push((p[3 * a + c] + p[3 * b + c]) / 2);
      mid.set(key, m);
    }
    return m;
  };
  const out = [];
  for (let t = 0; t < indices.length; t += 3) {
    const [a, b, c] = [indices[t], indices[t + 1], indices[t + 2]];
    const [ab, bc, ca] = [at(a, b), at(b, c), at(c, a)];
    out.push(a, ab, ca, ab, b, bc, ca, bc, c, ab, bc, ca);
  }
  return { positions: Float64Array.from(p), indices: Uint32Array.from(out) };
}

try {
  const { init, Deformer } = await import('isovol');
  await init({
    ...(params.has('wasm') ? { wasm: new URL(params.get('wasm'), location.href) } : {}),
    threads: Number(params.get('threads') ?? 1),
  });
  let mesh = parseOff(await (await fetch(params.get('mesh'))).text());
  for (let s = 0; s < Number(params.get('subdivide') ?? 2); s++) mesh = subdivide(mesh);
  const d = await Deformer.create(mesh, { dims: 10, backend: 'cpu' });
  d.lattice.preset('squash', 'z', 0.7);
  d.lattice.preset('twist', 'z', 60);
  const frames = [];
  for (let f = 0; f <= Number(params.get('frames') ?? 7); f++) {
    const t = performance.now();
    await d.update();
    const ms = performance.now() - t;
    if (f > 0) frames.push({ updateMs: ms, stageMs: d.report.stageMs, folds: d.report.folds, relativeError: d.report.relativeError });
  }
  // The per-vertex check the per-cell one replaces: one Jacobian determinant per vertex.
  const t = performance.now();
  const jacobianFolds = Array.from(d.jacobian()).filter((j) => !(j > 0)).length;
  const perVertexMs = performance.now() - t;
  await post({ vertices: d.vertexCount, threads: d.threads ?? 1, frames, perVertexMs, jacobianFolds });
} catch (e) {
  await post({ error: String(e?.stack ?? e) });
}
