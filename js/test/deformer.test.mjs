// The CPU path of the package, imported as a user imports it (`isovol` resolves to dist/).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { init, Deformer, IsovolError, gpuSupported } from 'isovol';
import { bunnyBytes, icosphere, maxDiff, vertex, dist, measuredError } from './helpers.mjs';

await init();

test('init is idempotent and gpuSupported is false in Node', async () => {
  await init();
  await init({ wasm: new URL('../dist/wasm/isovol_bg.wasm', import.meta.url) }); // already loaded: same promise
  assert.equal(await gpuSupported(), false);
});

test('bunny from bytes: twist keeps the volume to 1e-12, plain FFD does not', async () => {
  const d = await Deformer.create(bunnyBytes(), { dims: 6, name: 'bunny.off' });
  assert.equal(d.backend, 'cpu');
  assert.match(d.backendReason, /WebGPU/);
  assert.equal(d.vertexCount, 1839);
  assert.equal(d.faceCount, 3674);
  assert.equal(d.validation.closed, true);
  assert.equal(d.preserve, 'xyz');
  assert.equal(d.volume, null);
  assert.equal(d.report, null);
  const rest = d.positions64();
  d.lattice.preset('twist', 'z', 90);
  await d.update();
  const v = d.volume;
  assert.ok(measuredError(d) <= 1e-12, `relative error ${measuredError(d)}`);
  assert.ok(Math.abs(v.relativeError - measuredError(d)) <= 1e-12, 'the report agrees with the measurement');
  assert.ok(Math.abs(v.plainFfd - v.reference) / v.reference > 0.01, `plain FFD ${v.plainFfd} vs ${v.reference}`);
  assert.ok(Math.abs(v.corrected - v.reference) <= 1e-12 * v.reference);
  assert.equal(d.report.backend, 'cpu');
  assert.ok(d.report.frameMs > 0);
  // The corrector's own stage clock (performance.now, set by the bindings) runs in Node too.
  assert.ok(d.report.stageMs.reduce((a, [, v]) => a + v, 0) > 0, JSON.stringify(d.report.stageMs));
  assert.ok(maxDiff(rest, d.positions64()) > 0.1);
  const n = d.normals();
  assert.equal(n.length, 3 * 1839);
  assert.ok(Math.abs(Math.hypot(n[0], n[1], n[2]) - 1) < 1e-5);
  assert.equal(d.indices().length, 3 * 3674);
  assert.ok(d.positions() instanceof Float32Array);
  const jac = d.jacobian();
  assert.equal(jac.length, 1839);
  assert.ok(jac.every((j) => j > 0), 'no fold-over');
  d.dispose();
});

test('icosphere from arrays (Float64Array, Float32Array and number[]): every preset keeps the volume', async () => {
  const { positions, indices } = icosphere(3);
  for (const input of [
    { positions, indices },
    { positions: Float32Array.from(positions), indices },
    { positions: Array.from(positions), indices: Array.from(indices) },
  ]) {
    const d = await Deformer.create(input, { dims: [5, 6, 7] });
    assert.equal(d.vertexCount, 642);
    assert.ok(d.validation.signedVolume > 4.0 && d.validation.signedVolume < 4.19);
    assert.deepEqual(d.lattice.dims, [5, 6, 7]);
    for (const [name, amount] of [['squash', 0.7], ['taper', 0.5], ['bend', 60], ['twist', 120]]) {
      d.lattice.reset();
      d.lattice.preset(name, 'y', amount);
      await d.update();
      const v = d.volume;
      assert.ok(measuredError(d) <= 1e-12, `${name}: relative error ${measuredError(d)}`);
      if (name !== 'twist') assert.ok(Math.abs(v.plainFfd - v.reference) / v.reference > 0.01, `${name}: plain ${v.plainFfd}`);
    }
    d.dispose();
  }
});

test("preserve 'none' changes the volume (option and setter)", async () => {
  const sphere = icosphere(2);
  const d = await Deformer.create(sphere, { dims: 5, preserve: 'none' });
  assert.equal(d.preserve, 'none');
  d.lattice.preset('squash', 'z', 0.6);
  await d.update();
  assert.equal(d.volume.corrected, d.volume.plainFfd);
  assert.ok(Math.abs(d.volume.corrected - d.volume.reference) / d.volume.reference > 0.1);
  d.preserve = 'xy';
  assert.equal(d.preserve, 'xy');
  await d.update();
  assert.ok(measuredError(d) <= 1e-12);
  d.preserve = 'none';
  await d.update();
  assert.ok(measuredError(d) > 0.1);
  d.dispose();
});

