/**
 * Loading the WebAssembly: the two builds (single-threaded, threaded), `init()`, and the
 * instantiated glue the rest of the package calls.
 *
 * @module
 */

import type * as Glue from './wasm/isovol.js';
import { IsovolError, invalidArgument, toIsovolError } from './errors.js';

/** Where the `.wasm` comes from: its bytes, or a URL (string or `URL`) to fetch (in Node: a `file:` URL or path to read). */
export type WasmSource = ArrayBuffer | ArrayBufferView | URL | string;

/** Options of {@link init}. */
export interface InitOptions {
  /** The single-threaded build's `.wasm`; default: `./wasm/isovol_bg.wasm` next to this module (fetched in browsers, read with `fs` in Node). */
  wasm?: WasmSource;
  /** The threaded build's `.wasm`; default: `./wasm-threads/isovol_bg.wasm` next to this module. */
  wasmThreads?: WasmSource;
  /** The surface editor's `.wasm` ({@link Surface} loads it on first use); default: `./surface-wasm/isovol_surface_bg.wasm` next to this module. */
  surfaceWasm?: WasmSource;
  /**
   * Threads for the CPU corrector (WebGPU frames are unaffected):
   * - `'auto'` (default): the threaded build on `navigator.hardwareConcurrency` threads where
   *   the page is cross-origin isolated (`crossOriginIsolated`, which `SharedArrayBuffer`
   *   needs), the single-threaded build otherwise and in Node; {@link threadsReason} says why;
   * - `1`: the single-threaded build;
   * - `n ≥ 2`: the threaded build on `n` threads (the calling thread and `n − 1` Web Workers),
   *   or the error `threads_unavailable` where it cannot run.
   *
   * Results are bit-identical for every thread count.
   */
  threads?: 'auto' | number;
}

// ---------------------------------------------------------------------------------------------
// Loading

let ready: Promise<void> | undefined;

/** The wasm-bindgen glue of either build (the threaded one adds `startThreads`). */
type GlueModule = typeof Glue;
/** @internal The mesh deformer class of the glue. */
export type WasmDeformer = Glue.WasmDeformer;
/** @internal A bake in progress. */
export type WasmBake = Glue.WasmBake;
type ThreadedGlue = GlueModule & { startThreads(workers: number): Promise<void> };

/** The instantiated build, once {@link init} has resolved. */
let glue: GlueModule | undefined;
let whyThreads = 'init() has not run yet';

/** @internal The instantiated glue (after {@link init} has resolved). */
export function wasm(): GlueModule {
  if (glue === undefined) throw new IsovolError('internal', 'isovol was used before init() resolved');
  return glue;
}

/** @internal The last Rust panic's message, if any (for `internal` errors). */
export const lastPanic = (): string | undefined => glue?.lastPanic();

/** @internal Whether this runs in Node. */
export function nodeLike(): boolean {
  const p = (globalThis as { process?: { versions?: { node?: string } } }).process;
  return typeof p?.versions?.node === 'string';
}

async function readFileNode(where: URL | string): Promise<Uint8Array> {
  const name = 'node:fs/promises';
  const fs = (await import(/* webpackIgnore: true */ /* @vite-ignore */ name)) as {
    readFile(path: URL | string): Promise<Uint8Array>;
  };
  return fs.readFile(where);
}

/** The threads {@link InitOptions.threads} asks for: a count, and whether it was explicit. */
function threadRequest(threads: unknown): { count: number; explicit: boolean; reason: string } {
  if (threads === undefined || threads === 'auto') {
    const g = globalThis as { crossOriginIsolated?: boolean; navigator?: { hardwareConcurrency?: number } };
    if (nodeLike()) return { count: 1, explicit: false, reason: 'Node runs the single-threaded build' };
    if (g.crossOriginIsolated !== true) {
      return {
        count: 1,
        explicit: false,
        reason: 'the page is not cross-origin isolated (COOP/COEP headers), so SharedArrayBuffer is unavailable',
      };
    }
    const cores = g.navigator?.hardwareConcurrency ?? 1;
    if (!(cores >= 2)) return { count: 1, explicit: false, reason: `navigator.hardwareConcurrency is ${cores}` };
    return { count: Math.min(Math.floor(cores), MAX_THREADS), explicit: false, reason: `${cores} cores` };
  }
  if (typeof threads !== 'number' || !Number.isInteger(threads) || threads < 1 || threads > MAX_THREADS) {
    throw invalidArgument('options.threads', `must be 'auto' or an integer from 1 to ${MAX_THREADS}, got ${String(threads)}`);
  }
  return { count: threads, explicit: true, reason: `init({ threads: ${threads} })` };
}

/** The most threads {@link init} starts (each Web Worker holds a stack and an instance). */
const MAX_THREADS = 64;

