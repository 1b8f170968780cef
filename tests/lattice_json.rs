//! The `.lattice.json` format: bit-exact round trips for every basis and a rotated frame, errors
//! that name the offending field, no panics on malformed input. (The CLI's `--save-lattice` and
//! `--lattice` files: cli/tests/lattice_json.rs.)

use crate::common::*;
use glam::{DQuat, EulerRot};
use isovol::corrector::Deformer;
use isovol::ffd::json::{MAX_LATTICE_JSON_BYTES, from_json, to_json};
use isovol::ffd::{Frame, Lattice, LatticeOptions, presets};
use isovol::mesh::TriMesh;
use isovol::mesh::primitives::icosphere;
use isovol::spline::{BasisKind, KnotKind};
use isovol::{Axis, DVec3, Error};
use serde_json::{Value, json};

fn sphere() -> TriMesh {
    icosphere(8, 1.0, DVec3::new(0.3, -0.2, 0.1))
}

/// Twist, bend and pseudo-random offsets, plus a few extreme but finite coordinates.
fn deform(lattice: &mut Lattice, seed: u64) {
    presets::twist(lattice, Axis::W, 75.0);
    presets::bend(lattice, Axis::U, 40.0);
    let mut rng = Lcg(seed);
    let scale = lattice.frame().size.max_element();
    for p in lattice.points_mut() {
        *p += DVec3::new(rng.signed(), rng.signed(), rng.signed()) * 0.05 * scale;
    }
    let n = lattice.node_count();
    let pts = lattice.points_mut();
    pts[0].x = -0.0;
    pts[1].y = 5e-324; // smallest subnormal
    pts[2].z = f64::MAX;
    pts[n - 1].x = -f64::MAX;
    pts[n - 2].y = f64::MIN_POSITIVE;
    pts[n / 2].z = 1.0 / 3.0;
    pts[n / 3].x = 0.1 + 0.2;
}

fn bits(v: DVec3) -> [u64; 3] {
    v.to_array().map(f64::to_bits)
}

fn assert_bit_identical(a: &Lattice, b: &Lattice, name: &str) {
    assert_eq!(a, b, "{name}: lattice differs after the round trip");
    assert_eq!(a.dims(), b.dims(), "{name}");
    assert_eq!(a.kind(), b.kind(), "{name}");
    assert_eq!(a.degree(), b.degree(), "{name}");
    let (fa, fb) = (a.frame(), b.frame());
    assert_eq!(bits(fa.origin), bits(fb.origin), "{name}: frame.origin");
    assert_eq!(bits(fa.size), bits(fb.size), "{name}: frame.size");
    for k in 0..3 {
        assert_eq!(
            bits(fa.axes[k]),
            bits(fb.axes[k]),
            "{name}: frame.axes[{k}]"
        );
    }
    for (n, (p, q)) in a.points().iter().zip(b.points()).enumerate() {
        assert_eq!(bits(*p), bits(*q), "{name}: points[{n}] {p:?} vs {q:?}");
    }
}

fn rotated_frame() -> Frame {
    let q = DQuat::from_euler(EulerRot::XYZ, 0.3, -0.5, 0.9);
    let axes = [q * DVec3::X, q * DVec3::Y, q * DVec3::Z];
    Frame {
        origin: DVec3::new(0.25, -1.75, 3.125) - (axes[0] + axes[1] + axes[2]) * 1.6,
        axes,
        size: DVec3::new(3.2, 2.9, 3.7),
    }
}

