//! The control lattice: frame, per-axis bases, rest and current control points.

use glam::{DMat3, DVec3};

use super::Frame;
use crate::spline::{AxisBasis, BasisKind, MAX_POINTS};
use crate::{Error, Result};

/// Options for [`Lattice::fit`].
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct LatticeOptions {
    /// Control points per axis.
    ///
    /// # Default value
    /// `[10, 10, 10]` (the paper's 10³ lattice).
    pub dims: [usize; 3],
    /// Basis family.
    ///
    /// # Default value
    /// `BasisKind::BSpline(KnotKind::Uniform)` (the paper's uniform cubic B-spline).
    pub basis: BasisKind,
    /// Degree per axis (ignored for Bernstein, whose degree is `dims - 1`).
    ///
    /// # Default value
    /// `[3, 3, 3]`.
    pub degree: [usize; 3],
    /// Box margin around the mesh bounds, as a fraction of the largest extent, per side.
    ///
    /// # Default value
    /// `0.05`.
    pub margin: f64,
}

impl Default for LatticeOptions {
    fn default() -> Self {
        LatticeOptions {
            dims: [10; 3],
            basis: BasisKind::default(),
            degree: [3; 3],
            margin: 0.05,
        }
    }
}

/// A trivariate tensor-product lattice. Node `(i, j, k)` is at index `i + nu * (j + nv * k)`.
///
/// `rest` holds the control points at the Greville abscissae (the identity deformation);
/// `points` the current ones. The deformation of a point with parameter `u` inside the box is
/// `p + Σ (points - rest) B(u)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Lattice {
    frame: Frame,
    dims: [usize; 3],
    kind: BasisKind,
    bases: [AxisBasis; 3],
    rest: Vec<DVec3>,
    points: Vec<DVec3>,
}

impl Lattice {
    /// A lattice at rest in `frame`. `degree` is checked against the basis (Bernstein needs
    /// `dims - 1`).
    pub fn new(
        frame: Frame,
        dims: [usize; 3],
        kind: BasisKind,
        degree: [usize; 3],
    ) -> Result<Self> {
        frame.check("frame")?;
        let mut bases = Vec::with_capacity(3);
        for a in 0..3 {
            bases.push(AxisBasis::new(kind, degree[a], dims[a], &format!("[{a}]"))?);
        }
        let bases: [AxisBasis; 3] = bases
            .try_into()
            .map_err(|_| Error::Internal("3 bases".into()))?;
        let mut rest = Vec::with_capacity(dims[0] * dims[1] * dims[2]);
        for k in 0..dims[2] {
            for j in 0..dims[1] {
                for i in 0..dims[0] {
                    let u = DVec3::new(
                        bases[0].greville()[i],
                        bases[1].greville()[j],
                        bases[2].greville()[k],
                    );
                    rest.push(frame.point_at(u));
                }
            }
        }
        if rest.iter().any(|p| !p.is_finite()) {
            return Err(Error::lattice(
                "frame",
                "the box's control points overflow f64 (origin + size too large)",
            ));
        }
        let points = rest.clone();
        Ok(Lattice {
            frame,
            dims,
            kind,
            bases,
            rest,
            points,
        })
    }

    /// A lattice at rest around `min..max` (e.g. a mesh's bounds), grown by `options.margin`.
    /// For Bernstein the degree is taken from the dims.
    pub fn fit(min: DVec3, max: DVec3, options: &LatticeOptions) -> Result<Self> {
        if !(min.is_finite() && max.is_finite()) {
            return Err(Error::arg("bounds", "mesh bounds are not finite"));
        }
        let degree = match options.basis {
            BasisKind::Bernstein => options.dims.map(|n| n.clamp(1, MAX_POINTS) - 1),
            BasisKind::BSpline(_) => options.degree,
        };
        Lattice::new(
            Frame::fit(min, max, options.margin),
            options.dims,
            options.basis,
            degree,
        )
    }

    /// The oriented box.
    pub fn frame(&self) -> &Frame {
        &self.frame
    }

    /// Control points per axis.
    pub fn dims(&self) -> [usize; 3] {
        self.dims
    }

    /// Basis family.
    pub fn kind(&self) -> BasisKind {
        self.kind
    }

    /// Degree per axis.
    pub fn degree(&self) -> [usize; 3] {
        [
            self.bases[0].degree(),
            self.bases[1].degree(),
            self.bases[2].degree(),
        ]
    }

    /// The basis of one axis.
    pub fn basis(&self, axis: usize) -> &AxisBasis {
        &self.bases[axis]
    }

    /// Number of control points.
    pub fn node_count(&self) -> usize {
        self.rest.len()
    }

    /// Index of node `(i, j, k)`.
    pub fn index(&self, i: usize, j: usize, k: usize) -> usize {
        i + self.dims[0] * (j + self.dims[1] * k)
    }

    /// `(i, j, k)` of a node index.
    pub fn ijk(&self, n: usize) -> [usize; 3] {
        let [nu, nv, _] = self.dims;
        [n % nu, (n / nu) % nv, n / (nu * nv)]
    }

    /// Rest control points (world space).
    pub fn rest_points(&self) -> &[DVec3] {
        &self.rest
    }

    /// Current control points (world space).
    pub fn points(&self) -> &[DVec3] {
        &self.points
    }

    /// Mutable access to the current control points (world space).
    pub fn points_mut(&mut self) -> &mut [DVec3] {
        &mut self.points
    }

