//! Pins: surface points held exactly where they are while a surface point or control point
//! is dragged with the volume kept, at every scale, and the typed errors of impossible pins.
//! Volumes and positions are measured here, independently of the editor's report: the volume
//! by Gauss–Legendre quadrature of the divergence theorem over every knot span (exact for
//! polynomial patches up to rounding), positions by evaluating the surface.

use isovol::surface::examples::{cube, sphere_cube};
use isovol::surface::{
    EditOptions, EditTarget, Editor, Extent, MAX_PINS, Scale, SurfacePoint, measured_edit,
};
use isovol::{DVec3, DegenerateKind, Error};

use crate::common::quadrature::quadrature_volume;

fn pin(patch: usize, u: f64, v: f64) -> SurfacePoint {
    SurfacePoint { patch, u, v }
}

/// Pins on the dragged face and on the faces around it, including one far away.
fn pin_sets() -> Vec<Vec<SurfacePoint>> {
    vec![
        vec![pin(0, 0.3, 0.35)],
        vec![pin(0, 0.3, 0.35), pin(2, 0.5, 0.6)],
        vec![
            pin(0, 0.3, 0.35),
            pin(2, 0.5, 0.6),
            pin(0, 0.45, 0.9),
            pin(4, 0.25, 0.7),
            pin(1, 0.5, 0.5),
        ],
    ]
}

const TARGET: SurfacePoint = SurfacePoint {
    patch: 0,
    u: 0.7,
    v: 0.8,
};

fn degenerate(r: isovol::Result<impl std::fmt::Debug>) -> DegenerateKind {
    match r {
        Err(Error::Degenerate { kind, .. }) => kind,
        other => panic!("expected a degenerate error, got {other:?}"),
    }
}

fn invalid(r: isovol::Result<impl std::fmt::Debug>) -> (String, String) {
    match r {
        Err(Error::InvalidArgument { name, message }) => (name, message),
        other => panic!("expected an invalid-argument error, got {other:?}"),
    }
}

#[test]
fn pinned_drags_keep_the_volume_hold_every_pin_and_reach_the_target() {
    let t = DVec3::new(0.15, -0.1, 0.3);
    for (name, surface) in [
        ("cube", cube(15, 3).unwrap()),
        ("sphere", sphere_cube(15, 3).unwrap()),
    ] {
        let v0 = quadrature_volume(&surface);
        assert!(
            (v0 - surface.volume().unwrap()).abs() <= 1e-13 * v0,
            "{name}: {v0}"
        );
        for scale in [Scale::Fine, Scale::Level(1), Scale::EveryNthKnot(2)] {
            for extent in [Extent::All, Extent::Rings(3)] {
                for pins in pin_sets() {
                    let tag = format!("{name} {scale:?} {extent:?} {} pins", pins.len());
                    let mut s = surface.clone();
                    let start = s.eval(TARGET.patch, TARGET.u, TARGET.v).unwrap();
                    let held: Vec<DVec3> = pins
                        .iter()
                        .map(|p| s.eval(p.patch, p.u, p.v).unwrap())
                        .collect();
                    let mut o = EditOptions::default();
                    o.scale = scale.clone();
                    o.extent = extent.clone();
                    o.pins = pins.clone();
                    let target = EditTarget::SurfacePoint {
                        patch: TARGET.patch,
                        u: TARGET.u,
                        v: TARGET.v,
                    };
                    let r = measured_edit(&mut s, target, t, &o).unwrap();
                    let v1 = quadrature_volume(&s);
                    let rel = ((v1 - v0) / v0).abs();
                    assert!(rel <= 1e-12, "{tag}: volume {v0} -> {v1} ({rel:e})");
                    for (p, &h) in pins.iter().zip(&held) {
                        let now = s.eval(p.patch, p.u, p.v).unwrap();
                        assert!(now.distance(h) <= 1e-9, "{tag}: {p:?} moved to {now:?}");
                    }
                    let reached = s.eval(TARGET.patch, TARGET.u, TARGET.v).unwrap();
                    assert!(
                        reached.distance(start + t) <= 1e-9,
                        "{tag}: reached {reached:?}"
                    );
                    assert!(r.pin_error <= 1e-9, "{tag}: {}", r.pin_error);
                    assert!(r.relative_error <= 1e-12, "{tag}: {}", r.relative_error);
                    assert!(r.moved_points > 0, "{tag}");
                }
            }
        }
    }
}

