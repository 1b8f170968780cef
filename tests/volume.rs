//! The volume corrector against the paper's definitions: exact volume, minimal norm (KKT),
//! constraints, axis subsets, weights, degenerate systems.

use crate::common::*;
use isovol::corrector::{Correction, Deformer, NodeWeights, PointConstraint, SurfacePoint};
use isovol::ffd::{Frame, Lattice, LatticeOptions, presets};
use isovol::mesh::TriMesh;
use isovol::mesh::primitives::{icosphere, torus};
use isovol::spline::{BasisKind, KnotKind};
use isovol::{Axis, DVec3, DegenerateKind, Error};

fn sphere() -> TriMesh {
    icosphere(12, 1.0, DVec3::new(0.3, -0.2, 0.1))
}

fn donut() -> TriMesh {
    torus(1.0, 0.35, 48, 24)
}

/// A user deformation that changes the volume a lot.
fn deformed(mesh: &TriMesh, options: &LatticeOptions, preset: &str) -> Lattice {
    let mut l = fit(mesh, options);
    match preset {
        "twist" => presets::twist(&mut l, Axis::W, 120.0),
        "bend" => presets::bend(&mut l, Axis::U, 70.0),
        "squash" => presets::squash(&mut l, Axis::W, 0.55),
        "taper" => presets::taper(&mut l, Axis::V, 0.4),
        "all" => {
            presets::squash(&mut l, Axis::W, 0.7);
            presets::taper(&mut l, Axis::W, 1.6);
            presets::twist(&mut l, Axis::W, 90.0);
            presets::bend(&mut l, Axis::V, 45.0);
        }
        _ => unreachable!(),
    }
    l
}

#[test]
fn identity_at_rest_is_bit_exact_for_every_basis() {
    let mesh = sphere();
    for (name, o) in all_lattice_options(7) {
        let lattice = fit(&mesh, &o);
        let mut d = Deformer::new(&mesh, &lattice).unwrap();
        assert_eq!(d.deform(&lattice).unwrap(), mesh.positions, "{name}");
        let s = d.solve(&lattice, &Correction::default()).unwrap();
        // At rest the volume is already the reference: the passes move nothing measurable.
        assert!(
            s.report.relative_error < 1e-14,
            "{name}: {}",
            s.report.relative_error
        );
        for p in &mesh.positions[..50] {
            assert_eq!(lattice.deform_point(*p), *p, "{name}");
        }
    }
}

#[test]
fn linear_precision_for_every_basis() {
    // Control points moved by an affine map move every embedded point by the same map.
    let mesh = sphere();
    let m = glam::DMat3::from_cols(
        DVec3::new(1.2, 0.1, -0.2),
        DVec3::new(0.05, 0.8, 0.3),
        DVec3::new(-0.1, 0.2, 1.1),
    );
    let t = DVec3::new(0.4, -1.0, 2.0);
    for (name, o) in all_lattice_options(6) {
        let mut lattice = fit(&mesh, &o);
        for p in lattice.points_mut() {
            *p = m * *p + t;
        }
        let mut d = Deformer::new(&mesh, &lattice).unwrap();
        let out = d.deform(&lattice).unwrap();
        let worst = mesh
            .positions
            .iter()
            .zip(&out)
            .map(|(p, q)| (m * *p + t).distance(*q))
            .fold(0.0, f64::max);
        assert!(worst < 1e-12, "{name}: {worst}");
        assert!(
            (lattice.jacobian(mesh.positions[3]) - m).abs_diff_eq(glam::DMat3::ZERO, 1e-11),
            "{name}"
        );
    }
}

#[test]
fn exact_volume_after_correction_on_sphere_and_torus() {
    for (mesh_name, mesh) in [("icosphere", sphere()), ("torus", donut())] {
        for preset in ["twist", "bend", "squash", "taper", "all"] {
            for (basis, o) in all_lattice_options(7) {
                let lattice = deformed(&mesh, &o, preset);
                let mut d = Deformer::new(&mesh, &lattice).unwrap();
                let s = d.solve(&lattice, &Correction::default()).unwrap();
                let r = &s.report;
                let measured =
                    isovol::mesh::signed_volume(&s.positions, &mesh.triangles, mesh.centroid());
                let err = (measured - r.reference_volume).abs() / r.reference_volume;
                assert!(err <= 1e-12, "{mesh_name} {preset} {basis}: error {err:e}");
                assert!(r.relative_error <= 1e-12, "{mesh_name} {preset} {basis}");
                assert!(
                    (r.reference_volume - mesh.signed_volume()).abs() < 1e-12 * r.reference_volume
                );
                if preset == "squash" {
                    let change = (r.plain_volume - r.reference_volume).abs() / r.reference_volume;
                    assert!(
                        change > 0.2,
                        "{mesh_name} {basis}: squash changed volume by {change}"
                    );
                }
            }
        }
    }
}