test('referenceVolume: the output keeps the given volume', async () => {
  const d = await Deformer.create(icosphere(2), { dims: 5 });
  const rest = d.validation.signedVolume;
  d.referenceVolume = rest * 1.1;
  assert.equal(d.referenceVolume, rest * 1.1);
  d.lattice.preset('twist', 'x', 45);
  await d.update();
  assert.ok(Math.abs(d.volume.reference - rest * 1.1) <= 1e-15 * rest);
  assert.ok(measuredError(d) <= 1e-12);
  d.referenceVolume = undefined;
  await d.update();
  assert.ok(Math.abs(d.volume.corrected - rest) <= 1e-12 * rest);
  d.dispose();
});

test('drag moves the surface point to its target within 1e-9 and keeps the volume; setDragTarget', async () => {
  const sphere = icosphere(3);
  const d = await Deformer.create(sphere, { dims: 6 });
  const top = Array.from({ length: 642 }, (_, v) => v).reduce((a, v) => (sphere.positions[3 * v + 2] > sphere.positions[3 * a + 2] ? v : a));
  const source = vertex(sphere.positions, top);
  const target = [source[0] + 0.1, source[1] - 0.05, source[2] + 0.2];
  assert.equal(d.drag(source, target), 0);
  d.lattice.preset('squash', 'z', 0.9);
  await d.update();
  assert.ok(dist(vertex(d.positions64(), top), target) <= 1e-9, `drag residual ${dist(vertex(d.positions64(), top), target)}`);
  assert.ok(measuredError(d) <= 1e-12);
  assert.ok(d.report.constraintResidual <= 1e-9);
  const t2 = { x: source[0], y: source[1] + 0.1, z: source[2] + 0.1 }; // {x, y, z} objects work too
  d.setDragTarget(0, t2);
  await d.update();
  assert.ok(dist(vertex(d.positions64(), top), [t2.x, t2.y, t2.z]) <= 1e-9);
  d.clearDrags();
  await d.update();
  assert.ok(dist(vertex(d.positions64(), top), [t2.x, t2.y, t2.z]) > 1e-3);
  d.dispose();
});

test('pin keeps a point where it is while the lattice is edited', async () => {
  const sphere = icosphere(3);
  const d = await Deformer.create(sphere, { dims: 6 });
  const v = 7;
  const p = vertex(sphere.positions, v);
  assert.equal(d.pin(p), 0);
  d.lattice.preset('bend', 'x', 50);
  await d.update();
  assert.ok(dist(vertex(d.positions64(), v), p) <= 1e-9);
  assert.ok(measuredError(d) <= 1e-12);
  // Without the pin, the same edit moves that point.
  d.clearDrags();
  await d.update();
  assert.ok(dist(vertex(d.positions64(), v), p) > 1e-3);
  d.dispose();
});

test('weights: falloff keeps far nodes nearly still; fixed nodes do not move', async () => {
  const sphere = icosphere(3);
  const offsets = async (weights) => {
    const d = await Deformer.create(sphere, { dims: 6 });
    const source = vertex(sphere.positions, 0);
    d.drag(source, [source[0] * 1.3, source[1] * 1.3, source[2] * 1.3]);
    if (weights) d.weights(weights(d));
    await d.update();
    assert.ok(measuredError(d) <= 1e-12);
    const user = d.lattice.points();
    const corrected = d.lattice.correctedPoints();
    const out = Array.from({ length: d.lattice.nodeCount }, (_, n) => dist(vertex(user, n), vertex(corrected, n)));
    const far = d.lattice.restPoints();
    const farthest = out.map((_, n) => dist(vertex(far, n), source)).reduce((a, x, n, all) => (x > all[a] ? n : a), 0);
    d.dispose();
    return { out, farthest };
  };
  const uniform = await offsets(null);
  const local = await offsets(() => ({ falloff: { center: [0, 0, 0], radius: 0.3 } }));
  assert.ok(
    local.out[uniform.farthest] < 0.01 * uniform.out[uniform.farthest],
    `falloff: far node moved ${local.out[uniform.farthest]} vs ${uniform.out[uniform.farthest]} uniformly`,
  );
  const fixedMask = (d) => Array.from({ length: d.lattice.nodeCount }, (_, n) => d.lattice.ijk(n)[2] < 3);
  const fixed = await offsets((d) => ({ fixed: fixedMask(d) }));
  let n = 0;
  for (let k = 0; k < 3; k++) for (let j = 0; j < 6; j++) for (let i = 0; i < 6; i++, n++) assert.equal(fixed.out[i + 6 * (j + 6 * k)], 0);
  assert.equal(n, 108);
  const both = await offsets((d) => ({ falloff: { center: [0, 0, 0.5], radius: 0.5 }, fixed: Uint8Array.from(fixedMask(d), Number) }));
  assert.equal(both.out[0], 0);
});