#[test]
fn round_trip_is_bit_exact_for_every_basis_and_a_rotated_frame() {
    let mesh = sphere();
    let mut cases = 0;
    for (seed, (name, o)) in all_lattice_options(7).into_iter().enumerate() {
        // Fitted, axis-aligned.
        let mut fitted = fit(&mesh, &o);
        deform(&mut fitted, seed as u64 + 1);
        // Same structure in a rotated frame.
        let degree = match o.basis {
            BasisKind::Bernstein => o.dims.map(|n| n - 1),
            BasisKind::BSpline(_) => o.degree,
        };
        let mut rotated = Lattice::new(rotated_frame(), o.dims, o.basis, degree).unwrap();
        deform(&mut rotated, seed as u64 + 101);
        for (frame_name, lattice) in [("fitted", fitted), ("rotated", rotated)] {
            let label = format!("{name} {frame_name}");
            let text = to_json(&lattice);
            let back = from_json(&text).unwrap_or_else(|e| panic!("{label}: {e}\n{text}"));
            assert_bit_identical(&lattice, &back, &label);
            // Writing again gives the same text (a fixed point).
            assert_eq!(to_json(&back), text, "{label}");
            // The file is plain JSON with the documented keys.
            let v: Value = serde_json::from_str(&text).unwrap();
            let keys: Vec<&str> = v.as_object().unwrap().keys().map(|k| k.as_str()).collect();
            for k in ["basis", "degree", "dims", "frame", "points"] {
                assert!(keys.contains(&k), "{label}: key {k} missing in {keys:?}");
            }
            assert_eq!(
                v["points"].as_array().unwrap().len(),
                lattice.node_count(),
                "{label}"
            );
            cases += 1;
        }
    }
    assert_eq!(cases, 2 * 12);

    // Non-uniform mixed degrees and dims in a rotated frame, uniform knots too.
    for knots in [KnotKind::Uniform, KnotKind::Clamped] {
        let mut l = Lattice::new(
            rotated_frame(),
            [2, 9, 6],
            BasisKind::BSpline(knots),
            [1, 4, 5],
        )
        .unwrap();
        deform(&mut l, 7);
        let back = from_json(&to_json(&l)).unwrap();
        assert_bit_identical(&l, &back, &format!("mixed {knots:?}"));
    }
    // A lattice at rest stays at rest.
    let rest = fit(&mesh, &LatticeOptions::default());
    let back = from_json(&to_json(&rest)).unwrap();
    assert!(back.is_at_rest());
    assert_bit_identical(&rest, &back, "rest");
}

#[test]
fn knots_default_to_uniform_and_are_ignored_for_bernstein() {
    let l = Lattice::new(
        Frame::axis_aligned(DVec3::ZERO, DVec3::ONE),
        [4, 4, 4],
        BasisKind::BSpline(KnotKind::Uniform),
        [3, 3, 3],
    )
    .unwrap();
    let mut v: Value = serde_json::from_str(&to_json(&l)).unwrap();
    v.as_object_mut().unwrap().remove("knots");
    assert_eq!(from_json(&v.to_string()).unwrap(), l);
    v["knots"] = json!("clamped");
    assert_eq!(
        from_json(&v.to_string()).unwrap().kind(),
        BasisKind::BSpline(KnotKind::Clamped)
    );
    v["knots"] = json!("open");
    assert!(matches!(
        from_json(&v.to_string()),
        Err(Error::Parse { .. })
    ));
}

// ---------------------------------------------------------------------------------------------
// Errors.

/// A valid 4×4×4 uniform cubic file, as a JSON value to break.
fn valid() -> Value {
    let mut l = Lattice::new(
        Frame::axis_aligned(DVec3::new(-1.0, -2.0, -3.0), DVec3::new(1.0, 2.0, 3.0)),
        [4, 4, 4],
        BasisKind::BSpline(KnotKind::Uniform),
        [3, 3, 3],
    )
    .unwrap();
    presets::twist(&mut l, Axis::W, 30.0);
    serde_json::from_str(&to_json(&l)).unwrap()
}

fn with(f: impl FnOnce(&mut Value)) -> String {
    let mut v = valid();
    f(&mut v);
    v.to_string()
}

#[track_caller]
fn expect_parse(text: &str, needle: &str) {
    match from_json(text) {
        Err(Error::Parse { format, message }) => {
            assert_eq!(format, "lattice JSON");
            assert!(
                message.contains(needle),
                "message {message:?} should contain {needle:?}"
            );
        }
        other => panic!("expected a parse error naming {needle:?}, got {other:?}"),
    }
}

#[track_caller]
fn expect_field(text: &str, field: &str, needle: &str) {
    match from_json(text) {
        Err(Error::Lattice { field: f, message }) => {
            assert_eq!(f, field, "message: {message}");
            assert!(
                message.contains(needle),
                "message {message:?} should contain {needle:?}"
            );
            // The Display form names the field too.
            let e = from_json(text).unwrap_err().to_string();
            assert!(e.contains(&format!("`{field}`")), "{e}");
        }
        other => panic!("expected a lattice error on field {field:?}, got {other:?}"),
    }
}

