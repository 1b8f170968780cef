//! What an edit moves and what it keeps (steps iv–v): the target (a surface point or a control
//! point), the free set of its extent, the pins, checked and prepared once for any number of
//! edits of that target.

use std::ops::Range;

use glam::DVec3;
use serde::Serialize;

use super::Editor;
use crate::surface::extent::grow;
use crate::surface::multipatch::check_uv;
use crate::surface::solve::{PinRow, Tolerances};
use crate::surface::{Extent, Surface};
use crate::{Error, Result};

/// What the user displaces (paper section 3.4).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EditTarget {
    /// The surface point `S_patch(u, v)`.
    SurfacePoint {
        /// Patch index.
        patch: usize,
        /// Parameter in `[0, 1]`.
        u: f64,
        /// Parameter in `[0, 1]`.
        v: f64,
    },
    /// A coarse control point, by its index in the editor's coarse numbering
    /// ([`Editor::coarse_index`]); at [`Scale::Fine`](crate::surface::Scale::Fine) that is the surface's point index.
    ControlPoint {
        /// Coarse index.
        index: u32,
    },
}

/// A point `S_patch(u, v)` of the surface.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SurfacePoint {
    /// Patch index.
    pub patch: usize,
    /// Parameter in `[0, 1]`.
    pub u: f64,
    /// Parameter in `[0, 1]`.
    pub v: f64,
}

/// The most pins one edit may hold ([`Editor::prepare_pinned`]): each adds a row to the small
/// dense system of every pass.
pub const MAX_PINS: usize = 64;

/// A target and extent made ready for repeated edits (paper steps iii–iv): the free set `F`,
/// the coarse basis values at the point, and which patches each pass visits.
#[derive(Debug, Clone)]
pub struct PreparedTarget {
    pub(super) target: EditTarget,
    pub(super) free: Vec<u32>,
    /// `slot[g] = k + 1` when `free[k] = g`.
    pub(super) slot: Vec<u32>,
    pub(super) phi: Vec<f64>,
    pub(super) fixed: Option<u32>,
    pub(super) pins: Vec<SurfacePoint>,
    /// Coarse basis values of each pin over `F` (and at the fixed point).
    pub(super) pin_rows: Vec<PinRow>,
    pub(super) gradient: Vec<(usize, [Range<usize>; 2])>,
    pub(super) apply: Vec<usize>,
    pub(super) center: DVec3,
    pub(super) tolerances: Tolerances,
}

impl PreparedTarget {
    /// The target.
    pub fn target(&self) -> EditTarget {
        self.target
    }

    /// The free set `F` (coarse indices, sorted).
    pub fn free(&self) -> &[u32] {
        &self.free
    }

    /// The displaced control point (excluded from `F`), if the target is one.
    pub fn fixed(&self) -> Option<u32> {
        self.fixed
    }

    /// Coarse basis values at the displaced surface point, aligned with [`PreparedTarget::free`]
    /// (empty for a control-point target).
    pub fn phi(&self) -> &[f64] {
        &self.phi
    }

    /// The pins: surface points every edit of this target keeps where they are.
    pub fn pins(&self) -> &[SurfacePoint] {
        &self.pins
    }
}

impl Editor {
    /// Prepares `target` with `extent` (paper steps iii–iv) on the current `surface`: the
    /// same as [`Editor::prepare_pinned`] without pins.
    pub fn prepare(
        &self,
        surface: &Surface,
        target: EditTarget,
        extent: &Extent,
    ) -> Result<PreparedTarget> {
        self.prepare_pinned(surface, target, extent, &[])
    }

