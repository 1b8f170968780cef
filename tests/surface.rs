//! Closed B-spline surfaces and their detail- and volume-preserving editing (Sauvage, Hahmann,
//! Bonneau, Elber 2008): exact volume, tessellation, the `.surface.json` format, two-scale and
//! multiresolution edits, extents, seams and singular cases (the CLI: cli/tests/surface.rs).

use isovol::mesh::validate;
use isovol::spline::{FilterBank, Theta};
use isovol::surface::examples::{VaseOptions, cube, sphere_cube, vase};
use isovol::surface::json::{from_json, to_json};
use isovol::surface::{
    Edge, EditOptions, EditTarget, Editor, Extent, Multiresolution, Scale, Surface, measured_edit,
};
use isovol::{Axis, DVec3, DegenerateKind, Error};

const PAPER_POINT: EditTarget = EditTarget::SurfacePoint {
    patch: 0,
    u: 0.7,
    v: 0.8,
};
const PAPER_T: DVec3 = DVec3::new(0.2, 0.2, 0.9);

fn paper_cube() -> Surface {
    cube(15, 3).unwrap()
}

/// The vase with non-uniform knots along the profile of its side patches.
fn nonuniform_vase() -> Surface {
    let mut o = VaseOptions::default();
    o.profile_knots = Some(vec![
        0.04, 0.09, 0.15, 0.22, 0.3, 0.37, 0.45, 0.52, 0.58, 0.63, 0.7, 0.76, 0.81, 0.86, 0.9, 0.95,
    ]);
    vase(&o).unwrap()
}

fn options(scale: Scale, extent: Extent) -> EditOptions {
    let mut o = EditOptions::default();
    o.scale = scale;
    o.extent = extent;
    o
}

/// A point of side `e` of patch `q` at the side's parameter `t`.
fn side_point(s: &Surface, q: usize, e: Edge, t: f64) -> DVec3 {
    match e {
        Edge::V0 => s.eval(q, t, 0.0),
        Edge::V1 => s.eval(q, t, 1.0),
        Edge::U0 => s.eval(q, 0.0, t),
        Edge::U1 => s.eval(q, 1.0, t),
    }
    .unwrap()
}

/// Largest distance between the two sides of any seam, sampled densely.
fn seam_gap(s: &Surface) -> f64 {
    let topology = s.topology().unwrap();
    let mut gap: f64 = 0.0;
    for seam in &topology.seams {
        let [(qa, ea), (qb, eb)] = seam.sides;
        for k in 0..=300 {
            let t = k as f64 / 300.0;
            let tb = if seam.reversed { 1.0 - t } else { t };
            gap = gap.max(side_point(s, qa, ea, t).distance(side_point(s, qb, eb, tb)));
        }
    }
    gap
}

// ---------------------------------------------------------------- volume and tessellation

#[test]
fn unit_cube_of_six_flat_bicubic_patches_has_volume_one() {
    let s = paper_cube();
    assert_eq!(s.patches().len(), 6);
    assert!(
        s.patches()
            .iter()
            .all(|p| p.size() == [15, 15] && p.degree() == [3, 3])
    );
    assert_eq!(s.referenced_points(), 6 * 13 * 13 + 12 * 13 + 8);
    let v = s.volume().unwrap();
    assert!((v - 1.0).abs() < 1e-14, "{v}");
    // Other degrees and sizes, and translated far from the origin.
    for (n, d) in [(4, 3), (6, 2), (2, 1), (9, 5), (12, 7)] {
        let mut s = cube(n, d).unwrap();
        assert!((s.volume().unwrap() - 1.0).abs() < 1e-14, "n={n} d={d}");
        s.points_mut()
            .iter_mut()
            .for_each(|p| *p += DVec3::new(1e3, -2e3, 5e2));
        assert!(
            (s.volume().unwrap() - 1.0).abs() < 1e-11,
            "n={n} d={d} translated"
        );
    }
}

#[test]
fn volume_of_fine_tessellations_converges_quadratically() {
    for (name, s) in [
        ("sphere cube", sphere_cube(10, 3).unwrap()),
        ("vase", vase(&VaseOptions::default()).unwrap()),
        ("non-uniform vase", nonuniform_vase()),
    ] {
        let exact = s.volume().unwrap();
        let err = |k: usize| (s.tessellate(k).unwrap().signed_volume() - exact).abs();
        let (e1, e2, e3) = (err(4), err(8), err(16));
        let (r1, r2) = (e1 / e2, e2 / e3);
        assert!(
            (r1 - 4.0).abs() < 0.25 && (r2 - 4.0).abs() < 0.1,
            "{name}: {e1:e} {e2:e} {e3:e}"
        );
        assert!(e3 < 1e-3 * exact);
    }
}

