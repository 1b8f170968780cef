//! Exact volume preservation on real meshes from `data/meshes/` (put there by
//! `scripts/fetch-meshes.sh`): every preset on three lattice kinds, the minimal-norm (KKT)
//! property on one mesh, and a localised drag on the armadillo.
//!
//! Set `ISOVOL_SKIP_REAL_MESHES=1` to skip when the meshes cannot be fetched. Run with
//! `--nocapture` to see the table.

use std::path::{Path, PathBuf};

use crate::common::*;
use isovol::corrector::{Correction, Deformer, NodeWeights, PointConstraint, SurfacePoint};
use isovol::ffd::{Lattice, LatticeOptions, presets};
use isovol::mesh::io::read_mesh;
use isovol::mesh::{TriMesh, signed_volume, validate};
use isovol::spline::{BasisKind, KnotKind};
use isovol::{Axis, DVec3};

/// The closed meshes: the seven the brief names first, then the other closed ones the fetch
/// script provides (several shells, zero-area faces).
const MESHES: &[&str] = &[
    "armadillo.off",
    "bunny00.off",
    "refined_elephant.off",
    "knot1.off",
    "fandisk.off",
    "bear.off",
    "stanford-bunny.off",
    "elephant.off",
    "man.off",
    "knot2.off",
    "rotor.off",
    "bones.off",
    "mpi.off",
    "sphere.ply",
];

fn meshes_dir() -> Option<PathBuf> {
    if std::env::var("ISOVOL_SKIP_REAL_MESHES").is_ok_and(|v| v == "1") {
        eprintln!("ISOVOL_SKIP_REAL_MESHES=1: skipping the real-mesh volume tests");
        return None;
    }
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/meshes");
    assert!(
        dir.is_dir(),
        "{} is missing: run `bash scripts/fetch-meshes.sh` first (or set \
         ISOVOL_SKIP_REAL_MESHES=1 to skip the real-mesh tests)",
        dir.display()
    );
    Some(dir)
}

