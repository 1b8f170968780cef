//! One tensor-product B-spline patch (paper eq. 1): degrees, clamped knot vectors and the
//! global indices of its control points.

use glam::DVec3;

use crate::spline::knot_vector::check_clamped;
use crate::spline::{MAX_KNOT_DEGREE, basis_funs, basis_funs_with_derivatives, find_span};
use crate::{Error, Result};

/// Most control points one patch may have per direction.
pub const MAX_PATCH_SIDE: usize = 1 << 16;

/// Most control points one patch may have in all.
pub const MAX_PATCH_POINTS: usize = 1 << 24;

/// A side of the parameter square `[0, 1]²`, listed in the order of the patch's boundary loop
/// (counter-clockwise in `(u, v)`, so the loop runs the same way round as the outward normal
/// `S_u × S_v`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Edge {
    /// `v = 0`, run with `u` increasing.
    V0,
    /// `u = 1`, run with `v` increasing.
    U1,
    /// `v = 1`, run with `u` decreasing.
    V1,
    /// `u = 0`, run with `v` decreasing.
    U0,
}

impl Edge {
    /// The four sides in loop order.
    pub const ALL: [Edge; 4] = [Edge::V0, Edge::U1, Edge::V1, Edge::U0];

    /// The parameter direction along the side: 0 (`u`) for `V0`/`V1`, 1 (`v`) for `U0`/`U1`.
    pub fn direction(self) -> usize {
        match self {
            Edge::V0 | Edge::V1 => 0,
            Edge::U0 | Edge::U1 => 1,
        }
    }

    /// True when the boundary loop runs along the side with its parameter increasing.
    pub fn loop_forward(self) -> bool {
        matches!(self, Edge::V0 | Edge::U1)
    }

    /// `u=0`, `u=1`, `v=0`, `v=1`.
    pub fn name(self) -> &'static str {
        match self {
            Edge::V0 => "v=0",
            Edge::U1 => "u=1",
            Edge::V1 => "v=1",
            Edge::U0 => "u=0",
        }
    }

    /// Grid node `(i, j)` of an `n_u × n_v` grid at position `k` along this side, counted with
    /// the side's parameter increasing.
    pub fn node(self, k: usize, n: [usize; 2]) -> (usize, usize) {
        match self {
            Edge::V0 => (k, 0),
            Edge::V1 => (k, n[1] - 1),
            Edge::U0 => (0, k),
            Edge::U1 => (n[0] - 1, k),
        }
    }
}

/// A tensor-product B-spline patch `S(u, v) = Σ p_{ij} B_i(u) B_j(v)` on `[0, 1]²`.
///
/// Control point `(i, j)` (`i` along `u`, `j` along `v`) is `points[indices[i + m_u·j]]` of the
/// owning [`Surface`](super::Surface): neighbouring patches share their boundary points by
/// index, which makes the surface C0 by construction.
#[derive(Debug, Clone, PartialEq)]
pub struct Patch {
    name: Option<String>,
    degree: [usize; 2],
    knots: [Vec<f64>; 2],
    size: [usize; 2],
    indices: Vec<u32>,
}

impl Patch {
    /// A patch of `degree = [d_u, d_v]` (each ≥ 1) over clamped knot vectors `knots = [U, V]`
    /// on `[0, 1]`, with `indices` (length `m_u·m_v`, `m = knots.len() − degree − 1`) into the
    /// surface's point array.
    pub fn new(degree: [usize; 2], knots: [Vec<f64>; 2], indices: Vec<u32>) -> Result<Patch> {
        Patch::checked(degree, knots, indices, "patch")
    }

    /// Like [`Patch::new`]; errors name fields below `field` (e.g. `patches[2]`).
    pub(crate) fn checked(
        degree: [usize; 2],
        knots: [Vec<f64>; 2],
        indices: Vec<u32>,
        field: &str,
    ) -> Result<Patch> {
        let mut size = [0; 2];
        for a in 0..2 {
            if !(1..=MAX_KNOT_DEGREE).contains(&degree[a]) {
                return Err(Error::arg(
                    format!("{field}.degree[{a}]"),
                    format!(
                        "degree {} is not supported (1..={MAX_KNOT_DEGREE})",
                        degree[a]
                    ),
                ));
            }
            size[a] = check_clamped(&knots[a], degree[a], &format!("{field}.knots[{a}]"))?;
            if size[a] > MAX_PATCH_SIDE {
                return Err(Error::arg(
                    format!("{field}.knots[{a}]"),
                    format!(
                        "{} control points per side exceed the limit of {MAX_PATCH_SIDE}",
                        size[a]
                    ),
                ));
            }
        }
        let count = size[0] * size[1];
        if count > MAX_PATCH_POINTS {
            return Err(Error::arg(
                format!("{field}.indices"),
                format!("{count} control points exceed the per-patch limit of {MAX_PATCH_POINTS}"),
            ));
        }
        if indices.len() != count {
            return Err(Error::arg(
                format!("{field}.indices"),
                format!(
                    "{} indices for a {}×{} control net (the knots give {count})",
                    indices.len(),
                    size[0],
                    size[1]
                ),
            ));
        }
        Ok(Patch {
            name: None,
            degree,
            knots,
            size,
            indices,
        })
    }

