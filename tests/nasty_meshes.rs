//! Degenerate and hostile meshes: what each does, asserted (docs/limits.md, "Security and limits"
//! section states the same). Zero-area faces, duplicate vertices (welded or not), inside-out
//! meshes, disconnected shells, nested and intersecting shells, a self-intersecting shell,
//! vertices outside the lattice, and lattices that fold.

use crate::common::*;
use isovol::corrector::{Correction, Deformer};
use isovol::ffd::{Frame, Lattice, LatticeOptions, presets};
use isovol::mesh::io::{MeshFormat, read_mesh_bytes, write_mesh_bytes};
use isovol::mesh::primitives::{icosphere, unit_cube};
use isovol::mesh::{TriMesh, overlapping_shells, shell_volumes, shells, validate};
use isovol::spline::{BasisKind, KnotKind};
use isovol::{Axis, DVec3, DegenerateKind, Error};

fn squash_twist(mesh: &TriMesh) -> Lattice {
    let mut lattice = fit(mesh, &LatticeOptions::default());
    presets::squash(&mut lattice, Axis::W, 0.7);
    presets::twist(&mut lattice, Axis::W, 60.0);
    lattice
}

fn solve(mesh: &TriMesh, lattice: &Lattice) -> isovol::Result<isovol::corrector::Solution> {
    Deformer::new(mesh, lattice)?.solve(lattice, &Correction::default())
}

/// An icosphere with one edge `a–b` split at its midpoint `m` on one side only, closed again by
/// the zero-area triangle `(a, m, b)`: a closed, consistently oriented mesh with a sliver.
fn sphere_with_sliver() -> TriMesh {
    let mut mesh = icosphere(4, 1.0, DVec3::ZERO);
    let [a, b, _] = mesh.triangles[0];
    let other = mesh
        .triangles
        .iter()
        .position(|t| (0..3).any(|k| t[k] == b && t[(k + 1) % 3] == a))
        .unwrap();
    let d = *mesh.triangles[other]
        .iter()
        .find(|&&i| i != a && i != b)
        .unwrap();
    let m = mesh.vertex_count() as u32;
    mesh.positions
        .push((mesh.positions[a as usize] + mesh.positions[b as usize]) / 2.0);
    mesh.triangles[other] = [m, a, d];
    mesh.triangles.push([b, m, d]);
    mesh.triangles.push([a, m, b]);
    mesh
}

#[test]
fn zero_area_faces_are_counted_and_harmless() {
    // A geometric sliver (three distinct collinear corners) in a closed mesh.
    let mesh = sphere_with_sliver();
    let v = validate(&mesh);
    assert_eq!(
        (v.degenerate_faces, v.boundary_edges, v.inconsistent_edges),
        (1, 0, 0)
    );
    assert!(v.closed);
    let s = solve(&mesh, &squash_twist(&mesh)).unwrap();
    assert!(
        s.report.relative_error <= 1e-12,
        "{:e}",
        s.report.relative_error
    );

    // A face with a repeated index: no edges, no volume, no gradient; still closed.
    let mut mesh = icosphere(4, 1.0, DVec3::ZERO);
    mesh.triangles.push([3, 3, 7]);
    let v = validate(&mesh);
    assert_eq!((v.degenerate_faces, v.closed, v.shells), (1, true, 1));
    let s = solve(&mesh, &squash_twist(&mesh)).unwrap();
    assert!(s.report.relative_error <= 1e-12);

    // A flat, double-sided triangle: closed (each edge used once in each direction), but it
    // encloses nothing, and no node can change its volume: a typed error, not NaN.
    let flat = TriMesh::new(
        vec![DVec3::ZERO, DVec3::X, DVec3::Y],
        vec![[0, 1, 2], [0, 2, 1]],
    )
    .unwrap();
    let v = validate(&flat);
    assert!(v.closed && v.signed_volume == Some(0.0));
    assert!(matches!(
        solve(&flat, &fit(&flat, &LatticeOptions::default())),
        Err(Error::Degenerate {
            kind: DegenerateKind::ZeroVolumeGradient,
            ..
        })
    ));
}