fn load(dir: &Path, name: &str) -> TriMesh {
    let path = dir.join(name);
    assert!(
        path.is_file(),
        "{} is missing: run `bash scripts/fetch-meshes.sh` (or set ISOVOL_SKIP_REAL_MESHES=1)",
        path.display()
    );
    let mesh = read_mesh(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
    assert!(validate(&mesh).closed, "{name} should be closed");
    mesh
}

/// The three lattice kinds of the brief.
fn lattice_kinds() -> Vec<(&'static str, LatticeOptions)> {
    let cubic = LatticeOptions::default();
    let mut quadratic = LatticeOptions::default();
    quadratic.dims = [6, 8, 7];
    quadratic.degree = [2, 2, 2];
    quadratic.basis = BasisKind::BSpline(KnotKind::Clamped);
    let mut bernstein = LatticeOptions::default();
    bernstein.dims = [5, 5, 5];
    bernstein.basis = BasisKind::Bernstein;
    vec![
        ("uniform cubic 10³", cubic),
        ("clamped quadratic 6×8×7", quadratic),
        ("bernstein 5³", bernstein),
    ]
}

const PRESETS: [&str; 4] = ["twist 120", "bend 60", "squash 0.6", "combination"];

fn apply(lattice: &mut Lattice, preset: &str) {
    match preset {
        "twist 120" => presets::twist(lattice, Axis::W, 120.0),
        "bend 60" => presets::bend(lattice, Axis::U, 60.0),
        "squash 0.6" => presets::squash(lattice, Axis::V, 0.6),
        "combination" => {
            presets::squash(lattice, Axis::W, 0.7);
            presets::taper(lattice, Axis::V, 1.4);
            presets::twist(lattice, Axis::W, 90.0);
            presets::bend(lattice, Axis::U, 45.0);
        }
        _ => unreachable!(),
    }
}

#[test]
fn real_meshes_keep_their_volume_exactly() {
    let Some(dir) = meshes_dir() else { return };
    println!();
    println!(
        "| {:<20} | {:>8} | {:<11} | {:<23} | {:>14} | {:>16} |",
        "mesh", "vertices", "preset", "basis", "plain change %", "corrected error"
    );
    println!(
        "|{:-<22}|{:->10}|{:-<13}|{:-<25}|{:->16}|{:->18}|",
        "", ":", "", "", ":", ":"
    );
    let mut worst: (f64, String) = (0.0, String::new());
    let mut cases = 0;
    for name in MESHES {
        let mesh = load(&dir, name);
        let center = mesh.centroid();
        let rest = signed_volume(&mesh.positions, &mesh.triangles, center);
        assert!(rest > 0.0, "{name}: rest volume {rest}");
        for (basis, options) in lattice_kinds() {
            let at_rest = fit(&mesh, &options);
            let mut deformer = Deformer::new(&mesh, &at_rest).unwrap();
            assert_eq!(
                deformer.embedding().inside().len(),
                mesh.vertex_count(),
                "{name}: the fitted box holds every vertex"
            );
            assert!(
                (deformer.rest_volume() - rest).abs() <= 1e-13 * rest,
                "{name}: deformer rest volume {} vs {rest}",
                deformer.rest_volume()
            );
            for preset in PRESETS {
                let mut lattice = at_rest.clone();
                apply(&mut lattice, preset);
                let s = deformer
                    .solve(&lattice, &Correction::default())
                    .unwrap_or_else(|e| panic!("{name} {preset} {basis}: {e}"));
                let label = format!("{name} {preset} {basis}");
                // Independently measured, in world space, about the rest centroid.
                let plain = deformer.deform(&lattice).unwrap();
                let plain_volume = signed_volume(&plain, &mesh.triangles, center);
                let corrected = signed_volume(&s.positions, &mesh.triangles, center);
                let error = (corrected - rest).abs() / rest;
                let change = plain_volume / rest - 1.0;
                println!(
                    "| {:<20} | {:>8} | {:<11} | {:<23} | {:>+14.3} | {:>16.2e} |",
                    name,
                    mesh.vertex_count(),
                    preset,
                    basis,
                    100.0 * change,
                    error
                );
                assert!(error <= 1e-12, "{label}: relative volume error {error:e}");
                assert!(s.report.relative_error <= 1e-12, "{label}");
                assert!(
                    (s.report.plain_volume - plain_volume).abs() <= 1e-12 * rest,
                    "{label}: report plain {} vs measured {plain_volume}",
                    s.report.plain_volume
                );
                if preset == "squash 0.6" {
                    assert!(
                        (change + 0.4).abs() < 1e-9,
                        "{label}: squash 0.6 is linear, so the plain FFD scales the volume by \
                         exactly 0.6; got {change}"
                    );
                }
                assert!(s.positions.iter().all(|p| p.is_finite()), "{label}");
                if error > worst.0 {
                    worst = (error, label);
                }
                cases += 1;
            }
        }
    }
    println!(
        "\n{cases} cases, worst corrected error {:.2e} ({})",
        worst.0, worst.1
    );
    assert_eq!(cases, MESHES.len() * 12);
}

#[test]
fn offsets_are_minimal_norm_on_a_real_mesh() {
    let Some(dir) = meshes_dir() else { return };
    let mesh = load(&dir, "knot1.off");
    for (basis, options) in lattice_kinds() {
        let mut lattice = fit(&mesh, &options);
        apply(&mut lattice, "combination");
        check_kkt_minimal_norm(&mesh, &lattice, &Correction::default(), basis);
        check_kkt_minimal_norm(
            &mesh,
            &lattice,
            &Correction::default().with_axes("zx").unwrap(),
            &format!("{basis} zx"),
        );
    }
    // Weighted, with a drag, on the default lattice.
    let mut lattice = fit(&mesh, &LatticeOptions::default());
    apply(&mut lattice, "twist 120");
    let v = 17u32;
    let p = mesh.positions[v as usize];
    let mut c = Correction::default();
    c.weights = Some(NodeWeights::falloff(&lattice, p, 0.2 * diagonal(&mesh)).unwrap());
    c.constraints = vec![PointConstraint {
        source: SurfacePoint::Vertex(v),
        target: p + DVec3::new(0.02, 0.03, -0.01) * diagonal(&mesh),
    }];
    check_kkt_minimal_norm(&mesh, &lattice, &c, "knot1 weighted drag");
}

#[test]
fn localised_drag_on_the_armadillo() {
    let Some(dir) = meshes_dir() else { return };
    let mesh = load(&dir, "armadillo.off");
    let diag = diagonal(&mesh);
    let center = mesh.centroid();
    let rest = signed_volume(&mesh.positions, &mesh.triangles, center);
    // The vertex farthest from the centroid (a limb tip), pulled outward by 5% of the diagonal.
    let v = (0..mesh.vertex_count())
        .max_by(|&a, &b| {
            let da = mesh.positions[a].distance(center);
            da.total_cmp(&mesh.positions[b].distance(center))
        })
        .unwrap();
    let source = mesh.positions[v];
    let target = source + (source - center).normalize() * 0.05 * diag;
    let lattice = fit(&mesh, &LatticeOptions::default());
    let mut d = Deformer::new(&mesh, &lattice).unwrap();
    let mut c = Correction::default();
    c.constraints = vec![PointConstraint {
        source: SurfacePoint::Vertex(v as u32),
        target,
    }];
    // Uniform weights first, for comparison.
    let uniform = d.solve(&lattice, &c).unwrap();
    // Falloff radius: one node spacing (about 0.1 of the diagonal on the 10³ lattice).
    let radius = 0.1 * diag;
    c.weights = Some(NodeWeights::falloff(&lattice, source, radius).unwrap());
    let s = d.solve(&lattice, &c).unwrap();

    for (label, s) in [("uniform", &uniform), ("falloff", &s)] {
        let reached = s.positions[v];
        assert!(
            reached.distance(target) <= 1e-12 * diag,
            "{label}: vertex ended {:e} from the target",
            reached.distance(target)
        );
        assert!(s.report.constraint_residual <= 1e-12 * diag, "{label}");
        let vol = signed_volume(&s.positions, &mesh.triangles, center);
        assert!(
            (vol - rest).abs() <= 1e-12 * rest,
            "{label}: volume error {:e}",
            (vol - rest).abs() / rest
        );
        assert!(s.report.relative_error <= 1e-12, "{label}");
    }

    // Node moves against distance from the drag source.
    let moves = |s: &isovol::corrector::Solution| -> Vec<(f64, f64)> {
        lattice
            .points()
            .iter()
            .zip(s.lattice.points())
            .map(|(p, q)| (p.distance(source), p.distance(*q)))
            .collect()
    };
    let nearest_move = |m: &[(f64, f64)]| m.iter().min_by(|a, b| a.0.total_cmp(&b.0)).unwrap().1;
    let far_move = |m: &[(f64, f64)], k: f64| {
        m.iter()
            .filter(|(dist, _)| *dist > k * radius)
            .map(|x| x.1)
            .fold(0.0, f64::max)
    };
    let (mf, mu) = (moves(&s), moves(&uniform));
    let near = nearest_move(&mf);
    assert!(
        near > 0.05 * diag,
        "the nearest node carries the drag ({near})"
    );
    println!(
        "\narmadillo drag: vertex {v}, |drag| = {:.3} (5% of diagonal {diag:.1}), falloff radius {radius:.2}",
        0.05 * diag
    );
    println!(
        "| beyond | nodes | falloff: max move / nearest | uniform: max move / nearest | e^-k |"
    );
    println!("|---:|---:|---:|---:|---:|");
    for k in [3.0, 5.0, 7.0, 9.0] {
        println!(
            "| {k} radii | {} | {:.2e} | {:.2e} | {:.2e} |",
            mf.iter().filter(|m| m.0 > k * radius).count(),
            far_move(&mf, k) / near,
            far_move(&mu, k) / nearest_move(&mu),
            (-k).exp()
        );
    }
    // ω = exp(d/r), so a node's offset carries the factor ω⁻¹ = e^{-d/r}: about 5% at 3 radii
    // (so "< 1e-3 beyond 3 radii" cannot hold for this weight), below 1e-3 from 7 radii on.
    let k = 7.0;
    let beyond = mf.iter().filter(|m| m.0 > k * radius).count();
    assert!(beyond > 100, "{beyond} nodes beyond {k} radii");
    let far = far_move(&mf, k);
    assert!(
        far < 1e-3 * near,
        "falloff: nodes beyond {k} radii moved {far:e}, the nearest node {near:e}"
    );
    // Without the falloff the same nodes move much more.
    assert!(
        far_move(&mu, k) > 10.0 * far,
        "uniform {:e} vs falloff {far:e}",
        far_move(&mu, k)
    );
}
