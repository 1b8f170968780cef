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
//! bound folds everywhere; the others are checked point by point.
//!
//! The B-spline net of a corrected lattice is rough (the correction's offsets follow the
//! surface node by node), so for cubic lattices the bound is taken on each cell's **Bézier
//! form** instead (uniform knots: `b_0 = (p_0 + 4p_1 + p_2)/6`, … per axis, averages that smooth
//! the net; other knots: the span's blossom values; Bernstein: the control points themselves),
//! whose derivative net `b_{i+1} − b_i` has the same hull property; a block it cannot
//! decide is halved along each axis by de Casteljau, three levels deep at most and only where
//! points lie, before its points are checked one by one. The bench job's cells (416K vertices,
//! twist and squash, before and after correction) are all decided this way: a check costs a
//! few hundred cells, not a Jacobian per vertex.
//!
//! Everything is in frame-local coordinates (`Rᵀ P`), where the rest lattice's Jacobian is
//! `diag(size)`: a positive determinant means "not folded" for either frame handedness.

use glam::{DMat3, DVec3};

use super::Lattice;
use super::lattice::JacobianScratch;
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
        verdict(centre, radius)
    }

    /// Whether the deformation folds at world point `p` (Jacobian determinant ≤ 0 or not
    /// finite); never outside the box.
    pub fn folds_at(&self, p: DVec3) -> bool {
        self.folds_at_with(p, &mut JacobianScratch::new(self))
    }

    /// [`Lattice::folds_at`] with reused basis buffers.
    pub(crate) fn folds_at_with(&self, p: DVec3, scratch: &mut JacobianScratch) -> bool {
        let det = self.jacobian_with(p, scratch).determinant();
        det.is_nan() || det <= 0.0
    }
}

