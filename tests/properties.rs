//! Property tests (proptest): random closed meshes (perturbed, rotated, translated, scaled
//! icospheres; tori with random radii) under random lattices of every basis, with node moves
//! bounded so the lattice does not fold (positive Jacobian determinant at every vertex).
//!
//! - the corrected volume is exact: relative error ≤ 1e-12;
//! - each pass's offsets are the minimal-norm solution: they lie in the span of ω⁻¹α (α from
//!   the paper's face formula, computed independently in `tests/common`) and the drag rows;
//! - drags land on their targets to 1e-12 × the bounding-box diagonal;
//! - the rest lattice is the identity, bit for bit;
//! - export → import keeps positions bit-exactly for OBJ, PLY (binary double and ASCII) and
//!   OFF, and to the nearest `f32` for glTF/GLB and STL.
//!
//! Case counts keep the file well under a minute in release mode.
#![cfg(not(target_arch = "wasm32"))]

use crate::common::*;
use isovol::corrector::{Correction, Deformer, NodeWeights, PointConstraint, SurfacePoint};
use isovol::ffd::{Lattice, LatticeOptions};
use isovol::mesh::TriMesh;
use isovol::mesh::io::{MeshFormat, read_mesh_bytes, write_mesh_bytes, write_ply_ascii};
use isovol::mesh::primitives::{icosphere, torus};
use isovol::spline::{BasisKind, KnotKind};
use isovol::{Axis, DVec3};
use proptest::prelude::*;

fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        // No proptest-regressions/ files in the source tree; a failure prints its inputs.
        failure_persistence: None,
        max_global_rejects: 4096,
        ..ProptestConfig::default()
    }
}

/// Parameters of a random closed mesh.
#[derive(Debug, Clone)]
struct MeshParams {
    torus: bool,
    /// Icosphere frequency, or torus ring segments / 4.
    resolution: u32,
    /// Radial noise amplitude (icosphere), fraction of the radius: up to 20%.
    noise: f64,
    /// Minor / major radius (torus).
    ratio: f64,
    seed: u64,
    angles: [f64; 3],
    /// Translation in units of the mesh size.
    translation: [f64; 3],
    log10_scale: f64,
}

fn mesh_params() -> impl Strategy<Value = MeshParams> {
    (
        any::<bool>(),
        2u32..=10,
        0.0..0.2f64,
        0.15..0.8f64,
        any::<u64>(),
        [-3.2..3.2f64, -3.2..3.2f64, -3.2..3.2f64],
        [-10.0..10.0f64, -10.0..10.0f64, -10.0..10.0f64],
        -3.0..3.0f64,
    )
        .prop_map(
            |(torus, resolution, noise, ratio, seed, angles, translation, log10_scale)| {
                MeshParams {
                    torus,
                    resolution,
                    noise,
                    ratio,
                    seed,
                    angles,
                    translation,
                    log10_scale,
                }
            },
        )
}

fn build_mesh(p: &MeshParams) -> TriMesh {
    let mut rng = Lcg(p.seed | 1);
    let mut mesh = if p.torus {
        let major = 1.0 + rng.unit() * 2.0;
        torus(
            major,
            major * p.ratio,
            4 * p.resolution + 4,
            2 * p.resolution + 3,
        )
    } else {
        let mut m = icosphere(p.resolution, 1.0, DVec3::ZERO);
        // Radial noise keeps the sphere star-shaped, so it stays closed and embedded.
        for v in &mut m.positions {
            *v *= 1.0 + p.noise * rng.signed();
        }
        m
    };
    let rotation =
        glam::DQuat::from_euler(glam::EulerRot::XYZ, p.angles[0], p.angles[1], p.angles[2]);
    let scale = 10f64.powf(p.log10_scale);
    let t = DVec3::from_array(p.translation) * scale;
    for v in &mut mesh.positions {
        *v = rotation * *v * scale + t;
    }
    mesh
}

