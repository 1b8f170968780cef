//! The benchmarks behind `isovol bench`, `isovol bench --backend gpu`, `isovol bench-io`, `isovol bench-bake` and
//! `isovol surface bench`, and [`baseline`]: the paper's own scheme (its N×F CSR matrix, with
//! the figures its tests check) that `isovol bench` times the corrector against. The `isovol`
//! CLI (`isovol-cli`) parses their arguments and calls them; nothing here is part of the
//! library's API.
//!
//! Native only: the benches read files, start child processes and thread pools.

pub mod bake;
pub mod baseline;
pub mod common;
pub mod gpu;
pub mod io;
pub mod mesh;
pub mod surface;

/// Where the volume pipeline runs (`--backend` of `isovol bench` and `isovol deform`).
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Backend {
    /// The f64 CPU corrector.
    Cpu,
    /// The wgpu compute pipeline (Vulkan/Metal/DX12 natively), f32.
    Gpu,
}
