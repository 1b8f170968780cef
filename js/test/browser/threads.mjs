// Runs in headless Chromium (see ../browser.test.mjs), once on a cross-origin-isolated page
// (`?threads=3`: the threaded build) and once on a plain page (the single-threaded build). Each
// run deforms the same table of cases on the CPU and POSTs a digest of every output's bytes, so
// the test can assert the two builds give bit-identical results; each volume is also measured
// here, in f64, from the output positions.
const params = new URLSearchParams(location.search);
const results = [];
const outputs = [];
const check = (name, ok, detail = '') => results.push({ name, ok: Boolean(ok), detail: String(detail) });

/** A closed latitude-longitude sphere (radius 1, centre c) with `rings × segments + 2` vertices, outward-facing. */
function sphere(rings, segments, c = [0.1, -0.2, 0.3]) {
  const positions = [c[0], c[1], c[2] + 1];
  for (let r = 1; r <= rings; r++) {
    const theta = (Math.PI * r) / (rings + 1);
    for (let s = 0; s < segments; s++) {
      const phi = (2 * Math.PI * s) / segments;
      // A little bumpiness, so that the mesh is not symmetric about the lattice.
      const rad = 1 + 0.05 * Math.sin(3 * phi) * Math.sin(2 * theta);
      positions.push(c[0] + rad * Math.sin(theta) * Math.cos(phi), c[1] + rad * Math.sin(theta) * Math.sin(phi), c[2] + rad * Math.cos(theta));
    }
  }
  positions.push(c[0], c[1], c[2] - 1);
  const south = rings * segments + 1;
  const v = (r, s) => 1 + (r - 1) * segments + (s % segments);
  const indices = [];
  for (let s = 0; s < segments; s++) {
    indices.push(0, v(1, s), v(1, s + 1));
    for (let r = 1; r < rings; r++) {
      indices.push(v(r, s), v(r + 1, s), v(r + 1, s + 1), v(r, s), v(r + 1, s + 1), v(r, s + 1));
    }
    indices.push(south, v(rings, s + 1), v(rings, s));
  }
  return { positions: new Float64Array(positions), indices: new Uint32Array(indices) };
}

function signedVolume(p, ix) {
  let v = 0;
  for (let t = 0; t < ix.length; t += 3) {
    const a = 3 * ix[t], b = 3 * ix[t + 1], c = 3 * ix[t + 2];
    v += p[a] * (p[b + 1] * p[c + 2] - p[b + 2] * p[c + 1]) - p[a + 1] * (p[b] * p[c + 2] - p[b + 2] * p[c])
      + p[a + 2] * (p[b] * p[c + 1] - p[b + 1] * p[c]);
  }
  return v / 6;
}

async function digest(...arrays) {
  const bytes = new Uint8Array(arrays.reduce((n, a) => n + a.byteLength, 0));
  let at = 0;
  for (const a of arrays) {
    bytes.set(new Uint8Array(a.buffer, a.byteOffset, a.byteLength), at);
    at += a.byteLength;
  }
  const hash = new Uint8Array(await crypto.subtle.digest('SHA-256', bytes));
  return Array.from(hash, (b) => b.toString(16).padStart(2, '0')).join('');
}

// The table: [name, deformer options, what to do to it]. 160 × 320 + 2 = 51,202 vertices: seven
// chunks of the corrector's loops, so every thread gets some.
const mesh = sphere(160, 320);
const cases = [
  ['twist z 90°, xyz', { dims: 6 }, (d) => d.lattice.preset('twist', 'z', 90)],
  ['squash y 0.7, y only', { dims: 5, preserve: 'y' }, (d) => d.lattice.preset('squash', 'y', 0.7)],
  ['bend x 45°, clamped degree 2, zx', { dims: 5, degree: 2, knots: 'clamped', preserve: 'zx' }, (d) => d.lattice.preset('bend', 'x', 45)],
  ['taper z 0.6, Bernstein 4³, xyz', { dims: 4, basis: 'bernstein', degree: 3 }, (d) => d.lattice.preset('taper', 'z', 0.6)],
  ['drag a surface point, one pin, xyz', { dims: [5, 6, 4] }, (d) => {
    d.drag([0.1, -0.2, 1.3], [0.3, 0.1, 1.6]);
    d.pin([0.1, -0.2, -0.7]);
    d.lattice.preset('twist', 'y', 30);
  }],
];

try {
  const { init, Deformer, threads, threadsReason } = await import('isovol');
  const wanted = params.has('threads') ? Number(params.get('threads')) : 'auto';
  if (!crossOriginIsolated) {
    // Not isolated: asking for threads is refused by name; 'auto' then takes the single build.
    let code;
    try {
      await init({ threads: 2 });
    } catch (e) {
      code = e?.code;
    }
    check("init({ threads: 2 }) on a page that is not isolated throws 'threads_unavailable'", code === 'threads_unavailable', code);
  }
  await init({ threads: wanted });
  const n = threads();
  check(`threads() is ${crossOriginIsolated ? wanted : 1} (${threadsReason()})`, n === (crossOriginIsolated ? wanted : 1), n);
  for (const [name, options, edit] of cases) {
    const d = await Deformer.create(mesh, { ...options, backend: 'cpu' });
    check(`${name}: d.threads is ${n}`, d.threads === n, d.threads);
    edit(d);
    const t0 = performance.now();
    await d.update();
    const ms = performance.now() - t0;
    const p = d.positions64();
    const measured = Math.abs(signedVolume(p, d.indices()) / d.volume.reference - 1);
    check(`${name}: the volume measured from the output is kept (≤ 1e-12)`, measured <= 1e-12, measured);
    const folded = d.folded();
    outputs.push({ name, ms, digest: await digest(p, d.lattice.correctedPoints(), folded), folded: folded.length });
    d.dispose();
  }
} catch (e) {
  check('no exception', false, `${e?.name} ${e?.code ?? ''}: ${e?.message}\n${e?.stack}`);
}
await fetch('/result', { method: 'POST', body: JSON.stringify({ results, outputs, isolated: crossOriginIsolated }) });
