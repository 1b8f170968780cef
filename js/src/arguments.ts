/**
 * Argument checks shared by the classes: typed errors naming the argument, never a silent cast.
 *
 * @module
 */

import { invalidArgument } from './errors.js';
import type { Vec3 } from './types.js';

export function isArrayLike(a: unknown): a is ArrayLike<unknown> {
  return (
    a !== null &&
    typeof a === 'object' &&
    typeof (a as { length?: unknown }).length === 'number'
  );
}

/** `[x, y, z]` or `{x, y, z}` as a Float64Array of 3 (finiteness is checked on the Rust side). */
export function vec3(v: Vec3, name: string): Float64Array {
  if (isArrayLike(v)) {
    if (v.length !== 3) throw invalidArgument(name, `must be [x, y, z], got ${v.length} numbers`);
    return Float64Array.of(Number(v[0]), Number(v[1]), Number(v[2]));
  }
  if (v !== null && typeof v === 'object' && 'x' in v && 'y' in v && 'z' in v) {
    return Float64Array.of(Number(v.x), Number(v.y), Number(v.z));
  }
  throw invalidArgument(name, 'must be [x, y, z] or an {x, y, z} object');
}

export function float64(a: unknown, name: string): Float64Array {
  if (a instanceof Float64Array) return a;
  if (isArrayLike(a)) return Float64Array.from(a as ArrayLike<number>, Number);
  throw invalidArgument(name, 'must be a Float64Array, Float32Array or an array of numbers');
}

/** Indices as a Uint32Array; a plain array must hold non-negative integers (a cast would wrap them). */
export function uint32(a: unknown, name: string): Uint32Array {
  if (a instanceof Uint32Array) return a;
  let items: ArrayLike<unknown>;
  if (isArrayLike(a)) items = a;
  else if (a !== null && typeof a === 'object' && Symbol.iterator in a) items = Array.from(a as Iterable<unknown>);
  else throw invalidArgument(name, 'must be a Uint32Array or an array of non-negative integers');
  const out = new Uint32Array(items.length);
  for (let i = 0; i < items.length; i++) {
    const x = items[i];
    if (typeof x !== 'number' || !Number.isInteger(x) || x < 0 || x > 0xffffffff) {
      throw invalidArgument(name, `entry ${i} (${String(x)}) is not a non-negative integer`);
    }
    out[i] = x;
  }
  return out;
}

export function plainObject(o: unknown, name: string): Record<string, unknown> {
  if (o === undefined || o === null) return {};
  if (typeof o !== 'object' || Array.isArray(o)) throw invalidArgument(name, 'must be an object');
  return o as Record<string, unknown>;
}