#[test]
fn the_valid_base_file_loads() {
    let l = from_json(&valid().to_string()).unwrap();
    assert_eq!(l.dims(), [4, 4, 4]);
}

#[test]
fn unknown_and_missing_fields_are_parse_errors_naming_them() {
    expect_parse(&with(|v| v["colour"] = json!(1)), "colour");
    expect_parse(&with(|v| v["frame"]["scale"] = json!(2.0)), "scale");
    expect_parse(
        &with(|v| {
            v.as_object_mut().unwrap().remove("dims");
        }),
        "dims",
    );
    expect_parse(
        &with(|v| {
            v.as_object_mut().unwrap().remove("points");
        }),
        "points",
    );
    expect_parse(
        &with(|v| {
            v["frame"].as_object_mut().unwrap().remove("size");
        }),
        "size",
    );
    expect_parse(&with(|v| v["basis"] = json!("nurbs")), "nurbs");
    expect_parse(&with(|v| v["dims"] = json!([4, 4])), "");
    expect_parse(&with(|v| v["dims"] = json!([-4, 4, 4])), "");
    expect_parse(&with(|v| v["degree"] = json!(3)), "");
}

#[test]
fn structural_errors_name_the_field() {
    expect_field(&with(|v| v["dims"] = json!([65, 4, 4])), "dims[0]", "65");
    expect_field(&with(|v| v["dims"] = json!([4, 1, 4])), "dims[1]", "1");
    expect_field(&with(|v| v["dims"] = json!([4, 4, 0])), "dims[2]", "0");
    expect_field(&with(|v| v["degree"] = json!([3, 7, 3])), "degree[1]", "7");
    expect_field(&with(|v| v["degree"] = json!([3, 3, 0])), "degree[2]", "0");
    // Too few points for the degree.
    expect_field(
        &with(|v| {
            v["dims"] = json!([4, 4, 3]);
            let pts = v["points"].as_array_mut().unwrap();
            pts.truncate(48);
        }),
        "dims[2]",
        "degree 3",
    );
    // Bernstein: degree must be dims - 1.
    expect_field(
        &with(|v| {
            v["basis"] = json!("bernstein");
            v["dims"] = json!([5, 4, 4]);
        }),
        "degree[0]",
        "points - 1 = 4",
    );
    expect_field(
        &with(|v| {
            v["basis"] = json!("bernstein");
            v["degree"] = json!([3, 2, 3]);
        }),
        "degree[1]",
        "got 2",
    );
    // ... and loads when it is.
    let ok = with(|v| {
        v["basis"] = json!("bernstein");
        v.as_object_mut().unwrap().remove("knots");
    });
    // Degree [3,3,3] = dims - 1 for 4×4×4.
    assert_eq!(from_json(&ok).unwrap().kind(), BasisKind::Bernstein);
}

#[test]
fn point_errors_name_the_field() {
    expect_field(
        &with(|v| {
            v["points"].as_array_mut().unwrap().pop();
        }),
        "points",
        "expected 64 points",
    );
    expect_field(
        &with(|v| {
            let p = v["points"][0].clone();
            v["points"].as_array_mut().unwrap().push(p);
        }),
        "points",
        "got 65",
    );
    // null and strings are not numbers; a point needs exactly three.
    expect_parse(&with(|v| v["points"][5][1] = Value::Null), "null");
    expect_parse(&with(|v| v["points"][5][2] = json!("NaN")), "");
    expect_parse(&with(|v| v["points"][5][2] = json!("1.0")), "");
    expect_parse(&with(|v| v["points"][5] = json!([1.0, 2.0])), "");
    expect_parse(&with(|v| v["points"][5] = json!([1.0, 2.0, 3.0, 4.0])), "");
    // Bare NaN / Infinity tokens and out-of-range numbers are not JSON numbers.
    let text = valid().to_string();
    let first = text.find("\"points\":[[").unwrap() + "\"points\":[[".len();
    for bad in ["NaN", "Infinity", "-Infinity", "1e400", "nan"] {
        let comma = first + text[first..].find(',').unwrap();
        let t = format!("{}{bad}{}", &text[..first], &text[comma..]);
        assert!(
            matches!(from_json(&t), Err(Error::Parse { .. })),
            "{bad}: {:?}",
            from_json(&t)
        );
    }
}

