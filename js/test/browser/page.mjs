// Runs in headless Chromium (see ../browser.test.mjs): the default wasm URL (fetched next to
// dist/index.js), backend 'auto' taking WebGPU (SwiftShader), the three adapter on WebGPU, and
// the fall-back to the CPU when the device is lost mid-session. Results are POSTed back.
const results = [];
const check = (name, ok, detail = '') => results.push({ name, ok: Boolean(ok), detail: String(detail) });

/** Relative volume error of a deformer's output, measured here in f64 from its positions. */
function measuredError(d) {
  const p = d.positions64();
  const ix = d.indices();
  let v = 0;
  for (let t = 0; t < ix.length; t += 3) {
    const [a, b, c] = [ix[t], ix[t + 1], ix[t + 2]].map((i) => [p[3 * i], p[3 * i + 1], p[3 * i + 2]]);
    v += a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0]);
  }
  return Math.abs(v / 6 / d.volume.reference - 1);
}

// Capture the devices the binding creates, so that the test can destroy one (a "lost GPU").
const devices = [];
if (globalThis.GPUAdapter) {
  const request = GPUAdapter.prototype.requestDevice;
  GPUAdapter.prototype.requestDevice = async function (...args) {
    const device = await request.apply(this, args);
    devices.push(device);
    return device;
  };
}

