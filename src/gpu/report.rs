//! What the GPU pipeline hands back: the report of a read-back frame, the check of one that
//! stayed on the device, the solution, and the output buffers for drawing.

use glam::DVec3;

use crate::corrector::StageTimes;
use crate::ffd::Lattice;

/// What a GPU solve did.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[non_exhaustive]
pub struct GpuReport {
    /// Volume of the rest mesh (f64, from set-up).
    pub rest_volume: f64,
    /// Volume the correction aimed for.
    pub reference_volume: f64,
    /// Volume after the plain FFD (before any correction pass, drag-only ones included), as
    /// the GPU measured it (f32).
    pub plain_volume: f64,
    /// Volume after correction as the GPU measured it (f32).
    pub gpu_volume: f64,
    /// Volume of the read-back positions, measured on the CPU in f64.
    pub corrected_volume: f64,
    /// `|corrected - reference| / |reference|` (f64 measurement).
    pub relative_error: f64,
    /// Largest distance between a drag's surface point and its target (f64 measurement).
    pub constraint_residual: f64,
    /// `Σ α²/ω` of each volume pass (f32).
    pub sum_alpha2: Vec<f64>,
    /// Vertices where the corrected deformation folds (Jacobian determinant ≤ 0, f32).
    pub folds: u32,
    /// GPU time per stage, summed over the frame's kernels, from timestamp queries (`None`
    /// where the adapter has none). The f64 check of the read-back positions is not a GPU
    /// stage and is not counted.
    pub stages: Option<StageTimes>,
}

/// The frame's outputs on the GPU, for drawing with no read-back: world space, the mesh's own
/// vertex order, three `f32` per vertex (a `float32x3` attribute, 12-byte stride). Written by
/// every frame; before the first they hold the rest mesh.
#[derive(Debug, Clone, Copy)]
#[non_exhaustive]
pub struct GpuOutputs<'a> {
    /// The device the buffers live on (draw with it).
    pub device: &'a wgpu::Device,
    /// Positions. Usage `STORAGE | VERTEX | COPY_SRC`.
    pub positions: &'a wgpu::Buffer,
    /// Unit normals. Usage `STORAGE | VERTEX | COPY_SRC`.
    pub normals: &'a wgpu::Buffer,
    /// The mesh's triangles, a `u32` triangle list. Usage `INDEX | STORAGE | COPY_SRC`.
    pub indices: &'a wgpu::Buffer,
    /// The fold check: the Jacobian determinant of the corrected deformation per vertex, one
    /// `f32` each (≤ 0: the lattice folds there). Usage `STORAGE | VERTEX | COPY_SRC`.
    pub jacobians: &'a wgpu::Buffer,
    /// Vertices in `positions` and `normals`.
    pub vertex_count: u32,
    /// Entries of `indices` (three per triangle).
    pub index_count: u32,
}

/// What [`GpuDeformer::solve_on_gpu`](super::GpuDeformer::solve_on_gpu) measured without reading positions back: the GPU's own
/// f32 volumes.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[non_exhaustive]
pub struct GpuFrameCheck {
    /// Volume of the rest mesh (f64, from set-up).
    pub rest_volume: f64,
    /// Volume the correction aimed for.
    pub reference_volume: f64,
    /// Volume after the plain FFD (f32, GPU).
    pub plain_volume: f64,
    /// Volume after correction (f32, GPU).
    pub gpu_volume: f64,
    /// `|gpu_volume − reference| / |reference|` (absolute for a zero reference).
    pub relative_error: f64,
    /// Vertices where the corrected deformation folds (Jacobian determinant ≤ 0, f32).
    pub folds: u32,
}

/// The result of [`GpuDeformer::solve`](super::GpuDeformer::solve).
#[derive(Debug, Clone)]
pub struct GpuSolution {
    /// Deformed vertex positions (world, original vertex order).
    pub positions: Vec<DVec3>,
    /// Unit vertex normals computed on the GPU (world, original vertex order).
    pub normals: Vec<DVec3>,
    /// The corrected lattice.
    pub lattice: Lattice,
    /// Volumes, residuals, GPU stage times.
    pub report: GpuReport,
}