/// The minimal-norm (KKT) check, shared with the real-mesh tests.
fn check_kkt(mesh: &TriMesh, lattice: &Lattice, correction: &Correction, name: &str) {
    check_kkt_minimal_norm(mesh, lattice, correction, name);
}

#[test]
fn offsets_are_minimal_norm() {
    let mesh = sphere();
    for (basis, o) in all_lattice_options(6) {
        let lattice = deformed(&mesh, &o, "all");
        check_kkt(&mesh, &lattice, &Correction::default(), &basis);
        check_kkt(
            &mesh,
            &lattice,
            &Correction::default().with_axes("zx").unwrap(),
            &basis,
        );
    }
    let lattice = deformed(&donut(), &LatticeOptions::default(), "twist");
    let mut c = Correction::default();
    c.weights = Some(NodeWeights::falloff(&lattice, DVec3::new(1.0, 0.0, 0.0), 0.8).unwrap());
    check_kkt(&donut(), &lattice, &c, "weighted torus");
}

#[test]
fn excluded_axes_are_untouched() {
    let mesh = donut();
    let lattice = deformed(&mesh, &LatticeOptions::default(), "squash");
    let mut d = Deformer::new(&mesh, &lattice).unwrap();
    let plain = d.deform(&lattice).unwrap();
    for (axes, kept) in [("xy", vec![2]), ("z", vec![0, 1]), ("y", vec![0, 2])] {
        let s = d
            .solve(&lattice, &Correction::default().with_axes(axes).unwrap())
            .unwrap();
        assert!(
            s.report.relative_error <= 1e-12,
            "{axes}: {}",
            s.report.relative_error
        );
        for &a in &kept {
            for (p, q) in lattice.points().iter().zip(s.lattice.points()) {
                assert_eq!(p[a], q[a], "{axes}: lattice moved along axis {a}");
            }
            for (p, q) in plain.iter().zip(&s.positions) {
                assert_eq!(p[a], q[a], "{axes}: vertices moved along axis {a}");
            }
        }
        assert_eq!(s.report.passes.len(), axes.len());
    }
}

#[test]
fn drag_constraints_are_met_exactly_with_the_volume() {
    let mesh = sphere();
    let diag = diagonal(&mesh);
    let lattice = deformed(&mesh, &LatticeOptions::default(), "twist");
    let top = (0..mesh.vertex_count())
        .max_by(|&a, &b| mesh.positions[a].z.total_cmp(&mesh.positions[b].z))
        .unwrap();
    let constraints = vec![
        PointConstraint {
            source: SurfacePoint::Vertex(top as u32),
            target: mesh.positions[top] + DVec3::new(0.2, 0.1, 0.35),
        },
        PointConstraint {
            source: SurfacePoint::Face {
                face: 100,
                bary: [0.2, 0.3, 0.5],
            },
            target: DVec3::new(1.5, 0.0, 0.0),
        },
    ];
    for axes in ["xyz", "xy", "z", "none"] {
        let mut c = Correction::default().with_axes(axes).unwrap();
        c.constraints = constraints.clone();
        let mut d = Deformer::new(&mesh, &lattice).unwrap();
        let s = d.solve(&lattice, &c).unwrap();
        assert!(
            s.report.constraint_residual <= 1e-12 * diag,
            "{axes}: residual {:e}",
            s.report.constraint_residual
        );
        for k in &constraints {
            let p = k.source.position(&mesh, &s.positions).unwrap();
            assert!(p.distance(k.target) <= 1e-12 * diag, "{axes}");
        }
        if axes != "none" {
            assert!(
                s.report.relative_error <= 1e-12,
                "{axes}: {}",
                s.report.relative_error
            );
        }
        check_kkt(&mesh, &lattice, &c, axes);
    }
    // Eight drags at once.
    let mut c = Correction::default();
    for k in 0..8u32 {
        let v = k * 97;
        c.constraints.push(PointConstraint {
            source: SurfacePoint::Vertex(v),
            target: mesh.positions[v as usize] * 1.1,
        });
    }
    let mut d = Deformer::new(&mesh, &lattice).unwrap();
    let s = d.solve(&lattice, &c).unwrap();
    assert!(s.report.constraint_residual <= 1e-12 * diag);
    assert!(s.report.relative_error <= 1e-12);
}

