//! Shared helpers for the integration tests: an independent implementation of the paper's
//! face-based coefficients (eq. 10), and lattice builders. `parity` is the GPU parity matrix,
//! `quadrature` an independent surface volume; `shared` holds what the CLI's tests use too.

pub mod parity;
pub mod quadrature;
mod shared;

pub use shared::*;

use isovol::DVec3;
use isovol::ffd::{Lattice, LatticeOptions};
use isovol::mesh::TriMesh;
use isovol::spline::{BasisKind, KnotKind};

/// Every lattice basis the crate offers, as `(name, options)` with `dims` points per axis.
pub fn all_lattice_options(dims: usize) -> Vec<(String, LatticeOptions)> {
    let mut out = Vec::new();
    for degree in 1..=5usize {
        for knots in [KnotKind::Uniform, KnotKind::Clamped] {
            let mut o = LatticeOptions::default();
            o.dims = [dims.max(degree + 1); 3];
            o.degree = [degree; 3];
            o.basis = BasisKind::BSpline(knots);
            out.push((format!("bspline d{degree} {knots:?}"), o));
        }
    }
    let mut o = LatticeOptions::default();
    o.dims = [dims.min(8), dims.clamp(2, 8) - 1, 3];
    o.basis = BasisKind::Bernstein;
    out.push(("bernstein".into(), o));
    // Mixed degrees per axis.
    let mut o = LatticeOptions::default();
    o.dims = [6, 7, 8];
    o.degree = [2, 3, 5];
    o.basis = BasisKind::BSpline(KnotKind::Clamped);
    out.push(("bspline mixed".into(), o));
    out
}

pub fn fit(mesh: &TriMesh, options: &LatticeOptions) -> Lattice {
    let (lo, hi) = mesh.bounds().unwrap();
    Lattice::fit(lo, hi, options).unwrap()
}

/// α along world/frame axis `a`, straight from the paper's eq. (10):
/// `α_n = Σ_f (B_n(u_l) + B_n(u_m) + B_n(u_n)) / 6 · N_{f,a}` with `N_f` the face's
/// (unnormalised) normal on the *deformed* positions, `u` the rest parameters.
pub fn paper_alpha(lattice: &Lattice, rest: &TriMesh, deformed: &[DVec3], a: usize) -> Vec<f64> {
    let frame = lattice.frame();
    let rows: Vec<Vec<(usize, f64)>> = rest
        .positions
        .iter()
        .map(|&p| lattice.basis_row(frame.param(p)))
        .collect();
    let mut alpha = vec![0.0; lattice.node_count()];
    let axis = frame.axes[a];
    for t in &rest.triangles {
        let [l, m, n] = t.map(|i| i as usize);
        let normal = (deformed[m] - deformed[l])
            .cross(deformed[n] - deformed[l])
            .dot(axis);
        for v in [l, m, n] {
            for &(node, b) in &rows[v] {
                alpha[node] += b * normal / 6.0;
            }
        }
    }
    alpha
}

/// Distance of `v` from the span of `basis` vectors, relative to `|v|`.
pub fn relative_distance_from_span(v: &[f64], basis: &[Vec<f64>]) -> f64 {
    // Gram–Schmidt.
    let mut ortho: Vec<Vec<f64>> = Vec::new();
    for b in basis {
        let mut w = b.clone();
        for q in &ortho {
            let d: f64 = w.iter().zip(q).map(|(x, y)| x * y).sum();
            w.iter_mut().zip(q).for_each(|(x, y)| *x -= d * y);
        }
        let norm = w.iter().map(|x| x * x).sum::<f64>().sqrt();
        if norm > 1e-300 {
            w.iter_mut().for_each(|x| *x /= norm);
            ortho.push(w);
        }
    }
    let mut r = v.to_vec();
    for q in &ortho {
        let d: f64 = r.iter().zip(q).map(|(x, y)| x * y).sum();
        r.iter_mut().zip(q).for_each(|(x, y)| *x -= d * y);
    }
    let nv = v.iter().map(|x| x * x).sum::<f64>().sqrt();
    r.iter().map(|x| x * x).sum::<f64>().sqrt() / nv.max(1e-300)
}

pub fn mesh_with(rest: &TriMesh, positions: Vec<DVec3>) -> TriMesh {
    TriMesh {
        positions,
        triangles: rest.triangles.clone(),
    }
}

/// The minimal-norm (KKT) check of `tests/volume.rs`, shared: solves `correction` on `lattice`,
/// then replays the passes; before each, α from the paper's face formula (eq. 10) on the
/// positions the previous passes left. Every pass's offsets must lie in the span of `ω⁻¹α` and
/// the weighted drag rows (the stationarity condition of the minimal weighted-norm problem), and
/// replaying them must give the corrected lattice.
pub fn check_kkt_minimal_norm(
    mesh: &TriMesh,
    lattice: &Lattice,
    correction: &isovol::corrector::Correction,
    name: &str,
) {
    let mut d = isovol::corrector::Deformer::new(mesh, lattice).unwrap();
    let s = d.solve(lattice, correction).unwrap();
    let inv: Vec<f64> = match &correction.weights {
        Some(w) => w.inverse().to_vec(),
        None => vec![1.0; lattice.node_count()],
    };
    let mut current = lattice.clone();
    for pass in &s.report.passes {
        let a = pass.axis.index();
        let positions = d.deform(&current).unwrap();
        let mut span = Vec::new();
        if pass.volume {
            let alpha = paper_alpha(&current, mesh, &positions, a);
            span.push(
                alpha
                    .iter()
                    .zip(&inv)
                    .map(|(x, w)| x * w)
                    .collect::<Vec<_>>(),
            );
        }
        for c in &correction.constraints {
            let mut row = vec![0.0; lattice.node_count()];
            for (v, w) in c.source.vertex_weights(mesh).unwrap() {
                let u = lattice.frame().param(mesh.positions[v as usize]);
                for (n, b) in lattice.basis_row(u) {
                    row[n] += w * b * inv[n];
                }
            }
            span.push(row);
        }
        let dist = relative_distance_from_span(&pass.offsets, &span);
        assert!(
            dist < 1e-10,
            "{name} pass {}: offsets off the KKT span by {dist:e}",
            pass.axis
        );
        let axis = lattice.frame().axes[a];
        for (p, o) in current.points_mut().iter_mut().zip(&pass.offsets) {
            *p += axis * *o;
        }
    }
    let scale = lattice.frame().size.max_element();
    for (p, q) in current.points().iter().zip(s.lattice.points()) {
        assert!(p.distance(*q) < 1e-12 * scale.max(1.0), "{name}");
    }
}

/// `data/meshes/` (fetched by `scripts/fetch-meshes.sh`), or `None` when it is missing and
/// `ISOVOL_SKIP_REAL_MESHES` says that is fine; a missing folder fails the test otherwise.
pub fn real_mesh_dir() -> Option<&'static std::path::Path> {
    let dir = std::path::Path::new("data/meshes");
    if !dir.exists() {
        if std::env::var_os("ISOVOL_SKIP_REAL_MESHES").is_some() {
            return None;
        }
        panic!("data/meshes is missing: run scripts/fetch-meshes.sh");
    }
    Some(dir)
}

// Float draws of the shared generator: here, not in `shared.rs`, as only these tests use them.
impl Lcg {
    /// Uniform in `[0, 1)`.
    pub fn unit(&mut self) -> f64 {
        self.next_u64() as f64 / (1u64 << 53) as f64
    }

    /// Uniform in `[-1, 1)`.
    pub fn signed(&mut self) -> f64 {
        2.0 * self.unit() - 1.0
    }
}
