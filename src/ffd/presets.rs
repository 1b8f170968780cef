//! Deformation presets: space maps applied to the lattice's current control points, defined in
//! the box's local frame about its centre. Each takes the box axis it acts along; `s` below is a
//! point's lattice parameter along that axis (0 at the box's low face, 1 at the high face).

use glam::DVec3;
use serde::{Deserialize, Serialize};

use super::Lattice;
use crate::{Axis, Error, Result};

/// A preset by name (`twist`, `bend`, `taper`, `squash` in files and the bindings).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Preset {
    /// [`twist`]: the amount is in degrees.
    Twist,
    /// [`bend`]: the amount is in degrees.
    Bend,
    /// [`taper`]: the amount is a scale factor.
    Taper,
    /// [`squash`]: the amount is a scale factor.
    Squash,
}

impl Preset {
    /// Every preset.
    pub const ALL: [Preset; 4] = [Preset::Twist, Preset::Bend, Preset::Taper, Preset::Squash];

    /// The preset's name.
    pub fn name(self) -> &'static str {
        match self {
            Preset::Twist => "twist",
            Preset::Bend => "bend",
            Preset::Taper => "taper",
            Preset::Squash => "squash",
        }
    }

    /// The preset called `name`; the error names the argument `preset`.
    pub fn from_name(name: &str) -> Result<Preset> {
        Preset::ALL
            .into_iter()
            .find(|p| p.name() == name)
            .ok_or_else(|| {
                Error::arg(
                    "preset",
                    format!("`{name}`: use twist, bend, taper or squash"),
                )
            })
    }

    /// Applies the preset to `lattice` along `axis`.
    pub fn apply(self, lattice: &mut Lattice, axis: Axis, amount: f64) {
        match self {
            Preset::Twist => twist(lattice, axis, amount),
            Preset::Bend => bend(lattice, axis, amount),
            Preset::Taper => taper(lattice, axis, amount),
            Preset::Squash => squash(lattice, axis, amount),
        }
    }
}

/// The two axes perpendicular to `axis`, in cyclic order (`x → (y, z)`, `y → (z, x)`, ...).
fn perpendicular(axis: Axis) -> (usize, usize) {
    let a = axis.index();
    ((a + 1) % 3, (a + 2) % 3)
}

/// Applies `map(local point relative to the box centre, s)` to every control point.
fn apply(lattice: &mut Lattice, axis: Axis, map: impl Fn(DVec3, f64) -> DVec3) {
    let frame = *lattice.frame();
    let center = frame.to_local(frame.center());
    let a = axis.index();
    for p in lattice.points_mut() {
        let q = frame.to_local(*p);
        let s = q[a] / frame.size[a];
        *p = frame.from_local(center + map(q - center, s));
    }
}

/// Twist about the box's central line along `axis`: a point at parameter `s` turns by
/// `degrees · (s - 1/2)` (counter-clockwise looking down the axis), so the box centre stays put
/// and the two end faces turn by ±degrees/2.
pub fn twist(lattice: &mut Lattice, axis: Axis, degrees: f64) {
    let (b, c) = perpendicular(axis);
    let total = degrees.to_radians();
    apply(lattice, axis, |q, s| {
        let (sin, cos) = (total * (s - 0.5)).sin_cos();
        let mut r = q;
        r[b] = q[b] * cos - q[c] * sin;
        r[c] = q[b] * sin + q[c] * cos;
        r
    });
}

/// Bend the box's length along `axis` into a circular arc of `degrees` in total, curving toward
/// the next axis (`x` bends toward `y`, `y` toward `z`, `z` toward `x`); the centre of the box
/// stays fixed and the central line keeps its length.
pub fn bend(lattice: &mut Lattice, axis: Axis, degrees: f64) {
    let theta = degrees.to_radians();
    if theta.abs() < 1e-12 {
        return;
    }
    let (b, _) = perpendicular(axis);
    let a = axis.index();
    let length = lattice.frame().size[a];
    let radius = length / theta;
    apply(lattice, axis, |q, _| {
        let phi = q[a] / radius;
        let (sin, cos) = phi.sin_cos();
        let mut r = q;
        r[a] = (radius - q[b]) * sin;
        r[b] = radius - (radius - q[b]) * cos;
        r
    });
}

/// Taper: scale the cross-section perpendicular to `axis` by `1 + (factor - 1) · s`, from 1 at
/// the low face to `factor` at the high face.
pub fn taper(lattice: &mut Lattice, axis: Axis, factor: f64) {
    let (b, c) = perpendicular(axis);
    apply(lattice, axis, |q, s| {
        let k = 1.0 + (factor - 1.0) * s;
        let mut r = q;
        r[b] *= k;
        r[c] *= k;
        r
    });
}

/// Squash (`factor < 1`) or stretch (`factor > 1`) along `axis` about the box centre, leaving
/// the other axes alone — so the plain FFD changes the volume by `factor`, and the volume
/// correction has something to restore.
pub fn squash(lattice: &mut Lattice, axis: Axis, factor: f64) {
    let a = axis.index();
    apply(lattice, axis, |q, _| {
        let mut r = q;
        r[a] *= factor;
        r
    });
}
