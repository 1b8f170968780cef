//! The fold check (`Deformer::fold_check`: a per-cell bound, per-vertex Jacobians only where it
//! cannot decide) against the plain per-vertex check (`Lattice::folds_at` at every vertex), on
//! the corrected lattices of the parity matrix and on lattices made to fold.
#![cfg(not(target_arch = "wasm32"))]

use crate::common::parity;

use isovol::Axis;
use isovol::corrector::{Correction, Deformer};
use isovol::ffd::{Lattice, presets};
use isovol::mesh::TriMesh;

fn brute_force(lattice: &Lattice, mesh: &TriMesh) -> Vec<u32> {
    (0..mesh.vertex_count() as u32)
        .filter(|&v| lattice.folds_at(mesh.positions[v as usize]))
        .collect()
}

#[test]
fn fold_check_finds_exactly_the_vertices_a_per_vertex_check_finds() {
    let mut with_folds = 0;
    let mut cases = 0;
    for case in parity::cases(&[]) {
        let Ok(mut d) = Deformer::new(&case.mesh, &case.lattice) else {
            continue;
        };
        let mut lattices = vec![("user".to_string(), case.lattice.clone())];
        if let Ok(s) = d.solve(&case.lattice, &case.correction) {
            lattices.push(("corrected".into(), s.lattice));
        }
        // Made to fold: a strong twist, and the lattice mirrored through its centre plane.
        let mut twisted = case.lattice.clone();
        presets::twist(&mut twisted, Axis::W, 400.0);
        lattices.push(("twisted 400°".into(), twisted));
        let mut mirrored = case.lattice.clone();
        let frame = *mirrored.frame();
        let mid = frame.origin + frame.axes[0] * (0.5 * frame.size.x);
        for p in mirrored.points_mut() {
            *p -= frame.axes[0] * (2.0 * (*p - mid).dot(frame.axes[0]));
        }
        lattices.push(("mirrored".into(), mirrored));
        for (which, lattice) in lattices {
            let check = d.fold_check(&lattice).unwrap();
            let expected = brute_force(&lattice, &case.mesh);
            assert_eq!(check.folded, expected, "{} ({which})", case.name);
            assert!(check.cells_decided <= check.cells);
            with_folds += !expected.is_empty() as usize;
            cases += 1;
        }
    }
    assert!(
        with_folds >= 10,
        "only {with_folds} of {cases} lattices fold"
    );
}

#[test]
fn the_bound_decides_every_cell_at_rest_and_of_a_moderate_edit_before_and_after_correction() {
    use isovol::ffd::LatticeOptions;
    use isovol::spline::{BasisKind, KnotKind};
    let mesh = isovol::mesh::primitives::icosphere(40, 1.0, isovol::DVec3::ZERO);
    let (lo, hi) = mesh.bounds().unwrap();
    // Every cubic lattice: the uniform B-spline (Bézier form from the paper's matrix), clamped
    // knots (Bézier form by blossoming, other matrices at the boundary cells) and Bernstein.
    let mut clamped = LatticeOptions::default();
    clamped.basis = BasisKind::BSpline(KnotKind::Clamped);
    clamped.dims = [6, 5, 7];
    let mut bernstein = LatticeOptions::default();
    bernstein.basis = BasisKind::Bernstein;
    bernstein.dims = [4, 4, 4];
    for (name, options) in [
        ("uniform", LatticeOptions::default()),
        ("clamped", clamped),
        ("Bernstein", bernstein),
    ] {
        let mut lattice = Lattice::fit(lo, hi, &options).unwrap();
        let d = Deformer::new(&mesh, &lattice).unwrap();
        let rest = d.fold_check(&lattice).unwrap();
        assert!(
            rest.folded.is_empty() && rest.vertices_evaluated == 0,
            "{name}: {rest:?}"
        );
        presets::squash(&mut lattice, Axis::W, 0.7);
        presets::twist(&mut lattice, Axis::W, 60.0);
        let edited = d.fold_check(&lattice).unwrap();
        assert!(edited.folded.is_empty());
        assert_eq!(edited.vertices_evaluated, 0, "{name}: {edited:?}");
        assert_eq!(brute_force(&lattice, &mesh), edited.folded);
        // The corrected lattice's control net is far rougher (offsets follow the surface), but
        // its cells' Bézier forms still decide.
        let mut d = d;
        let corrected = d.solve(&lattice, &Correction::default()).unwrap().lattice;
        let check = d.fold_check(&corrected).unwrap();
        assert!(
            check.folded.is_empty() && check.vertices_evaluated == 0,
            "{name}: {check:?}"
        );
        assert_eq!(brute_force(&corrected, &mesh), check.folded);
    }
}
