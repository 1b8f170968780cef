//! Univariate spline bases used by the lattice, one per axis.
//!
//! Every basis here is a partition of unity with linear precision: with control values at the
//! [Greville abscissae](AxisBasis::greville) it reproduces `t` exactly, which is what makes the
//! rest lattice the identity. Parameters live in `[0, 1]`.

mod banded;
mod bernstein;
mod bspline;
mod gauss;
pub mod knot_insertion;
pub mod knot_removal;
pub mod knot_vector;
mod theta;
pub mod wavelet;

use serde::{Deserialize, Serialize};

use crate::{Error, Result};

pub use banded::{BandCholesky, least_squares, null_vector};
pub use bernstein::bernstein_basis;
pub use bspline::{
    MAX_KNOT_DEGREE, basis_funs, basis_funs_with_derivatives, clamped_knots, find_span,
    uniform_knots,
};
pub use gauss::GaussLegendre;
pub use knot_insertion::{KnotInsertion, insert_knot};
pub use knot_removal::KnotRemoval;
pub use theta::Theta;
pub use wavelet::{FilterBank, WaveletHierarchy};

/// Highest B-spline degree supported.
pub const MAX_BSPLINE_DEGREE: usize = 5;
/// Fewest control points per axis.
pub const MIN_POINTS: usize = 2;
/// Most control points per axis.
pub const MAX_POINTS: usize = 64;

/// How a B-spline's knot vector is laid out over the parameter domain `[0, 1]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum KnotKind {
    /// Uniform knots with spacing `1/(n-d)`, the domain `[t_d, t_n] = [0, 1]`: every basis
    /// function is a translate of one (the paper's uniform cubic B-spline). The outer control
    /// points lie outside the box.
    #[default]
    Uniform,
    /// `d+1`-fold end knots and uniform interior knots: the lattice's outer control points lie on
    /// the box faces.
    Clamped,
}

/// The family of a lattice's univariate bases.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BasisKind {
    /// B-spline of the given knot layout (degree per axis is given separately).
    BSpline(KnotKind),
    /// Bernstein polynomials (Bézier, the classic Sederberg–Parry FFD): degree = points − 1.
    Bernstein,
}

impl Default for BasisKind {
    fn default() -> Self {
        BasisKind::BSpline(KnotKind::Uniform)
    }
}

/// A basis family by name (`bspline`, `bernstein` in lattice files, the CLI and the bindings);
/// with a [`KnotKind`] it makes a [`BasisKind`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum BasisFamily {
    /// B-spline (degree and knots given separately: --degree, --knots).
    #[default]
    Bspline,
    /// Bernstein / Bézier (degree = points − 1).
    Bernstein,
}

impl BasisKind {
    /// The basis of `family`; `knots` applies to B-splines only.
    pub fn of(family: BasisFamily, knots: KnotKind) -> BasisKind {
        match family {
            BasisFamily::Bspline => BasisKind::BSpline(knots),
            BasisFamily::Bernstein => BasisKind::Bernstein,
        }
    }

    /// The family's name.
    pub fn family(self) -> BasisFamily {
        match self {
            BasisKind::BSpline(_) => BasisFamily::Bspline,
            BasisKind::Bernstein => BasisFamily::Bernstein,
        }
    }

    /// The knot layout (B-splines only).
    pub fn knots(self) -> Option<KnotKind> {
        match self {
            BasisKind::BSpline(k) => Some(k),
            BasisKind::Bernstein => None,
        }
    }
}

/// One axis' basis: `count` functions on `[0, 1]`, at most `order()` of which are non-zero at
/// any parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct AxisBasis {
    kind: BasisKind,
    degree: usize,
    count: usize,
    /// Full knot vector (`count + degree + 1` knots) for B-splines; empty for Bernstein.
    knots: Vec<f64>,
    greville: Vec<f64>,
}

impl AxisBasis {
    /// A basis of `count` functions. For B-splines `degree` must be 1..=5 and
    /// `count >= degree + 1`; for Bernstein `degree` must be `count - 1`. `field` names the axis in
    /// errors (e.g. `dims[0]`).
    pub fn new(kind: BasisKind, degree: usize, count: usize, field: &str) -> Result<Self> {
        if !(MIN_POINTS..=MAX_POINTS).contains(&count) {
            return Err(Error::lattice(
                format!("dims{field}"),
                format!("{count} control points; each axis takes {MIN_POINTS}..={MAX_POINTS}"),
            ));
        }
        let knots = match kind {
            BasisKind::Bernstein => {
                if degree != count - 1 {
                    return Err(Error::lattice(
                        format!("degree{field}"),
                        format!(
                            "Bernstein degree must be points - 1 = {}, got {degree}",
                            count - 1
                        ),
                    ));
                }
                Vec::new()
            }
            BasisKind::BSpline(knots) => {
                if !(1..=MAX_BSPLINE_DEGREE).contains(&degree) {
                    return Err(Error::lattice(
                        format!("degree{field}"),
                        format!("B-spline degree {degree}; supported are 1..={MAX_BSPLINE_DEGREE}"),
                    ));
                }
                if count < degree + 1 {
                    return Err(Error::lattice(
                        format!("dims{field}"),
                        format!(
                            "{count} control points are too few for degree {degree} \
                             (need at least {})",
                            degree + 1
                        ),
                    ));
                }
                match knots {
                    KnotKind::Uniform => uniform_knots(degree, count),
                    KnotKind::Clamped => clamped_knots(degree, count),
                }
            }
        };
        let greville = match kind {
            BasisKind::Bernstein => (0..count).map(|i| i as f64 / (count - 1) as f64).collect(),
            BasisKind::BSpline(_) => (0..count)
                .map(|i| knots[i + 1..=i + degree].iter().sum::<f64>() / degree as f64)
                .collect(),
        };
        Ok(AxisBasis {
            kind,
            degree,
            count,
            knots,
            greville,
        })
    }

