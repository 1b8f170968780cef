//! What a solve reports: volumes, residuals, the passes, and stage times. [`StageTimes`] is
//! the one per-stage breakdown every backend fills (the CPU from its clock, the GPU from
//! timestamp queries), so tables and the bindings read both the same way.

use serde::Serialize;

use crate::Axis;
use crate::ffd::Lattice;
use glam::DVec3;

/// One correction pass.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PassReport {
    /// The axis the offsets moved along.
    pub axis: Axis,
    /// Whether this pass carried the volume constraint (otherwise drags only).
    pub volume: bool,
    /// Volume before the pass.
    pub volume_before: f64,
    /// Volume change the pass was asked for.
    pub target_change: f64,
    /// `Σ α²/ω` over the nodes (the volume row's squared weighted norm).
    pub sum_alpha2: f64,
    /// Euclidean norm of the offsets `δ`.
    pub offset_norm: f64,
    /// Lagrange multipliers, volume row first.
    pub multipliers: Vec<f64>,
    /// The pass's offset per node, along `axis` (not serialized).
    #[serde(skip)]
    pub offsets: Vec<f64>,
}

/// Milliseconds per stage of one pass.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct PassTimes {
    /// Face terms and vertex gradient `g` (plus the volume measurement).
    pub gradient_ms: f64,
    /// `α = Bᵀ g / 6`.
    pub alpha_ms: f64,
    /// Gram system and offsets.
    pub solve_ms: f64,
    /// Vertex update `x_a += B δ`.
    pub update_ms: f64,
}

/// Milliseconds per stage of a solve.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Timings {
    /// Plain FFD of all vertices.
    pub ffd_ms: f64,
    /// Each correction pass.
    pub passes: Vec<PassTimes>,
    /// Independent measurement of the final volume.
    pub measure_ms: f64,
    /// World-space output positions and lattice.
    pub output_ms: f64,
    /// Everything.
    pub total_ms: f64,
}

/// What a solve did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Report {
    /// Volume of the rest mesh.
    pub rest_volume: f64,
    /// Volume the correction aimed for.
    pub reference_volume: f64,
    /// Volume after the plain (uncorrected) FFD.
    pub plain_volume: f64,
    /// Volume after correction (measured independently, face by face).
    pub corrected_volume: f64,
    /// `|corrected - reference| / |reference|`.
    pub relative_error: f64,
    /// Largest distance between a drag's surface point and its target, after correction.
    pub constraint_residual: f64,
    /// Vertices inside the lattice box (the deformed ones).
    pub inside_vertices: usize,
    /// The passes, in order.
    pub passes: Vec<PassReport>,
    /// Stage times.
    pub times: Timings,
}

/// The result of [`Deformer::solve`](super::Deformer::solve).
#[derive(Debug, Clone)]
pub struct Solution {
    /// Deformed vertex positions (world space), in the mesh's vertex order.
    pub positions: Vec<DVec3>,
    /// The corrected lattice: the input lattice plus the offsets.
    pub lattice: Lattice,
    /// Volumes, residuals, timings.
    pub report: Report,
}

/// Milliseconds per stage of one frame, the same stages on every backend. Correction stages are
/// summed over the passes.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
#[non_exhaustive]
pub struct StageTimes {
    /// Plain FFD of every vertex.
    pub ffd_ms: f64,
    /// Face terms and vertex gradients `g` (with the per-pass volume measurement).
    pub gradient_ms: f64,
    /// `α = Bᵀ g / 6` (on the GPU: per-chunk partials and their reduction).
    pub alpha_ms: f64,
    /// Gram systems and offsets.
    pub solve_ms: f64,
    /// Vertex updates `x_a += B δ`.
    pub update_ms: f64,
    /// Independent measurement of the final volume.
    pub measure_ms: f64,
    /// World-space output (positions, normals on the GPU, the corrected lattice).
    pub output_ms: f64,
    /// The fold check of the corrected deformation (Jacobian determinant ≤ 0).
    pub folds_ms: f64,
}

impl StageTimes {
    /// The stages' names, in pipeline order.
    pub const NAMES: [&'static str; 8] = [
        "ffd", "gradient", "alpha", "solve", "update", "measure", "output", "folds",
    ];

    /// `(name, ms)` per stage, in pipeline order.
    pub fn named(&self) -> [(&'static str, f64); 8] {
        let ms = [
            self.ffd_ms,
            self.gradient_ms,
            self.alpha_ms,
            self.solve_ms,
            self.update_ms,
            self.measure_ms,
            self.output_ms,
            self.folds_ms,
        ];
        std::array::from_fn(|i| (Self::NAMES[i], ms[i]))
    }

    /// Adds `ms` to the stage called `name` (one of [`StageTimes::NAMES`]); `false` if there is
    /// no such stage.
    pub fn add(&mut self, name: &str, ms: f64) -> bool {
        let slot = match name {
            "ffd" => &mut self.ffd_ms,
            "gradient" => &mut self.gradient_ms,
            "alpha" => &mut self.alpha_ms,
            "solve" => &mut self.solve_ms,
            "update" => &mut self.update_ms,
            "measure" => &mut self.measure_ms,
            "output" => &mut self.output_ms,
            "folds" => &mut self.folds_ms,
            _ => return false,
        };
        *slot += ms;
        true
    }

    /// The sum of the stages.
    pub fn total_ms(&self) -> f64 {
        self.named().iter().map(|(_, ms)| ms).sum()
    }
}

impl Timings {
    /// The per-stage breakdown, passes summed.
    pub fn stages(&self) -> StageTimes {
        let sum = |f: fn(&PassTimes) -> f64| self.passes.iter().map(f).sum::<f64>();
        StageTimes {
            ffd_ms: self.ffd_ms,
            gradient_ms: sum(|p| p.gradient_ms),
            alpha_ms: sum(|p| p.alpha_ms),
            solve_ms: sum(|p| p.solve_ms),
            update_ms: sum(|p| p.update_ms),
            measure_ms: self.measure_ms,
            output_ms: self.output_ms,
            folds_ms: 0.0,
        }
    }
}

/// `|volume − reference| / |reference|`, or the absolute error for a zero reference: how every
/// backend reports a frame's volume error.
pub(crate) fn relative_error(volume: f64, reference: f64) -> f64 {
    if reference != 0.0 {
        (volume - reference).abs() / reference.abs()
    } else {
        (volume - reference).abs()
    }
}