#[test]
fn pins_change_the_edit_only_where_they_are_needed() {
    // With pins the solution differs from the unpinned one, and without the volume
    // constraint the pins still hold while the volume is free.
    let s0 = cube(15, 3).unwrap();
    let target = EditTarget::SurfacePoint {
        patch: 0,
        u: 0.7,
        v: 0.8,
    };
    let t = DVec3::new(0.0, 0.0, 0.4);
    let pins = vec![pin(0, 0.6, 0.7), pin(0, 0.8, 0.9)];
    let mut free = s0.clone();
    let mut o = EditOptions::default();
    measured_edit(&mut free, target, t, &o).unwrap();
    o.pins = pins.clone();
    o.preserve_volume = false;
    let mut pinned = s0.clone();
    let r = measured_edit(&mut pinned, target, t, &o).unwrap();
    assert!(r.pin_error <= 1e-9);
    assert!(r.reach_error <= 1e-9);
    assert!(r.volume_after > r.volume_before);
    assert!(quadrature_volume(&pinned) > quadrature_volume(&s0) + 1e-3);
    for p in &pins {
        assert!(
            free.eval(p.patch, p.u, p.v)
                .unwrap()
                .distance(s0.eval(p.patch, p.u, p.v).unwrap())
                > 1e-3
        );
    }
}

#[test]
fn a_dragged_control_point_with_pins_lands_exactly_and_holds_them() {
    let s0 = cube(15, 3).unwrap();
    let v0 = quadrature_volume(&s0);
    let editor0 = Editor::new(&s0, &Scale::Fine).unwrap();
    let index = editor0.coarse_index(0, 7, 7);
    // Pins under the control point's basis function (so it moves them) and away from it.
    let pins = vec![pin(0, 0.5, 0.55), pin(0, 0.42, 0.47), pin(3, 0.5, 0.5)];
    let t = DVec3::new(0.05, 0.1, 0.2);
    // Rings that reach past the flat top face's sides (on the face alone the x and y volume
    // gradients vanish).
    for extent in [Extent::All, Extent::Rings(9)] {
        let mut s = s0.clone();
        let mut editor = Editor::new(&s, &Scale::Fine).unwrap();
        let held: Vec<DVec3> = pins
            .iter()
            .map(|p| s.eval(p.patch, p.u, p.v).unwrap())
            .collect();
        let before = s.points()[index as usize];
        let prepared = editor
            .prepare_pinned(&s, EditTarget::ControlPoint { index }, &extent, &pins)
            .unwrap();
        assert_eq!(prepared.pins(), &pins[..]);
        editor.edit(&mut s, &prepared, t, true).unwrap();
        assert!(s.points()[index as usize].distance(before + t) <= 1e-12);
        for (p, &h) in pins.iter().zip(&held) {
            let now = s.eval(p.patch, p.u, p.v).unwrap();
            assert!(now.distance(h) <= 1e-9, "{extent:?} {p:?}: {now:?}");
        }
        let rel = ((quadrature_volume(&s) - v0) / v0).abs();
        assert!(rel <= 1e-12, "{extent:?}: {rel:e}");
    }
    // At a two-scale level too.
    let mut s = s0.clone();
    let mut editor = Editor::new(&s, &Scale::EveryNthKnot(2)).unwrap();
    let index = editor.coarse_index(0, 4, 4);
    let pins = vec![pin(0, 0.5, 0.5), pin(2, 0.3, 0.3)];
    let held: Vec<DVec3> = pins
        .iter()
        .map(|p| s.eval(p.patch, p.u, p.v).unwrap())
        .collect();
    let prepared = editor
        .prepare_pinned(&s, EditTarget::ControlPoint { index }, &Extent::All, &pins)
        .unwrap();
    editor.edit(&mut s, &prepared, t, true).unwrap();
    for (p, &h) in pins.iter().zip(&held) {
        assert!(s.eval(p.patch, p.u, p.v).unwrap().distance(h) <= 1e-9);
    }
    assert!(((quadrature_volume(&s) - v0) / v0).abs() <= 1e-12);
}

