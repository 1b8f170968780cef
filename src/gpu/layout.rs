//! `#[repr(C)]` mirrors of the WGSL structs in `src/gpu/shaders/common.wgsl` and `src/gpu/shaders/state.wgsl`,
//! field for field, with explicit padding to WGSL's 16-byte uniform alignment.

use bytemuck::{Pod, Zeroable};

/// Vertices per chunk of the α reduction, inputs per segment of `alpha_reduce`, and the
/// kernels' workgroup size (`WG` in WGSL).
pub const CHUNK: usize = 64;
/// Most drag constraints the GPU solve takes at once.
pub const MAX_DRAGS: usize = 8;
/// Most weights per axis on the GPU (`degree + 1`; the alpha kernel's workgroup memory).
pub const MAX_ORDER: usize = 8;

/// Per-dispatch parameters (`Params` in WGSL).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct Params {
    pub axis: u32,
    pub volume: u32,
    pub passes_left: u32,
    pub drags: u32,
    pub inside: u32,
    pub vertices: u32,
    pub faces: u32,
    pub nodes: u32,
    pub chunks: u32,
    pub ou: u32,
    pub ov: u32,
    pub ow: u32,
    pub nu: u32,
    pub nv: u32,
    pub slots: u32,
    pub mode: u32,
    pub first_volume: u32,
    pub pass_index: u32,
    /// Chunks of inside vertices (the first `alpha_chunks` of `chunks`): only they have α
    /// partials; the rest hold outside vertices, which count towards the volume only.
    pub alpha_chunks: u32,
    /// Index of the first volume partial in the partials buffer (`alpha_chunks * slots`).
    pub vol_base: u32,
    /// Testing hook ([`super::GpuFault`]): the update kernel adds `fault_offset` to this working
    /// vertex's pass coordinate; `u32::MAX` (no vertex) otherwise.
    pub fault_vertex: u32,
    pub fault_offset: f32,
    pub _pad0: u32,
    pub _pad1: u32,
}

/// Parameters of one level of the segmented multi-level reduction (`ReduceParams` in
/// `src/gpu/shaders/alpha_reduce.wgsl`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct ReduceParams {
    /// Segments (workgroups) in this level.
    pub segments: u32,
    /// 1 on the first level: inputs are read through the node → partials list.
    pub gather: u32,
    /// Where this level's first output goes.
    pub out_offset: u32,
    /// Factor applied to the outputs (1/6 on the last level, 1 otherwise).
    pub scale: f32,
}

/// The frame state kept on the GPU (`State` in WGSL).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct State {
    pub v_ref: f32,
    pub v_now: f32,
    pub v_plain: f32,
    pub v_final: f32,
    pub status: u32,
    pub status_row: u32,
    pub status_pass: u32,
    pub _pad: u32,
    pub lambda: [f32; 12],
    pub pass_volume: [f32; 8],
    pub sum_alpha2: [f32; 8],
}

/// The lattice frame for the world-space outputs (`World` in `src/gpu/shaders/world.wgsl`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct World {
    /// Columns of the local → world rotation (`w` unused).
    pub rotation: [[f32; 4]; 3],
    /// `det(axes)` = ±1.
    pub orientation: f32,
    pub _pad: [f32; 3],
}

const _: () = assert!(std::mem::size_of::<Params>() == 96);
const _: () = assert!(std::mem::size_of::<World>() == 64);
const _: () = assert!(std::mem::size_of::<ReduceParams>() == 16);
const _: () = assert!(std::mem::size_of::<State>() == 144);
