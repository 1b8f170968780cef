//! The state an edit is measured against, and the measuring: the target's and the pins'
//! positions before and after, the points that moved, and (level edits) the detail change.

use glam::DVec3;

use super::{EditOutcome, EditTarget, Editor, PatchScale, SurfacePoint};
use crate::Result;
use crate::surface::{Multiresolution, Scale, Surface};

/// The state an edit is measured against (by [`measured_edit`](super::measured_edit) and the surface session): where
/// the target and the pins are before the edit, and (level edits) the detail coefficients.
pub(crate) struct EditProbe {
    target: EditTarget,
    pins: Vec<SurfacePoint>,
    level: Option<usize>,
    /// Control-point targets: the coarse numbering is the fine one (no patch coarsened).
    fine_numbering: bool,
    /// Level edits of a control point: a polyhedron vertex `(patch, k)` holding it.
    vertex: Option<(usize, usize)>,
    mr_before: Option<Multiresolution>,
    position_before: Option<DVec3>,
    pins_before: Vec<DVec3>,
}

/// What [`EditProbe::measure`] measured on the edited surface.
pub(crate) struct EditMeasures {
    pub position_before: Option<DVec3>,
    pub position_after: Option<DVec3>,
    pub target_position: Option<DVec3>,
    pub reach_error: f64,
    pub pin_error: f64,
    pub moved_points: usize,
    pub max_detail_change: Option<f64>,
}

impl EditProbe {
    pub(crate) fn new(
        editor: &Editor,
        surface: &Surface,
        target: EditTarget,
        pins: &[SurfacePoint],
    ) -> Result<EditProbe> {
        let level = match editor.scale {
            Scale::Level(e) => Some(e),
            _ => None,
        };
        let vertex = match target {
            EditTarget::ControlPoint { index } => (0..surface.patches().len()).find_map(|q| {
                let k = editor.coarse_indices(q).iter().position(|&g| g == index)?;
                Some((q, k))
            }),
            EditTarget::SurfacePoint { .. } => None,
        };
        let mut probe = EditProbe {
            target,
            pins: pins.to_vec(),
            level,
            fine_numbering: !editor.patches.iter().any(PatchScale::coarsened),
            vertex,
            mr_before: level
                .map(|e| Multiresolution::decompose(surface, e))
                .transpose()?,
            position_before: None,
            pins_before: Vec::new(),
        };
        probe.position_before = probe.position(surface, probe.mr_before.as_ref());
        probe.pins_before = probe.pins_at(surface)?;
        Ok(probe)
    }

    /// Where the target is: the surface point, the fine control point, or (level edits) the
    /// polyhedron vertex; `None` for a two-scale control point, which has no position.
    fn position(&self, s: &Surface, mr: Option<&Multiresolution>) -> Option<DVec3> {
        match self.target {
            EditTarget::SurfacePoint { patch, u, v } => s.eval(patch, u, v).ok(),
            EditTarget::ControlPoint { index } if self.fine_numbering => {
                s.points().get(index as usize).copied()
            }
            EditTarget::ControlPoint { .. } => {
                let (q, k) = self.vertex?;
                Some(mr?.patch(q).coarse()[k])
            }
        }
    }

    fn pins_at(&self, s: &Surface) -> Result<Vec<DVec3>> {
        self.pins
            .iter()
            .map(|p| s.eval(p.patch, p.u, p.v))
            .collect()
    }

    /// Measures `surface` after an edit of `displacement` (`before`: its control points before,
    /// `fixed`: the displaced control point, if the target is one).
    pub(crate) fn measure(
        &self,
        surface: &Surface,
        before: &[DVec3],
        outcome: &EditOutcome,
        fixed: Option<u32>,
        displacement: DVec3,
    ) -> Result<EditMeasures> {
        let mr_after = self
            .level
            .map(|e| Multiresolution::decompose(surface, e))
            .transpose()?;
        let position_after = self.position(surface, mr_after.as_ref());
        let target_position = self.position_before.map(|p| p + displacement);
        let reach_error = match (position_after, target_position) {
            (Some(a), Some(b)) => a.distance(b),
            _ => outcome
                .coarse_displacement
                .iter()
                .find(|(g, _)| Some(*g) == fixed)
                .map_or(0.0, |(_, d)| d.distance(displacement)),
        };
        let pin_error = self
            .pins_before
            .iter()
            .zip(self.pins_at(surface)?)
            .map(|(a, b)| a.distance(b))
            .fold(0.0, f64::max);
        Ok(EditMeasures {
            position_before: self.position_before,
            position_after,
            target_position,
            reach_error,
            pin_error,
            moved_points: before
                .iter()
                .zip(surface.points())
                .filter(|(a, b)| a != b)
                .count(),
            max_detail_change: match (&self.mr_before, &mr_after) {
                (Some(a), Some(b)) => Some(a.max_detail_difference(b)),
                _ => None,
            },
        })
    }
}