#[test]
fn without_pins_prepare_pinned_is_bit_identical_to_prepare() {
    let s0 = sphere_cube(15, 3).unwrap();
    for scale in [Scale::Fine, Scale::Level(1), Scale::EveryNthKnot(2)] {
        let target = EditTarget::SurfacePoint {
            patch: 2,
            u: 0.3,
            v: 0.6,
        };
        let t = DVec3::new(0.1, 0.2, -0.1);
        let mut editor = Editor::new(&s0, &scale).unwrap();
        let (mut a, mut b) = (s0.clone(), s0.clone());
        let pa = editor.prepare(&a, target, &Extent::Rings(2)).unwrap();
        let pb = editor
            .prepare_pinned(&b, target, &Extent::Rings(2), &[])
            .unwrap();
        let oa = editor.edit(&mut a, &pa, t, true).unwrap();
        let ob = editor.edit(&mut b, &pb, t, true).unwrap();
        assert_eq!(a.points(), b.points(), "{scale:?}");
        assert_eq!(oa.passes, ob.passes);
        assert_eq!(oa.coarse_displacement, ob.coarse_displacement);
        // And measured_edit with empty pins reports no pin error.
        let mut c = s0.clone();
        let mut o = EditOptions::default();
        o.scale = scale.clone();
        o.extent = Extent::Rings(2);
        let r = measured_edit(&mut c, target, t, &o).unwrap();
        assert_eq!(r.pin_error, 0.0);
        assert_eq!(c.points(), a.points());
    }
}

#[test]
fn a_pin_at_the_dragged_point_or_a_repeated_pin_is_a_dependent_pin() {
    let s0 = cube(15, 3).unwrap();
    let target = EditTarget::SurfacePoint {
        patch: 0,
        u: 0.7,
        v: 0.8,
    };
    let t = DVec3::new(0.0, 0.1, 0.2);
    let run = |pins: Vec<SurfacePoint>, scale: Scale| {
        let mut s = s0.clone();
        let mut o = EditOptions::default();
        o.pins = pins;
        o.scale = scale;
        let r = measured_edit(&mut s, target, t, &o);
        if r.is_err() {
            assert_eq!(s.points(), s0.points(), "a refused edit leaves the surface");
        }
        r
    };
    for scale in [Scale::Fine, Scale::Level(1)] {
        assert_eq!(
            degenerate(run(vec![pin(0, 0.7, 0.8)], scale.clone())),
            DegenerateKind::DependentPin {
                pin: 0,
                on: "the displaced point".into()
            }
        );
        let e = run(
            vec![pin(0, 0.2, 0.2), pin(0, 0.5, 0.5), pin(0, 0.2, 0.2)],
            scale.clone(),
        )
        .unwrap_err();
        assert!(e.to_string().contains("pin 2 depends on pin 0"), "{e}");
        assert_eq!(
            degenerate(Err::<(), _>(e)),
            DegenerateKind::DependentPin {
                pin: 2,
                on: "pin 0".into()
            }
        );
    }
}