#[test]
fn duplicate_vertices_welded_or_not() {
    let cube = unit_cube();
    // Unwelded: every face its own four corners (24 vertices for 8 positions). Each quad's
    // outline is a boundary edge: 6 × 4 = 24, so volume preservation is refused by count.
    let mut split = TriMesh::default();
    for quad in cube.triangles.chunks(2) {
        let corners: Vec<u32> = {
            let mut c: Vec<u32> = quad.iter().flatten().copied().collect();
            c.sort_unstable();
            c.dedup();
            c
        };
        let base = split.vertex_count() as u32;
        split
            .positions
            .extend(corners.iter().map(|&i| cube.positions[i as usize]));
        for t in quad {
            split
                .triangles
                .push(t.map(|i| base + corners.iter().position(|&c| c == i).unwrap() as u32));
        }
    }
    assert_eq!((split.vertex_count(), split.face_count()), (24, 12));
    let v = validate(&split);
    assert_eq!((v.boundary_edges, v.shells, v.closed), (24, 6, false));
    let lattice = squash_twist(&split);
    match solve(&split, &lattice) {
        Err(Error::NotClosed {
            boundary_edges: 24,
            non_manifold_edges: 0,
            inconsistent_edges: 0,
            ..
        }) => {}
        other => panic!("{:?}", other.map(|s| s.report)),
    }
    // Plain FFD still works, and coincident vertices move identically (FFD is a function of
    // the rest position): the surface does not tear.
    let moved = Deformer::new(&split, &lattice)
        .unwrap()
        .deform(&lattice)
        .unwrap();
    for i in 0..24 {
        for j in 0..24 {
            if split.positions[i] == split.positions[j] {
                assert_eq!(moved[i], moved[j]);
            }
        }
    }

    // Welded: STL stores corners per triangle, and the reader welds bit-identical ones, so the
    // same 24-corner cube comes back as the closed 8-vertex cube.
    let stl = write_mesh_bytes(&split, MeshFormat::Stl).unwrap();
    let welded = read_mesh_bytes(&stl, MeshFormat::Stl).unwrap();
    assert_eq!(welded.vertex_count(), 8);
    assert!(validate(&welded).closed);
    let s = solve(&welded, &squash_twist(&welded)).unwrap();
    assert!(s.report.relative_error <= 1e-12);

    // A duplicate no face uses is carried along, moving exactly like its twin.
    let mut mesh = icosphere(4, 1.0, DVec3::ZERO);
    mesh.positions.push(mesh.positions[17]);
    let v = validate(&mesh);
    assert_eq!((v.unreferenced_vertices, v.closed), (1, true));
    let s = solve(&mesh, &squash_twist(&mesh)).unwrap();
    assert!(s.report.relative_error <= 1e-12);
    assert_eq!(s.positions[17], *s.positions.last().unwrap());
}

#[test]
fn inside_out_meshes_keep_their_signed_volume() {
    let mesh = icosphere(6, 1.0, DVec3::new(0.3, 0.0, -0.2));
    let inverted = flipped(&mesh);
    let v = validate(&inverted);
    assert!(v.closed);
    let volume = v.signed_volume.unwrap();
    assert!((volume + mesh.signed_volume()).abs() < 1e-15, "{volume}");
    assert!(volume < -4.0);
    let lattice = squash_twist(&mesh);
    let a = solve(&mesh, &lattice).unwrap();
    let b = solve(&inverted, &lattice).unwrap();
    // The correction keeps the *signed* volume: negative stays negative...
    assert_eq!(b.report.reference_volume, b.report.rest_volume);
    assert!(b.report.corrected_volume < 0.0);
    assert!(b.report.relative_error <= 1e-12);
    // ...and the shape is the same as for the outward mesh (α and the target both flip sign).
    let diag = diagonal(&mesh);
    let worst = max_distance(&a.positions, &b.positions);
    assert!(worst <= 1e-12 * diag, "{worst:e}");
}

