//! What an edit reports: per axis pass and per stage ([`Editor::edit`]'s outcome), and the
//! measured one-call edit ([`measured_edit`]): volumes before and after, how far the target and
//! the pins ended from where they were asked to be, what moved.

use glam::DVec3;
use serde::Serialize;

use super::probe::EditProbe;
use super::{EditTarget, Editor, SurfacePoint};
use crate::surface::volume::trilinear_volume;
use crate::surface::{Extent, Scale, Surface};
use crate::time::now_ms;
use crate::{Axis, Result};

/// One axis pass, for reports.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AxisPass {
    /// The axis whose coordinates this pass moved (`"x"`, `"y"`, `"z"` in JSON).
    #[serde(serialize_with = "axis_name")]
    pub axis: Axis,
    /// The target component was 0: nothing to do.
    pub skipped: bool,
    /// `Σ_F Θ̃²`.
    pub sum_theta2: f64,
    /// `Σ_F φ̃²` (surface-point targets).
    pub sum_phi2: f64,
    /// `Σ_F φ̃ Θ̃`.
    pub sum_phi_theta: f64,
    /// The paper's `α` (surface-point targets with the volume constraint).
    pub alpha: f64,
    /// Lagrange multiplier of the volume constraint.
    pub lambda: f64,
    /// Lagrange multiplier of the position constraint.
    pub mu: f64,
}

fn axis_name<S: serde::Serializer>(a: &Axis, s: S) -> std::result::Result<S::Ok, S::Error> {
    s.serialize_str(&a.to_string())
}

/// Milliseconds spent in each stage of [`Editor::edit`], summed over the passes.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct EditTimes {
    /// Fine gradients (eq. 13), knot removal (Appendix A) and the seam sums.
    pub gradient_ms: f64,
    /// The closed forms.
    pub solve_ms: f64,
    /// Knot insertion and the update of the fine control points.
    pub apply_ms: f64,
    /// The whole edit.
    pub total_ms: f64,
}

/// The result of [`Editor::edit`].
#[derive(Debug, Clone, PartialEq)]
pub struct EditOutcome {
    /// The x, y and z passes.
    pub passes: Vec<AxisPass>,
    /// The coarse displacement `δ̃` (or `δ^e`) of every moved coarse point: `(index, δ)`.
    pub coarse_displacement: Vec<(u32, DVec3)>,
    /// Stage times.
    pub times: EditTimes,
}

/// Options of [`measured_edit`].
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct EditOptions {
    /// The scale of the deformation.
    ///
    /// # Default value
    /// [`Scale::Fine`].
    pub scale: Scale,
    /// The free control points.
    ///
    /// # Default value
    /// [`Extent::All`].
    pub extent: Extent,
    /// Keep the enclosed volume (`false`: only the displacement constraint, minimal norm).
    ///
    /// # Default value
    /// `true`.
    pub preserve_volume: bool,
    /// Surface points held where they are ([`Editor::prepare_pinned`]).
    ///
    /// # Default value
    /// None.
    pub pins: Vec<SurfacePoint>,
}

impl Default for EditOptions {
    fn default() -> Self {
        EditOptions {
            scale: Scale::Fine,
            extent: Extent::All,
            preserve_volume: true,
            pins: Vec::new(),
        }
    }
}

/// `DVec3` as `[x, y, z]` in reports (glam's serde support is not enabled in this crate).
mod vec3 {
    use glam::DVec3;
    use serde::Serializer;

    pub fn serialize<S: Serializer>(v: &DVec3, s: S) -> Result<S::Ok, S::Error> {
        serde::Serialize::serialize(&v.to_array(), s)
    }

    pub mod option {
        use glam::DVec3;
        use serde::Serializer;

        pub fn serialize<S: Serializer>(v: &Option<DVec3>, s: S) -> Result<S::Ok, S::Error> {
            serde::Serialize::serialize(&v.map(|v| v.to_array()), s)
        }
    }
}