#[test]
fn falloff_weights_keep_far_nodes_still_and_fixed_nodes_fixed() {
    let mesh = sphere();
    let mut o = LatticeOptions::default();
    o.dims = [8; 3];
    let lattice = deformed(&mesh, &o, "squash");
    let center = mesh.positions[0];
    let far = |p: &DVec3| p.distance(center) > 1.5;
    let mut d = Deformer::new(&mesh, &lattice).unwrap();
    let moved = |s: &isovol::corrector::Solution| -> (f64, f64) {
        let mut near_max: f64 = 0.0;
        let mut far_max: f64 = 0.0;
        for (p, q) in lattice.points().iter().zip(s.lattice.points()) {
            let m = p.distance(*q);
            if far(p) {
                far_max = far_max.max(m)
            } else {
                near_max = near_max.max(m)
            }
        }
        (near_max, far_max)
    };
    let uniform = d.solve(&lattice, &Correction::default()).unwrap();
    let mut c = Correction::default();
    c.weights = Some(NodeWeights::falloff(&lattice, center, 0.15).unwrap());
    let local = d.solve(&lattice, &c).unwrap();
    assert!(local.report.relative_error <= 1e-12);
    let (un, uf) = moved(&uniform);
    let (ln, lf) = moved(&local);
    assert!(
        uf > 0.1 * un,
        "uniform weights move far nodes too ({uf} vs {un})"
    );
    assert!(
        lf < 1e-3 * ln,
        "falloff: far nodes moved {lf:e}, near {ln:e}"
    );

    // A mask of fixed nodes: the bottom half of the lattice stays exactly where the user put it.
    let mask: Vec<bool> = (0..lattice.node_count())
        .map(|n| lattice.ijk(n)[2] < 4)
        .collect();
    let mut c = Correction::default();
    c.weights = Some(
        NodeWeights::uniform(lattice.node_count())
            .with_fixed(&mask)
            .unwrap(),
    );
    let s = d.solve(&lattice, &c).unwrap();
    assert!(s.report.relative_error <= 1e-12);
    for (n, (p, q)) in lattice.points().iter().zip(s.lattice.points()).enumerate() {
        if mask[n] {
            assert_eq!(p, q, "fixed node {n} moved");
        }
    }
}

#[test]
fn reference_volume_can_be_set() {
    let mesh = donut();
    let lattice = deformed(&mesh, &LatticeOptions::default(), "bend");
    let mut d = Deformer::new(&mesh, &lattice).unwrap();
    let mut c = Correction::default();
    c.reference_volume = Some(1.25 * d.rest_volume());
    let s = d.solve(&lattice, &c).unwrap();
    let v = isovol::mesh::signed_volume(&s.positions, &mesh.triangles, DVec3::ZERO);
    assert!((v / (1.25 * d.rest_volume()) - 1.0).abs() <= 1e-12);
}

#[test]
fn rotated_lattice_frame_corrects_along_its_own_axes() {
    let mesh = sphere();
    let q = glam::DQuat::from_euler(glam::EulerRot::XYZ, 0.3, -0.5, 0.9);
    let axes = [q * DVec3::X, q * DVec3::Y, q * DVec3::Z];
    let frame = Frame {
        origin: -(axes[0] + axes[1] + axes[2]) * 1.6 + DVec3::new(0.3, -0.2, 0.1),
        axes,
        size: DVec3::splat(3.2),
    };
    let mut lattice = Lattice::new(
        frame,
        [7, 7, 7],
        BasisKind::BSpline(KnotKind::Clamped),
        [3, 3, 3],
    )
    .unwrap();
    presets::twist(&mut lattice, Axis::W, 100.0);
    presets::squash(&mut lattice, Axis::U, 0.6);
    let mut d = Deformer::new(&mesh, &lattice).unwrap();
    assert_eq!(d.embedding().inside().len(), mesh.vertex_count());
    let s = d
        .solve(&lattice, &Correction::default().with_axes("y").unwrap())
        .unwrap();
    assert!(s.report.relative_error <= 1e-12);
    for (p, q) in lattice.points().iter().zip(s.lattice.points()) {
        let off = *q - *p;
        assert!(
            off.dot(axes[0]).abs() < 1e-13 && off.dot(axes[2]).abs() < 1e-13,
            "offset not along frame axis v"
        );
    }
    check_kkt(&mesh, &lattice, &Correction::default(), "rotated frame");
}