#[test]
fn disconnected_shells_keep_the_total_not_each() {
    let big = icosphere(6, 1.0, DVec3::ZERO);
    let small = icosphere(6, 0.5, DVec3::new(3.0, 0.0, 0.0));
    let mesh = join(&big, &small);
    let volumes = shell_volumes(&mesh);
    assert_eq!(volumes.len(), 2);
    assert_eq!(validate(&mesh).shells, 2);
    assert!((volumes[0] - big.signed_volume()).abs() < 1e-14);
    assert!((volumes[1] - small.signed_volume()).abs() < 1e-14);
    assert!((volumes[0] + volumes[1] - mesh.signed_volume()).abs() < 1e-13);
    assert_eq!(overlapping_shells(&shells(&mesh), 10), Some(vec![]));

    // A taper along x squeezes the far (small) sphere more than the big one.
    let mut lattice = fit(&mesh, &LatticeOptions::default());
    presets::taper(&mut lattice, Axis::U, 0.6);
    let s = solve(&mesh, &lattice).unwrap();
    assert!(s.report.relative_error <= 1e-12);
    let after = shell_volumes(&mesh_with(&mesh, s.positions));
    let total: f64 = after.iter().sum();
    assert!((total - mesh.signed_volume()).abs() <= 1e-12 * mesh.signed_volume());
    // Each shell's volume changed by percent: only the total is preserved.
    let (r0, r1) = (after[0] / volumes[0], after[1] / volumes[1]);
    assert!(r0 > 1.01 && r1 < 0.9, "{r0} {r1}");
}

#[test]
fn nested_and_intersecting_shells_are_flagged() {
    // A cavity: an inward-facing sphere inside an outward one. Bounds overlap (nested), the
    // cavity's volume is negative, and the total is the solid shell's volume.
    let outer = icosphere(5, 1.0, DVec3::ZERO);
    let inner = flipped(&icosphere(5, 0.5, DVec3::ZERO));
    let hollow = join(&outer, &inner);
    let v = shell_volumes(&hollow);
    assert!(v[0] > 4.0 && v[1] < -0.5, "{v:?}");
    assert!((v[0] + v[1] - hollow.signed_volume()).abs() < 1e-13);
    assert_eq!(overlapping_shells(&shells(&hollow), 10), Some(vec![(0, 1)]));
    let s = solve(&hollow, &squash_twist(&hollow)).unwrap();
    assert!(s.report.relative_error <= 1e-12);

    // Two intersecting spheres: both positive, the lens counted twice in the total. Flagged
    // by the bounds screen, not computed.
    let a = icosphere(5, 1.0, DVec3::ZERO);
    let b = icosphere(5, 1.0, DVec3::new(1.0, 0.0, 0.0));
    let both = join(&a, &b);
    let v = shell_volumes(&both);
    assert!(v[0] > 4.0 && v[1] > 4.0);
    assert!((both.signed_volume() - 2.0 * a.signed_volume()).abs() < 1e-12);
    assert_eq!(overlapping_shells(&shells(&both), 10), Some(vec![(0, 1)]));

    // One shell that passes through itself (the top cap mirrored through the sphere) is not
    // detected: one shell, no overlap pair, closed; the volume kept is its signed volume (each
    // region counted by its winding number).
    let mut knot = icosphere(6, 1.0, DVec3::ZERO);
    for p in &mut knot.positions {
        if p.z > 0.3 {
            p.x = -p.x * 1.5;
        }
    }
    let val = validate(&knot);
    assert!(val.closed);
    assert_eq!(val.shells, 1);
    assert_eq!(overlapping_shells(&shells(&knot), 10), Some(vec![]));
    let s = solve(&knot, &squash_twist(&knot)).unwrap();
    assert!(s.report.relative_error <= 1e-12);
}