    /// Replaces all control points, checking count and finiteness.
    pub fn set_points(&mut self, points: &[DVec3]) -> Result<()> {
        if points.len() != self.points.len() {
            return Err(Error::lattice(
                "points",
                format!(
                    "expected {} points ({}×{}×{}), got {}",
                    self.points.len(),
                    self.dims[0],
                    self.dims[1],
                    self.dims[2],
                    points.len()
                ),
            ));
        }
        if let Some(i) = points.iter().position(|p| !p.is_finite()) {
            return Err(Error::lattice(
                format!("points[{i}]"),
                "coordinate is not finite",
            ));
        }
        self.points.copy_from_slice(points);
        Ok(())
    }

    /// Puts every control point back at rest.
    pub fn reset(&mut self) {
        self.points.copy_from_slice(&self.rest);
    }

    /// True when no control point has moved.
    pub fn is_at_rest(&self) -> bool {
        self.points == self.rest
    }

    /// Displacement of node `n` from rest (world space).
    pub fn displacement(&self, n: usize) -> DVec3 {
        self.points[n] - self.rest[n]
    }

    /// Displacements of all nodes in frame-local coordinates (`R^T (P - P_rest)`).
    pub fn local_displacements(&self) -> Vec<DVec3> {
        let rt = self.frame.rotation().transpose();
        self.points
            .iter()
            .zip(&self.rest)
            .map(|(p, r)| rt * (*p - *r))
            .collect()
    }

    /// Whether a parameter lies in the box `[0,1]³` (the deformed region).
    pub fn contains_param(u: DVec3) -> bool {
        (0.0..=1.0).contains(&u.x) && (0.0..=1.0).contains(&u.y) && (0.0..=1.0).contains(&u.z)
    }

    /// The non-zero basis products at parameter `u`: pairs `(node, B_ijk(u))`. Empty outside the
    /// box.
    pub fn basis_row(&self, u: DVec3) -> Vec<(usize, f64)> {
        if !Lattice::contains_param(u) {
            return Vec::new();
        }
        let mut w: [Vec<f64>; 3] = std::array::from_fn(|a| vec![0.0; self.bases[a].order()]);
        let first: [usize; 3] = std::array::from_fn(|a| self.bases[a].eval(u[a], &mut w[a]));
        let mut row = Vec::with_capacity(w[0].len() * w[1].len() * w[2].len());
        for (k, wk) in w[2].iter().enumerate() {
            for (j, wj) in w[1].iter().enumerate() {
                for (i, wi) in w[0].iter().enumerate() {
                    let n = self.index(first[0] + i, first[1] + j, first[2] + k);
                    row.push((n, wi * wj * wk));
                }
            }
        }
        row
    }

    /// Deformed position of one world point (identity outside the box).
    pub fn deform_point(&self, p: DVec3) -> DVec3 {
        let u = self.frame.param(p);
        p + self
            .basis_row(u)
            .into_iter()
            .map(|(n, b)| self.displacement(n) * b)
            .sum::<DVec3>()
    }

    /// Jacobian `∂x/∂p` of the deformation at a world point (identity outside the box). Its
    /// determinant turning non-positive means the lattice folds there.
    pub fn jacobian(&self, p: DVec3) -> DMat3 {
        let mut scratch = JacobianScratch::new(self);
        self.jacobian_with(p, &mut scratch)
    }

    /// How many of `points` (world positions at rest, e.g. a mesh's vertices) the deformation
    /// folds: the Jacobian determinant there is `≤ 0` (or not finite). Points outside the box
    /// are not moved, so never folded. A folded vertex means the deformed mesh turns inside out
    /// locally; the volume correction still holds the signed volume, but the shape is no longer
    /// a faithful embedding.
    pub fn fold_count(&self, points: &[DVec3]) -> usize {
        let mut scratch = JacobianScratch::new(self);
        points
            .iter()
            .filter(|&&p| self.folds_at_with(p, &mut scratch))
            .count()
    }

    pub(crate) fn jacobian_with(&self, p: DVec3, s: &mut JacobianScratch) -> DMat3 {
        let u = self.frame.param(p);
        if !Lattice::contains_param(u) {
            return DMat3::IDENTITY;
        }
        let (w, d) = (&mut s.values, &mut s.derivs);
        let first: [usize; 3] = std::array::from_fn(|a| {
            self.bases[a].eval_with_derivatives(u[a], &mut w[a], &mut d[a])
        });
        // ∂x/∂u_a = Σ P_n ∂B_n/∂u_a; dividing by size gives ∂x/∂(local a); rotate to world.
        let mut cols = [DVec3::ZERO; 3];
        for k in 0..w[2].len() {
            for j in 0..w[1].len() {
                for i in 0..w[0].len() {
                    let n = self.index(first[0] + i, first[1] + j, first[2] + k);
                    let p = self.points[n];
                    cols[0] += p * (d[0][i] * w[1][j] * w[2][k]);
                    cols[1] += p * (w[0][i] * d[1][j] * w[2][k]);
                    cols[2] += p * (w[0][i] * w[1][j] * d[2][k]);
                }
            }
        }
        let s = self.frame.size;
        let local = DMat3::from_cols(cols[0] / s.x, cols[1] / s.y, cols[2] / s.z);
        local * self.frame.rotation().transpose()
    }
}

/// Per-axis basis values and derivatives, reused across Jacobian evaluations.
pub(crate) struct JacobianScratch {
    values: [Vec<f64>; 3],
    derivs: [Vec<f64>; 3],
}

impl JacobianScratch {
    pub(crate) fn new(lattice: &Lattice) -> Self {
        JacobianScratch {
            values: std::array::from_fn(|a| vec![0.0; lattice.bases[a].order()]),
            derivs: std::array::from_fn(|a| vec![0.0; lattice.bases[a].order()]),
        }
    }
}
