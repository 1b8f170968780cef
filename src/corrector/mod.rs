//! The closed-form volume corrector (paper sections 3–5), in `f64`.

mod constraint;
mod correction;
mod deformer;
mod folds;
mod gram;
mod objects;
mod pass;
mod report;
mod weights;

pub use constraint::{PointConstraint, SurfacePoint, closest_on_triangle};
pub use correction::{Correction, MAX_CONSTRAINTS, VolumeScope, parse_axes};
pub use deformer::Deformer;
#[cfg(feature = "gpu")]
pub(crate) use deformer::{SolveInputs, WorkingMesh};
pub use folds::FoldCheck;
#[cfg(feature = "gpu")]
pub(crate) use report::relative_error;
pub use report::{PassReport, PassTimes, Report, Solution, StageTimes, Timings};
pub use weights::NodeWeights;