#[test]
fn frame_errors_name_the_field() {
    expect_field(
        &with(|v| v["frame"]["axes"][1] = json!([0.0, 2.0, 0.0])),
        "frame.axes[1]",
        "unit length",
    );
    expect_field(
        &with(|v| v["frame"]["axes"][0] = json!([0.0, 0.0, 0.0])),
        "frame.axes[0]",
        "unit length",
    );
    let s = 0.5f64.sqrt();
    expect_field(
        &with(|v| v["frame"]["axes"][1] = json!([s, s, 0.0])),
        "frame.axes",
        "not orthogonal",
    );
    expect_field(
        &with(|v| v["frame"]["size"][2] = json!(0.0)),
        "frame.size[2]",
        "positive",
    );
    expect_field(
        &with(|v| v["frame"]["size"][2] = json!(-1.5)),
        "frame.size[2]",
        "-1.5",
    );
    expect_field(
        &with(|v| v["frame"]["size"][0] = json!(-0.0)),
        "frame.size[0]",
        "positive",
    );
    // Axes within the 1e-9 orthonormality tolerance load; just outside do not.
    let l = from_json(&with(|v| {
        v["frame"]["axes"][1] = json!([0.0, 1.0 + 5e-10, 0.0])
    }));
    assert!(l.is_ok(), "{l:?}");
    expect_field(
        &with(|v| v["frame"]["axes"][1] = json!([0.0, 1.0 + 1e-8, 0.0])),
        "frame.axes[1]",
        "unit length",
    );
    // A left-handed (mirrored) frame is orthonormal and loads.
    let l = from_json(&with(|v| v["frame"]["axes"][2] = json!([0.0, 0.0, -1.0])));
    assert!(l.is_ok(), "{l:?}");
}

#[test]
fn size_limit_truncation_and_garbage_are_errors() {
    // 70 MB of valid-looking JSON (whitespace padding) is refused before parsing.
    let base = valid().to_string();
    let mut big = String::with_capacity(70_000_000);
    big.push_str(&base[..base.len() - 1]);
    big.push_str(&" ".repeat(70_000_000 - base.len()));
    big.push('}');
    assert!(big.len() > MAX_LATTICE_JSON_BYTES);
    match from_json(&big) {
        Err(Error::Parse { message, .. }) => {
            assert!(message.contains("limit"), "{message}");
            assert!(
                message.contains(&MAX_LATTICE_JSON_BYTES.to_string()),
                "{message}"
            );
        }
        other => panic!("{other:?}"),
    }
    // Just under the limit is parsed normally.
    let mut fits = String::with_capacity(MAX_LATTICE_JSON_BYTES);
    fits.push_str(&base[..base.len() - 1]);
    fits.push_str(&" ".repeat(MAX_LATTICE_JSON_BYTES - base.len()));
    fits.push('}');
    assert_eq!(fits.len(), MAX_LATTICE_JSON_BYTES);
    assert!(from_json(&fits).is_ok());

    expect_parse("", "");
    expect_parse("   \n", "");
    expect_parse("null", "");
    expect_parse("[]", "");
    expect_parse("{}", "");
    expect_parse(&base[..base.len() / 2], "");
    expect_parse(&base[..base.len() - 1], "");
    expect_parse(&format!("{base} x"), "trailing");
    expect_parse(&format!("{}{}", "[".repeat(10_000), "]".repeat(10_000)), "");
    expect_parse(&"{\"a\":".repeat(10_000), "");
}

