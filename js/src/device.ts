/**
 * Lending an application's `GPUDevice` to the wasm pipeline. wgpu 30 cannot wrap a device it
 * did not request, so while the deformer is created `navigator.gpu.requestAdapter()` answers
 * with an adapter whose `requestDevice()` returns the application's device (its own features,
 * limits and adapter info), and is restored as soon as the deformer exists. Compute and
 * drawing then share one device, so `d.gpu`'s buffers bind in the application's pipelines.
 *
 * @module
 */

import { invalidArgument } from './errors.js';

interface DeviceLike {
  readonly features: unknown;
  readonly limits: unknown;
  readonly queue: unknown;
  readonly adapterInfo?: unknown;
  createBuffer(descriptor: unknown): unknown;
}

interface GpuLike {
  requestAdapter(options?: unknown): Promise<unknown>;
}

function isDevice(d: unknown): d is DeviceLike {
  return (
    d !== null &&
    typeof d === 'object' &&
    typeof (d as { createBuffer?: unknown }).createBuffer === 'function' &&
    typeof (d as { queue?: unknown }).queue === 'object' &&
    'features' in d &&
    'limits' in d
  );
}

/**
 * Makes `navigator.gpu.requestAdapter()` hand out `device` until the returned function is
 * called. Throws `invalid_argument` (`options.device`) for anything that is not a `GPUDevice`,
 * or where WebGPU is not exposed.
 */
export function lendDevice(device: unknown): () => void {
  if (!isDevice(device)) throw invalidArgument('options.device', 'must be a GPUDevice');
  const gpu = (globalThis as { navigator?: { gpu?: GpuLike } }).navigator?.gpu;
  if (gpu === undefined || gpu === null) throw invalidArgument('options.device', 'WebGPU is not exposed here (no navigator.gpu)');
  const own = Object.prototype.hasOwnProperty.call(gpu, 'requestAdapter');
  const previous = gpu.requestAdapter;
  const info = device.adapterInfo ?? { vendor: '', architecture: '', device: '', description: '' };
  const adapter = {
    features: device.features,
    limits: device.limits,
    info,
    isFallbackAdapter: false,
    requestDevice: async (): Promise<DeviceLike> => device,
    requestAdapterInfo: async (): Promise<unknown> => info,
  };
  gpu.requestAdapter = async (): Promise<unknown> => adapter;
  return () => {
    if (own) gpu.requestAdapter = previous;
    else delete (gpu as { requestAdapter?: unknown }).requestAdapter;
  };
}