#[test]
fn vertices_outside_the_box_stay_put() {
    let mesh = sphere();
    let frame = Frame::axis_aligned(DVec3::new(-1.0, -1.0, 0.2), DVec3::new(1.6, 1.0, 1.2));
    let mut lattice = Lattice::new(
        frame,
        [6, 6, 6],
        BasisKind::BSpline(KnotKind::Clamped),
        [3, 3, 3],
    )
    .unwrap();
    presets::taper(&mut lattice, Axis::W, 0.5);
    let mut d = Deformer::new(&mesh, &lattice).unwrap();
    let s = d.solve(&lattice, &Correction::default()).unwrap();
    assert!(s.report.relative_error <= 1e-12);
    let mut outside = 0;
    for (p, q) in mesh.positions.iter().zip(&s.positions) {
        if !Lattice::contains_param(frame.param(*p)) {
            assert_eq!(p, q);
            outside += 1;
        }
    }
    assert!(outside > 100 && s.report.inside_vertices + outside == mesh.vertex_count());
}

#[test]
fn degenerate_systems_are_typed_errors() {
    let mesh = sphere();
    let lattice = deformed(&mesh, &LatticeOptions::default(), "squash");
    let mut d = Deformer::new(&mesh, &lattice).unwrap();
    // Every node fixed: Σα²/ω = 0.
    let mut c = Correction::default();
    c.weights = Some(
        NodeWeights::uniform(lattice.node_count())
            .with_fixed(&vec![true; lattice.node_count()])
            .unwrap(),
    );
    match d.solve(&lattice, &c) {
        Err(Error::Degenerate {
            axis: Axis::U,
            kind: DegenerateKind::ZeroVolumeGradient,
        }) => {}
        other => panic!("{other:?}"),
    }
    // The same vertex dragged twice: colinear rows.
    let drag = PointConstraint {
        source: SurfacePoint::Vertex(5),
        target: DVec3::new(0.0, 0.0, 2.0),
    };
    let mut c = Correction::default();
    c.constraints = vec![drag, drag];
    match d.solve(&lattice, &c) {
        Err(Error::Degenerate {
            kind: DegenerateKind::DependentConstraints { row: 2 },
            ..
        }) => {}
        other => panic!("{other:?}"),
    }
    // A drag of a vertex outside the box.
    let frame = Frame::axis_aligned(DVec3::new(-1.0, -1.0, 0.2), DVec3::new(1.6, 1.0, 1.2));
    let small = Lattice::new(
        frame,
        [5, 5, 5],
        BasisKind::BSpline(KnotKind::Clamped),
        [3, 3, 3],
    )
    .unwrap();
    let low = (0..mesh.vertex_count())
        .min_by(|&a, &b| mesh.positions[a].z.total_cmp(&mesh.positions[b].z))
        .unwrap();
    let mut d = Deformer::new(&mesh, &small).unwrap();
    let mut c = Correction::default();
    c.constraints = vec![PointConstraint {
        source: SurfacePoint::Vertex(low as u32),
        target: DVec3::ZERO,
    }];
    match d.solve(&small, &c) {
        Err(Error::Degenerate {
            kind: DegenerateKind::UnreachableConstraint { constraint: 0 },
            ..
        }) => {}
        other => panic!("{other:?}"),
    }
    // Never NaN: the error message names the cause.
    let e = d.solve(&small, &c).unwrap_err().to_string();
    assert!(e.contains("drag constraint 0"), "{e}");
}