#[test]
fn random_byte_mutations_never_panic() {
    let base = valid().to_string().into_bytes();
    let mut rng = Lcg(0x5eed);
    let (mut ok, mut err) = (0, 0);
    for round in 0..400 {
        let mut b = base.clone();
        let edits = 1 + rng.below(4);
        for _ in 0..edits {
            let i = rng.below(b.len());
            match rng.below(5) {
                0 => b[i] = rng.below(256) as u8,
                1 => b[i] = b"0123456789-+.eE,[]{}\":nul "[rng.below(26)],
                2 => {
                    b.remove(i);
                }
                3 => b.insert(i, b"9e,]}\"-0."[rng.below(9)]),
                _ => b.truncate(i),
            }
            if b.is_empty() {
                break;
            }
        }
        let text = String::from_utf8_lossy(&b).into_owned();
        let r = std::panic::catch_unwind(|| from_json(&text));
        match r {
            Ok(Ok(_)) => ok += 1,
            Ok(Err(e)) => {
                // Every error has a code and a message.
                assert!(!e.to_string().is_empty());
                err += 1;
            }
            Err(_) => panic!("from_json panicked on mutation {round}: {text:?}"),
        }
    }
    assert!(err > 100, "{ok} ok, {err} errors");
    println!("mutations: {ok} loaded, {err} refused");
}

// ---------------------------------------------------------------------------------------------
// Bugs found by these tests, fixed in src/; kept as named regression tests.

/// A left-handed lattice frame (orthonormal, so `from_json` and `Frame::check` accept it):
/// the deformer measures volumes in the mirrored frame-local coordinates, so every volume in the
/// report has the wrong sign and `reference_volume` (a world volume) is targeted with the wrong
/// sign: asking for 1.2× the volume turns the mesh inside out (world signed volume -1.2×) while
/// the report claims a relative error of 0.
#[test]
fn left_handed_frame_keeps_world_volumes() {
    let mesh = sphere();
    let text = with(|v| {
        v["frame"]["origin"] = json!([-1.5, -1.5, 1.5]);
        v["frame"]["axes"][2] = json!([0.0, 0.0, -1.0]);
        v["frame"]["size"] = json!([3.0, 3.0, 3.0]);
        v["basis"] = json!("bspline");
        v["knots"] = json!("clamped");
    });
    let mut lattice = from_json(&text).unwrap();
    lattice.reset();
    presets::squash(&mut lattice, Axis::W, 0.7);
    let world = mesh.signed_volume();
    assert!(world > 0.0);
    let mut d = Deformer::new(&mesh, &lattice).unwrap();
    let s = d
        .solve(&lattice, &isovol::corrector::Correction::default())
        .unwrap();
    let measured = isovol::mesh::signed_volume(&s.positions, &mesh.triangles, DVec3::ZERO);
    assert!((measured - world).abs() <= 1e-12 * world);
    // The reported volumes are world volumes.
    assert!(
        (s.report.rest_volume - world).abs() <= 1e-12 * world,
        "rest_volume {} but the mesh's volume is {world}",
        s.report.rest_volume
    );
    assert!(s.report.plain_volume > 0.0, "{}", s.report.plain_volume);
    // A reference volume is a world volume.
    let mut c = isovol::corrector::Correction::default();
    c.reference_volume = Some(1.2 * world);
    let s = d.solve(&lattice, &c).unwrap();
    let measured = isovol::mesh::signed_volume(&s.positions, &mesh.triangles, DVec3::ZERO);
    assert!(
        (measured - 1.2 * world).abs() <= 1e-12 * world,
        "asked for {}, got world volume {measured} (report: relative error {:e})",
        1.2 * world,
        s.report.relative_error
    );
}

/// A frame whose box overflows `f64` (finite origin and size, but `origin + size` is infinite)
/// passes `Frame::check`, so such a file loads with infinite rest points. A solve on it then
/// fails with the misleading "`reference_volume` must be finite, got NaN"; and a fresh
/// `Lattice::new` in that frame (points = rest points) is written by `to_json` with `null`
/// coordinates, which `from_json` refuses.
#[test]
fn frame_whose_box_overflows_is_refused() {
    let text = with(|v| {
        v["frame"]["origin"] = json!([1.6e308, 0.0, 0.0]);
        v["frame"]["size"] = json!([1.7e308, 1.0, 1.0]);
    });
    match from_json(&text) {
        Err(Error::Lattice { field, .. }) => assert!(field.starts_with("frame"), "{field}"),
        Ok(l) => panic!(
            "accepted; rest points finite: {}",
            l.rest_points().iter().all(|p| p.is_finite())
        ),
        Err(e) => panic!("{e}"),
    }
}