/// The bound's verdict from the columns' hull centres and radii (see the module docs).
fn verdict(centre: [DVec3; 3], radius: [f64; 3]) -> CellFolds {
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

/// Deepest subdivision of a uniform cubic cell (8 children per level).
const MAX_DEPTH: u32 = 3;

/// A uniform cubic cell as a tricubic Bézier block (node `i + 4j + 16k`), frame-local.
type Bezier = [DVec3; 64];

/// Per axis of one cubic cell: row `k` gives Bézier point `b_k = Σ_i m[k][i] p_i` of the cell's
/// span from its four control points.
type ToBezier = [[f64; 4]; 4];

/// The Bézier points of the span `[t_j, t_{j+1}]` (`j = first + 3`) of a cubic B-spline on
/// `knots`, as combinations of its four control points: the blossom values
/// `f(t_j^{3−k}, t_{j+1}^k)`, each by the de Boor triangle with the arguments as its three
/// levels' parameters (exact up to rounding for any knots, multiple ones included).
fn bspline_to_bezier(knots: &[f64], first: usize) -> ToBezier {
    let j = first + 3;
    let (a, b) = (knots[j], knots[j + 1]);
    std::array::from_fn(|k| {
        // 3 − k arguments t_j and k arguments t_{j+1} (the blossom is symmetric).
        let args: [f64; 3] = std::array::from_fn(|r| if r < k { b } else { a });
        // d[i] holds the coefficients (over the four control points) of de Boor point i.
        let mut d: [[f64; 4]; 4] =
            std::array::from_fn(|i| std::array::from_fn(|c| if c == i { 1.0 } else { 0.0 }));
        for (r, &x) in (1..=3).zip(&args) {
            for i in (r..4).rev() {
                let lo = knots[first + i];
                let hi = knots[first + i + 4 - r];
                let alpha = (x - lo) / (hi - lo);
                d[i] = std::array::from_fn(|c| (1.0 - alpha) * d[i - 1][c] + alpha * d[i][c]);
            }
        }
        d[3]
    })
}

/// Sorts the points of one cell of a lattice that is cubic on every axis (B-spline with any
/// knots, or Bernstein of degree 3; `first`: the cell's first node; each point's parameters
/// within the cell's span in `[0, 1]³` and an id) into folded and undecided ones. The cell's
/// control points are converted to its Bézier form, whose derivative nets bound the Jacobian
/// much more tightly than the B-spline net; a block the bound cannot decide is split at its
/// middle by de Casteljau (down to three levels, only where points lie), and the points of
/// blocks still undecided are left for a per-point check.
pub fn classify_cubic_cell(
    lattice: &Lattice,
    first: [usize; 3],
    points: &mut [(DVec3, u32)],
    folded: &mut Vec<u32>,
    undecided: &mut Vec<u32>,
) {
    let rt = lattice.frame().rotation().transpose();
    let mut b: Bezier = [DVec3::ZERO; 64];
    for k in 0..4 {
        for j in 0..4 {
            for i in 0..4 {
                let n = lattice.index(first[0] + i, first[1] + j, first[2] + k);
                b[i + 4 * j + 16 * k] = rt * lattice.points()[n];
            }
        }
    }
    for (axis, &first_node) in first.iter().enumerate() {
        let basis = lattice.basis(axis);
        if basis.kind() == BasisKind::Bernstein {
            continue; // Bernstein control points are the Bézier points.
        }
        if basis.is_uniform_cubic() {
            // b0 = (p0 + 4p1 + p2)/6, b1 = (2p1 + p2)/3, b2 = (p1 + 2p2)/3, b3 = (p1 + 4p2 + p3)/6.
            each_line(&mut b, axis, |p| {
                [
                    (p[0] + 4.0 * p[1] + p[2]) / 6.0,
                    (2.0 * p[1] + p[2]) / 3.0,
                    (p[1] + 2.0 * p[2]) / 3.0,
                    (p[1] + 4.0 * p[2] + p[3]) / 6.0,
                ]
            });
        } else {
            let m = bspline_to_bezier(basis.knots(), first_node);
            each_line(&mut b, axis, |p| {
                m.map(|row| row[0] * p[0] + row[1] * p[1] + row[2] * p[2] + row[3] * p[3])
            });
        }
    }
    classify_block(&b, DVec3::ZERO, 1.0, 0, points, folded, undecided);
}

impl Lattice {
    /// Whether every axis is cubic (a B-spline of degree 3 with any knots, or Bernstein of
    /// degree 3), so that [`classify_cubic_cell`] applies.
    pub fn is_cubic(&self) -> bool {
        (0..3).all(|a| self.basis(a).degree() == 3)
    }

    /// For [`classify_cubic_cell`]: rest-space point `p`'s parameters within the span of the
    /// cell whose first node is `first`, each clamped to `[0, 1]`.
    pub fn cell_params(&self, first: [usize; 3], p: DVec3) -> DVec3 {
        let t = self.frame().param(p);
        DVec3::from_array(std::array::from_fn(|a| {
            let basis = self.basis(a);
            let local = match basis.kind() {
                BasisKind::Bernstein => t[a],
                BasisKind::BSpline(_) => {
                    let k = basis.knots();
                    let j = first[a] + 3;
                    (t[a] - k[j]) / (k[j + 1] - k[j])
                }
            };
            local.clamp(0.0, 1.0)
        }))
    }
}

/// Applies `f` to every line of four control points along `axis`.
fn each_line(b: &mut Bezier, axis: usize, f: impl Fn([DVec3; 4]) -> [DVec3; 4]) {
    let stride = [1, 4, 16][axis];
    for other in 0..16 {
        // The start of the line: the other two indices spread over the other two axes.
        let (lo, hi) = (other % 4, other / 4);
        let start = match axis {
            0 => 4 * lo + 16 * hi,
            1 => lo + 16 * hi,
            _ => lo + 4 * hi,
        };
        let line = std::array::from_fn(|i| b[start + i * stride]);
        for (i, p) in f(line).into_iter().enumerate() {
            b[start + i * stride] = p;
        }
    }
}

fn classify_block(
    b: &Bezier,
    lo: DVec3,
    size: f64,
    depth: u32,
    points: &mut [(DVec3, u32)],
    folded: &mut Vec<u32>,
    undecided: &mut Vec<u32>,
) {
    if points.is_empty() {
        return;
    }
    match bezier_verdict(b) {
        CellFolds::None => return,
        CellFolds::All => return folded.extend(points.iter().map(|p| p.1)),
        CellFolds::Unknown if depth == MAX_DEPTH => {
            return undecided.extend(points.iter().map(|p| p.1));
        }
        CellFolds::Unknown => {}
    }
    // Split at the middle along each axis: eight children, the points partitioned among them.
    let half = size * 0.5;
    let mid = lo + DVec3::splat(half);
    let mut children = [[DVec3::ZERO; 64]; 8];
    for (c, child) in children.iter_mut().enumerate() {
        *child = *b;
        for axis in 0..3 {
            let right = (c >> axis) & 1 == 1;
            each_line(child, axis, |p| {
                let m = (p[0] + 3.0 * p[1] + 3.0 * p[2] + p[3]) / 8.0;
                if right {
                    [
                        m,
                        (p[1] + 2.0 * p[2] + p[3]) / 4.0,
                        (p[2] + p[3]) / 2.0,
                        p[3],
                    ]
                } else {
                    [
                        p[0],
                        (p[0] + p[1]) / 2.0,
                        (p[0] + 2.0 * p[1] + p[2]) / 4.0,
                        m,
                    ]
                }
            });
        }
    }
    // Partition in place by child index (bit a set: the upper half along axis a).
    let child_of = |p: DVec3| -> usize {
        (p.x > mid.x) as usize | ((p.y > mid.y) as usize) << 1 | ((p.z > mid.z) as usize) << 2
    };
    points.sort_unstable_by_key(|p| child_of(p.0));
    let mut rest = points;
    for (c, child) in children.iter().enumerate() {
        let count = rest.iter().take_while(|p| child_of(p.0) == c).count();
        let (mine, others) = rest.split_at_mut(count);
        let offset = DVec3::new(
            (c & 1) as f64 * half,
            ((c >> 1) & 1) as f64 * half,
            ((c >> 2) & 1) as f64 * half,
        );
        classify_block(child, lo + offset, half, depth + 1, mine, folded, undecided);
        rest = others;
    }
}

/// The bound on a Bézier block: its derivative nets along each axis (`b_{i+1} − b_i`, the
/// positive factor 3 dropped) hold the Jacobian's columns in their convex hulls.
fn bezier_verdict(b: &Bezier) -> CellFolds {
    let mut centre = [DVec3::ZERO; 3];
    let mut radius = [0.0; 3];
    for axis in 0..3 {
        let stride = [1, 4, 16][axis];
        let diffs = || {
            (0..64)
                .filter(move |n| (n / stride) % 4 < 3)
                .map(move |n| b[n + stride] - b[n])
        };
        let (lo, hi) = diffs().fold(
            (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |(lo, hi), q| (lo.min(q), hi.max(q)),
        );
        let m = (lo + hi) * 0.5;
        centre[axis] = m;
        radius[axis] = diffs().map(|q| q.distance(m)).fold(0.0, f64::max);
    }
    verdict(centre, radius)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spline::{AxisBasis, BasisKind, KnotKind};

    #[test]
    fn blossoming_gives_the_uniform_matrix_on_uniform_knots_and_reproduces_the_spline() {
        let knots: Vec<f64> = (0..12).map(|i| i as f64 * 0.25 - 0.5).collect();
        let m = bspline_to_bezier(&knots, 2);
        let uniform = [
            [1.0 / 6.0, 4.0 / 6.0, 1.0 / 6.0, 0.0],
            [0.0, 2.0 / 3.0, 1.0 / 3.0, 0.0],
            [0.0, 1.0 / 3.0, 2.0 / 3.0, 0.0],
            [0.0, 1.0 / 6.0, 4.0 / 6.0, 1.0 / 6.0],
        ];
        for (row, want) in m.iter().zip(&uniform) {
            for (a, b) in row.iter().zip(want) {
                assert!((a - b).abs() <= 1e-15, "{m:?}");
            }
        }
        // Clamped knots, every span: the Bézier form evaluates to the B-spline.
        let basis = AxisBasis::new(BasisKind::BSpline(KnotKind::Clamped), 3, 7, "test").unwrap();
        let k = basis.knots().to_vec();
        let p = [0.3, -1.2, 2.0, 0.7, 1.1, -0.4, 0.9];
        for first in 0..=3 {
            let m = bspline_to_bezier(&k, first);
            let (a, b) = (k[first + 3], k[first + 4]);
            for s in [0.0, 0.3, 0.5, 0.9, 1.0] {
                let t = a + s * (b - a);
                let bez: f64 = (0..4)
                    .map(|i| {
                        let c: f64 = (0..4).map(|c| m[i][c] * p[first + c]).sum();
                        let binom = [1.0, 3.0, 3.0, 1.0][i];
                        c * binom * s.powi(i as i32) * (1.0 - s).powi(3 - i as i32)
                    })
                    .sum();
                let mut w = [0.0; 4];
                let i0 = basis.eval(t, &mut w);
                let spline: f64 = (0..4).map(|c| w[c] * p[i0 + c]).sum();
                assert!(
                    (bez - spline).abs() <= 1e-13,
                    "span {first}, s {s}: {bez} vs {spline}"
                );
            }
        }
    }
}