#[test]
fn more_pins_than_the_free_points_can_hold_is_a_dependent_pin() {
    // One ring at the fine scale frees the 4×4 bicubic basis functions at the point (plus
    // their neighbours); 36 pins in the point's knot span over-determine them.
    let s0 = cube(15, 3).unwrap();
    let mut pins = Vec::new();
    for i in 0..6 {
        for j in 0..6 {
            pins.push(pin(0, 0.67 + 0.014 * i as f64, 0.755 + 0.014 * j as f64));
        }
    }
    let mut s = s0.clone();
    let mut o = EditOptions::default();
    o.extent = Extent::Rings(0);
    o.pins = pins;
    let r = measured_edit(
        &mut s,
        EditTarget::SurfacePoint {
            patch: 0,
            u: 0.7,
            v: 0.8,
        },
        DVec3::new(0.0, 0.0, 0.1),
        &o,
    );
    assert!(matches!(degenerate(r), DegenerateKind::DependentPin { .. }));
}

#[test]
fn a_pin_the_dragged_control_point_moves_but_no_free_point_reaches_is_unheld() {
    let s0 = cube(15, 3).unwrap();
    let editor0 = Editor::new(&s0, &Scale::Fine).unwrap();
    let index = editor0.coarse_index(0, 7, 7);
    // Free points only on the bottom face: the pin on the top face cannot be corrected.
    let bottom: Vec<u32> = editor0.coarse_indices(1).to_vec();
    let mut s = s0.clone();
    let mut o = EditOptions::default();
    o.extent = Extent::Points(bottom);
    o.pins = vec![pin(1, 0.5, 0.5), pin(0, 0.5, 0.5)];
    let r = measured_edit(
        &mut s,
        EditTarget::ControlPoint { index },
        DVec3::new(0.0, 0.0, 0.1),
        &o,
    );
    let e = r.unwrap_err();
    assert!(e.to_string().contains("pin 1 cannot be held"), "{e}");
    assert_eq!(
        degenerate(Err::<(), _>(e)),
        DegenerateKind::UnheldPin { pin: 1 }
    );
}

#[test]
fn invalid_pins_are_refused_by_name() {
    let s = cube(15, 3).unwrap();
    let editor = Editor::new(&s, &Scale::Fine).unwrap();
    let target = EditTarget::SurfacePoint {
        patch: 0,
        u: 0.7,
        v: 0.8,
    };
    let prep = |pins: &[SurfacePoint]| editor.prepare_pinned(&s, target, &Extent::All, pins);
    let (name, message) = invalid(prep(&[pin(0, 0.1, 0.1), pin(6, 0.5, 0.5)]));
    assert_eq!(name, "pins[1]");
    assert!(message.contains("patch 6"), "{message}");
    assert_eq!(invalid(prep(&[pin(0, 1.5, 0.1)])).0, "pins[0]");
    assert_eq!(invalid(prep(&[pin(0, 0.5, -0.1)])).0, "pins[0]");
    assert_eq!(
        invalid(prep(&[pin(0, 0.5, 0.5), pin(0, f64::NAN, 0.5)])).0,
        "pins[1]"
    );
    let many = vec![pin(0, 0.5, 0.5); MAX_PINS + 1];
    let (name, message) = invalid(prep(&many));
    assert_eq!(name, "pins");
    assert!(message.contains(&MAX_PINS.to_string()), "{message}");
    prep(&[pin(0, 0.0, 1.0), pin(5, 1.0, 0.0)]).unwrap();
}

// ---------------------------------------------------------------- .surface.json limits

fn json_error(text: &str) -> Error {
    isovol::surface::json::from_json(text).unwrap_err()
}

fn patch_json(degree: [usize; 2], knots: [&str; 2], indices: &str) -> String {
    format!(
        r#"{{"degree": [{}, {}], "size": [2, 2], "knots": [[{}], [{}]], "indices": [{indices}]}}"#,
        degree[0], degree[1], knots[0], knots[1]
    )
}