/// Every basis: B-spline of degree 1..=5 with uniform or clamped knots, and Bernstein.
fn lattice_options(basis: usize, dims: [usize; 3]) -> LatticeOptions {
    let mut o = LatticeOptions::default();
    if basis == 10 {
        o.basis = BasisKind::Bernstein;
        o.dims = dims.map(|n| n.min(7));
    } else {
        let degree = basis / 2 + 1;
        o.basis = BasisKind::BSpline(if basis.is_multiple_of(2) {
            KnotKind::Uniform
        } else {
            KnotKind::Clamped
        });
        o.degree = [degree; 3];
        o.dims = dims.map(|n| n.max(degree + 1));
    }
    o
}

/// Moves every node by a random vector of length < `fraction` × the node spacing (the box size
/// over the node count per axis, the smallest spacing any basis here has), in the lattice
/// frame.
fn move_nodes(lattice: &mut Lattice, seed: u64, fraction: f64) {
    let mut rng = Lcg(seed | 1);
    let spacing = lattice.frame().size / DVec3::from_array(lattice.dims().map(|n| n as f64));
    let bound = fraction / 3f64.sqrt();
    for p in lattice.points_mut() {
        *p += DVec3::new(rng.signed(), rng.signed(), rng.signed()) * bound * spacing;
    }
}

fn no_fold(lattice: &Lattice, mesh: &TriMesh) -> bool {
    mesh.positions
        .iter()
        .all(|&p| lattice.jacobian(p).determinant() > 0.0)
}

fn axes_from(bits: u8, order: u8) -> Vec<Axis> {
    let mut axes: Vec<Axis> = Axis::ALL
        .iter()
        .copied()
        .filter(|a| bits & (1 << a.index()) != 0)
        .collect();
    if axes.is_empty() {
        axes.push(Axis::ALL[usize::from(order % 3)]);
    }
    let n = axes.len();
    axes.rotate_left(usize::from(order) % n);
    axes
}

/// A random closed mesh and a random non-folding lattice around it.
fn case(
    p: &MeshParams,
    basis: usize,
    dims: [usize; 3],
    seed: u64,
    fraction: f64,
) -> Option<(TriMesh, Lattice)> {
    let mesh = build_mesh(p);
    let mut lattice = fit(&mesh, &lattice_options(basis, dims));
    move_nodes(&mut lattice, seed, fraction);
    no_fold(&lattice, &mesh).then_some((mesh, lattice))
}

proptest! {
    #![proptest_config(config(1024))]

    #[test]
    fn corrected_volume_is_exact(
        p in mesh_params(),
        basis in 0usize..=10,
        dims in [4usize..=8, 4usize..=8, 4usize..=8],
        seed in any::<u64>(),
        fraction in 0.05..0.3f64,
        bits in 1u8..8,
        order in any::<u8>(),
    ) {
        let Some((mesh, lattice)) = case(&p, basis, dims, seed, fraction) else {
            return Err(TestCaseError::reject("the lattice folds"));
        };
        let mut correction = Correction::default();
        correction.axes = axes_from(bits, order);
        let mut d = Deformer::new(&mesh, &lattice).unwrap();
        let s = d.solve(&lattice, &correction).unwrap();
        let r = &s.report;
        prop_assert!(r.relative_error <= 1e-12, "relative error {:e}", r.relative_error);
        // The report's volume is measured independently of the passes; check it once more here
        // in world coordinates.
        let world = mesh_with(&mesh, s.positions.clone()).signed_volume();
        prop_assert!(
            (world - r.reference_volume).abs() <= 1e-12 * r.reference_volume.abs(),
            "world volume {world} vs reference {}", r.reference_volume
        );
    }
}

proptest! {
    #![proptest_config(config(256))]

    #[test]
    fn offsets_are_minimal_norm(
        p in mesh_params(),
        basis in 0usize..=10,
        dims in [4usize..=6, 4usize..=6, 4usize..=6],
        seed in any::<u64>(),
        fraction in 0.05..0.3f64,
        bits in 1u8..8,
        order in any::<u8>(),
        weighted in any::<bool>(),
        drag in proptest::option::of((any::<u32>(), 0.0..0.05f64)),
    ) {
        let Some((mesh, lattice)) = case(&p, basis, dims, seed, fraction) else {
            return Err(TestCaseError::reject("the lattice folds"));
        };
        let mut correction = Correction::default();
        correction.axes = axes_from(bits, order);
        let diag = diagonal(&mesh);
        if weighted {
            let center = mesh.positions[0];
            correction.weights = Some(NodeWeights::falloff(&lattice, center, 0.5 * diag).unwrap());
        }
        if let Some((face, offset)) = drag {
            let source = SurfacePoint::Face { face: face % mesh.face_count() as u32, bary: [0.2, 0.3, 0.5] };
            let at = source.position(&mesh, &mesh.positions).unwrap();
            correction.constraints.push(PointConstraint { source, target: at + DVec3::splat(offset * diag) });
        }
        // Solves, then replays every pass against α from the paper's eq. (10).
        check_kkt_minimal_norm(&mesh, &lattice, &correction, "property");
    }
}