    /// Prepares `target` with `extent` and `pins`: surface points that every edit of this
    /// target keeps exactly where they are (at most [`MAX_PINS`]). Each pass then solves the
    /// least-norm problem over `F` with one more linear row per pin (its coarse basis values)
    /// by a small Gram system; the volume stays exact. Without pins the passes use the paper's
    /// closed forms.
    pub fn prepare_pinned(
        &self,
        surface: &Surface,
        target: EditTarget,
        extent: &Extent,
        pins: &[SurfacePoint],
    ) -> Result<PreparedTarget> {
        self.check_surface(surface)?;
        if pins.len() > MAX_PINS {
            return Err(Error::arg(
                "pins",
                format!("{} pins; at most {MAX_PINS} are allowed", pins.len()),
            ));
        }
        for (i, pin) in pins.iter().enumerate() {
            let field = format!("pins[{i}]");
            if pin.patch >= surface.patches().len() {
                return Err(Error::arg(
                    &field,
                    format!(
                        "patch {} does not exist (the surface has {} patches)",
                        pin.patch,
                        surface.patches().len()
                    ),
                ));
            }
            if !(0.0..=1.0).contains(&pin.u) || !(0.0..=1.0).contains(&pin.v) {
                return Err(Error::arg(
                    &field,
                    format!("parameters ({}, {}) are not in [0, 1]", pin.u, pin.v),
                ));
            }
        }
        let (center, size) = surface.center_and_size();
        let (seeds, phi_entries, fixed) = match target {
            EditTarget::SurfacePoint { patch, u, v } => {
                surface.patch(patch)?;
                check_uv(u, v)?;
                let phi = self.coarse_basis(patch, u, v);
                (phi.iter().map(|&(g, _)| g).collect::<Vec<_>>(), phi, None)
            }
            EditTarget::ControlPoint { index } => {
                if index as usize >= self.coarse_count || !self.referenced[index as usize] {
                    return Err(Error::arg(
                        "control_point",
                        format!(
                            "control point {index} does not exist at this scale (coarse indices \
                             0..{} of the patches' coarse nets)",
                            self.coarse_count
                        ),
                    ));
                }
                (vec![index], Vec::new(), Some(index))
            }
        };
        let mut free: Vec<u32> = match extent {
            Extent::All => (0..self.coarse_count as u32)
                .filter(|&g| self.referenced[g as usize])
                .collect(),
            Extent::Rings(r) => grow(&seeds, *r, &self.offsets, &self.neighbours),
            Extent::Points(list) => {
                if let Some(&g) = list
                    .iter()
                    .find(|&&g| g as usize >= self.coarse_count || !self.referenced[g as usize])
                {
                    return Err(Error::arg(
                        "extent",
                        format!("control point {g} does not exist at this scale"),
                    ));
                }
                list.clone()
            }
        };
        free.sort_unstable();
        free.dedup();
        if let Some(f) = fixed {
            free.retain(|&g| g != f);
        }
        let mut slot = vec![0u32; self.coarse_count];
        for (k, &g) in free.iter().enumerate() {
            slot[g as usize] = k as u32 + 1;
        }
        let mut phi = Vec::new();
        if fixed.is_none() {
            phi = vec![0.0; free.len()];
            for &(g, w) in &phi_entries {
                if slot[g as usize] != 0 {
                    phi[slot[g as usize] as usize - 1] += w;
                }
            }
        }
        let pin_rows = pins
            .iter()
            .map(|pin| {
                let mut row = PinRow::default();
                for (g, w) in self.coarse_basis(pin.patch, pin.u, pin.v) {
                    match slot[g as usize] {
                        0 if fixed == Some(g) => row.fixed += w,
                        0 => {}
                        k => row.entries.push((k - 1, w)),
                    }
                }
                row.entries.sort_unstable_by_key(|e| e.0);
                row
            })
            .collect();
        let mut gradient = Vec::new();
        let mut apply = Vec::new();
        for (q, p) in self.patches.iter().enumerate() {
            let [nu, nv] = p.coarse_size;
            let (mut lo, mut hi) = ([usize::MAX; 2], [0usize; 2]);
            for j in 0..nv {
                for i in 0..nu {
                    let g = p.coarse_index[i + nu * j];
                    if slot[g as usize] != 0 || fixed == Some(g) {
                        lo = [lo[0].min(i), lo[1].min(j)];
                        hi = [hi[0].max(i), hi[1].max(j)];
                    }
                }
            }
            if lo[0] == usize::MAX {
                continue;
            }
            apply.push(q);
            gradient.push((
                q,
                [p.fine_rows(0, lo[0], hi[0]), p.fine_rows(1, lo[1], hi[1])],
            ));
        }
        let size = size.max(f64::MIN_POSITIVE);
        Ok(PreparedTarget {
            target,
            free,
            slot,
            phi,
            fixed,
            pins: pins.to_vec(),
            pin_rows,
            gradient,
            apply,
            center,
            tolerances: Tolerances {
                theta: 1e-12 * size * size,
                phi: 1e-10,
                sin2: 1e-12,
            },
        })
    }
}