#[test]
fn tessellations_are_closed_consistently_oriented_and_welded() {
    let mut edited = paper_cube();
    measured_edit(&mut edited, PAPER_POINT, PAPER_T, &EditOptions::default()).unwrap();
    for s in [
        paper_cube(),
        edited,
        vase(&VaseOptions::default()).unwrap(),
        nonuniform_vase(),
    ] {
        for k in [1, 2, 5] {
            let mesh = s.tessellate(k).unwrap();
            let v = validate(&mesh);
            assert!(v.closed, "{v:?}");
            assert_eq!(
                (
                    v.boundary_edges,
                    v.non_manifold_edges,
                    v.inconsistent_edges,
                    v.shells
                ),
                (0, 0, 0, 1)
            );
            assert_eq!(v.unreferenced_vertices, 0);
            assert!(mesh.signed_volume() > 0.0);
        }
    }
    // Euler characteristic of a sphere, and the vertex count of a welded cube.
    let mesh = paper_cube().tessellate(1).unwrap();
    let v = validate(&mesh);
    assert_eq!(v.vertices as i64 - v.edges as i64 + v.faces as i64, 2);
    assert_eq!(mesh.vertex_count(), 6 * 11 * 11 + 12 * 11 + 8);
}

#[test]
fn evaluation_and_derivatives() {
    let s = paper_cube();
    // The top face is S(u, v) = (u, v, 1), parametrised linearly.
    let [p, su, sv] = s.eval_derivatives(0, 0.7, 0.8).unwrap();
    assert!(p.distance(DVec3::new(0.7, 0.8, 1.0)) < 1e-15);
    assert!(su.distance(DVec3::X) < 1e-13 && sv.distance(DVec3::Y) < 1e-13);
    // Derivatives against central differences on a curved surface.
    let s = vase(&VaseOptions::default()).unwrap();
    let h = 1e-6;
    for (q, u, v) in [(0, 0.3, 0.4), (1, 0.77, 0.21), (2, 0.5, 0.61)] {
        let [_, su, sv] = s.eval_derivatives(q, u, v).unwrap();
        let fu = (s.eval(q, u + h, v).unwrap() - s.eval(q, u - h, v).unwrap()) / (2.0 * h);
        let fv = (s.eval(q, u, v + h).unwrap() - s.eval(q, u, v - h).unwrap()) / (2.0 * h);
        assert!(su.distance(fu) < 1e-6 * su.length().max(1.0));
        assert!(sv.distance(fv) < 1e-6 * sv.length().max(1.0));
    }
    assert!(
        matches!(s.eval(0, 1.5, 0.0), Err(Error::InvalidArgument { name, .. }) if name == "uv")
    );
    assert!(
        matches!(s.eval(7, 0.5, 0.5), Err(Error::InvalidArgument { name, .. }) if name == "patch")
    );
}

#[test]
fn open_surfaces_are_refused_for_volume() {
    let s = paper_cube();
    let mut patches = s.patches().to_vec();
    patches.pop();
    let open = Surface::new(s.points().to_vec(), patches).unwrap();
    match open.volume() {
        Err(Error::NotClosed {
            boundary_edges,
            hint,
            ..
        }) => {
            assert_eq!(boundary_edges, 4);
            assert!(hint.contains("shared with no other patch"), "{hint}");
        }
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        Editor::new(&open, &Scale::Fine),
        Err(Error::NotClosed { .. })
    ));
    // Tessellation of an open surface is still possible (an open mesh).
    assert_eq!(
        validate(&open.tessellate(2).unwrap()).boundary_edges,
        4 * 24
    );
}

// ---------------------------------------------------------------- the .surface.json format

#[test]
fn surface_json_round_trips_bit_exactly() {
    let mut edited = nonuniform_vase();
    measured_edit(
        &mut edited,
        EditTarget::SurfacePoint {
            patch: 1,
            u: 0.31,
            v: 0.47,
        },
        DVec3::new(0.1, -0.05, 0.02),
        &options(Scale::EveryNthKnot(2), Extent::All),
    )
    .unwrap();
    for s in [paper_cube(), vase(&VaseOptions::default()).unwrap(), edited] {
        let text = to_json(&s);
        let back = from_json(&text).unwrap();
        assert_eq!(back, s);
        for (a, b) in back.points().iter().zip(s.points()) {
            for k in 0..3 {
                assert_eq!(a[k].to_bits(), b[k].to_bits());
            }
        }
        for (a, b) in back.patches().iter().zip(s.patches()) {
            assert_eq!(a.name(), b.name());
            for d in 0..2 {
                assert!(
                    a.knots(d)
                        .iter()
                        .zip(b.knots(d))
                        .all(|(x, y)| x.to_bits() == y.to_bits())
                );
            }
        }
        assert_eq!(to_json(&back), text);
    }
}

fn small_json(patch_extra: &str, top_extra: &str) -> String {
    format!(
        r#"{{"patches": [{{"degree": [1, 1], "size": [2, 2], "knots": [[0, 0, 1, 1], [0, 0, 1, 1]],
            "indices": [0, 1, 2, 3]{patch_extra}}}],
            "points": [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]]{top_extra}}}"#
    )
}

fn json_field_error(text: &str) -> (String, String) {
    match from_json(text) {
        Err(Error::InvalidArgument { name, message }) => (name, message),
        other => panic!("expected an argument error, got {other:?}"),
    }
}

