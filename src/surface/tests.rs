//! Unit tests of the surface module: volume, tessellation, topology of the examples.

use super::examples::{VaseOptions, cube, sphere_cube, vase};
use super::*;
use crate::mesh::validate;

#[test]
fn unit_cube_volume_is_one() {
    for (n, d) in [(15, 3), (4, 3), (6, 2), (3, 1), (9, 5)] {
        let s = cube(n, d).unwrap();
        let v = s.volume().unwrap();
        assert!((v - 1.0).abs() < 1e-14, "n={n} d={d}: {v}");
        assert!(s.topology().unwrap().is_closed());
    }
}

#[test]
fn tessellations_are_closed_and_oriented() {
    let vase = vase(&VaseOptions::default()).unwrap();
    for s in [cube(15, 3).unwrap(), sphere_cube(8, 3).unwrap(), vase] {
        for k in [1, 3] {
            let mesh = s.tessellate(k).unwrap();
            let val = validate(&mesh);
            assert!(
                val.closed && val.shells == 1 && val.unreferenced_vertices == 0,
                "{val:?}"
            );
            assert!(mesh.signed_volume() > 0.0);
        }
    }
}

#[test]
fn vase_topology() {
    let s = vase(&VaseOptions::default()).unwrap();
    let t = s.topology().unwrap();
    assert!(t.is_closed(), "{t:?}");
    assert_eq!(t.seams.len(), 4);
    let v = s.volume().unwrap();
    let mesh_v = s.tessellate(16).unwrap().signed_volume();
    assert!((v - mesh_v).abs() < 1e-3 * v, "{v} vs {mesh_v}");
}

#[test]
fn cube_edit_smoke() {
    use glam::DVec3;
    for (scale, extent) in [
        (Scale::Fine, Extent::All),
        (Scale::Fine, Extent::Rings(4)),
        (Scale::Level(1), Extent::All),
        (Scale::Level(1), Extent::Rings(2)),
        (Scale::Level(0), Extent::All),
        (Scale::EveryNthKnot(2), Extent::All),
        (Scale::EveryNthKnot(3), Extent::Rings(3)),
    ] {
        let mut s = cube(15, 3).unwrap();
        let o = EditOptions {
            scale: scale.clone(),
            extent: extent.clone(),
            ..Default::default()
        };
        let r = measured_edit(
            &mut s,
            EditTarget::SurfacePoint {
                patch: 0,
                u: 0.7,
                v: 0.8,
            },
            DVec3::new(0.2, 0.2, 0.9),
            &o,
        )
        .unwrap();
        println!(
            "{scale:?} {extent:?}: V {} -> {} rel {:e} reach {:e} free {} moved {} detail {:?} edit {:.3} ms",
            r.volume_before,
            r.volume_after,
            r.relative_error,
            r.reach_error,
            r.free_points,
            r.moved_points,
            r.max_detail_change,
            r.edit.total_ms
        );
        assert!(r.relative_error < 1e-12);
        assert!(r.reach_error < 1e-12);
    }
}

#[test]
fn tessellation_parameters_locate_triangles_on_the_surface() {
    let s = vase(&VaseOptions::default()).unwrap();
    let t = s.tessellation(3).unwrap();
    assert_eq!(t.triangle_patch.len(), t.mesh.face_count());
    for (k, tri) in t.mesh.triangles.iter().enumerate().step_by(7) {
        let q = t.triangle_patch[k] as usize;
        for (&vertex, &[u, v]) in tri.iter().zip(&t.triangle_uv[k]) {
            let p = s.eval(q, u, v).unwrap();
            assert!(p.distance(t.mesh.positions[vertex as usize]) < 1e-14);
        }
    }
}
