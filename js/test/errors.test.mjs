// Bad input throws the documented IsovolError code, naming the argument.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { init, Deformer, ERROR_CODES, IsovolError } from 'isovol';
import { toIsovolError } from '../dist/errors.js';
import { icosphere, throwsCode, rejectsCode } from './helpers.mjs';

await init();
const sphere = icosphere(2);

test('IsovolError is an Error with name and code', () => {
  const e = new IsovolError('parse', 'bad');
  assert.ok(e instanceof Error);
  assert.equal(e.name, 'IsovolError');
  assert.equal(e.code, 'parse');
});

test('raw wasm errors and panics are mapped', () => {
  const raw = Object.assign(new Error('GPU limit exceeded: x'), { name: 'IsovolError', code: 'gpu_limit' });
  const e = toIsovolError(raw);
  assert.ok(e instanceof IsovolError);
  assert.equal(e.code, 'gpu_limit');
  assert.equal(e.message, raw.message);
  assert.equal(e.cause, raw);
  const other = toIsovolError(new TypeError('boom'));
  assert.equal(other.code, 'internal');
  // (A panic: RuntimeError → internal with lastPanic()'s message. Not triggered here, because it
  // poisons the module for every later test; the mapping is one branch of toIsovolError.)
});

test('wrong positions length → invalid_argument naming positions', async () => {
  await rejectsCode(Deformer.create({ positions: [0, 0, 0, 1, 1], indices: [] }), 'invalid_argument', /positions/);
});

test('NaN position → invalid_argument naming positions', async () => {
  const p = Float64Array.from(sphere.positions);
  p[7] = NaN;
  await rejectsCode(Deformer.create({ positions: p, indices: sphere.indices }), 'invalid_argument', /positions.*entry 7/);
});

test('bad indices: negative or fractional in a plain array → invalid_argument; out of range → invalid_mesh', async () => {
  await rejectsCode(Deformer.create({ positions: sphere.positions, indices: [0, 1, -1] }), 'invalid_argument', /indices/);
  await rejectsCode(Deformer.create({ positions: sphere.positions, indices: [0, 1, 2.5] }), 'invalid_argument', /indices/);
  await rejectsCode(Deformer.create({ positions: sphere.positions, indices: [0, 1] }), 'invalid_argument', /indices/);
  await rejectsCode(Deformer.create({ positions: sphere.positions, indices: [0, 1, 100000] }), 'invalid_mesh');
});

test('unsupported bytes (random garbage) → unsupported_format or parse', async () => {
  let seed = 12345;
  const garbage = Uint8Array.from({ length: 1001 }, () => ((seed = (seed * 1103515245 + 12345) >>> 0) >>> 24));
  await assert.rejects(Deformer.create(garbage), (e) => e instanceof IsovolError && ['unsupported_format', 'parse'].includes(e.code));
  await rejectsCode(Deformer.create(new Uint8Array(0)), 'unsupported_format');
  await rejectsCode(Deformer.create(new TextEncoder().encode('OFF\n3 1 0\n0 0 0\n1 0 zero\n')), 'parse');
});

test('not file bytes or arrays → invalid_argument naming mesh', async () => {
  await rejectsCode(Deformer.create(new Float32Array(9)), 'invalid_argument', /mesh/);
  await rejectsCode(Deformer.create('bunny.off'), 'invalid_argument', /mesh/);
  await rejectsCode(Deformer.create({ positions: 3 }), 'invalid_argument', /positions/);
});

test("open mesh: preserve 'xyz' → not_closed; 'none' works", async () => {
  const open = { positions: sphere.positions, indices: sphere.indices.slice(3) };
  await rejectsCode(Deformer.create(open, { preserve: 'xyz' }), 'not_closed', /1 boundary edge|boundary edge/);
  const d = await Deformer.create(open, { preserve: 'none', dims: 4 });
  assert.equal(d.validation.boundaryEdges, 3);
  d.lattice.preset('squash', 'z', 0.8);
  await d.update();
  assert.equal(d.volume.corrected, d.volume.plainFfd);
  throwsCode(() => { d.preserve = 'z'; }, 'not_closed');
  assert.equal(d.preserve, 'none');
  d.dispose();
  // Without a preserve option an open mesh gets a plain FFD.
  const e = await Deformer.create(open, { dims: 4 });
  assert.equal(e.preserve, 'none');
  e.dispose();
});

test("backend 'webgpu' in Node → gpu_unavailable; unknown backend → invalid_argument", async () => {
  await rejectsCode(Deformer.create(sphere, { backend: 'webgpu' }), 'gpu_unavailable');
  await rejectsCode(Deformer.create(sphere, { backend: 'cuda' }), 'invalid_argument', /options\.backend/);
  const d = await Deformer.create(sphere, { backend: 'cpu' });
  assert.equal(d.backend, 'cpu');
  assert.equal(d.backendReason, 'requested');
  d.dispose();
});