#[test]
fn open_meshes_are_refused_for_preservation_but_deform() {
    let mut mesh = sphere();
    mesh.triangles.pop();
    let lattice = deformed(&mesh, &LatticeOptions::default(), "twist");
    let mut d = Deformer::new(&mesh, &lattice).unwrap();
    match d.solve(&lattice, &Correction::default()) {
        Err(Error::NotClosed {
            boundary_edges: 3,
            non_manifold_edges: 0,
            ..
        }) => {}
        other => panic!("{other:?}"),
    }
    assert!(
        d.solve(&lattice, &Correction::default().with_axes("none").unwrap())
            .is_ok()
    );
    // A point cloud deforms too.
    let cloud = TriMesh {
        positions: sphere().positions,
        triangles: vec![],
    };
    let mut d = Deformer::new(&cloud, &lattice).unwrap();
    let out = d.deform(&lattice).unwrap();
    assert_eq!(out.len(), cloud.vertex_count());
    assert!(matches!(
        d.solve(&lattice, &Correction::default()),
        Err(Error::NotClosed { .. })
    ));
}

#[test]
fn mismatched_lattice_and_bad_arguments_are_errors() {
    let mesh = sphere();
    let lattice = fit(&mesh, &LatticeOptions::default());
    let mut d = Deformer::new(&mesh, &lattice).unwrap();
    let mut o = LatticeOptions::default();
    o.dims = [5, 5, 5];
    let other = fit(&mesh, &o);
    assert!(matches!(
        d.solve(&other, &Correction::default()),
        Err(Error::InvalidArgument { .. })
    ));
    assert!(matches!(
        Correction::default().with_axes("xq"),
        Err(Error::InvalidArgument { .. })
    ));
    assert!(matches!(
        Correction::default().with_axes("xx"),
        Err(Error::InvalidArgument { .. })
    ));
    assert!(NodeWeights::from_weights(&[1.0, f64::NAN]).is_err());
    assert!(
        NodeWeights::from_weights(&[1.0, f64::INFINITY])
            .unwrap()
            .inverse()[1]
            == 0.0
    );
    let mut c = Correction::default();
    c.constraints = vec![PointConstraint {
        source: SurfacePoint::Vertex(1),
        target: DVec3::NAN,
    }];
    assert!(matches!(
        d.solve(&lattice, &c),
        Err(Error::InvalidArgument { .. })
    ));
    let mut bad = lattice.clone();
    bad.points_mut()[7].y = f64::NAN;
    match d.solve(&bad, &Correction::default()) {
        Err(Error::Lattice { field, .. }) => assert_eq!(field, "points[7]"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_lattice_squashed_flat_is_degenerate_across_but_fine_along() {
    let mesh = sphere();
    let lattice = deformed(&mesh, &LatticeOptions::default(), "squash");
    let mut flat = fit(&mesh, &LatticeOptions::default());
    presets::squash(&mut flat, Axis::W, 0.0);
    let mut d = Deformer::new(&mesh, &lattice).unwrap();
    // Along x and y the flat mesh has no volume gradient (only rounding noise).
    match d.solve(&flat, &Correction::default()) {
        Err(Error::Degenerate {
            axis: Axis::U,
            kind: DegenerateKind::ZeroVolumeGradient,
        }) => {}
        other => panic!("{:?}", other.map(|s| s.report)),
    }
    // Along z the correction un-flattens it and restores the volume exactly.
    let s = d
        .solve(&flat, &Correction::default().with_axes("z").unwrap())
        .unwrap();
    assert!(
        s.report.relative_error <= 1e-12,
        "{}",
        s.report.relative_error
    );
    assert!(s.report.plain_volume.abs() < 1e-12 * s.report.reference_volume);
}

/// Two spheres of different sizes side by side, as one mesh; the faces of the first come first.
fn two_spheres() -> (TriMesh, usize) {
    let a = icosphere(8, 1.0, DVec3::new(-1.3, 0.0, 0.0));
    let b = icosphere(6, 0.6, DVec3::new(1.1, 0.2, 0.1));
    let offset = a.positions.len() as u32;
    let faces_a = a.triangles.len();
    let mut mesh = a;
    mesh.positions.extend(b.positions);
    mesh.triangles
        .extend(b.triangles.iter().map(|t| t.map(|i| i + offset)));
    (mesh, faces_a)
}

/// Each object's volume, measured here from positions and its own faces.
fn object_volumes(mesh: &TriMesh, positions: &[DVec3], faces_a: usize) -> [f64; 2] {
    let vol = |faces: &[[u32; 3]]| {
        faces
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| positions[i as usize]);
                a.dot(b.cross(c))
            })
            .sum::<f64>()
            / 6.0
    };
    [
        vol(&mesh.triangles[..faces_a]),
        vol(&mesh.triangles[faces_a..]),
    ]
}

