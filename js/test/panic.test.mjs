// A Rust panic aborts the wasm instance (a WebAssembly.RuntimeError in JS): it becomes an
// IsovolError 'internal' carrying lastPanic()'s message, and every later call is refused with
// that message. (Its own file: node --test runs each file in its own process, and this poisons
// the module for good.)
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { init, Deformer } from 'isovol';
import { toIsovolError } from '../dist/errors.js';
import { icosphere, throwsCode, rejectsCode } from './helpers.mjs';

test('a real Rust panic: internal with the panic hook\'s message; the instance is refused afterwards', async () => {
  await init();
  const d = await Deformer.create(icosphere(1), { dims: 4, backend: 'cpu' });
  throwsCode(() => d.panicForTesting(), 'internal', /panicked.*panicForTesting: a deliberate panic/s);
  throwsCode(() => d.positions(), 'internal', /aborted by an earlier panic.*deliberate panic/s);
  await rejectsCode(Deformer.create(icosphere(1)), 'internal', /earlier panic.*deliberate panic/s);
});

test('RuntimeError → internal with lastPanic()\'s message, or says there was none', async () => {
  const e = toIsovolError(new WebAssembly.RuntimeError('unreachable'), () => 'isovol panicked (a bug, please report it): at lib.rs:1');
  assert.equal(e.code, 'internal');
  assert.match(e.message, /panicked.*lib\.rs:1/);
  assert.ok(e.cause instanceof WebAssembly.RuntimeError);
  const silent = toIsovolError(new WebAssembly.RuntimeError('unreachable'), () => undefined);
  assert.match(silent.message, /without a panic message/);
});
