// Runs in headless Chromium (see ../browser.test.mjs): the default wasm URL (fetched next to
// dist/index.js), backend 'auto' taking WebGPU (SwiftShader), the three adapter on WebGPU, and
// the fall-back to the CPU when the device is lost mid-session. Results are POSTed back.
const results = [];
const check = (name, ok, detail = '') => results.push({ name, ok: Boolean(ok), detail: String(detail) });

/** Signed volume of triangles `ix` over positions `p` (x, y, z per vertex), in f64. */
function signedVolume(p, ix) {
  let v = 0;
  for (let t = 0; t < ix.length; t += 3) {
    const [a, b, c] = [ix[t], ix[t + 1], ix[t + 2]].map((i) => [p[3 * i], p[3 * i + 1], p[3 * i + 2]]);
    v += a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0]);
  }
  return v / 6;
}

/** Relative volume error of a deformer's output, measured here in f64 from its positions. */
function measuredError(d) {
  return Math.abs(signedVolume(d.positions64(), d.indices()) / d.volume.reference - 1);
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
  // The module was fetched from its default URL, next to dist/index.js (the resource timing
  // entries name every URL the page loaded).
  const dist = new URL('.', import.meta.resolve('isovol')).href;
  const wasmUrls = performance.getEntriesByType('resource').map((e) => e.name).filter((n) => /isovol_bg\.wasm$/.test(n));
  check('init() fetches the default wasm URL', wasmUrls.some((u) => u === `${dist}wasm/isovol_bg.wasm` || u === `${dist}wasm-threads/isovol_bg.wasm`), wasmUrls.join(', ') || 'no wasm fetched');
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

  // Frames kept on the GPU: only the frame state is mapped, the outputs hold the frame and draw.
  const k = await Deformer.create(bunny, { dims: 6 });
  k.lattice.preset('twist', 'y', 60);
  let mapped = 0;
  const mapAsync = GPUBuffer.prototype.mapAsync;
  GPUBuffer.prototype.mapAsync = function (mode, offset = 0, size) {
    mapped += size ?? this.size - offset;
    return mapAsync.call(this, mode, offset, size);
  };
  await k.update({ readback: false });
  GPUBuffer.prototype.mapAsync = mapAsync;
  const kr = k.report;
  check('update({ readback: false }) maps ≤ 1 KB', mapped <= 1024, `${mapped} bytes`);
  check('... reports the GPU f32 volume (exact: false, no residual) within 1e-5',
    kr.backend === 'webgpu' && kr.exact === false && kr.relativeError <= 1e-5 && kr.constraintResidual === null && kr.folds === 0, JSON.stringify(kr));
  check('... leaves positions() to a read-back', k.positionsCurrent === false);
  const out = k.gpu;
  check('d.gpu: GPUBuffers with VERTEX / INDEX usage and the counts',
    out !== null && out.positions instanceof GPUBuffer && (out.positions.usage & GPUBufferUsage.VERTEX) !== 0 &&
      (out.normals.usage & GPUBufferUsage.VERTEX) !== 0 && (out.indices.usage & GPUBufferUsage.INDEX) !== 0 &&
      out.jacobians instanceof GPUBuffer && out.jacobians.size >= 4 * out.vertexCount &&
      out.vertexCount === k.vertexCount && out.indexCount === 3 * k.faceCount && out.device === devices.at(-1),
    JSON.stringify({ vertexCount: out?.vertexCount, indexCount: out?.indexCount }));
  // Read the outputs here (a copy this test makes) and measure their volume in f64.
  const dev = out.device;
  const bytes = 12 * out.vertexCount;
  const staging = dev.createBuffer({ size: bytes, usage: GPUBufferUsage.MAP_READ | GPUBufferUsage.COPY_DST });
  const enc = dev.createCommandEncoder();
  enc.copyBufferToBuffer(out.positions, 0, staging, 0, bytes);
  dev.queue.submit([enc.finish()]);
  await staging.mapAsync(GPUMapMode.READ);
  const pos = new Float32Array(staging.getMappedRange().slice(0));
  staging.unmap();
  const vol = signedVolume(pos, k.indices());
  check("the output buffer's volume (measured here) is the report's within 1e-5", Math.abs(vol - kr.corrected) <= 1e-5 * Math.abs(kr.reference), `${vol} vs ${kr.corrected}`);
  // Draw the buffers (an orthographic view of the bounding box into a 64×64 target).
  const boxLo = [Infinity, Infinity, Infinity];
  const boxHi = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < pos.length; i++) {
    boxLo[i % 3] = Math.min(boxLo[i % 3], pos[i]);
    boxHi[i % 3] = Math.max(boxHi[i % 3], pos[i]);
  }
  const half = Math.max(boxHi[0] - boxLo[0], boxHi[1] - boxLo[1], boxHi[2] - boxLo[2]) * 0.6;
  const center = [0, 1, 2].map((a) => (boxLo[a] + boxHi[a]) / 2);
  const module = dev.createShaderModule({ code: `
    @vertex fn vs(@location(0) p: vec3<f32>) -> @builtin(position) vec4<f32> {
      let q = (p - vec3<f32>(${center.join(', ')})) / ${half};
      return vec4<f32>(q.x, q.y, 0.5 + 0.4 * q.z, 1.0);
    }
    @fragment fn fs() -> @location(0) vec4<f32> { return vec4<f32>(1.0, 1.0, 1.0, 1.0); }` });
  const pipeline = dev.createRenderPipeline({
    layout: 'auto',
    vertex: { module, entryPoint: 'vs', buffers: [{ arrayStride: 12, attributes: [{ shaderLocation: 0, offset: 0, format: 'float32x3' }] }] },
    fragment: { module, entryPoint: 'fs', targets: [{ format: 'rgba8unorm' }] },
    primitive: { topology: 'triangle-list' },
  });
  const target = dev.createTexture({ size: [64, 64], format: 'rgba8unorm', usage: GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.COPY_SRC });
  const pixels = dev.createBuffer({ size: 256 * 64, usage: GPUBufferUsage.MAP_READ | GPUBufferUsage.COPY_DST });
  const draw = dev.createCommandEncoder();
  const pass = draw.beginRenderPass({ colorAttachments: [{ view: target.createView(), loadOp: 'clear', storeOp: 'store', clearValue: { r: 0, g: 0, b: 0, a: 0 } }] });
  pass.setPipeline(pipeline);
  pass.setVertexBuffer(0, out.positions);
  pass.setIndexBuffer(out.indices, 'uint32');
  pass.drawIndexed(out.indexCount);
  pass.end();
  draw.copyTextureToBuffer({ texture: target }, { buffer: pixels, bytesPerRow: 256 }, [64, 64]);
  dev.queue.submit([draw.finish()]);
  await pixels.mapAsync(GPUMapMode.READ);
  const lit = new Uint8Array(pixels.getMappedRange()).filter((x, i) => i % 4 === 0 && x === 255).length;
  pixels.unmap();
  check('d.gpu buffers draw (the mesh covers part of a 64×64 target)', lit > 200 && lit < 64 * 64, `${lit} lit pixels`);
  const exact = await k.measure();
  check('measure(): exact, positions current, the same volume to 1e-5, ≤ 1e-6 from its positions',
    k.report.exact === true && k.positionsCurrent && Math.abs(exact.corrected - kr.corrected) <= 1e-5 * Math.abs(kr.reference) && measuredError(k) <= 1e-6,
    JSON.stringify(k.report));
  k.dispose();

  // The application's device: the deformer computes on it and requests no device of its own.
  const appDevice = await (await navigator.gpu.requestAdapter()).requestDevice();
  const before = devices.length;
  const shared = await Deformer.create(bunny, { dims: 6, device: appDevice });
  check("options.device: the deformer uses the application's device and requests none",
    shared.backend === 'webgpu' && devices.length === before && shared.gpu.device === appDevice,
    `${shared.backend}: ${shared.backendReason}; devices ${before} → ${devices.length}`);
  check('... and navigator.gpu.requestAdapter is restored', navigator.gpu.requestAdapter === GPU.prototype.requestAdapter);
  shared.lattice.preset('twist', 'z', 45);
  await shared.update();
  check('... and keeps the volume (measured here, f32 bound)', shared.report.backend === 'webgpu' && measuredError(shared) <= 1e-5,
    measuredError(shared));
  shared.dispose();
  check('disposing the deformer leaves the application device usable', (() => {
    try {
      appDevice.createBuffer({ size: 16, usage: GPUBufferUsage.COPY_DST }).destroy();
      return true;
    } catch {
      return false;
    }
  })());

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

  // three.js WebGPURenderer on the deformer's device: the frame goes into the geometry's GPU
  // buffers by a gather pass and a copy; nothing but the frame state is mapped, the CPU arrays
  // are not touched.
  const TW = await import('three/webgpu');
  const canvas = document.createElement('canvas');
  canvas.width = 64;
  canvas.height = 64;
  const renderer = new TW.WebGPURenderer({ canvas });
  await renderer.init();
  // Draw into a render target: this browser's headless flags do not present WebGPU canvases.
  renderer.setRenderTarget(new TW.RenderTarget(64, 64));
  // A glTF: the bunny exported as .glb by the package, loaded by three's GLTFLoader.
  const { GLTFLoader } = await import('three/addons/loaders/GLTFLoader.js');
  const exporter = await Deformer.create(bunny, { backend: 'cpu' });
  const glb = exporter.export('glb');
  exporter.dispose();
  const gltf = await new GLTFLoader().parseAsync(glb.buffer.slice(glb.byteOffset, glb.byteOffset + glb.byteLength), '');
  let geo = null;
  gltf.scene.traverse((o) => { if (o.isMesh && geo === null) geo = o.geometry; });
  if (geo.getAttribute('normal') === undefined) geo.computeVertexNormals();
  const scene = new TW.Scene();
  const cam = new TW.PerspectiveCamera(50, 1, 0.1, 1000);
  geo.computeBoundingSphere();
  const c0 = geo.boundingSphere.center;
  cam.position.set(c0.x, c0.y, c0.z + 4 * geo.boundingSphere.radius);
  cam.lookAt(c0);
  scene.add(new TW.Mesh(geo, new TW.MeshNormalMaterial()));
  const onGpu = await createDeformer(geo, { dims: 5, device: renderer.backend.device });
  renderer.render(scene, cam); // uploads the attributes (the mesh is in view, so not culled)
  onGpu.lattice.preset('bend', 'x', 45);
  const cpuArray = geo.getAttribute('position').array.slice();
  let mappedThree = 0;
  const mapThree = GPUBuffer.prototype.mapAsync;
  GPUBuffer.prototype.mapAsync = function (mode, offset = 0, size) {
    mappedThree += size ?? this.size - offset;
    return mapThree.call(this, mode, offset, size);
  };
  await onGpu.update({ renderer });
  GPUBuffer.prototype.mapAsync = mapThree;
  check('three WebGPURenderer, a glTF: update({ renderer }) maps ≤ 1 KB and leaves the CPU arrays alone',
    mappedThree <= 1024 && onGpu.deformer.report.exact === false &&
      geo.getAttribute('position').array.every((x, i) => x === cpuArray[i]),
    `${mappedThree} bytes, ${JSON.stringify(onGpu.deformer.report)}`);
  const attrBuffer = renderer.backend.get(geo.getAttribute('position')).buffer;
  const tdev = renderer.backend.device;
  const nbytes = 12 * geo.getAttribute('position').count;
  const tstage = tdev.createBuffer({ size: nbytes, usage: GPUBufferUsage.MAP_READ | GPUBufferUsage.COPY_DST });
  const tenc = tdev.createCommandEncoder();
  tenc.copyBufferToBuffer(attrBuffer, 0, tstage, 0, nbytes);
  tdev.queue.submit([tenc.finish()]);
  await tstage.mapAsync(GPUMapMode.READ);
  const onGpuPositions = new Float32Array(tstage.getMappedRange().slice(0));
  tstage.unmap();
  renderer.render(scene, cam);
  // The same frame read back and written on the CPU, for comparison.
  await onGpu.update();
  const readBack = geo.getAttribute('position').array;
  let threeDiff = 0;
  for (let i = 0; i < readBack.length; i++) threeDiff = Math.max(threeDiff, Math.abs(readBack[i] - onGpuPositions[i]));
  let moved = 0;
  for (let i = 0; i < readBack.length; i++) moved = Math.max(moved, Math.abs(readBack[i] - cpuArray[i]));
  check("... the renderer's position buffer holds the frame (≤ 1e-5 from the read-back one; it moved)",
    threeDiff <= 1e-5 && moved > 0.01, `diff ${threeDiff}, moved ${moved}`);

  // The lattice gizmo on that renderer: a node dragged by pointer events on the canvas; each
  // frame goes to the renderer's buffers (GPU-resident), the helper draws in the same scene.
  const { LatticeControls } = await import('isovol/three');
  Object.assign(canvas.style, { position: 'fixed', left: '0px', top: '0px', width: '256px', height: '256px' });
  document.body.append(canvas);
  const controls = new LatticeControls(onGpu, cam, canvas, { renderer });
  scene.children[0].add(controls.helper);
  let grabbed = -1;
  for (let n = 0; n < onGpu.lattice.nodeCount && grabbed < 0; n++) {
    const [i, j, k] = onGpu.lattice.ijk(n);
    const at = controls.nodeClientPosition(n);
    if (i > 0 && j > 0 && k > 0 && i < 4 && j < 4 && k < 4 && at !== null && controls.pickNode(at.x, at.y) === n) grabbed = n;
  }
  const at = controls.nodeClientPosition(grabbed);
  const pointer = (type, x, y) =>
    canvas.dispatchEvent(new PointerEvent(type, { clientX: x, clientY: y, button: 0, buttons: type === 'pointerup' ? 0 : 1, pointerId: 7, isPrimary: true, bubbles: true }));
  const edits = [];
  controls.addEventListener('edit-end', (e) => edits.push(e));
  const latticeBefore = onGpu.lattice.points();
  pointer('pointerdown', at.x, at.y);
  for (let s = 1; s <= 5; s++) pointer('pointermove', at.x + 4 * s, at.y - 3 * s);
  pointer('pointerup', at.x + 20, at.y - 15);
  await controls.update();
  const gpuResident = onGpu.deformer.report.exact === false;
  renderer.render(scene, cam);
  await onGpu.update(); // read back, to measure the volume here
  const gizmoError = Math.abs(signedVolume(geo.getAttribute('position').array, geo.index.array) / signedVolume(onGpu.restPositions, onGpu.deformer.indices()) - 1);
  const movedNode = Math.hypot(...[0, 1, 2].map((a) => onGpu.lattice.points()[3 * grabbed + a] - latticeBefore[3 * grabbed + a]));
  check('LatticeControls on WebGPURenderer: a pointer drag of a node updates on the GPU (frames GPU-resident), volume from the geometry ≤ 1e-5',
    grabbed >= 0 && gpuResident && edits.length === 1 && movedNode > 0 && gizmoError <= 1e-5,
    `node ${grabbed} moved ${movedNode}, GPU-resident ${gpuResident}, ${edits.length} edit-end, volume error ${gizmoError}`);
  controls.dispose();
  canvas.remove();
  onGpu.dispose();
  renderer.dispose();

  // B-spline surfaces: the surface editor's own module, fetched next to dist/ on first use;
  // edit times of the paper's cube and of the sphere at n = 66 (printed with the checks).
  const { Surface } = await import('isovol');
  for (const [name, options, target, bound] of [
    ['cube', {}, { patch: 'top', u: 0.7, v: 0.8 }, 'cube'],
    ['sphere', { n: 66 }, { patch: 0, u: 0.5, v: 0.5 }, 'sphere n = 66'],
  ]) {
    const s = await Surface.example(name, options);
    const edits = [];
    for (let k = 0; k < 7; k++) edits.push(s.edit({ target, displacement: [0, 0, k % 2 ? -0.02 : 0.02] }));
    const ms = (r, skip) => r.stageMs.filter(([n]) => !skip.includes(n)).reduce((a, [, v]) => a + v, 0);
    const median = (a) => [...a].sort((x, y) => x - y)[Math.floor(a.length / 2)];
    const edit = median(edits.map((r) => ms(r, ['setup', 'measure'])));
    const measure = median(edits.map((r) => r.stageMs.find(([n]) => n === 'measure')[1]));
    check(`Surface in the browser (${bound}): every edit keeps the volume (≤ 1e-12) and reaches its target (≤ 1e-9)`,
      edits.every((r) => r.relativeError <= 1e-12 && r.reachError <= 1e-9),
      `median edit ${edit.toFixed(2)} ms + measurement ${measure.toFixed(2)} ms, ${s.pointCount} control points`);
    s.dispose();
  }
} catch (e) {
  check('no exception', false, `${e?.name} ${e?.code ?? ''}: ${e?.message}\n${e?.stack}`);
}
await fetch('/result', { method: 'POST', body: JSON.stringify(results) });