#[test]
fn volume_each_keeps_every_objects_own_volume_where_total_lets_them_trade() {
    use isovol::corrector::VolumeScope;
    let (mesh, faces_a) = two_spheres();
    let rest = object_volumes(&mesh, &mesh.positions, faces_a);
    let mut lattice = fit(&mesh, &LatticeOptions::default());
    // Squeeze the left end only: the big sphere loses volume under the plain FFD.
    presets::taper(&mut lattice, Axis::U, 1.8);
    let mut d = Deformer::new(&mesh, &lattice).unwrap();
    assert_eq!(d.object_count(), 2);

    let total = d.solve(&lattice, &Correction::default()).unwrap();
    let t = object_volumes(&mesh, &total.positions, faces_a);
    assert!(
        ((t[0] + t[1]) - (rest[0] + rest[1])).abs() <= 1e-12 * (rest[0] + rest[1]),
        "total kept"
    );
    assert!(
        (t[0] - rest[0]).abs() > 1e-3 * rest[0],
        "with total the objects trade volume: {t:?} vs {rest:?}"
    );

    let mut each = Correction::default();
    each.volume = VolumeScope::Each;
    let s = d.solve(&lattice, &each).unwrap();
    let e = object_volumes(&mesh, &s.positions, faces_a);
    for k in 0..2 {
        assert!(
            (e[k] - rest[k]).abs() <= 1e-12 * rest[k],
            "object {k}: {} vs {}",
            e[k],
            rest[k]
        );
    }
    assert!(s.report.relative_error <= 1e-12);

    // With a drag as well: the drag is met and both volumes still hold.
    let source = SurfacePoint::closest(&mesh, DVec3::new(-1.3, 1.0, 0.0)).unwrap();
    let target = DVec3::new(-1.2, 1.25, 0.1);
    each.constraints.push(PointConstraint { source, target });
    let s = d.solve(&lattice, &each).unwrap();
    let e = object_volumes(&mesh, &s.positions, faces_a);
    for k in 0..2 {
        assert!(
            (e[k] - rest[k]).abs() <= 1e-12 * rest[k],
            "object {k} with a drag"
        );
    }
    let reached = source.position(&mesh, &s.positions).unwrap();
    assert!(reached.distance(target) < 1e-10, "{reached} vs {target}");

    // A reference volume scales every object's target alike.
    each.constraints.clear();
    each.reference_volume = Some(1.1 * (rest[0] + rest[1]));
    let s = d.solve(&lattice, &each).unwrap();
    let e = object_volumes(&mesh, &s.positions, faces_a);
    for k in 0..2 {
        assert!(
            (e[k] - 1.1 * rest[k]).abs() <= 1e-12 * rest[k],
            "object {k} scaled"
        );
    }
}

#[test]
fn volume_each_leaves_an_object_outside_the_lattice_alone_and_keeps_the_one_inside() {
    use isovol::corrector::VolumeScope;
    let (mesh, faces_a) = two_spheres();
    let rest = object_volumes(&mesh, &mesh.positions, faces_a);
    // A box around the left sphere only.
    let left = icosphere(8, 1.0, DVec3::new(-1.3, 0.0, 0.0));
    let mut lattice = fit(&left, &LatticeOptions::default());
    presets::twist(&mut lattice, Axis::W, 90.0);
    presets::squash(&mut lattice, Axis::W, 0.7);
    let mut each = Correction::default();
    each.volume = VolumeScope::Each;
    let s = Deformer::new(&mesh, &lattice)
        .unwrap()
        .solve(&lattice, &each)
        .unwrap();
    let e = object_volumes(&mesh, &s.positions, faces_a);
    assert!((e[0] - rest[0]).abs() <= 1e-12 * rest[0]);
    assert_eq!(e[1], rest[1]);
    let moved_right = mesh.positions[left.positions.len()..]
        .iter()
        .zip(&s.positions[left.positions.len()..])
        .any(|(a, b)| a != b);
    assert!(!moved_right, "the sphere outside the box did not move");
}