test('unknown or malformed option → invalid_argument naming it', async () => {
  await rejectsCode(Deformer.create(sphere, { dimz: 4 }), 'invalid_argument', /options\.dimz/);
  await rejectsCode(Deformer.create(sphere, { dims: 'big' }), 'invalid_argument', /options\.dims/);
  await rejectsCode(Deformer.create(sphere, { margin: -1 }), 'invalid_argument', /options\.margin/);
  await rejectsCode(Deformer.create(sphere, { basis: 'nurbs' }), 'invalid_argument', /options\.basis/);
  await rejectsCode(Deformer.create(sphere, { preserve: 'xq' }), 'invalid_argument', /preserve/);
  await rejectsCode(Deformer.create(sphere, { name: 7 }), 'invalid_argument', /options\.name/);
  await rejectsCode(Deformer.create(sphere, { device: {} }), 'invalid_argument', /options\.device/);
  await rejectsCode(Deformer.create(sphere, { dims: 1 }), 'invalid_lattice');
  await rejectsCode(Deformer.create(sphere, 'xyz'), 'invalid_argument', /options/);
});

test('method arguments are checked and named', async () => {
  const d = await Deformer.create(sphere, { dims: 4 });
  throwsCode(() => d.drag([0, 0], [0, 0, 1]), 'invalid_argument', /source/);
  throwsCode(() => d.drag([0, 0, 1], [0, NaN, 1]), 'invalid_argument', /target/);
  throwsCode(() => d.pin('here'), 'invalid_argument', /point/);
  throwsCode(() => d.setDragTarget(0, [0, 0, 1]), 'invalid_argument', /index/);
  throwsCode(() => d.setDragTarget(-1, [0, 0, 1]), 'invalid_argument', /index/);
  d.drag([0, 0, 1], [0, 0, 1.1]);
  throwsCode(() => d.setDragTarget(0, [0, 0, 1, 2, 3, 4]), 'invalid_argument', /target/);
  throwsCode(() => d.weights({ falloff: { center: [0, 0, 0], radius: 0 } }), 'invalid_argument', /falloff\.radius/);
  throwsCode(() => d.weights({ falloff: { center: [0, 0], radius: 1 } }), 'invalid_argument', /falloff\.center/);
  throwsCode(() => d.weights({ fixed: [true, false] }), 'invalid_argument', /fixed/);
  throwsCode(() => d.lattice.preset('spin', 'z', 1), 'invalid_argument', /spin/);
  throwsCode(() => d.lattice.preset('twist', 'q', 1), 'invalid_argument', /axis/);
  throwsCode(() => d.lattice.preset('twist', 'z', Infinity), 'invalid_argument', /amount/);
  throwsCode(() => d.lattice.move([0, 0, 1], [64]), 'invalid_argument', /nodes/);
  throwsCode(() => d.lattice.move([0, 0, NaN], [1]), 'invalid_argument', /delta/);
  throwsCode(() => d.lattice.select([0, 64]), 'invalid_argument', /nodes/);
  throwsCode(() => d.lattice.setPoints([1, 2, 3]), 'invalid_lattice', /points/);
  const json = JSON.parse(d.lattice.userJSON());
  throwsCode(() => d.lattice.load({ ...json, dims: [4, 4, 5] }), 'invalid_lattice', /points/);
  throwsCode(() => d.lattice.load('{"dims": [2, 2]}'), 'parse');
  throwsCode(() => d.lattice.load('not json'), 'parse');
  throwsCode(() => d.lattice.configure({ preserve: 'x' }), 'invalid_argument', /options\.preserve/);
  throwsCode(() => d.lattice.configure({ dims: 100 }), 'invalid_lattice');
  throwsCode(() => d.lattice.index(4, 0, 0), 'invalid_argument', /\bi\b/);
  throwsCode(() => d.lattice.ijk(64), 'invalid_argument');
  throwsCode(() => { d.referenceVolume = NaN; }, 'invalid_argument', /referenceVolume/);
  throwsCode(() => { d.preserve = 'xx'; }, 'invalid_argument', /preserve/);
  throwsCode(() => d.export('fbx'), 'unsupported_format', /fbx/);
  // Nothing above changed the lattice.
  assert.deepEqual(d.lattice.points(), d.lattice.restPoints());
  d.dispose();
});

test('every error code the Rust side throws has its TypeScript counterpart', async () => {
  const { wasm } = await import('../dist/wasm.js');
  const rust = wasm().errorCodes();
  assert.ok(rust.length >= 10, `codes from wasm: ${rust}`);
  const missing = rust.filter((c) => !ERROR_CODES.includes(c));
  assert.deepEqual(missing, [], 'Rust codes without a TypeScript counterpart');
  for (const c of rust) {
    const e = toIsovolError(Object.assign(new Error('x'), { code: c }));
    assert.equal(e.code, c, `${c} keeps its code through the mapping`);
  }
});

test('70 drags on a tetrahedron: limit_exceeded, naming the count and the limit', async () => {
  const d = await Deformer.create(
    { positions: [0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1], indices: [0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3] },
    { backend: 'cpu' },
  );
  try {
    const drag = () => {
      for (let i = 0; i < 70; i++) d.drag([0.1 + i * 1e-3, 0.1, 0.1], [0.1 + i * 1e-3, 0.12, 0.1]);
    };
    let err;
    try {
      drag();
      await d.update();
    } catch (e) {
      err = e;
    }
    assert.ok(err instanceof IsovolError, String(err));
    assert.equal(err.code, 'limit_exceeded', err.message);
    assert.match(err.message, /70|65|64/);
  } finally {
    d.dispose();
  }
});
