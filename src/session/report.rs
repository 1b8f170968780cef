//! What a finished frame measured.

use serde::{Serialize, Serializer};

use super::Backend;
use crate::corrector::StageTimes;
use crate::time::now_ms;

/// What the last frame measured: volumes, the drags' residual, and times. With `exact` the
/// volumes are f64 measurements of the output positions (every CPU frame, and GPU frames read
/// back); without it (a frame kept on the GPU, [`Session::begin_frame_on_gpu`](super::Session::begin_frame_on_gpu)) they are the
/// GPU's own f32 reduction and the drags are not measured. JSON is camelCase; `stageMs` is
/// `[[stage, ms], ...]` (empty where a GPU has no timestamp queries).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
#[non_exhaustive]
pub struct FrameReport {
    /// The backend that computed the frame.
    pub backend: Backend,
    /// The volume kept.
    pub reference: f64,
    /// The rest mesh's volume.
    pub rest: f64,
    /// Volume after the plain FFD.
    #[serde(rename = "plainFfd")]
    pub plain_ffd: f64,
    /// Volume after the correction (see `exact`).
    pub corrected: f64,
    /// `|corrected − reference| / |reference|`.
    pub relative_error: f64,
    /// Largest distance of a drag or pin from its target (`None`: not measured, a frame kept
    /// on the GPU).
    pub constraint_residual: Option<f64>,
    /// Whether the volumes and the residual are f64 measurements of the output positions.
    pub exact: bool,
    /// Vertices where the corrected deformation folds (Jacobian determinant ≤ 0): counted by
    /// the GPU's fold-check kernel, or by the CPU's per-cell check ([`Session::folded_vertices`](super::Session::folded_vertices)
    /// lists them).
    pub folds: Option<u32>,
    /// Wall time from [`Session::begin_frame`](super::Session::begin_frame) to [`Session::finish_frame`](super::Session::finish_frame), ms.
    pub frame_ms: f64,
    /// Time per stage: the corrector's clock on the CPU, timestamp queries on the GPU.
    #[serde(rename = "stageMs", serialize_with = "stage_pairs")]
    pub stages: Option<StageTimes>,
}

impl FrameReport {
    /// A frame's report, its time counted from `started_ms` to now.
    pub(super) fn measured(
        backend: Backend,
        [rest, reference, plain_ffd, corrected]: [f64; 4],
        relative_error: f64,
        constraint_residual: Option<f64>,
        started_ms: f64,
        stages: Option<StageTimes>,
        folds: Option<u32>,
    ) -> FrameReport {
        FrameReport {
            backend,
            reference,
            rest,
            plain_ffd,
            corrected,
            relative_error,
            constraint_residual,
            exact: constraint_residual.is_some(),
            folds,
            frame_ms: now_ms() - started_ms,
            stages,
        }
    }
}

fn stage_pairs<S: Serializer>(
    stages: &Option<StageTimes>,
    s: S,
) -> std::result::Result<S::Ok, S::Error> {
    let pairs: Vec<(&str, f64)> = stages.map(|t| t.named().to_vec()).unwrap_or_default();
    pairs.serialize(s)
}