/** @internal Node reads file: URLs and plain paths itself (its fetch cannot). */
export async function resolveSource(source: unknown): Promise<unknown> {
  if (nodeLike() && (source instanceof URL || typeof source === 'string')) {
    const url = typeof source === 'string' ? safeUrl(source) : source;
    if (url === undefined || url.protocol === 'file:') return readFileNode(url ?? (source as string));
  }
  return source;
}

async function loadSingle(options: InitOptions): Promise<GlueModule> {
  const source = await resolveSource(options.wasm ?? new URL('./wasm/isovol_bg.wasm', import.meta.url));
  const module = await import('./wasm/isovol.js');
  try {
    await module.default({ module_or_path: source as never });
  } catch (e) {
    throw new IsovolError('io', `could not load isovol's WebAssembly: ${(e as Error)?.message ?? e}`, {
      cause: e,
    });
  }
  return module;
}

async function loadThreaded(options: InitOptions, threads: number): Promise<GlueModule> {
  const g = globalThis as { crossOriginIsolated?: boolean; Worker?: unknown };
  if (nodeLike() || typeof g.Worker !== 'function') throw new Error('Web Workers are unavailable here');
  if (g.crossOriginIsolated !== true) {
    throw new Error('the page is not cross-origin isolated (it needs the COOP/COEP headers), so SharedArrayBuffer is unavailable');
  }
  const source = options.wasmThreads ?? new URL('./wasm-threads/isovol_bg.wasm', import.meta.url);
  // The same exports as the single-threaded glue (its types are not generated separately).
  const module = (await import('./wasm-threads/isovol.js')) as unknown as ThreadedGlue;
  await module.default({ module_or_path: source as never });
  module.installPanicHook();
  await module.startThreads(threads - 1);
  return module;
}

/** @internal Where `Surface` loads its module from (set by `init({ surfaceWasm })`). */
export let surfaceWasmSource: WasmSource | undefined;

async function load(options: InitOptions): Promise<void> {
  if (options === null || typeof options !== 'object' || Array.isArray(options)) throw invalidArgument('options', 'must be an object');
  surfaceWasmSource = options.surfaceWasm;
  const request = threadRequest(options.threads);
  if (request.count > 1) {
    try {
      glue = await loadThreaded(options, request.count);
      whyThreads = `threaded build on ${request.count} threads (${request.reason})`;
    } catch (e) {
      if (request.explicit) {
        throw new IsovolError('threads_unavailable', `${request.count} threads were asked for, but the threaded build cannot run here: ${(e as Error)?.message ?? e}`, { cause: e });
      }
      whyThreads = `single-threaded build: the threaded build failed to start (${(e as Error)?.message ?? e})`;
    }
  } else {
    whyThreads = `single-threaded build: ${request.reason}`;
  }
  glue ??= await loadSingle(options);
  glue.installPanicHook();
}

/**
 * Threads the CPU corrector runs on: 1 for the single-threaded build, the calling thread plus
 * the Web Workers for the threaded one ({@link InitOptions.threads}). 1 before {@link init}.
 */
export function threads(): number {
  return glue?.cpuThreads() ?? 1;
}

/** Why {@link threads} is what it is (which build runs, and why). */
export function threadsReason(): string {
  return whyThreads;
}

function safeUrl(s: string): URL | undefined {
  try {
    return new URL(s);
  } catch {
    return undefined;
  }
}

/**
 * Loads and instantiates the WebAssembly module (once; later calls return the same promise,
 * whatever their options) and installs the panic hook. Two builds ship: the single-threaded one
 * (`wasm/`) and a threaded one (`wasm-threads/`, Web Workers sharing the module's memory),
 * chosen by {@link InitOptions.threads}; only the chosen one is downloaded. In browsers and
 * bundlers the `.wasm` next to this module is fetched (`new URL('./wasm/isovol_bg.wasm',
 * import.meta.url)`), in Node it is read with `fs`; pass `{ wasm }` / `{ wasmThreads }` (bytes
 * or a URL) to load them from elsewhere. {@link Deformer.create} calls it for you.
 */
export function init(options: InitOptions = {}): Promise<void> {
  if (ready === undefined) {
    ready = load(options).catch((e: unknown) => {
      ready = undefined;
      throw toIsovolError(e);
    });
  }
  return ready;
}

/**
 * Whether WebGPU is usable here: `navigator.gpu` exists and `requestAdapter()` returns an
 * adapter (a function, not a getter, because that check is asynchronous). Needs no `init()`.
 */
export async function gpuSupported(): Promise<boolean> {
  const gpu = (globalThis as { navigator?: { gpu?: { requestAdapter(): Promise<unknown> } } }).navigator
    ?.gpu;
  if (gpu === undefined || gpu === null) return false;
  try {
    return (await gpu.requestAdapter()) != null;
  } catch {
    return false;
  }
}