#[test]
fn vertices_outside_the_lattice() {
    let mesh = icosphere(8, 1.0, DVec3::ZERO);
    // A box over the upper part only: the rest of the sphere is not moved, and the volume is
    // still exact (outside vertices count in the volume but have no nodes to move them).
    let frame = Frame::axis_aligned(DVec3::new(-1.2, -1.2, 0.1), DVec3::new(1.2, 1.2, 1.2));
    let mut lattice = Lattice::new(
        frame,
        [6, 6, 6],
        BasisKind::BSpline(KnotKind::Clamped),
        [3; 3],
    )
    .unwrap();
    presets::squash(&mut lattice, Axis::W, 0.6);
    let s = solve(&mesh, &lattice).unwrap();
    assert!(s.report.relative_error <= 1e-12);
    let outside = mesh
        .positions
        .iter()
        .zip(&s.positions)
        .filter(|(p, q)| {
            let out = !Lattice::contains_param(frame.param(**p));
            if out {
                assert_eq!(p, q);
            }
            out
        })
        .count();
    assert_eq!(outside + s.report.inside_vertices, mesh.vertex_count());
    assert!(outside > mesh.vertex_count() / 3, "{outside}");

    // A box that misses the mesh entirely: no node can change the volume (typed error);
    // plain FFD is the identity.
    let away = Frame::axis_aligned(DVec3::splat(5.0), DVec3::splat(6.0));
    let lattice = Lattice::new(away, [4; 3], BasisKind::default(), [3; 3]).unwrap();
    let mut d = Deformer::new(&mesh, &lattice).unwrap();
    assert_eq!(d.deform(&lattice).unwrap(), mesh.positions);
    match d.solve(&lattice, &Correction::default()) {
        Err(Error::Degenerate {
            axis: Axis::U,
            kind: DegenerateKind::ZeroVolumeGradient,
        }) => {}
        other => panic!("{:?}", other.map(|s| s.report)),
    }
}

/// The determinant of the Jacobian by central differences of `deform_point`.
fn fd_determinant(lattice: &Lattice, p: DVec3, h: f64) -> f64 {
    let col =
        |e: DVec3| (lattice.deform_point(p + e * h) - lattice.deform_point(p - e * h)) / (2.0 * h);
    glam::DMat3::from_cols(col(DVec3::X), col(DVec3::Y), col(DVec3::Z)).determinant()
}

#[test]
fn folding_lattices_are_counted() {
    let mesh = icosphere(8, 1.0, DVec3::ZERO);
    let mut options = LatticeOptions::default();
    options.dims = [2, 2, 3];
    options.degree = [1; 3];
    let rest = fit(&mesh, &options);
    assert_eq!(rest.fold_count(&mesh.positions), 0);
    // Piecewise linear along z with nodes at t = 0, 1/2, 1: lift the middle layer above the top
    // one. The lower half is stretched (det J > 0), the upper half turned over (det J < 0).
    let mut lattice = rest.clone();
    let size = lattice.frame().size;
    for n in 4..8 {
        lattice.points_mut()[n].z += 0.8 * size.z;
    }
    let folded = lattice.fold_count(&mesh.positions);
    let t = |p: DVec3| lattice.frame().param(p).z;
    let upper = mesh.positions.iter().filter(|&&p| t(p) > 0.5).count();
    let on_kink = mesh.positions.iter().filter(|&&p| t(p) == 0.5).count();
    assert!(upper > 250 && upper < 400, "{upper}");
    assert!(
        (upper..=upper + on_kink).contains(&folded),
        "{folded} vs {upper} (+{on_kink})"
    );
    // Independently, by finite differences of `deform_point` away from the kink.
    for &p in &mesh.positions {
        if (t(p) - 0.5).abs() > 1e-4 {
            let det = fd_determinant(&lattice, p, 1e-7);
            assert_eq!(det < 0.0, t(p) > 0.5, "det {det} at t = {}", t(p));
            assert!(
                (det.abs() - if t(p) > 0.5 { 0.6 } else { 2.6 }).abs() < 1e-6,
                "{det}"
            );
        }
    }
    // The correction still holds the signed volume of the folded result.
    let s = solve(&mesh, &lattice).unwrap();
    assert!(s.report.relative_error <= 1e-12);
}
