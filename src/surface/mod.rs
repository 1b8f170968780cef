//! Closed multi-patch B-spline surfaces and their detail-preserving, volume-preserving editing:
//! Sauvage, Hahmann, Bonneau, Elber, *Detail preserving deformation of B-spline surfaces with
//! volume constraint* (CAGD 25(8), 2008).
//!
//! - [`Patch`], [`Surface`]: tensor-product B-spline patches of any degree ≥ 1 on clamped,
//!   possibly non-uniform knots, sharing boundary control points through one global index
//!   (C0 joins by construction); evaluation, derivatives, [`Surface::tessellate`] to a closed
//!   [`TriMesh`](crate::TriMesh), the `.surface.json` format ([`json`]).
//! - [`Surface::volume`]: the exact volume as the paper's trilinear form (section 4.1) with θ
//!   tensors ([`crate::spline::Theta`]).
//! - [`Editor`]: the interactive edit (sections 4.2–4.5) at a [`Scale`] — the fine control
//!   points, a two-scale coarse knot sub-sequence (non-uniform, section 4.3) or a uniform
//!   multiresolution level (section 4.4) — within an [`Extent`], by the closed forms (15), (16),
//!   (21) and (22), one pass per axis, keeping the volume exactly.
//! - [`Multiresolution`]: the endpoint-interpolating B-spline wavelet decomposition of every
//!   patch (section 3.3), its coarse control polyhedron and detail coefficients.
//! - [`examples`]: the paper's unit cube and a vase of revolution with fine detail.

mod editor;
pub mod examples;
mod extent;
pub mod json;

mod multipatch;
mod multires;
mod patch;
mod scale;
mod session;
mod solve;
mod tessellate;
mod topology;
mod volume;

pub use editor::{
    AxisPass, EditOptions, EditOutcome, EditReport, EditTarget, EditTimes, Editor, MAX_PINS,
    PreparedTarget, SurfacePoint, measured_edit,
};
pub use extent::Extent;
pub use multipatch::{MAX_PATCHES, MAX_SURFACE_POINTS, Surface};
pub use multires::{LevelDetails, Multiresolution, PatchMultiresolution};
pub use patch::{Edge, MAX_PATCH_POINTS, MAX_PATCH_SIDE, Patch};
pub use scale::Scale;
pub use session::{ControlNet, SurfaceEdit, SurfaceEditReport, SurfaceSession};
pub use tessellate::{MAX_SAMPLES_PER_SPAN, Tessellation};
pub use topology::{Seam, SideKind, Topology};

#[cfg(test)]
mod tests;