try {
  const { init, Deformer, gpuSupported } = await import('isovol');
  await init();
  check('init() fetches the default wasm URL', true);
  const gpu = await gpuSupported();
  check('gpuSupported() is true (SwiftShader)', gpu === true, gpu);
  const bunny = new Uint8Array(await (await fetch('/assets/bunny.off')).arrayBuffer());

  const d = await Deformer.create(bunny, { dims: 6 });
  check("backend 'auto' takes WebGPU", d.backend === 'webgpu', `${d.backend}: ${d.backendReason}`);
  d.lattice.preset('twist', 'z', 90);
  const user = d.lattice.userJSON();
  await d.update();
  const g = d.report;
  check('WebGPU update keeps the volume (f32: ≤ 1e-5)', g.backend === 'webgpu' && g.relativeError <= 1e-5, JSON.stringify(g));
  check('WebGPU report has stage times', Array.isArray(g.stageMs), JSON.stringify(g.stageMs));
  const gpuPositions = d.positions64();

  // Lose the device: the next update falls back to the CPU with the lattice state intact.
  check('the binding requested one device', devices.length === 1, devices.length);
  devices.at(-1).destroy();
  await new Promise((r) => setTimeout(r, 50));
  await d.update();
  check('after device loss, backend is cpu', d.backend === 'cpu', `${d.backend}: ${d.backendReason}`);
  check('backendReason says the device was lost', /lost/.test(d.backendReason), d.backendReason);
  check('the CPU frame keeps the volume to 1e-12', d.report.backend === 'cpu' && d.volume.relativeError <= 1e-12, JSON.stringify(d.report));
  check('the lattice survived the fall-back', d.lattice.userJSON() === user);
  const cpuPositions = d.positions64();
  let diff = 0;
  for (let i = 0; i < cpuPositions.length; i++) diff = Math.max(diff, Math.abs(cpuPositions[i] - gpuPositions[i]));
  check('CPU and WebGPU outputs agree (≤ 1e-4 of a ~3-unit mesh)', diff <= 1e-4, diff);
  d.dispose();

  // A WebGPU frame that fails its own volume check: 'auto' redoes it on the CPU and says why;
  // 'webgpu' throws gpu_inaccurate.
  const f = await Deformer.create(bunny, { dims: 6 });
  f.lattice.preset('squash', 'y', 0.7);
  await f.update();
  check('before the fault, the WebGPU frame is kept', f.report.backend === 'webgpu', JSON.stringify(f.report));
  f.injectGpuFaultForTesting(10, 0.2);
  await f.update();
  check("an inaccurate WebGPU frame is redone on the CPU ('auto')", f.backend === 'cpu' && f.report.backend === 'cpu',
    `${f.backend}: ${f.backendReason}`);
  check('backendReason names the refused error', /refused.*relative volume error/.test(f.backendReason), f.backendReason);
  check('the redone frame keeps the volume to 1e-12 (measured here from its positions)',
    measuredError(f) <= 1e-12, measuredError(f));
  f.dispose();

  // A lattice whose box covers 60 % of the bunny along y, top layer sheared, loaded as JSON:
  // WebGPU gives the CPU's answer.
  const base = await Deformer.create(bunny, { dims: 5, backend: 'cpu' });
  const partial = JSON.parse(base.lattice.userJSON());
  const rest = base.positions64();
  const lo = [Infinity, Infinity, Infinity];
  const hi = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < rest.length; i++) {
    lo[i % 3] = Math.min(lo[i % 3], rest[i]);
    hi[i % 3] = Math.max(hi[i % 3], rest[i]);
  }
  const diagonal = Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
  base.dispose();
  const [nu, nv] = partial.dims;
  const origin = partial.frame.origin;
  partial.frame.size[1] *= 0.6;
  partial.points = partial.points.map(([x, y, z], n) => {
    const j = Math.floor(n / nu) % nv;
    return [x + (j === nv - 1 ? 0.15 * partial.frame.size[0] : 0), origin[1] + (y - origin[1]) * 0.6, z];
  });
  const pg = await Deformer.create(bunny, { dims: 5 });
  const pc = await Deformer.create(bunny, { dims: 5, backend: 'cpu' });
  for (const x of [pg, pc]) {
    x.lattice.load(partial);
    await x.update();
  }
  check('a partial lattice loaded on WebGPU keeps the volume (≤ 1e-6, measured here)',
    pg.report.backend === 'webgpu' && measuredError(pg) <= 1e-6, `${pg.report.backend}: ${measuredError(pg)}`);
  const pgp = pg.positions64();
  const pcp = pc.positions64();
  let worst = 0;
  for (let i = 0; i < pgp.length; i += 3) {
    worst = Math.max(worst, Math.hypot(pgp[i] - pcp[i], pgp[i + 1] - pcp[i + 1], pgp[i + 2] - pcp[i + 2]));
  }
  check('… and agrees with the CPU within 1e-6 × the diagonal', worst <= 1e-6 * diagonal, `${worst / diagonal} × diagonal`);
  check('… whose own error is ≤ 1e-12', measuredError(pc) <= 1e-12, measuredError(pc));
  pg.dispose();
  pc.dispose();
  const w = await Deformer.create(bunny, { dims: 6, backend: 'webgpu' });
  w.lattice.preset('squash', 'y', 0.7);
  w.injectGpuFaultForTesting(10, 0.2);
  let thrown;
  try {
    await w.update();
  } catch (e) {
    thrown = e;
  }
  check("backend 'webgpu' throws gpu_inaccurate for it", thrown?.code === 'gpu_inaccurate', `${thrown?.code}: ${thrown?.message}`);
  w.dispose();

  const c = await Deformer.create(bunny, { backend: 'cpu', dims: 6 });
  c.lattice.preset('twist', 'z', 90);
  await c.update();
  check("backend 'cpu' in the browser", c.backend === 'cpu' && c.volume.relativeError <= 1e-12 && c.report.frameMs > 0, JSON.stringify(c.report));
  c.dispose();

  const THREE = await import('three');
  const { createDeformer } = await import('isovol/three');
  const box = new THREE.BoxGeometry(1, 1, 1, 4, 4, 4);
  const ig = await createDeformer(box, { dims: 5, backend: 'webgpu' });
  ig.lattice.preset('bend', 'x', 45);
  const version = box.getAttribute('position').version;
  await ig.update();
  check('three adapter on WebGPU', ig.deformer.backend === 'webgpu' && ig.deformer.volume.relativeError <= 1e-5 && box.getAttribute('position').version > version,
    JSON.stringify(ig.deformer.report));
  ig.dispose();
} catch (e) {
  check('no exception', false, `${e?.name} ${e?.code ?? ''}: ${e?.message}\n${e?.stack}`);
}
await fetch('/result', { method: 'POST', body: JSON.stringify(results) });