    /// The same patch with a name (used by the CLI's `--patch` and in messages).
    pub fn with_name(mut self, name: impl Into<String>) -> Patch {
        self.name = Some(name.into());
        self
    }

    /// The patch's name, if it has one.
    pub fn name(&self) -> Option<&str> {
        self.name.as_deref()
    }

    /// Degrees `[d_u, d_v]`.
    pub fn degree(&self) -> [usize; 2] {
        self.degree
    }

    /// Knot vector of direction `a` (0 = `u`, 1 = `v`).
    pub fn knots(&self, a: usize) -> &[f64] {
        &self.knots[a]
    }

    /// Control points per direction `[m_u, m_v]`.
    pub fn size(&self) -> [usize; 2] {
        self.size
    }

    /// Number of control points `m_u·m_v`.
    pub fn len(&self) -> usize {
        self.indices.len()
    }

    /// Never true (a patch has at least `(d+1)²` control points).
    pub fn is_empty(&self) -> bool {
        self.indices.is_empty()
    }

    /// Global point indices, `(i, j)` at `i + m_u·j`.
    pub fn indices(&self) -> &[u32] {
        &self.indices
    }

    /// Global index of control point `(i, j)`.
    pub fn index(&self, i: usize, j: usize) -> u32 {
        self.indices[i + self.size[0] * j]
    }

    /// Global indices along a side, with the side's parameter increasing.
    pub fn edge_indices(&self, edge: Edge) -> Vec<u32> {
        let n = self.size[edge.direction()];
        (0..n)
            .map(|k| {
                let (i, j) = edge.node(k, self.size);
                self.index(i, j)
            })
            .collect()
    }

    /// `S(u, v)`; parameters are clamped to `[0, 1]`.
    pub fn eval(&self, points: &[DVec3], u: f64, v: f64) -> DVec3 {
        let [du, dv] = self.degree;
        let (mut bu, mut bv) = ([0.0; MAX_KNOT_DEGREE + 1], [0.0; MAX_KNOT_DEGREE + 1]);
        let (su, u) = self.span(0, u);
        let (sv, v) = self.span(1, v);
        basis_funs(&self.knots[0], du, su, u, &mut bu);
        basis_funs(&self.knots[1], dv, sv, v, &mut bv);
        let mut s = DVec3::ZERO;
        for (b, &wv) in bv.iter().enumerate().take(dv + 1) {
            let j = sv - dv + b;
            let mut row = DVec3::ZERO;
            for (a, &wu) in bu.iter().enumerate().take(du + 1) {
                row += wu * points[self.index(su - du + a, j) as usize];
            }
            s += wv * row;
        }
        s
    }

    /// `[S, ∂S/∂u, ∂S/∂v]` at `(u, v)` (clamped to `[0, 1]`).
    pub fn eval_derivatives(&self, points: &[DVec3], u: f64, v: f64) -> [DVec3; 3] {
        let [du, dv] = self.degree;
        let mut bu = [0.0; MAX_KNOT_DEGREE + 1];
        let mut bv = [0.0; MAX_KNOT_DEGREE + 1];
        let mut dbu = [0.0; MAX_KNOT_DEGREE + 1];
        let mut dbv = [0.0; MAX_KNOT_DEGREE + 1];
        let (su, u) = self.span(0, u);
        let (sv, v) = self.span(1, v);
        basis_funs_with_derivatives(&self.knots[0], du, su, u, &mut bu, &mut dbu);
        basis_funs_with_derivatives(&self.knots[1], dv, sv, v, &mut bv, &mut dbv);
        let mut out = [DVec3::ZERO; 3];
        for b in 0..=dv {
            let j = sv - dv + b;
            let (mut row, mut row_u) = (DVec3::ZERO, DVec3::ZERO);
            for a in 0..=du {
                let p = points[self.index(su - du + a, j) as usize];
                row += bu[a] * p;
                row_u += dbu[a] * p;
            }
            out[0] += bv[b] * row;
            out[1] += bv[b] * row_u;
            out[2] += dbv[b] * row;
        }
        out
    }

    /// The basis functions of direction `a` that are non-zero at `t`: first index and values.
    pub fn basis(&self, a: usize, t: f64) -> (usize, Vec<f64>) {
        let d = self.degree[a];
        let (s, t) = self.span(a, t);
        let mut b = vec![0.0; d + 1];
        basis_funs(&self.knots[a], d, s, t, &mut b);
        (s - d, b)
    }

    /// Knot span of `t` (clamped to `[0, 1]`) in direction `a`, and the clamped parameter.
    fn span(&self, a: usize, t: f64) -> (usize, f64) {
        let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
        (
            find_span(&self.knots[a], self.degree[a], self.size[a], t),
            t,
        )
    }
}