fn tmp(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("isovol-pins-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn surface_json_limits_are_typed_errors_naming_the_field_and_the_limit() {
    use isovol::spline::MAX_KNOT_DEGREE;
    use isovol::surface::json::MAX_SURFACE_JSON_BYTES;
    use isovol::surface::{MAX_PATCH_POINTS, MAX_PATCH_SIDE, MAX_PATCHES};
    let named = |e: Error, field: &str, limit: usize| match e {
        Error::InvalidArgument { name, message } => {
            assert_eq!(name, field, "{message}");
            assert!(message.contains(&limit.to_string()), "{message}");
        }
        other => panic!("expected {field}: {other:?}"),
    };
    // Degree: 1..=MAX_KNOT_DEGREE.
    let d = MAX_KNOT_DEGREE + 1;
    let clamped = |n: usize| {
        let mut k = vec!["0"; d + 1];
        k.extend(vec!["1"; n + d + 1 - (d + 1)]);
        k.join(", ")
    };
    let text = format!(
        r#"{{"patches": [{}], "points": [[0, 0, 0]]}}"#,
        patch_json([1, d], ["0, 0, 1, 1", &clamped(2)], "0, 0, 0, 0")
    );
    named(json_error(&text), "patches[0].degree[1]", MAX_KNOT_DEGREE);
    // Control points per side.
    let side = MAX_PATCH_SIDE + 1;
    let mut k: Vec<String> = vec!["0".into(); 2];
    k.extend((1..side - 1).map(|i| format!("{}", i as f64 / (side - 1) as f64)));
    k.extend(vec!["1".into(); 2]);
    let text = format!(
        r#"{{"patches": [{{"degree": [1, 1], "size": [{side}, 2], "knots": [[{}], [0, 0, 1, 1]], "indices": []}}], "points": [[0, 0, 0]]}}"#,
        k.join(",")
    );
    named(json_error(&text), "patches[0].knots[0]", MAX_PATCH_SIDE);
    // Control points per patch: 4097 × 4097 > 2^24.
    let side = 4097;
    assert!(side * side > MAX_PATCH_POINTS && side <= MAX_PATCH_SIDE);
    let mut k: Vec<String> = vec!["0".into(); 2];
    k.extend((1..side - 1).map(|i| format!("{}", i as f64 / (side - 1) as f64)));
    k.extend(vec!["1".into(); 2]);
    let k = k.join(",");
    let text = format!(
        r#"{{"patches": [{{"degree": [1, 1], "size": [{side}, {side}], "knots": [[{k}], [{k}]], "indices": []}}], "points": [[0, 0, 0]]}}"#
    );
    named(json_error(&text), "patches[0].indices", MAX_PATCH_POINTS);
    // Patches.
    let one = patch_json([1, 1], ["0, 0, 1, 1", "0, 0, 1, 1"], "0, 0, 0, 0");
    let text = format!(
        r#"{{"patches": [{}], "points": [[0, 0, 0]]}}"#,
        vec![one.as_str(); MAX_PATCHES + 1].join(",")
    );
    named(json_error(&text), "patches", MAX_PATCHES);
    // Text size, in from_json and (from the file's size, before reading) in read_surface.
    let big = " ".repeat(MAX_SURFACE_JSON_BYTES + 1);
    match json_error(&big) {
        Error::Parse { message, .. } => {
            assert!(
                message.contains(&MAX_SURFACE_JSON_BYTES.to_string()),
                "{message}"
            )
        }
        other => panic!("{other:?}"),
    }
    drop(big);
    let path = tmp("huge.surface.json");
    let f = std::fs::File::create(&path).unwrap();
    f.set_len(MAX_SURFACE_JSON_BYTES as u64 + 1).unwrap();
    match isovol::surface::json::read_surface(&path).unwrap_err() {
        Error::Parse { message, .. } => {
            assert!(
                message.contains(&MAX_SURFACE_JSON_BYTES.to_string()),
                "{message}"
            )
        }
        other => panic!("{other:?}"),
    }
    std::fs::remove_file(&path).unwrap();
}
