//! Shared helpers for the integration tests: an independent implementation of the paper's
//! face-based coefficients (eq. 10), and lattice builders.
#![allow(dead_code)]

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

pub fn diagonal(mesh: &TriMesh) -> f64 {
    let (lo, hi) = mesh.bounds().unwrap();
    lo.distance(hi)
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
