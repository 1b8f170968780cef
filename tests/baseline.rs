//! The paper's scheme ([`PaperBaseline`]) against the rest volume, the fast [`Deformer`], and the
//! paper's sparsity figures.

use isovol::baseline::PaperBaseline;
use isovol::ffd::{Lattice, LatticeOptions, presets};
use isovol::mesh::primitives::{icosphere, torus};
use isovol::mesh::{TriMesh, signed_volume};
use isovol::volume::{Correction, Deformer};
use isovol::{Axis, DVec3, DegenerateKind, Error};

fn fit(mesh: &TriMesh) -> Lattice {
    let (lo, hi) = mesh.bounds().unwrap();
    Lattice::fit(lo, hi, &LatticeOptions::default()).unwrap()
}

fn diagonal(mesh: &TriMesh) -> f64 {
    let (lo, hi) = mesh.bounds().unwrap();
    lo.distance(hi)
}

fn cases() -> Vec<(&'static str, TriMesh, Lattice)> {
    let mut out = Vec::new();
    for (name, mesh) in [
        ("icosphere", icosphere(12, 1.0, DVec3::ZERO)),
        ("torus", torus(1.0, 0.35, 48, 24)),
    ] {
        let mut twisted = fit(&mesh);
        presets::twist(&mut twisted, Axis::W, 120.0);
        let mut squashed = fit(&mesh);
        presets::squash(&mut squashed, Axis::W, 0.55);
        let mut both = fit(&mesh);
        presets::squash(&mut both, Axis::U, 0.7);
        presets::twist(&mut both, Axis::V, 90.0);
        out.push((name, mesh.clone(), twisted));
        out.push((name, mesh.clone(), squashed));
        out.push((name, mesh, both));
    }
    out
}

fn relative_error(mesh: &TriMesh, positions: &[DVec3]) -> f64 {
    let rest = mesh.signed_volume();
    let now = signed_volume(positions, &mesh.triangles, mesh.centroid());
    (now - rest).abs() / rest.abs()
}

#[test]
fn corrected_volume_is_exact() {
    for (name, mesh, lattice) in cases() {
        let mut b = PaperBaseline::new(&mesh, &lattice).unwrap();
        let r = b.solve(&lattice, &Axis::ALL).unwrap();
        let plain_error = (r.plain_volume - r.rest_volume).abs() / r.rest_volume;
        assert!(
            plain_error > 1e-3,
            "{name}: the preset must change the volume"
        );
        let e = relative_error(&mesh, &r.positions);
        assert!(e <= 1e-12, "{name}: relative volume error {e:e}");
        let e = (r.corrected_volume - r.rest_volume).abs() / r.rest_volume;
        assert!(e <= 1e-12, "{name}: reported relative volume error {e:e}");
        assert_eq!(r.per_pass.len(), 3);
    }
}

#[test]
fn matches_the_fast_deformer() {
    for (name, mesh, lattice) in cases() {
        let tolerance = 1e-10 * diagonal(&mesh);
        let mut b = PaperBaseline::new(&mesh, &lattice).unwrap();
        let mut d = Deformer::new(&mesh, &lattice).unwrap();
        for axes in ["xyz", "xy", "z", "zx"] {
            let correction = Correction::default().with_axes(axes).unwrap();
            let fast = d.solve(&lattice, &correction).unwrap();
            let slow = b.solve(&lattice, &correction.axes).unwrap();
            let worst = fast
                .positions
                .iter()
                .zip(&slow.positions)
                .map(|(p, q)| p.distance(*q))
                .fold(0.0, f64::max);
            assert!(
                worst <= tolerance,
                "{name} {axes}: positions differ by {worst:e}"
            );
            let worst = fast
                .lattice
                .points()
                .iter()
                .zip(slow.lattice.points())
                .map(|(p, q)| p.distance(*q))
                .fold(0.0, f64::max);
            assert!(
                worst <= tolerance,
                "{name} {axes}: lattices differ by {worst:e}"
            );
            let rel = |x: f64, y: f64| (x - y).abs() / y.abs();
            assert!(rel(slow.plain_volume, fast.report.plain_volume) < 1e-12);
            assert!(rel(slow.rest_volume, fast.report.rest_volume) < 1e-13);
            for (s, f) in slow.per_pass.iter().zip(&fast.report.passes) {
                assert_eq!(s.axis, Some(f.axis));
                assert!(rel(s.sum_alpha2, f.sum_alpha2) < 1e-10, "{name} {axes}");
            }
        }
    }
}