/// Everything [`measured_edit`] measured.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EditReport {
    /// The target.
    pub target: EditTarget,
    /// The requested displacement.
    #[serde(with = "vec3")]
    pub displacement: DVec3,
    /// Whether the volume was kept.
    pub preserve_volume: bool,
    /// Exact volume before the edit.
    pub volume_before: f64,
    /// Exact volume after the edit.
    pub volume_after: f64,
    /// `|after − before| / |before|`.
    pub relative_error: f64,
    /// The displaced point before: the surface point, the fine control point (fine scale) or
    /// the vertex of the coarse control polyhedron (multiresolution level); `None` for a
    /// two-scale control point, which has no position of its own.
    #[serde(with = "vec3::option")]
    pub position_before: Option<DVec3>,
    /// The same point after the edit.
    #[serde(with = "vec3::option")]
    pub position_after: Option<DVec3>,
    /// `position_before + displacement`.
    #[serde(with = "vec3::option")]
    pub target_position: Option<DVec3>,
    /// `|position_after − target_position|` (or, without positions, of the applied coarse
    /// displacement minus the requested one).
    pub reach_error: f64,
    /// The largest distance between a pin's position before and after the edit, evaluated on
    /// the surface (0 without pins).
    pub pin_error: f64,
    /// The pins held.
    pub pins: Vec<SurfacePoint>,
    /// `|F|`.
    pub free_points: usize,
    /// Fine control points that moved.
    pub moved_points: usize,
    /// Multiresolution level edits: the largest change of any detail coefficient (they should
    /// not change).
    pub max_detail_change: Option<f64>,
    /// The passes.
    pub passes: Vec<AxisPass>,
    /// Times of the set-up (step iii, [`Editor::new`]) and preparation (step iv) in ms.
    pub setup_ms: f64,
    /// Preparation time in ms.
    pub prepare_ms: f64,
    /// The interactive edit (step vi).
    pub edit: EditTimes,
    /// Time of the measurements in this report (volumes, positions) in ms.
    pub measure_ms: f64,
}

/// Sets up, prepares and runs one edit of `surface` and measures it: the one-call form of
/// [`Editor::new`], [`Editor::prepare`] and [`Editor::edit`].
pub fn measured_edit(
    surface: &mut Surface,
    target: EditTarget,
    displacement: DVec3,
    options: &EditOptions,
) -> Result<EditReport> {
    let t0 = now_ms();
    let mut editor = Editor::new(surface, &options.scale)?;
    let t1 = now_ms();
    let prepared = editor.prepare_pinned(surface, target, &options.extent, &options.pins)?;
    let t2 = now_ms();
    let m0 = now_ms();
    let thetas = editor.thetas.clone();
    let center = prepared.center;
    let volume_before = trilinear_volume(surface, &thetas, center);
    let probe = EditProbe::new(&editor, surface, target, &options.pins)?;
    let before = surface.points().to_vec();
    let m1 = now_ms();
    let outcome = editor.edit(surface, &prepared, displacement, options.preserve_volume)?;
    let m2 = now_ms();
    let volume_after = trilinear_volume(surface, &thetas, center);
    let m = probe.measure(surface, &before, &outcome, prepared.fixed, displacement)?;
    let m3 = now_ms();
    Ok(EditReport {
        target,
        displacement,
        preserve_volume: options.preserve_volume,
        volume_before,
        volume_after,
        relative_error: ((volume_after - volume_before) / volume_before).abs(),
        position_before: m.position_before,
        position_after: m.position_after,
        target_position: m.target_position,
        reach_error: m.reach_error,
        pin_error: m.pin_error,
        pins: options.pins.clone(),
        free_points: prepared.free.len(),
        moved_points: m.moved_points,
        max_detail_change: m.max_detail_change,
        passes: outcome.passes,
        setup_ms: t1 - t0,
        prepare_ms: t2 - t1,
        edit: outcome.times,
        measure_ms: (m1 - m0) + (m3 - m2),
    })
}
