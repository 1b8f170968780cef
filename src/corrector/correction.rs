//! What a solve corrects: the volume axes and scope, the drags, the weights.

use super::constraint::PointConstraint;
use super::weights::NodeWeights;
use crate::{Axis, Error, Result};

/// Most drag constraints one solve takes. Each is a dense row over the lattice nodes and a row
/// of the Gram system, so the limit bounds both: on the largest (64³) lattice, 64 drags are
/// 128 MiB of rows and ~10⁹ flops per pass for the Gram matrix. (The GPU pipeline takes 8.)
pub const MAX_CONSTRAINTS: usize = 64;

/// What to correct and how.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Correction {
    /// Axes of the volume-correcting passes, in order (`[]` turns volume preservation off).
    ///
    /// # Default value
    /// `[U, V, W]` (x, then y, then z).
    pub axes: Vec<Axis>,
    /// The volume to keep.
    ///
    /// # Default value
    /// `None`: the rest mesh's volume.
    pub reference_volume: Option<f64>,
    /// Per-node weights of the least-squares cost.
    ///
    /// # Default value
    /// `None`: all weights 1.
    pub weights: Option<NodeWeights>,
    /// Drag constraints: surface points that must reach targets exactly.
    ///
    /// # Default value
    /// none.
    pub constraints: Vec<PointConstraint>,
    /// Whose volume is kept when the mesh has several objects (vertex-connected components).
    ///
    /// # Default value
    /// [`VolumeScope::Total`].
    pub volume: VolumeScope,
}

/// Whose volume a correction keeps when the mesh has several objects.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum VolumeScope {
    /// The total enclosed volume (the paper's one constraint per pass): one object may shrink
    /// while another swells. What every backend runs.
    #[default]
    Total,
    /// Every object (vertex-connected component) keeps its own volume: one constraint per
    /// object per pass, solved with the drags (CPU only; the same as `Total` for one object).
    /// A given reference volume scales every object's target by `reference / rest`.
    Each,
}

impl VolumeScope {
    /// `each` or `total` (any case), naming `field` in the error.
    pub fn parse(text: &str, field: &str) -> Result<VolumeScope> {
        match text.trim().to_ascii_lowercase().as_str() {
            "each" => Ok(VolumeScope::Each),
            "total" => Ok(VolumeScope::Total),
            _ => Err(Error::arg(field, format!("`{text}` is not each or total"))),
        }
    }
}

impl Default for Correction {
    fn default() -> Self {
        Correction {
            axes: Axis::ALL.to_vec(),
            reference_volume: None,
            weights: None,
            constraints: Vec::new(),
            volume: VolumeScope::Total,
        }
    }
}

impl Correction {
    /// The default correction (x, y, z passes, rest volume).
    pub fn new() -> Self {
        Self::default()
    }

    /// Sets the axes from a string like `xyz`, `xy`, `z`, `zx` or `none`.
    pub fn with_axes(mut self, axes: &str) -> Result<Self> {
        self.axes = parse_axes(axes)?;
        Ok(self)
    }
}

/// Parses an axis list: any order of distinct `x`, `y`, `z` (or `u`, `v`, `w`); `none` or an
/// empty string for no volume preservation.
pub fn parse_axes(text: &str) -> Result<Vec<Axis>> {
    let t = text.trim();
    if t.is_empty() || t.eq_ignore_ascii_case("none") {
        return Ok(Vec::new());
    }
    let mut axes = Vec::new();
    for c in t.chars() {
        let axis = Axis::from_char(c).ok_or_else(|| {
            Error::arg(
                "preserve",
                format!("`{c}` in `{t}` is not an axis (use x, y, z or none)"),
            )
        })?;
        if axes.contains(&axis) {
            return Err(Error::arg(
                "preserve",
                format!("axis {axis} appears twice in `{t}`"),
            ));
        }
        axes.push(axis);
    }
    Ok(axes)
}