#[test]
fn sparsity_matches_the_paper() {
    let sphere = icosphere(12, 1.0, DVec3::ZERO);
    let donut = torus(1.0, 0.35, 48, 24);
    // The paper's own sphere: an icosahedron subdivided 4 times (5,120 faces, table 1: 322,598
    // non-zeros, 6.3 %).
    let paper_sphere = icosphere(16, 1.0, DVec3::ZERO);
    for (name, mesh) in [
        ("icosphere", sphere),
        ("torus", donut),
        ("paper sphere", paper_sphere),
    ] {
        let lattice = fit(&mesh);
        let b = PaperBaseline::new(&mesh, &lattice).unwrap();
        let f = mesh.face_count();
        let nnz = b.nnz();
        println!(
            "{name}: F = {f}, nnz = {nnz} ({:.2} per face, density {:.2} %), {:.1} MB matrix, \
             {:.1} MB vertex lists",
            nnz as f64 / f as f64,
            100.0 * b.density(),
            b.matrix_bytes() as f64 / 1e6,
            b.vertex_basis_bytes() as f64 / 1e6,
        );
        assert_eq!((b.rows(), b.cols()), (1000, f));
        assert!(nnz >= 27 * f && nnz <= 64 * 3 * f, "{name}: nnz {nnz}");
        assert!(nnz >= 20 * f);
        assert_eq!(
            b.memory_bytes(),
            b.matrix_bytes() + b.vertex_basis_bytes(),
            "{name}"
        );

        // Every column of B sums to 3/6 (partition of unity at each of the face's vertices);
        // every row's columns ascend; every vertex has at most 64 products summing to 1.
        let (row_ptr, col, value) = b.matrix();
        let mut column_sum = vec![0.0; f];
        for r in 0..b.rows() {
            let (s, e) = (row_ptr[r], row_ptr[r + 1]);
            assert!(col[s..e].windows(2).all(|w| w[0] < w[1]), "{name} row {r}");
            for k in s..e {
                column_sum[col[k] as usize] += value[k];
            }
        }
        for (j, s) in column_sum.iter().enumerate() {
            assert!((s - 0.5).abs() < 1e-13, "{name}: column {j} sums to {s}");
        }
        for v in 0..mesh.vertex_count() {
            let (nodes, values) = b.vertex_basis(v);
            assert!(nodes.len() <= 64 && nodes.windows(2).all(|w| w[0] < w[1]));
            assert!((values.iter().sum::<f64>() - 1.0).abs() < 1e-13);
        }
        if name == "paper sphere" {
            // Table 1 reports ≈ 63 non-zeros per face on the 10³ grid.
            let per_face = nnz as f64 / f as f64;
            assert!((55.0..=80.0).contains(&per_face), "{per_face}");
        }
    }
}

#[test]
fn passes_follow_the_axes() {
    for (name, mesh, lattice) in cases() {
        let mut b = PaperBaseline::new(&mesh, &lattice).unwrap();
        let plain = b.solve(&lattice, &[]).unwrap();
        assert!(plain.per_pass.is_empty());
        assert_eq!(plain.plain_volume, plain.corrected_volume);
        assert_eq!(plain.lattice, lattice);

        let r = b.solve(&lattice, &[Axis::U, Axis::V]).unwrap();
        assert_eq!(r.per_pass.len(), 2, "{name}");
        assert_eq!(r.per_pass[0].axis, Some(Axis::U));
        assert_eq!(r.per_pass[1].axis, Some(Axis::V));
        for p in &r.per_pass {
            assert!(p.sum_alpha2 > 0.0, "{name}");
            assert!(p.volume_ms >= 0.0 && p.spmv_ms >= 0.0 && p.update_ms >= 0.0);
        }
        assert!(relative_error(&mesh, &r.positions) <= 1e-12, "{name}");
        // z is untouched exactly: vertices and lattice.
        for (p, q) in r.positions.iter().zip(&plain.positions) {
            assert_eq!(p.z, q.z, "{name}");
        }
        for (p, q) in r.lattice.points().iter().zip(lattice.points()) {
            assert_eq!(p.z, q.z, "{name}");
        }
        assert!(
            r.positions
                .iter()
                .zip(&plain.positions)
                .any(|(p, q)| p.x != q.x)
        );

        let r = b.solve(&lattice, &[Axis::W]).unwrap();
        assert_eq!(r.per_pass.len(), 1);
        assert!(relative_error(&mesh, &r.positions) <= 1e-12, "{name}");
        for (p, q) in r.positions.iter().zip(&plain.positions) {
            assert_eq!((p.x, p.y), (q.x, q.y), "{name}");
        }
    }
}

