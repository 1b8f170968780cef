// A Rust panic aborts the wasm instance (a WebAssembly.RuntimeError in JS): it becomes an
// IsovolError 'internal' carrying lastPanic()'s message, and every later call is refused with
// that message. (Its own file: node --test runs each file in its own process, and this poisons
// the module for good.)
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { init, Deformer } from 'isovol';
import { toIsovolError } from '../dist/errors.js';
import { icosphere, throwsCode, rejectsCode } from './helpers.mjs';

test('RuntimeError → internal with the panic message; the instance is refused afterwards', async () => {
  await init();
  const d = await Deformer.create(icosphere(1), { dims: 4 });
  const e = toIsovolError(new WebAssembly.RuntimeError('unreachable'), () => 'isovol panicked (a bug, please report it): at lib.rs:1');
  assert.equal(e.code, 'internal');
  assert.match(e.message, /panicked.*lib\.rs:1/);
  assert.ok(e.cause instanceof WebAssembly.RuntimeError);
  throwsCode(() => d.positions(), 'internal', /aborted by an earlier panic.*lib\.rs:1/);
  await rejectsCode(Deformer.create(icosphere(1)), 'internal', /earlier panic/);
  const silent = toIsovolError(new WebAssembly.RuntimeError('unreachable'), () => undefined);
  assert.match(silent.message, /without a panic message/);
});