proptest! {
    #![proptest_config(config(512))]

    #[test]
    fn drags_are_met(
        p in mesh_params(),
        basis in 0usize..=10,
        dims in [5usize..=8, 5usize..=8, 5usize..=8],
        seed in any::<u64>(),
        fraction in 0.0..0.3f64,
        bits in 0u8..8,
        drags in proptest::collection::vec((any::<u32>(), [0.0..1.0f64, 0.0..1.0f64], [-0.03..0.03f64, -0.03..0.03f64, -0.03..0.03f64]), 1..=3),
    ) {
        let Some((mesh, lattice)) = case(&p, basis, dims, seed, fraction) else {
            return Err(TestCaseError::reject("the lattice folds"));
        };
        let diag = diagonal(&mesh);
        let mut correction = Correction::default();
        correction.axes = if bits == 0 { Vec::new() } else { axes_from(bits, 0) };
        let mut sources: Vec<DVec3> = Vec::new();
        for (face, [a, b], offset) in drags {
            let (a, b) = if a + b > 1.0 { (1.0 - a, 1.0 - b) } else { (a, b) };
            let source = SurfacePoint::Face {
                face: face % mesh.face_count() as u32,
                bary: [a, b, 1.0 - a - b],
            };
            let at = source.position(&mesh, &mesh.positions).unwrap();
            // Well-separated drags: nearby ones are (nearly) dependent, a typed error.
            if sources.iter().any(|s| s.distance(at) < 0.25 * diag) {
                continue;
            }
            sources.push(at);
            correction.constraints.push(PointConstraint {
                source,
                target: at + DVec3::from_array(offset) * diag,
            });
        }
        let mut d = Deformer::new(&mesh, &lattice).unwrap();
        let s = d.solve(&lattice, &correction).unwrap();
        prop_assert!(
            s.report.constraint_residual <= 1e-12 * diag,
            "drag residual {:e} (diagonal {diag:e})", s.report.constraint_residual
        );
        for c in &correction.constraints {
            let reached = c.source.position(&mesh, &s.positions).unwrap();
            prop_assert!(reached.distance(c.target) <= 1e-12 * diag);
        }
        if !correction.axes.is_empty() {
            prop_assert!(s.report.relative_error <= 1e-12);
        }
    }
}

proptest! {
    #![proptest_config(config(256))]

    #[test]
    fn the_rest_lattice_is_the_identity_bit_for_bit(
        p in mesh_params(),
        basis in 0usize..=10,
        dims in [2usize..=9, 2usize..=9, 2usize..=9],
    ) {
        let mesh = build_mesh(&p);
        let lattice = fit(&mesh, &lattice_options(basis, dims));
        let mut d = Deformer::new(&mesh, &lattice).unwrap();
        prop_assert_eq!(&d.deform(&lattice).unwrap(), &mesh.positions);
        let s = d.solve(&lattice, &Correction::default().with_axes("none").unwrap()).unwrap();
        prop_assert_eq!(&s.positions, &mesh.positions);
        prop_assert_eq!(s.lattice.points(), lattice.points());
        for &v in mesh.positions.iter().take(40) {
            prop_assert_eq!(lattice.deform_point(v), v);
        }
        prop_assert_eq!(lattice.fold_count(&mesh.positions), 0);
    }
}

/// Finite `f64`s of every magnitude class: normal (any exponent), subnormal, zero.
fn any_coordinate() -> impl Strategy<Value = f64> + Clone {
    prop_oneof![
        4 => proptest::num::f64::NORMAL,
        1 => proptest::num::f64::SUBNORMAL,
        1 => proptest::num::f64::ZERO,
        4 => -1e3..1e3f64,
    ]
}

