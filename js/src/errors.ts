/**
 * Typed errors. Every error the package throws is an {@link IsovolError} with a stable
 * {@link IsovolErrorCode}: the Rust crate's codes (`isovol::Error::CODES`, which the wasm module
 * exports as `errorCodes()`; a test fails when one is missing here) and the TypeScript layer's
 * `disposed` and `threads_unavailable` (`busy` comes from both).
 *
 * @module
 */

/**
 * Every error code, the one list the type and the wasm error mapping are made from.
 *
 * | code | meaning |
 * |---|---|
 * | `io` | reading or writing failed (e.g. the `.wasm` could not be fetched or read) |
 * | `parse` | a mesh or `.lattice.json` could not be parsed (the message names the format and where) |
 * | `unsupported_format` | the bytes (or the export format name) match no supported format |
 * | `invalid_mesh` | inconsistent mesh data (index out of range, no vertices, ...) |
 * | `limit_exceeded` | an input is larger than a documented limit (names the quantity, its value and the limit: e.g. more than 64 drags and pins) |
 * | `not_closed` | volume preservation asked for a mesh that is not closed and consistently oriented (the message counts the bad edges; use `preserve: 'none'`) |
 * | `invalid_lattice` | a lattice description is invalid (names the field, e.g. `dims[1]`) |
 * | `invalid_argument` | an argument is invalid (names it, e.g. `positions`, `options.dims`) |
 * | `degenerate` | the volume correction has no unique solution (e.g. all nodes fixed, dependent drags) |
 * | `gpu_unavailable` | `backend: 'webgpu'` was asked for and no WebGPU adapter/device is available |
 * | `gpu_limit` | the mesh or lattice exceeds the adapter's limits |
 * | `device_lost` | the WebGPU device was lost (with `backend: 'auto'`/`'webgpu'`, `update()` falls back to the CPU instead of throwing this) |
 * | `gpu_inaccurate` | a WebGPU frame failed its own check (volume or drag, measured in f64 from its positions, past the f32 bound) and was refused; with `backend: 'auto'`, `update()` redoes it on the CPU instead of throwing this |
 * | `busy` | a structural change (`configure`, `load`) was attempted while an `update()` is in flight |
 * | `internal` | a bug in isovol (a Rust panic: the wasm instance is unusable afterwards) |
 * | `disposed` | the `Deformer` was disposed |
 * | `threads_unavailable` | `init({ threads: n })` with `n ≥ 2` where the threaded build cannot run (not cross-origin isolated, no Web Workers, or its workers failed to start) |
 */
export const ERROR_CODES = [
  'io',
  'parse',
  'unsupported_format',
  'invalid_mesh',
  'limit_exceeded',
  'not_closed',
  'invalid_lattice',
  'invalid_argument',
  'degenerate',
  'gpu_unavailable',
  'gpu_limit',
  'device_lost',
  'gpu_inaccurate',
  'busy',
  'internal',
  'disposed',
  'threads_unavailable',
] as const;

/** Stable, machine-readable error codes (see {@link ERROR_CODES}). */
export type IsovolErrorCode = (typeof ERROR_CODES)[number];

const CODES: ReadonlySet<string> = new Set(ERROR_CODES);

/** The one error class of the package: `code` tells what went wrong, `message` names the cause. */
export class IsovolError extends Error {
  /** The stable code (see {@link IsovolErrorCode}). */
  readonly code: IsovolErrorCode;

  constructor(code: IsovolErrorCode, message: string, options?: { cause?: unknown }) {
    super(message, options);
    this.name = 'IsovolError';
    this.code = code;
  }
}

/** An `invalid_argument` error naming the argument (same wording as the Rust side). */
export function invalidArgument(name: string, message: string): IsovolError {
  return new IsovolError('invalid_argument', `invalid argument \`${name}\`: ${message}`);
}

/** Set once a Rust panic has aborted the wasm instance: every later call is refused. */
let aborted: string | undefined;

/** The message of the panic that aborted the wasm instance, if one did. */
export function abortedMessage(): string | undefined {
  return aborted;
}

/**
 * Turns anything thrown by the wasm side into an {@link IsovolError}: a Rust error (a JS `Error`
 * with a `code`) keeps its code and message; a `WebAssembly.RuntimeError` (a panic aborted the
 * instance) becomes `internal` with the panic's message from `lastPanic`.
 */
export function toIsovolError(e: unknown, lastPanic?: () => string | undefined): IsovolError {
  if (e instanceof IsovolError) return e;
  if (typeof WebAssembly !== 'undefined' && e instanceof WebAssembly.RuntimeError) {
    let panic: string | undefined;
    try {
      panic = lastPanic?.();
    } catch {
      panic = undefined;
    }
    aborted = panic ?? `isovol's WebAssembly instance aborted (${e.message}) without a panic message`;
    return new IsovolError('internal', aborted, { cause: e });
  }
  if (e instanceof Error) {
    const code = (e as Error & { code?: unknown }).code;
    if (typeof code === 'string' && CODES.has(code)) {
      return new IsovolError(code as IsovolErrorCode, e.message, { cause: e });
    }
    return new IsovolError('internal', `unexpected ${e.name}: ${e.message}`, { cause: e });
  }
  return new IsovolError('internal', `unexpected exception: ${String(e)}`, { cause: e });
}

/** Throws `internal` if a panic has aborted the wasm instance earlier. */
export function checkAborted(): void {
  if (aborted !== undefined) {
    throw new IsovolError(
      'internal',
      `isovol's WebAssembly instance was aborted by an earlier panic and cannot be used again ` +
        `(reload the page or process): ${aborted}`,
    );
  }
}

/**
 * Runs `f` on a binding's live wasm object: `disposed` once it is gone (`what` names the
 * class), refused after a panic aborted the instance, and wasm errors as `IsovolError`s
 * (`lastPanic`: the module's panic message, for `internal`).
 */
export function callLive<R, T>(raw: R | undefined, what: string, lastPanic: () => string | undefined, f: (raw: R) => T): T {
  checkAborted();
  if (raw === undefined) throw new IsovolError('disposed', `this ${what} was disposed`);
  try {
    return f(raw);
  } catch (e) {
    throw toIsovolError(e, lastPanic);
  }
}