    /// The basis family.
    pub fn kind(&self) -> BasisKind {
        self.kind
    }

    /// Polynomial degree.
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// Number of basis functions (control points along this axis).
    pub fn count(&self) -> usize {
        self.count
    }

    /// Most functions non-zero at one parameter: `degree + 1`.
    pub fn order(&self) -> usize {
        self.degree + 1
    }

    /// The knot vector (empty for Bernstein).
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }

    /// Greville abscissae: the parameters at which control values reproduce `t` exactly.
    pub fn greville(&self) -> &[f64] {
        &self.greville
    }

    /// True for the uniform cubic B-spline, which [`AxisBasis::eval`] evaluates from the
    /// paper's matrix form.
    pub fn is_uniform_cubic(&self) -> bool {
        self.kind == BasisKind::BSpline(KnotKind::Uniform) && self.degree == 3
    }

    /// Evaluates the `order()` possibly non-zero functions at `t` (clamped to `[0, 1]`) into
    /// `values`, and returns the index of the first one.
    pub fn eval(&self, t: f64, values: &mut [f64]) -> usize {
        let t = t.clamp(0.0, 1.0);
        match self.kind {
            BasisKind::Bernstein => {
                bernstein_basis(self.degree, t, values);
                0
            }
            BasisKind::BSpline(_) if self.is_uniform_cubic() => {
                let spans = (self.count - 3) as f64;
                let (span, local) = uniform_span(t, spans);
                uniform_cubic(local, values);
                span
            }
            BasisKind::BSpline(_) => {
                let span = find_span(&self.knots, self.degree, self.count, t);
                bspline::basis_funs(&self.knots, self.degree, span, t, values);
                span - self.degree
            }
        }
    }

    /// Like [`AxisBasis::eval`], also writing the first derivatives `d/dt` into `derivatives`.
    pub fn eval_with_derivatives(
        &self,
        t: f64,
        values: &mut [f64],
        derivatives: &mut [f64],
    ) -> usize {
        let t = t.clamp(0.0, 1.0);
        match self.kind {
            BasisKind::Bernstein => {
                bernstein::bernstein_with_derivatives(self.degree, t, values, derivatives);
                0
            }
            BasisKind::BSpline(_) => {
                let span = find_span(&self.knots, self.degree, self.count, t);
                bspline::basis_funs_with_derivatives(
                    &self.knots,
                    self.degree,
                    span,
                    t,
                    values,
                    derivatives,
                );
                span - self.degree
            }
        }
    }
}

impl AxisBasis {
    /// For the uniform cubic B-spline: the index of the first non-zero function at `t` and the
    /// local parameter `s ∈ [0, 1]` within its span, from which [`uniform_cubic`] gives the four
    /// weights. `None` for other bases.
    pub fn uniform_cubic_local(&self, t: f64) -> Option<(usize, f64)> {
        self.is_uniform_cubic()
            .then(|| uniform_span(t.clamp(0.0, 1.0), (self.count - 3) as f64))
    }
}

/// Span index and local parameter in `[0, 1]` of `t` in a uniform subdivision of `[0, 1]` into
/// `spans` pieces; `t = 1` belongs to the last span.
#[inline]
fn uniform_span(t: f64, spans: f64) -> (usize, f64) {
    let s = t * spans;
    let span = (s.floor()).min(spans - 1.0).max(0.0);
    (span as usize, s - span)
}

/// The uniform cubic B-spline's four non-zero functions at local parameter `s ∈ [0, 1]`, from the
/// paper's matrix form (section 6.2):
/// `[B0 B1 B2 B3] = 1/6 [[1,-3,3,-1],[4,0,-6,3],[1,3,3,-3],[0,0,0,1]] · [1, s, s², s³]`.
#[inline]
pub fn uniform_cubic(s: f64, out: &mut [f64]) {
    let s2 = s * s;
    let s3 = s2 * s;
    let r = 1.0 - s;
    out[0] = r * r * r / 6.0;
    out[1] = (4.0 - 6.0 * s2 + 3.0 * s3) / 6.0;
    out[2] = (1.0 + 3.0 * s + 3.0 * s2 - 3.0 * s3) / 6.0;
    out[3] = s3 / 6.0;
}

#[cfg(test)]
mod tests;