/// Coordinates inside the `f32` range (what glTF and STL can store).
fn f32_coordinate() -> impl Strategy<Value = f64> + Clone {
    prop_oneof![
        4 => -1e30..1e30f64,
        4 => -1.0..1.0f64,
        1 => proptest::num::f64::SUBNORMAL,
    ]
}

fn random_positions(
    coordinate: impl Strategy<Value = f64> + Clone,
) -> impl Strategy<Value = TriMesh> {
    proptest::collection::vec([coordinate.clone(), coordinate.clone(), coordinate], 3..60)
        .prop_flat_map(|ps| {
            let n = ps.len() as u32;
            (
                Just(ps.into_iter().map(DVec3::from_array).collect::<Vec<_>>()),
                proptest::collection::vec([0..n, 0..n, 0..n], 0..80),
            )
        })
        .prop_map(|(positions, triangles)| TriMesh {
            positions,
            triangles,
        })
}

proptest! {
    #![proptest_config(config(512))]

    #[test]
    fn f64_formats_round_trip_bit_exactly(mesh in random_positions(any_coordinate())) {
        for format in [MeshFormat::Obj, MeshFormat::Ply, MeshFormat::Off] {
            let back = read_mesh_bytes(&write_mesh_bytes(&mesh, format).unwrap(), format).unwrap();
            prop_assert_eq!(back.triangles.as_slice(), mesh.triangles.as_slice(), "{}", format);
            for (a, b) in mesh.positions.iter().zip(&back.positions) {
                // Bits, not ==: -0.0 must stay -0.0.
                prop_assert_eq!(a.to_array().map(f64::to_bits), b.to_array().map(f64::to_bits), "{}", format);
            }
            prop_assert_eq!(back.positions.len(), mesh.positions.len());
        }
        let ascii = read_mesh_bytes(&write_ply_ascii(&mesh).unwrap(), MeshFormat::Ply).unwrap();
        prop_assert_eq!(ascii, mesh);
    }

    #[test]
    fn f32_formats_round_trip_to_f32(mesh in random_positions(f32_coordinate())) {
        let rounded = |p: DVec3| p.as_vec3().as_dvec3();
        for format in [MeshFormat::Glb, MeshFormat::Gltf] {
            let back = read_mesh_bytes(&write_mesh_bytes(&mesh, format).unwrap(), format).unwrap();
            prop_assert_eq!(back.triangles.as_slice(), mesh.triangles.as_slice());
            let expected: Vec<DVec3> = mesh.positions.iter().map(|&p| rounded(p)).collect();
            prop_assert_eq!(back.positions, expected);
        }
        // STL stores triangle corners (and welds identical ones on reading).
        let back = read_mesh_bytes(&write_mesh_bytes(&mesh, MeshFormat::Stl).unwrap(), MeshFormat::Stl).unwrap();
        prop_assert_eq!(back.face_count(), mesh.face_count());
        for (t, u) in mesh.triangles.iter().zip(&back.triangles) {
            for k in 0..3 {
                prop_assert_eq!(back.positions[u[k] as usize], rounded(mesh.positions[t[k] as usize]));
            }
        }
    }

    #[test]
    fn writers_keep_what_they_cannot_store_out(mesh in random_positions(any_coordinate())) {
        // Every writer either writes (and the reader takes it back with the same faces) or
        // refuses by vertex, e.g. a coordinate beyond f32 for glTF/STL.
        for format in MeshFormat::ALL {
            match write_mesh_bytes(&mesh, format) {
                Ok(bytes) => {
                    let back = read_mesh_bytes(&bytes, format).unwrap();
                    prop_assert_eq!(back.face_count(), mesh.face_count());
                }
                Err(isovol::Error::InvalidMesh(m)) => {
                    prop_assert!(matches!(format, MeshFormat::Glb | MeshFormat::Gltf | MeshFormat::Stl));
                    prop_assert!(m.contains("f32 range"), "{}", m);
                }
                Err(e) => prop_assert!(false, "{format}: {e}"),
            }
        }
    }
}