test('lattice.configure and lattice.load keep drags and pins; the new lattice meets them', async () => {
  const sphere = icosphere(3);
  const d = await Deformer.create(sphere, { dims: 5 });
  const source = vertex(sphere.positions, 7);
  const target = [source[0] * 1.1, source[1] * 1.1, source[2] * 1.1];
  d.drag(source, target);
  d.lattice.configure({ dims: [6, 7, 5] });
  d.lattice.preset('twist', 'y', 40);
  await d.update();
  assert.ok(dist(vertex(d.positions64(), 7), target) <= 1e-9, 'the drag survived configure');
  const saved = d.lattice.userJSON();
  d.lattice.configure({ dims: 4 });
  d.lattice.load(saved);
  await d.update();
  assert.ok(dist(vertex(d.positions64(), 7), target) <= 1e-9, 'the drag survived load');
  assert.ok(measuredError(d) <= 1e-12);
  d.dispose();
});

test('lattice: select/move, setPoints, index/ijk, correctedJSON/userJSON/toJSON → load round trip, configure', async () => {
  const sphere = icosphere(2);
  const a = await Deformer.create(sphere, { dims: [4, 5, 6] });
  const L = a.lattice;
  assert.equal(L.nodeCount, 120);
  assert.equal(L.index(1, 2, 3), 1 + 4 * (2 + 5 * 3));
  assert.deepEqual(L.ijk(L.index(3, 4, 5)), [3, 4, 5]);
  assert.deepEqual(L.points(), L.restPoints());
  const top = [];
  for (let j = 0; j < 5; j++) for (let i = 0; i < 4; i++) top.push(L.index(i, j, 5));
  L.select(top);
  assert.deepEqual(Array.from(L.selection), top);
  L.move([0, 0, 0.3]);
  const moved = L.points();
  assert.ok(Math.abs(moved[3 * top[0] + 2] - L.restPoints()[3 * top[0] + 2] - 0.3) < 1e-15);
  L.move({ x: 0.1, y: 0, z: 0 }, [0]);
  await a.update();
  assert.ok(measuredError(a) <= 1e-12);

  // The corrected lattice, loaded as a user lattice into a fresh deformer, reproduces the output.
  const b = await Deformer.create(sphere, { dims: [4, 5, 6], preserve: 'none' });
  b.lattice.load(a.lattice.correctedJSON());
  assert.deepEqual(b.lattice.points(), a.lattice.correctedPoints());
  await b.update();
  assert.ok(maxDiff(a.positions64(), b.positions64()) <= 1e-12, `max diff ${maxDiff(a.positions64(), b.positions64())}`);
  // The user lattice round-trips bit for bit, as text and as a parsed object; toJSON() is that
  // object, so JSON.stringify(lattice) writes a lattice file.
  b.lattice.load(JSON.parse(a.lattice.userJSON()));
  assert.deepEqual(b.lattice.points(), a.lattice.points());
  assert.equal(b.lattice.userJSON(), a.lattice.userJSON());
  assert.deepEqual(a.lattice.toJSON(), JSON.parse(a.lattice.userJSON()));
  b.lattice.load(JSON.stringify(a.lattice));
  assert.deepEqual(b.lattice.points(), a.lattice.points());
  b.lattice.setPoints(a.lattice.restPoints());
  assert.deepEqual(b.lattice.points(), a.lattice.restPoints());

  // A lattice of other dims re-embeds the mesh.
  const c = await Deformer.create(sphere, { dims: 4, degree: 2 });
  c.lattice.select([0, 1]);
  c.lattice.load(a.lattice.userJSON());
  assert.deepEqual(c.lattice.dims, [4, 5, 6]);
  assert.equal(c.lattice.selection.length, 0);
  await c.update();
  assert.ok(maxDiff(a.positions64(), c.positions64()) <= 1e-12);

  // configure: a new lattice at rest.
  c.lattice.configure({ dims: [3, 3, 3], basis: 'bernstein', degree: 2 });
  assert.deepEqual(c.lattice.dims, [3, 3, 3]);
  assert.deepEqual(c.lattice.points(), c.lattice.restPoints());
  c.lattice.preset('taper', 'z', 0.5);
  await c.update();
  assert.ok(measuredError(c) <= 1e-12);
  assert.equal(c.lattice.toJSON().basis, 'bernstein');
  for (const d of [a, b, c]) d.dispose();
});

