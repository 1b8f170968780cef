//! Where an FFD folds (Jacobian determinant ≤ 0), decided per lattice cell by a bound, and per
//! point only where the bound cannot decide.
//!
//! Column `a` of the Jacobian is the derivative of a tensor-product spline, itself a spline of
//! one degree less along `a` whose control vectors are scaled differences of the control
//! points, `Q_i = d / (t_{i+d+1} − t_{i+1}) · (P_{i+1} − P_i)` (Bernstein: `d · (P_{i+1} − P_i)`).
//! Its basis functions are non-negative and sum to one, so on one cell the column lies in the
//! convex hull of that cell's `d · (d+1)²` vectors `Q`. With `m_a` the centre of their bounding
//! box and `r_a` the largest distance of a `Q` from it, every Jacobian in the cell is
//! `[m_0 + e_0, m_1 + e_1, m_2 + e_2]` with `|e_a| ≤ r_a`; expanding the determinant by columns
//! and bounding each term by Hadamard's inequality,
//!
//! `|det J − det M| ≤ (|m_0| + r_0)(|m_1| + r_1)(|m_2| + r_2) − |m_0||m_1||m_2|`.
//!
//! A cell whose `det M` exceeds that bound has no fold; one whose `det M` is below minus the
//! bound folds everywhere; the others are checked point by point. Most cells of a moderate
//! edit are decided by the bound, so a whole check costs a few hundred cells, not a Jacobian
//! per vertex.
//!
//! Everything is in frame-local coordinates (`Rᵀ P`), where the rest lattice's Jacobian is
//! `diag(size)`: a positive determinant means "not folded" for either frame handedness.

use glam::{DMat3, DVec3};

use super::Lattice;
use crate::spline::BasisKind;

/// What the bound says about one cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CellFolds {
    /// The Jacobian determinant is positive everywhere in the cell.
    None,
    /// It is negative everywhere in the cell.
    All,
    /// The bound cannot tell: check each point.
    Unknown,
}

impl Lattice {
    /// The scale of the difference `P_{i+1} − P_i` along `axis` in the derivative's control
    /// vector (0 where the knot span is empty).
    fn derivative_scale(&self, axis: usize, i: usize) -> f64 {
        let b = self.basis(axis);
        let d = b.degree() as f64;
        match b.kind() {
            BasisKind::Bernstein => d,
            BasisKind::BSpline(_) => {
                let t = b.knots();
                let width = t[i + b.degree() + 1] - t[i + 1];
                if width > 0.0 { d / width } else { 0.0 }
            }
        }
    }

    /// The bound's verdict on the cell whose first influencing node is `first` (`(i, j, k)` of
    /// the `order()³` block of nodes that moves its points).
    pub fn cell_folds(&self, first: [usize; 3]) -> CellFolds {
        let rt = self.frame().rotation().transpose();
        let order: [usize; 3] = std::array::from_fn(|a| self.basis(a).order());
        let mut centre = [DVec3::ZERO; 3];
        let mut radius = [0.0; 3];
        for a in 0..3 {
            // The block's difference vectors along a: (order[a] − 1) × the other two orders.
            let step = |ijk: [usize; 3]| {
                let mut next = ijk;
                next[a] += 1;
                let p = self.points()[self.index(next[0], next[1], next[2])]
                    - self.points()[self.index(ijk[0], ijk[1], ijk[2])];
                rt * p * self.derivative_scale(a, ijk[a])
            };
            let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
            let each = |f: &mut dyn FnMut(DVec3)| {
                let mut count = order;
                count[a] -= 1;
                for k in 0..count[2] {
                    for j in 0..count[1] {
                        for i in 0..count[0] {
                            f(step([first[0] + i, first[1] + j, first[2] + k]));
                        }
                    }
                }
            };
            each(&mut |q| {
                lo = lo.min(q);
                hi = hi.max(q);
            });
            let m = (lo + hi) * 0.5;
            let mut r: f64 = 0.0;
            each(&mut |q| r = r.max(q.distance(m)));
            centre[a] = m;
            radius[a] = r;
        }
        let det = DMat3::from_cols(centre[0], centre[1], centre[2]).determinant();
        let n = centre.map(|m| m.length());
        let outer = (n[0] + radius[0]) * (n[1] + radius[1]) * (n[2] + radius[2]);
        let bound = outer - n[0] * n[1] * n[2];
        // The bound and det are computed with rounding: keep a margin of it.
        let margin = 1e-12 * outer;
        if !(det.is_finite() && bound.is_finite()) {
            CellFolds::Unknown
        } else if det - bound > margin {
            CellFolds::None
        } else if det + bound < -margin {
            CellFolds::All
        } else {
            CellFolds::Unknown
        }
    }

    /// Whether the deformation folds at world point `p` (Jacobian determinant ≤ 0 or not
    /// finite); never outside the box.
    pub fn folds_at(&self, p: DVec3) -> bool {
        let det = self.jacobian(p).determinant();
        det.is_nan() || det <= 0.0
    }
}
