//! A closed surface made of B-spline patches that share boundary control points.

use glam::DVec3;

use super::{Patch, Topology};
use crate::{Error, Result};

/// Most control points a surface may have.
pub const MAX_SURFACE_POINTS: usize = 1 << 26;

/// Most patches a surface may have.
pub const MAX_PATCHES: usize = 1 << 16;

/// A multi-patch tensor-product B-spline surface: one shared array of control points and
/// patches that refer to it by index (paper section 3.1). Patches that list the same indices
/// along a side are joined C0 along it; see [`Topology`].
#[derive(Debug, Clone, PartialEq)]
pub struct Surface {
    points: Vec<DVec3>,
    patches: Vec<Patch>,
}

impl Surface {
    /// A surface from control points and patches. Every index must refer to a point and every
    /// point must be finite. (Closedness is checked where it matters: [`Surface::volume`] and
    /// editing.)
    pub fn new(points: Vec<DVec3>, patches: Vec<Patch>) -> Result<Surface> {
        if points.len() > MAX_SURFACE_POINTS {
            return Err(Error::arg(
                "points",
                format!(
                    "{} points exceed the limit of {MAX_SURFACE_POINTS}",
                    points.len()
                ),
            ));
        }
        if patches.is_empty() || patches.len() > MAX_PATCHES {
            return Err(Error::arg(
                "patches",
                format!(
                    "{} patches; a surface takes 1..={MAX_PATCHES}",
                    patches.len()
                ),
            ));
        }
        if let Some(i) = points.iter().position(|p| !p.is_finite()) {
            return Err(Error::arg(
                format!("points[{i}]"),
                format!("{:?} is not finite", points[i].to_array()),
            ));
        }
        for (q, patch) in patches.iter().enumerate() {
            if let Some(k) = patch
                .indices()
                .iter()
                .position(|&g| g as usize >= points.len())
            {
                return Err(Error::arg(
                    format!("patches[{q}].indices[{k}]"),
                    format!(
                        "index {} is out of range: the surface has {} points",
                        patch.indices()[k],
                        points.len()
                    ),
                ));
            }
        }
        Ok(Surface { points, patches })
    }

    /// The control points.
    pub fn points(&self) -> &[DVec3] {
        &self.points
    }

    /// The control points, for editing in place (indices stay as they are).
    pub fn points_mut(&mut self) -> &mut [DVec3] {
        &mut self.points
    }

    /// The patches.
    pub fn patches(&self) -> &[Patch] {
        &self.patches
    }

    /// Patch `q`, or an error naming `field`.
    pub fn patch(&self, q: usize) -> Result<&Patch> {
        self.patches.get(q).ok_or_else(|| {
            Error::arg(
                "patch",
                format!(
                    "patch {q} does not exist (the surface has {})",
                    self.patches.len()
                ),
            )
        })
    }

    /// The patch called `key`, or with index `key`.
    pub fn find_patch(&self, key: &str) -> Result<usize> {
        if let Some(q) = self.patches.iter().position(|p| p.name() == Some(key)) {
            return Ok(q);
        }
        match key.trim().parse::<usize>() {
            Ok(q) if q < self.patches.len() => Ok(q),
            _ => {
                let names: Vec<String> = self
                    .patches
                    .iter()
                    .enumerate()
                    .map(|(q, p)| match p.name() {
                        Some(n) => format!("{q} ({n})"),
                        None => q.to_string(),
                    })
                    .collect();
                Err(Error::arg(
                    "patch",
                    format!("no patch `{key}`; the surface has {}", names.join(", ")),
                ))
            }
        }
    }

    /// Total control points referenced by the patches, counting shared points once.
    pub fn referenced_points(&self) -> usize {
        let mut seen = vec![false; self.points.len()];
        for p in &self.patches {
            for &g in p.indices() {
                seen[g as usize] = true;
            }
        }
        seen.iter().filter(|&&s| s).count()
    }

    /// `S(u, v)` on patch `q`. `u` and `v` must be finite and in `[0, 1]`.
    pub fn eval(&self, q: usize, u: f64, v: f64) -> Result<DVec3> {
        check_uv(u, v)?;
        Ok(self.patch(q)?.eval(&self.points, u, v))
    }

    /// `[S, S_u, S_v]` on patch `q`. `u` and `v` must be finite and in `[0, 1]`.
    pub fn eval_derivatives(&self, q: usize, u: f64, v: f64) -> Result<[DVec3; 3]> {
        check_uv(u, v)?;
        Ok(self.patch(q)?.eval_derivatives(&self.points, u, v))
    }

    /// The seam structure (see [`Topology`]).
    pub fn topology(&self) -> Result<Topology> {
        Topology::new(self)
    }

    /// Centroid of the referenced control points and the diagonal of their bounding box.
    pub fn center_and_size(&self) -> (DVec3, f64) {
        let mut seen = vec![false; self.points.len()];
        let (mut sum, mut count) = (DVec3::ZERO, 0usize);
        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        for p in &self.patches {
            for &g in p.indices() {
                if !std::mem::replace(&mut seen[g as usize], true) {
                    let x = self.points[g as usize];
                    sum += x;
                    count += 1;
                    lo = lo.min(x);
                    hi = hi.max(x);
                }
            }
        }
        if count == 0 {
            return (DVec3::ZERO, 0.0);
        }
        (sum / count as f64, lo.distance(hi))
    }
}

/// `(u, v)` must be finite and inside the unit square.
pub(crate) fn check_uv(u: f64, v: f64) -> Result<()> {
    for (name, t) in [("u", u), ("v", v)] {
        if !(0.0..=1.0).contains(&t) {
            return Err(Error::arg(
                "uv",
                format!("{name} = {t} is outside the parameter domain [0, 1]"),
            ));
        }
    }
    Ok(())
}