test('export every format and re-import: same vertex count and volume; obj/ply/off bit-exact', async () => {
  const d = await Deformer.create(bunnyBytes(), { dims: 5 });
  d.lattice.preset('bend', 'x', 40);
  await d.update();
  const positions = d.positions64();
  const volume = d.volume.corrected;
  for (const format of ['glb', 'gltf', 'obj', 'stl', 'ply', 'off']) {
    const bytes = d.export(format);
    assert.ok(bytes instanceof Uint8Array && bytes.length > 1000, format);
    const back = await Deformer.create(bytes, { name: `out.${format}` });
    assert.equal(back.vertexCount, d.vertexCount, format);
    assert.equal(back.faceCount, d.faceCount, format);
    const v = back.validation.signedVolume;
    assert.ok(Math.abs(v - volume) / volume <= 1e-6, `${format}: volume ${v} vs ${volume}`);
    if (['obj', 'ply', 'off'].includes(format)) {
      assert.deepEqual(back.positions64(), positions, `${format}: positions not bit-exact`);
    } else if (format !== 'stl') {
      // f32 formats (STL welds and so reorders vertices: its volume check above suffices).
      assert.ok(maxDiff(back.positions64(), positions) <= 1e-6, format);
    }
    // The format is sniffed from the content: no name needed.
    const sniffed = await Deformer.create(bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength));
    assert.equal(sniffed.vertexCount, d.vertexCount, `${format} (ArrayBuffer, no name)`);
    back.dispose();
    sniffed.dispose();
  }
  d.dispose();
});

test('updates run one at a time; structural changes during an update throw busy', async () => {
  const d = await Deformer.create(icosphere(2), { dims: 5 });
  d.lattice.preset('twist', 'z', 30);
  const p1 = d.update();
  const p2 = d.update();
  assert.throws(() => d.lattice.configure({ dims: 4 }), (e) => e instanceof IsovolError && e.code === 'busy');
  assert.throws(() => d.lattice.load(d.lattice.userJSON()), (e) => e.code === 'busy');
  await Promise.all([p1, p2]);
  d.lattice.configure({ dims: 4 });
  assert.deepEqual(d.lattice.dims, [4, 4, 4]);
  d.dispose();
});

test('dispose() frees; then every use throws code disposed', async () => {
  const d = await Deformer.create(icosphere(1), { dims: 4 });
  const lattice = d.lattice;
  d.dispose();
  d.dispose(); // idempotent
  assert.equal(d.disposed, true);
  for (const use of [
    () => d.positions(),
    () => d.backend,
    () => d.volume,
    () => d.preserve,
    () => { d.preserve = 'x'; },
    () => d.drag([0, 0, 1], [0, 0, 2]),
    () => d.export('obj'),
    () => lattice.points(),
    () => lattice.dims,
    () => lattice.preset('twist', 'z', 10),
    () => lattice.toJSON(),
  ]) {
    assert.throws(use, (e) => e instanceof IsovolError && e.code === 'disposed');
  }
  await assert.rejects(d.update(), (e) => e instanceof IsovolError && e.code === 'disposed');
});
