//! The volume pipeline as WebGPU compute shaders, through `wgpu` (Vulkan, Metal, DX12 natively;
//! WebGPU in the browser). Same answers as [`crate::corrector`] within f32.
//!
//! - [`GpuDeformer`] owns the device buffers of one mesh and lattice; [`GpuDeformer::solve`]
//!   runs a frame and reads the result back, [`GpuDeformer::submit`] runs one without reading.
//!   A read-back frame whose volume (measured in f64 from its positions) misses the reference
//!   by more than [`GPU_VOLUME_TOLERANCE`], or whose drag misses by more than
//!   [`GPU_DRAG_TOLERANCE`], is refused with [`crate::Error::GpuInaccurate`]; the CPU corrector
//!   gives the exact answer for it.
//! - [`request_device`] finds an adapter and opens a device with timestamp queries where the
//!   adapter has them; callers with their own device pass it in instead.
//! - Kernels live in `src/gpu/shaders/`, one file per kernel; [`kernels::KERNELS`] declares each one's
//!   bindings, from which layouts, pipelines and bind groups are built.

mod buffers;
mod checks;
mod deformer;
pub mod kernels;
pub mod layout;
mod readback;
mod report;
mod setup;
pub mod shaders;

pub use checks::{GPU_DRAG_TOLERANCE, GPU_VOLUME_TOLERANCE};
pub use deformer::{GpuDeformer, GpuFault};
pub use report::{GpuFrameCheck, GpuOutputs, GpuReport, GpuSolution};

use crate::{Error, Result};

/// An opened device: the adapter's description, device and queue.
pub struct GpuContext {
    /// Adapter name, backend and type, for reports.
    pub adapter: wgpu::AdapterInfo,
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
}

/// Opens the default adapter (high performance preferred) with its full limits, and timestamp
/// queries where supported. Fails with [`Error::GpuUnavailable`] where there is no adapter.
pub async fn request_device() -> Result<GpuContext> {
    let instance =
        wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    let adapter = instance
        .request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            force_fallback_adapter: false,
            compatible_surface: None,
            apply_limit_buckets: false,
        })
        .await
        .map_err(|e| Error::GpuUnavailable(format!("no GPU adapter: {e}")))?;
    let info = adapter.get_info();
    let features = adapter.features() & wgpu::Features::TIMESTAMP_QUERY;
    let (device, queue) = adapter
        .request_device(&wgpu::DeviceDescriptor {
            label: Some("isovol"),
            required_features: features,
            required_limits: adapter.limits(),
            ..Default::default()
        })
        .await
        .map_err(|e| Error::GpuUnavailable(format!("{} refused a device: {e}", info.name)))?;
    Ok(GpuContext {
        adapter: info,
        device,
        queue,
    })
}