#[test]
fn surface_json_errors_name_the_field() {
    assert!(from_json(&small_json("", "")).is_ok());
    for (patch, top, needle) in [
        (r#", "colour": 1"#, "", "colour"),
        ("", r#", "extra": []"#, "extra"),
    ] {
        match from_json(&small_json(patch, top)) {
            Err(Error::Parse { format, message }) => {
                assert_eq!(format, "surface JSON");
                assert!(
                    message.contains(&format!("unknown field `{needle}`")),
                    "{message}"
                );
            }
            other => panic!("{other:?}"),
        }
    }
    let cases = [
        (
            small_json("", "").replace(r#""size": [2, 2]"#, r#""size": [3, 2]"#),
            "patches[0].knots[0]",
        ),
        (
            small_json("", "").replace("[0, 1, 2, 3]", "[0, 1, 2]"),
            "patches[0].indices",
        ),
        (
            small_json("", "").replace("[0, 1, 2, 3]", "[0, 1, 2, 9]"),
            "patches[0].indices[3]",
        ),
        (
            small_json("", "").replace(
                "[[0, 0, 1, 1], [0, 0, 1, 1]]",
                "[[0, 0, 1, 1], [0, 0.5, 1, 1]]",
            ),
            "patches[0].knots[1]",
        ),
        (
            small_json("", "")
                .replace(r#""degree": [1, 1]"#, r#""degree": [0, 1]"#)
                .replace(r#""size": [2, 2]"#, r#""size": [3, 2]"#),
            "patches[0].degree[0]",
        ),
        (small_json("", r#", "format": "mesh""#), "format"),
        (small_json("", r#", "version": 2"#), "version"),
    ];
    for (text, field) in cases {
        let (name, message) = json_field_error(&text);
        assert_eq!(name, field, "{message}");
    }
    // Non-finite and malformed numbers are parse errors.
    assert!(matches!(
        from_json(&small_json("", "").replace("[1, 1, 0]", "[1, 1e999, 0]")),
        Err(Error::Parse { .. })
    ));
    assert!(matches!(from_json("{"), Err(Error::Parse { .. })));
}

// ---------------------------------------------------------------- editing: the paper's cube

#[test]
fn the_papers_cube_edit_keeps_the_volume_and_reaches_the_target() {
    for (scale, extent) in [
        (Scale::Fine, Extent::All),
        (Scale::Fine, Extent::Rings(4)),
        (Scale::Level(2), Extent::All),
        (Scale::Level(1), Extent::All),
        (Scale::Level(1), Extent::Rings(2)),
        (Scale::Level(0), Extent::All),
        (Scale::EveryNthKnot(2), Extent::All),
        (Scale::EveryNthKnot(3), Extent::Rings(3)),
        (Scale::EveryNthKnot(4), Extent::Rings(1)),
    ] {
        let mut s = paper_cube();
        let r = measured_edit(
            &mut s,
            PAPER_POINT,
            PAPER_T,
            &options(scale.clone(), extent.clone()),
        )
        .unwrap();
        let tag = format!("{scale:?} {extent:?}");
        assert!((r.volume_before - 1.0).abs() < 1e-14, "{tag}");
        assert!(r.relative_error <= 1e-12, "{tag}: {:e}", r.relative_error);
        let reached = s.eval(0, 0.7, 0.8).unwrap();
        assert!(
            reached.distance(DVec3::new(0.9, 1.0, 1.9)) <= 1e-12,
            "{tag}: {reached:?}"
        );
        assert!(r.reach_error <= 1e-12);
        assert!(seam_gap(&s) <= 1e-14, "{tag}: {:e}", seam_gap(&s));
        // Plain moving (volume free) grows the cube.
        let mut plain = paper_cube();
        let mut o = options(scale, extent);
        o.preserve_volume = false;
        let rp = measured_edit(&mut plain, PAPER_POINT, PAPER_T, &o).unwrap();
        assert!(rp.volume_after > 1.01, "{tag}: {}", rp.volume_after);
        assert!(rp.reach_error <= 1e-12);
    }
}

#[test]
fn control_point_edits_land_exactly() {
    // Fine scale: the point itself; multiresolution: the coarse polyhedron's vertex; two-scale:
    // the coarse coefficient.
    for scale in [
        Scale::Fine,
        Scale::Level(1),
        Scale::Level(0),
        Scale::EveryNthKnot(2),
    ] {
        let mut s = paper_cube();
        let editor = Editor::new(&s, &scale).unwrap();
        let [nu, nv] = editor.coarse_size(0);
        let index = editor.coarse_index(0, nu / 2, nv / 2 + 1);
        let r = measured_edit(
            &mut s,
            EditTarget::ControlPoint { index },
            DVec3::new(0.05, -0.1, 0.3),
            &options(scale.clone(), Extent::All),
        )
        .unwrap();
        assert!(r.relative_error <= 1e-12, "{scale:?}");
        assert!(r.reach_error <= 1e-12, "{scale:?}: {:e}", r.reach_error);
        match scale {
            Scale::Fine | Scale::Level(_) => assert!(r.position_after.is_some()),
            _ => assert!(r.position_after.is_none()),
        }
        assert!(seam_gap(&s) <= 1e-14);
    }
}

#[test]
fn edits_of_every_axis_subset_and_repeated_edits() {
    let mut s = paper_cube();
    let mut editor = Editor::new(&s, &Scale::Level(1)).unwrap();
    let prepared = editor.prepare(&s, PAPER_POINT, &Extent::Rings(2)).unwrap();
    let v0 = s.volume().unwrap();
    let start = s.eval(0, 0.7, 0.8).unwrap();
    let mut total = DVec3::ZERO;
    // A drag: many small steps from the moving surface, only some axes at a time.
    for k in 0..20 {
        let step = match k % 4 {
            0 => DVec3::new(0.01, 0.0, 0.0),
            1 => DVec3::new(0.0, 0.01, 0.0),
            2 => DVec3::new(0.0, 0.0, 0.045),
            _ => DVec3::new(0.0, 0.0, 0.0),
        };
        let out = editor.edit(&mut s, &prepared, step, true).unwrap();
        assert_eq!(
            out.passes.iter().filter(|p| p.skipped).count(),
            if k % 4 == 3 { 3 } else { 2 }
        );
        total += step;
    }
    assert!(((s.volume().unwrap() - v0) / v0).abs() <= 1e-12);
    assert!(s.eval(0, 0.7, 0.8).unwrap().distance(start + total) <= 1e-12);
}

// ---------------------------------------------------------------- two-scale (non-uniform)

#[test]
fn two_scale_edits_on_non_uniform_knots() {
    let s0 = nonuniform_vase();
    assert!(
        Scale::levels(&s0).is_err(),
        "non-uniform: no wavelet levels"
    );
    let v0 = s0.volume().unwrap();
    // Explicit coarse knots: the sides keep 4 profile knots; u keeps every other.
    let keep_profile = [0.15, 0.37, 0.58, 0.81];
    let coarse: Vec<[Vec<f64>; 2]> = s0
        .patches()
        .iter()
        .enumerate()
        .map(|(q, p)| {
            [0, 1].map(|a| {
                let d = p.degree()[a];
                let k = p.knots(a);
                let interior = &k[d + 1..k.len() - d - 1];
                let mut out = vec![0.0; d + 1];
                out.extend(
                    interior
                        .iter()
                        .enumerate()
                        .filter(|(i, t)| {
                            if q < 2 && a == 1 {
                                keep_profile.contains(t)
                            } else {
                                i % 2 == 1
                            }
                        })
                        .map(|(_, t)| *t),
                );
                out.extend(vec![1.0; d + 1]);
                out
            })
        })
        .collect();
    for scale in [Scale::Knots(coarse), Scale::EveryNthKnot(2), Scale::Fine] {
        for extent in [Extent::All, Extent::Rings(2)] {
            for (target, t) in [
                (
                    EditTarget::SurfacePoint {
                        patch: 0,
                        u: 0.4,
                        v: 0.45,
                    },
                    DVec3::new(0.15, 0.1, -0.05),
                ),
                (
                    EditTarget::SurfacePoint {
                        patch: 2,
                        u: 0.5,
                        v: 0.3,
                    },
                    DVec3::new(0.0, 0.05, -0.2),
                ),
            ] {
                let mut s = s0.clone();
                let r = measured_edit(&mut s, target, t, &options(scale.clone(), extent.clone()))
                    .unwrap();
                let tag = format!("{scale:?} {extent:?} {target:?}");
                assert!((r.volume_before - v0).abs() < 1e-14 * v0);
                assert!(r.relative_error <= 1e-12, "{tag}: {:e}", r.relative_error);
                assert!(r.reach_error <= 1e-12, "{tag}: {:e}", r.reach_error);
                assert!(seam_gap(&s) <= 1e-14, "{tag}");
            }
        }
    }
}

#[test]
fn coarse_gradient_is_the_exact_volume_derivative() {
    // The volume is linear in each coordinate, so moving one coarse point by 1 along an axis
    // (its fine points by a column of the knot-insertion matrix) changes it by exactly Θ̃.
    for (s, scale) in [
        (nonuniform_vase(), Scale::EveryNthKnot(2)),
        (paper_cube(), Scale::Level(1)),
        (sphere_cube(9, 3).unwrap(), Scale::Fine),
    ] {
        let v0 = s.volume().unwrap();
        let mut editor = Editor::new(&s, &scale).unwrap();
        for axis in 0..3 {
            let grad = editor.volume_gradient(&s, axis).unwrap();
            let scale_of = grad.iter().map(|g| g.abs()).fold(0.0, f64::max);
            for index in (0..editor.coarse_count() as u32).step_by(37) {
                let mut moved = s.clone();
                let prepared = editor
                    .prepare(
                        &moved,
                        EditTarget::ControlPoint { index },
                        &Extent::Points(vec![]),
                    )
                    .unwrap();
                let mut t = DVec3::ZERO;
                t[axis] = 1.0;
                editor.edit(&mut moved, &prepared, t, false).unwrap();
                let dv = moved.volume().unwrap() - v0;
                assert!(
                    (dv - grad[index as usize]).abs() <= 1e-12 * scale_of.max(1.0),
                    "{scale:?} axis {axis} point {index}: {dv} vs {}",
                    grad[index as usize]
                );
            }
        }
    }
}

// ---------------------------------------------------------------- multiresolution (uniform)

fn max_diff(a: &[DVec3], b: &[DVec3]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (*x - *y).abs().max_element())
        .fold(0.0, f64::max)
}

#[test]
fn wavelet_decomposition_reconstructs_perfectly() {
    for s in [
        paper_cube(),
        vase(&VaseOptions::default()).unwrap(),
        sphere_cube(11, 3).unwrap(),
    ] {
        let n = Scale::levels(&s).unwrap();
        for e in 0..=n {
            let mr = Multiresolution::decompose(&s, e).unwrap();
            for (q, patch) in s.patches().iter().enumerate() {
                let fine: Vec<DVec3> = patch
                    .indices()
                    .iter()
                    .map(|&g| s.points()[g as usize])
                    .collect();
                assert!(
                    max_diff(&mr.patch(q).reconstruct(), &fine) <= 1e-13,
                    "level {e} patch {q}"
                );
                let (poly, size) = mr.control_polyhedron(q);
                assert_eq!(poly.len(), size[0] * size[1]);
            }
            let mut back = s.clone();
            mr.reconstruct(&mut back).unwrap();
            assert!(max_diff(back.points(), s.points()) <= 1e-13);
        }
    }
    // Quadratic and cubic hierarchies: the vase (d = 2) has levels 0..=3, the cube (d = 3) 0..=2.
    assert_eq!(
        Scale::levels(&vase(&VaseOptions::default()).unwrap()).unwrap(),
        3
    );
    assert_eq!(Scale::levels(&paper_cube()).unwrap(), 2);
}

#[test]
fn multiresolution_edits_change_the_coarse_level_only() {
    let vase0 = vase(&VaseOptions::default()).unwrap();
    let cases = [
        (paper_cube(), 1, PAPER_POINT, PAPER_T),
        (paper_cube(), 0, PAPER_POINT, PAPER_T),
        (
            vase0.clone(),
            1,
            EditTarget::SurfacePoint {
                patch: 0,
                u: 0.5,
                v: 0.35,
            },
            DVec3::new(0.0, 0.25, 0.1),
        ),
        (
            vase0,
            2,
            EditTarget::SurfacePoint {
                patch: 1,
                u: 0.3,
                v: 0.6,
            },
            DVec3::new(-0.1, 0.0, 0.15),
        ),
    ];
    for (s0, e, target, t) in cases {
        let before = Multiresolution::decompose(&s0, e).unwrap();
        let mut s = s0.clone();
        let mut editor = Editor::new(&s, &Scale::Level(e)).unwrap();
        let prepared = editor.prepare(&s, target, &Extent::All).unwrap();
        let v0 = s.volume().unwrap();
        let out = editor.edit(&mut s, &prepared, t, true).unwrap();
        assert!(((s.volume().unwrap() - v0) / v0).abs() <= 1e-12);
        let after = Multiresolution::decompose(&s, e).unwrap();
        // Details untouched.
        assert!(
            before.max_detail_difference(&after) <= 1e-14,
            "level {e}: {:e}",
            before.max_detail_difference(&after)
        );
        // The coarse level moved by δ^e, exactly as the MR basis says (p^e + δ^e).
        let mut expected = before.clone();
        expected
            .add_coarse(&editor, &out.coarse_displacement)
            .unwrap();
        for q in 0..s.patches().len() {
            assert!(max_diff(expected.patch(q).coarse(), after.patch(q).coarse()) <= 1e-13);
        }
        // Reconstructing p^e + δ^e with the old details gives the edited surface.
        let mut rebuilt = s0.clone();
        expected.reconstruct(&mut rebuilt).unwrap();
        assert!(max_diff(rebuilt.points(), s.points()) <= 1e-13);
        // The ripples (fine detail) are still there: the details are not small.
        let largest = before
            .patches()
            .iter()
            .flat_map(|p| {
                p.details()
                    .iter()
                    .flat_map(|d| d.d0.iter().chain(&d.d1).chain(&d.d2))
            })
            .map(|d| d.abs().max_element())
            .fold(0.0, f64::max);
        assert!(largest > 1e-3 || e == 0 || s.patches().len() == 6);
    }
}

#[test]
fn paper_theta_recursion_matches_the_fine_gradient() {
    // Paper eqs. (17)–(20) and Fig. 3 on one patch: transform θ^n along its three axes with the
    // synthesis filters [P Q] (level by level, the yellow block shrinking), transform the
    // coordinates with the analysis filters, and check that (18) gives the volume of (17) and
    // (20) restricted to the level-e scaling functions gives the editor's coarse gradient.
    // A curved patch: the +x face of the sphere-shaped cube.
    let s = sphere_cube(15, 3).unwrap();
    let patch = &s.patches()[2];
    let (m, d) = (15, 3);
    let theta = Theta::new(patch.knots(0), d);
    // Full 1D synthesis W (fine coefficients = W · MR coefficients), MR coefficients ordered
    // [φ^e | ψ^e | ψ^{e+1} | …]; built from the filter banks of levels e+1..n.
    let e = 1;
    let banks: Vec<FilterBank> = (e + 1..=2)
        .map(|j| FilterBank::new(d, 3 << (j - 1)))
        .collect::<Result<_, _>>()
        .unwrap();
    let mut w = vec![vec![0.0; m]; m]; // w[row][col]
    for col in 0..m {
        let mut c = vec![0.0; m];
        c[col] = 1.0;
        // Synthesise from level e upwards.
        let mut cur = c[..banks[0].coarse_count()].to_vec();
        let mut offset = banks[0].coarse_count();
        for b in &banks {
            let det = &c[offset..offset + b.detail_count()];
            let mut fine = vec![0.0; b.fine_count()];
            b.synthesize(&cur, det, 1, &mut fine);
            offset += b.detail_count();
            cur = fine;
        }
        for row in 0..m {
            w[row][col] = cur[row];
        }
    }
    // θ^e_{abc} = Σ θ^n_{ijk} W_ia W_jb W_kc.
    let mut t1 = vec![0.0; m * m * m];
    let idx = |a: usize, b: usize, c: usize| (a * m + b) * m + c;
    for a in 0..m {
        for j in 0..m {
            for k in 0..m {
                t1[idx(a, j, k)] = (0..m).map(|i| w[i][a] * theta.get(i, j, k)).sum();
            }
        }
    }
    let mut t2 = vec![0.0; m * m * m];
    for a in 0..m {
        for b in 0..m {
            for k in 0..m {
                t2[idx(a, b, k)] = (0..m).map(|j| w[j][b] * t1[idx(a, j, k)]).sum();
            }
        }
    }
    let mut te = vec![0.0; m * m * m];
    for a in 0..m {
        for b in 0..m {
            for c in 0..m {
                te[idx(a, b, c)] = (0..m).map(|k| w[k][c] * t2[idx(a, b, k)]).sum();
            }
        }
    }
    // MR coordinates X^e = W⁻¹ X W⁻ᵀ (standard tensor decomposition), by solving with W.
    let winv = invert(&w);
    let coord = |axis: usize| -> Vec<f64> {
        let x: Vec<f64> = patch
            .indices()
            .iter()
            .map(|&g| s.points()[g as usize][axis])
            .collect();
        let mut out = vec![0.0; m * m];
        for a in 0..m {
            for b in 0..m {
                let mut v = 0.0;
                for i in 0..m {
                    for j in 0..m {
                        v += winv[a][i] * x[i + m * j] * winv[b][j];
                    }
                }
                out[a + m * b] = v;
            }
        }
        out
    };
    let fine = |axis: usize| -> Vec<f64> {
        patch
            .indices()
            .iter()
            .map(|&g| s.points()[g as usize][axis])
            .collect()
    };
    let trilinear = |th: &dyn Fn(usize, usize, usize) -> f64,
                     x: &[f64],
                     y: &[f64],
                     z: &[f64],
                     only_i: Option<(usize, usize)>| {
        let mut sum = 0.0;
        for iv in 0..m {
            for iu in 0..m {
                if only_i.is_some_and(|o| o != (iu, iv)) {
                    continue;
                }
                let xi = if only_i.is_some() {
                    1.0
                } else {
                    x[iu + m * iv]
                };
                if xi == 0.0 {
                    continue;
                }
                for jv in 0..m {
                    for ju in 0..m {
                        let yj = y[ju + m * jv];
                        for kv in 0..m {
                            for ku in 0..m {
                                let c = th(ju, ku, iu) * th(iv, kv, jv)
                                    - th(iu, ku, ju) * th(jv, kv, iv);
                                sum += xi * yj * z[ku + m * kv] * c;
                            }
                        }
                    }
                }
            }
        }
        sum
    };
    let (x, y, z) = (fine(0), fine(1), fine(2));
    let (xe, ye, ze) = (coord(0), coord(1), coord(2));
    let th_n = |a: usize, b: usize, c: usize| theta.get(a, b, c);
    let th_e = |a: usize, b: usize, c: usize| te[idx(a, b, c)];
    let v17 = trilinear(&th_n, &x, &y, &z, None);
    let v18 = trilinear(&th_e, &xe, &ye, &ze, None);
    assert!((v17 - v18).abs() < 1e-13, "{v17} vs {v18}");
    // Eq. (20) for the level-e scaling functions vs Tᵀ Θ_YZ (the editor's per-patch path).
    let coarse_m = banks[0].coarse_count();
    let t = isovol::spline::KnotInsertion::new(
        &isovol::spline::knot_vector::clamped_uniform(d, 6),
        patch.knots(0),
        d,
        "c",
    )
    .unwrap();
    for (iu, iv) in [(0, 0), (2, 3), (4, 5), (8, 8), (5, 1)] {
        let eq20 = trilinear(&th_e, &xe, &ye, &ze, Some((iu, iv)));
        assert!(iu < coarse_m && iv < coarse_m);
        // Tᵀ G: Σ_{fine i} T_{i_u iu} T_{i_v iv} G(i).
        let mut fast = 0.0;
        for fv in 0..m {
            for fu in 0..m {
                let w = t.entry(fu, iu) * t.entry(fv, iv);
                if w != 0.0 {
                    fast += w * trilinear(&th_n, &x, &y, &z, Some((fu, fv)));
                }
            }
        }
        assert!((eq20 - fast).abs() < 1e-13, "({iu},{iv}): {eq20} vs {fast}");
    }
}

/// Gauss–Jordan inverse of a small dense matrix.
fn invert(a: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let n = a.len();
    let mut m: Vec<Vec<f64>> = a
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let mut row = r.clone();
            row.extend((0..n).map(|j| if i == j { 1.0 } else { 0.0 }));
            row
        })
        .collect();
    for c in 0..n {
        let p = (c..n)
            .max_by(|&i, &j| m[i][c].abs().total_cmp(&m[j][c].abs()))
            .unwrap();
        m.swap(c, p);
        let d = m[c][c];
        m[c].iter_mut().for_each(|x| *x /= d);
        for r in 0..n {
            if r != c {
                let f = m[r][c];
                let pivot = m[c].clone();
                for (x, y) in m[r].iter_mut().zip(&pivot) {
                    *x -= f * y;
                }
            }
        }
    }
    m.into_iter().map(|r| r[n..].to_vec()).collect()
}

// ---------------------------------------------------------------- extent and seams

#[test]
fn points_outside_the_extent_do_not_move() {
    for (scale, rings) in [
        (Scale::Fine, 3),
        (Scale::Fine, 5),
        (Scale::Level(1), 1),
        (Scale::EveryNthKnot(3), 2),
    ] {
        let s0 = paper_cube();
        let mut s = s0.clone();
        let mut editor = Editor::new(&s, &scale).unwrap();
        let prepared = editor
            .prepare(&s, PAPER_POINT, &Extent::Rings(rings))
            .unwrap();
        // F crosses the seams of the top patch (index 0) into its neighbours.
        let in_other = (1..6)
            .filter(|&q| {
                editor
                    .coarse_indices(q)
                    .iter()
                    .any(|g| prepared.free().contains(g))
            })
            .count();
        assert!(
            in_other >= 1,
            "{scale:?} rings {rings}: F stays on the top patch"
        );
        editor.edit(&mut s, &prepared, PAPER_T, true).unwrap();
        let support = editor.fine_support(&s0, prepared.free());
        let mut moved = 0;
        for (g, (a, b)) in s0.points().iter().zip(s.points()).enumerate() {
            let same = (0..3).all(|k| a[k].to_bits() == b[k].to_bits());
            if !same {
                moved += 1;
                assert!(
                    support.binary_search(&(g as u32)).is_ok(),
                    "{scale:?}: point {g} moved outside F"
                );
            }
        }
        assert!(moved > 0);
        if scale == Scale::Fine {
            // At the fine scale F is a set of the surface's own points.
            assert!(support.iter().all(|g| prepared.free().contains(g)));
        }
        assert!(((s.volume().unwrap() - 1.0) / 1.0).abs() <= 1e-12);
    }
}

#[test]
fn shared_points_are_single_entries_and_seams_stay_c0() {
    let s0 = vase(&VaseOptions::default()).unwrap();
    let before_count = s0.points().len();
    let topology = s0.topology().unwrap();
    assert!(topology.is_closed());
    // Every seam lists the same global indices on both sides (no duplicated points).
    for seam in &topology.seams {
        let [(qa, ea), (qb, eb)] = seam.sides;
        let mut a = s0.patches()[qa].edge_indices(ea);
        let b = s0.patches()[qb].edge_indices(eb);
        if seam.reversed {
            a.reverse();
        }
        assert_eq!(a, b);
    }
    for (scale, target) in [
        (
            Scale::Level(1),
            EditTarget::SurfacePoint {
                patch: 0,
                u: 0.02,
                v: 0.5,
            },
        ),
        (
            Scale::Fine,
            EditTarget::SurfacePoint {
                patch: 1,
                u: 0.99,
                v: 0.1,
            },
        ),
        (
            Scale::EveryNthKnot(2),
            EditTarget::SurfacePoint {
                patch: 2,
                u: 0.5,
                v: 0.97,
            },
        ),
    ] {
        let mut s = s0.clone();
        let r = measured_edit(
            &mut s,
            target,
            DVec3::new(0.1, -0.2, 0.05),
            &options(scale.clone(), Extent::All),
        )
        .unwrap();
        assert!(
            r.relative_error <= 1e-12 && r.reach_error <= 1e-12,
            "{scale:?}"
        );
        assert_eq!(s.points().len(), before_count);
        assert_eq!(s.patches(), s0.patches());
        assert!(seam_gap(&s) <= 1e-14, "{scale:?}: {:e}", seam_gap(&s));
        // Poles stay poles (a single index), and the mesh stays closed.
        assert!(validate(&s.tessellate(2).unwrap()).closed);
    }
}

// ---------------------------------------------------------------- singular cases (α = 0)

fn degenerate(r: isovol::Result<isovol::surface::EditReport>) -> (Axis, DegenerateKind) {
    match r {
        Err(Error::Degenerate { axis, kind }) => (axis, kind),
        other => panic!("expected a degenerate error, got {other:?}"),
    }
}

#[test]
fn singular_cases_are_typed_errors() {
    let s0 = paper_cube();
    let editor = Editor::new(&s0, &Scale::Fine).unwrap();
    let top = |i: usize, j: usize| editor.coarse_index(0, i, j);
    let bottom_middle = editor.coarse_index(1, 7, 7);
    // Cause 1: the free points' basis functions all vanish at the point.
    let mut s = s0.clone();
    let r = measured_edit(
        &mut s,
        PAPER_POINT,
        PAPER_T,
        &options(Scale::Fine, Extent::Points(vec![bottom_middle])),
    );
    assert_eq!(degenerate(r), (Axis::U, DegenerateKind::NoPointSupport));
    // Cause 2 (and eq. 14): on the flat top face the x-gradient of the volume vanishes, so an
    // extent inside the face cannot keep the volume along x.
    let center = EditTarget::SurfacePoint {
        patch: 0,
        u: 0.5,
        v: 0.5,
    };
    let r = measured_edit(
        &mut s0.clone(),
        center,
        PAPER_T,
        &options(Scale::Fine, Extent::Rings(0)),
    );
    assert_eq!(degenerate(r), (Axis::U, DegenerateKind::NoVolumeSupport));
    let r = measured_edit(
        &mut s0.clone(),
        EditTarget::ControlPoint { index: top(7, 7) },
        PAPER_T,
        &options(
            Scale::Fine,
            Extent::Points(vec![top(6, 7), top(8, 7), top(7, 6)]),
        ),
    );
    assert_eq!(degenerate(r), (Axis::U, DegenerateKind::NoVolumeSupport));
    // …but moving only along z works there, and without volume preservation anything works.
    measured_edit(
        &mut s0.clone(),
        center,
        DVec3::new(0.0, 0.0, 0.3),
        &options(Scale::Fine, Extent::Rings(0)),
    )
    .unwrap();
    let mut o = options(Scale::Fine, Extent::Rings(0));
    o.preserve_volume = false;
    measured_edit(&mut s0.clone(), center, PAPER_T, &o).unwrap();
    // Cause 3: a single free point on the seam with the +x face: φ and Θ̃ are colinear
    // (1-vectors), so position and volume cannot both be met.
    let near_edge = EditTarget::SurfacePoint {
        patch: 0,
        u: 0.98,
        v: 0.5,
    };
    let r = measured_edit(
        &mut s0.clone(),
        near_edge,
        PAPER_T,
        &options(Scale::Fine, Extent::Points(vec![top(14, 7)])),
    );
    assert_eq!(
        degenerate(r),
        (Axis::U, DegenerateKind::ColinearConstraints)
    );
    // The messages name the cause.
    let msg = Error::Degenerate {
        axis: Axis::U,
        kind: DegenerateKind::ColinearConstraints,
    }
    .to_string();
    assert!(msg.contains("along x") && msg.contains("cause 3"), "{msg}");
}

#[test]
fn invalid_requests_are_refused_by_name() {
    let s = paper_cube();
    let arg = |r: isovol::Result<Editor>| match r {
        Err(Error::InvalidArgument { name, .. }) => name,
        Err(other) => panic!("{other:?}"),
        Ok(_) => panic!("accepted"),
    };
    assert_eq!(arg(Editor::new(&s, &Scale::Level(3))), "level");
    assert_eq!(
        arg(Editor::new(&s, &Scale::EveryNthKnot(0))),
        "coarse_knots"
    );
    // every:3 on the vase's 15 interior knots keeps 3/16, 6/16, …, 15/16: not mirror-symmetric,
    // so the seam between the back and the bottom, whose sides run opposite ways, would get
    // different coarse knots.
    let v = vase(&VaseOptions::default()).unwrap();
    assert_eq!(
        arg(Editor::new(&v, &Scale::EveryNthKnot(3))),
        "coarse_knots"
    );
    assert!(Editor::new(&v, &Scale::EveryNthKnot(2)).is_ok());
    let bad = vec![
        [
            vec![0.0, 0.0, 0.0, 0.0, 0.3, 1.0, 1.0, 1.0, 1.0],
            s.patches()[0].knots(1).to_vec()
        ];
        6
    ];
    assert_eq!(
        arg(Editor::new(&s, &Scale::Knots(bad))),
        "coarse_knots[0][0]"
    );
    assert!(matches!(
        Scale::levels(&nonuniform_vase()),
        Err(Error::InvalidArgument { .. })
    ));
    let editor = Editor::new(&s, &Scale::Fine).unwrap();
    let prep = |t: EditTarget, e: &Extent| match editor.prepare(&s, t, e) {
        Err(Error::InvalidArgument { name, .. }) => name,
        other => panic!("{other:?}"),
    };
    assert_eq!(
        prep(EditTarget::ControlPoint { index: 99_999 }, &Extent::All),
        "control_point"
    );
    assert_eq!(
        prep(
            EditTarget::SurfacePoint {
                patch: 0,
                u: -0.1,
                v: 0.5
            },
            &Extent::All
        ),
        "uv"
    );
    assert_eq!(
        prep(
            EditTarget::SurfacePoint {
                patch: 9,
                u: 0.1,
                v: 0.5
            },
            &Extent::All
        ),
        "patch"
    );
    assert_eq!(prep(PAPER_POINT, &Extent::Points(vec![1 << 30])), "extent");
    let mut editor = editor;
    let p = editor.prepare(&s, PAPER_POINT, &Extent::All).unwrap();
    let mut other = vase(&VaseOptions::default()).unwrap();
    assert!(
        matches!(editor.edit(&mut other, &p, PAPER_T, true), Err(Error::InvalidArgument { name, .. }) if name == "surface")
    );
    let mut s2 = s.clone();
    assert!(
        matches!(editor.edit(&mut s2, &p, DVec3::new(f64::NAN, 0.0, 0.0), true), Err(Error::InvalidArgument { name, .. }) if name == "displacement")
    );
}

#[test]
fn hostile_json_sizes_are_errors_not_panics() {
    let huge = small_json("", "").replace(
        r#""degree": [1, 1]"#,
        r#""degree": [18446744073709551615, 1]"#,
    );
    let (name, _) = json_field_error(&huge);
    assert_eq!(name, "patches[0].knots[0]");
    let huge =
        small_json("", "").replace(r#""size": [2, 2]"#, r#""size": [18446744073709551615, 2]"#);
    let (name, _) = json_field_error(&huge);
    assert_eq!(name, "patches[0].knots[0]");
    assert!(
        matches!(from_json(r#"{"patches": [], "points": []}"#), Err(Error::InvalidArgument { name, .. }) if name == "patches")
    );
    assert!(matches!(
        from_json(r#"{"patches": 3, "points": []}"#),
        Err(Error::Parse { .. })
    ));
}