#[test]
fn degenerate_and_mismatched_inputs() {
    let mesh = icosphere(6, 1.0, DVec3::ZERO);
    // A lattice far away from the mesh: no vertex inside, Σα² = 0.
    let far = Lattice::fit(
        DVec3::splat(10.0),
        DVec3::splat(11.0),
        &LatticeOptions::default(),
    )
    .unwrap();
    let mut b = PaperBaseline::new(&mesh, &far).unwrap();
    assert_eq!(b.nnz(), 0);
    match b.solve(&far, &[Axis::V]) {
        Err(Error::Degenerate {
            axis: Axis::V,
            kind: DegenerateKind::ZeroVolumeGradient,
        }) => {}
        other => panic!("expected a degenerate error, got {other:?}"),
    }
    let r = b.solve(&far, &[]).unwrap();
    assert_eq!(r.positions, mesh.positions);

    let lattice = fit(&mesh);
    assert!(matches!(
        b.solve(&lattice, &Axis::ALL),
        Err(Error::InvalidArgument { .. })
    ));

    // At rest the output is the input, bit for bit, and the volume already the reference.
    let mut b = PaperBaseline::new(&mesh, &lattice).unwrap();
    let r = b.solve(&lattice, &[]).unwrap();
    assert_eq!(r.positions, mesh.positions);
    let r = b.solve(&lattice, &Axis::ALL).unwrap();
    assert!(relative_error(&mesh, &r.positions) <= 1e-13);

    // An open mesh cannot be volume-corrected.
    let mut open = mesh.clone();
    open.triangles.pop();
    let mut b = PaperBaseline::new(&open, &lattice).unwrap();
    assert!(matches!(
        b.solve(&lattice, &Axis::ALL),
        Err(Error::NotClosed { .. })
    ));
    assert!(b.solve(&lattice, &[]).is_ok());
}

/// Timing on a dragon-sized icosphere (437 K vertices, 874 K faces) with a 10³ lattice:
/// `cargo test --release --test baseline -- --ignored --nocapture`.
#[test]
#[ignore]
fn timing_437k() {
    let mesh = icosphere(209, 1.0, DVec3::ZERO);
    let mut lattice = fit(&mesh);
    presets::twist(&mut lattice, Axis::W, 90.0);
    presets::squash(&mut lattice, Axis::W, 0.7);
    let t = std::time::Instant::now();
    let mut b = PaperBaseline::new(&mesh, &lattice).unwrap();
    let setup = t.elapsed().as_secs_f64() * 1e3;
    println!(
        "V = {}, F = {}, N = {}: nnz = {} ({:.2}/face, density {:.2} %), matrix {:.1} MB, \
         vertex lists {:.1} MB, total {:.1} MB; set-up {setup:.0} ms (internal {:.0} ms)",
        mesh.vertex_count(),
        mesh.face_count(),
        b.rows(),
        b.nnz(),
        b.nnz() as f64 / mesh.face_count() as f64,
        100.0 * b.density(),
        b.matrix_bytes() as f64 / 1e6,
        b.vertex_basis_bytes() as f64 / 1e6,
        b.memory_bytes() as f64 / 1e6,
        b.setup_ms(),
    );
    let mut d = Deformer::new(&mesh, &lattice).unwrap();
    let correction = Correction::default();
    for round in 0..3 {
        let t = std::time::Instant::now();
        let r = b.solve(&lattice, &Axis::ALL).unwrap();
        let slow = t.elapsed().as_secs_f64() * 1e3;
        let t = std::time::Instant::now();
        let s = d.solve(&lattice, &correction).unwrap();
        let fast = t.elapsed().as_secs_f64() * 1e3;
        println!(
            "round {round}: baseline xyz {slow:.1} ms wall (ffd {:.1} + passes, frame {:.1}, \
             total {:.1}); fast Deformer {fast:.1} ms wall (total {:.1}); ratio {:.1}×; \
             baseline rel. error {:.1e}",
            r.ffd_ms,
            r.frame_ms(),
            r.total_ms,
            s.report.times.total_ms,
            slow / fast,
            (r.corrected_volume - r.rest_volume).abs() / r.rest_volume,
        );
        let ft = &s.report.times;
        println!(
            "  fast: ffd {:.1} ms, measure {:.1} ms, output {:.1} ms",
            ft.ffd_ms, ft.measure_ms, ft.output_ms
        );
        for p in &ft.passes {
            println!(
                "  fast pass: gradient {:.1} ms, alpha {:.1} ms, solve {:.1} ms, update {:.1} ms",
                p.gradient_ms, p.alpha_ms, p.solve_ms, p.update_ms
            );
        }
        for p in &r.per_pass {
            println!(
                "  pass {:?}: volume {:.1} ms, face terms {:.1} ms, spmv {:.1} ms, \
                 sum sq {:.3} ms, update {:.1} ms",
                p.axis, p.volume_ms, p.face_terms_ms, p.spmv_ms, p.sum_sq_ms, p.update_ms
            );
        }
    }
}
