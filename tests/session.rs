//! The editing session on the CPU: options (typed, named errors), what survives a lattice change,
//! weights, frames. Every volume and residual is measured here from the output positions. The
//! GPU backend's fallbacks are in `tests/gpu.rs`.

use isovol::corrector::PointConstraint;
use isovol::ffd::presets::Preset;
use isovol::ffd::{Lattice, json};
use isovol::mesh::primitives::{icosphere, torus};
use isovol::mesh::{TriMesh, signed_volume};
use isovol::session::{Backend, BackendChoice, Falloff, Session, SessionOptions};
use isovol::spline::{BasisFamily, BasisKind, KnotKind};
use isovol::{Axis, DVec3, Error};

fn volume(mesh: &TriMesh, positions: &[DVec3]) -> f64 {
    signed_volume(positions, &mesh.triangles, DVec3::ZERO)
}

fn sphere_session(options: &str) -> Session {
    let mesh = icosphere(6, 1.0, DVec3::new(0.2, -0.1, 0.3));
    Session::new(mesh, &SessionOptions::from_json(options).unwrap()).unwrap()
}

fn update(s: &mut Session) -> Result<(), Error> {
    pollster::block_on(s.update()).map(|_| ())
}

fn arg_name(e: Error) -> String {
    match e {
        Error::InvalidArgument { name, .. } => name,
        other => panic!("expected invalid_argument, got {other:?}"),
    }
}

fn drag_residual(s: &Session, drag: &PointConstraint) -> f64 {
    drag.source
        .position(s.mesh(), s.positions())
        .unwrap()
        .distance(drag.target)
}

#[test]
fn options_parse_per_axis_numbers_names_and_defaults() {
    let o = SessionOptions::from_json(
        r#"{"dims": 6, "basis": "bspline", "degree": [3, 2, 1], "knots": "clamped",
            "margin": 0.1, "preserve": "zx", "backend": "cpu"}"#,
    )
    .unwrap();
    assert_eq!(o.dims, Some([6; 3]));
    assert_eq!(o.degree, Some([3, 2, 1]));
    assert_eq!(o.basis, Some(BasisFamily::Bspline));
    assert_eq!(o.knots, Some(KnotKind::Clamped));
    assert_eq!(o.backend, Some(BackendChoice::Cpu));
    let l = o.lattice_options().unwrap();
    assert_eq!(l.basis, BasisKind::BSpline(KnotKind::Clamped));
    assert_eq!((l.dims, l.margin), ([6; 3], 0.1));
    assert_eq!(
        SessionOptions::from_json("").unwrap(),
        SessionOptions::default()
    );
    assert_eq!(
        SessionOptions::from_json(r#"{"dims": null}"#).unwrap(),
        SessionOptions::default()
    );
}

#[test]
fn option_errors_name_the_field() {
    let name = |text: &str| arg_name(SessionOptions::from_json(text).unwrap_err());
    assert_eq!(name(r#"{"dimz": 4}"#), "options.dimz");
    assert_eq!(name(r#"{"dims": "big"}"#), "options.dims");
    assert_eq!(name(r#"{"dims": [4, 4]}"#), "options.dims");
    assert_eq!(name(r#"{"degree": -1}"#), "options.degree");
    assert_eq!(name(r#"{"basis": "nurbs"}"#), "options.basis");
    assert_eq!(name(r#"{"knots": 3}"#), "options.knots");
    assert_eq!(name(r#"{"backend": "cuda"}"#), "options.backend");
    assert_eq!(name(r#"{"preserve": 1}"#), "options.preserve");
    assert_eq!(name(r#""xyz""#), "options");
    assert_eq!(name("{"), "options");
    let margin = SessionOptions::from_json(r#"{"margin": -1}"#).unwrap();
    assert_eq!(
        arg_name(margin.lattice_options().unwrap_err()),
        "options.margin"
    );
    let mesh = icosphere(2, 1.0, DVec3::ZERO);
    let o = SessionOptions::from_json(r#"{"preserve": "xq"}"#).unwrap();
    assert!(matches!(
        Session::new(mesh.clone(), &o),
        Err(Error::InvalidArgument { name, .. }) if name.contains("preserve")
    ));
    let o = SessionOptions::from_json(r#"{"dims": 1}"#).unwrap();
    assert!(matches!(Session::new(mesh, &o), Err(Error::Lattice { .. })));
}

#[test]
fn volume_is_kept_by_default_on_closed_meshes_and_off_on_open_ones() {
    let s = sphere_session("");
    assert_eq!(s.preserve(), &Axis::ALL);
    assert_eq!(s.backend(), Backend::Cpu);
    let mut open = icosphere(2, 1.0, DVec3::ZERO);
    open.triangles.pop();
    let s = Session::new(open.clone(), &SessionOptions::default()).unwrap();
    assert!(s.preserve().is_empty());
    let o = SessionOptions::from_json(r#"{"preserve": "xyz"}"#).unwrap();
    assert!(matches!(
        Session::new(open, &o),
        Err(Error::NotClosed { .. })
    ));
    let mut s = s;
    assert!(matches!(s.set_preserve("z"), Err(Error::NotClosed { .. })));
    s.set_preserve("none").unwrap();
}

#[test]
fn a_cpu_frame_keeps_the_rest_volume_and_meets_drags_measured_from_its_positions() {
    let mut s = sphere_session(r#"{"dims": 6}"#);
    let rest = volume(s.mesh(), &s.mesh().positions);
    s.apply_preset(Preset::Twist, Axis::W, 70.0).unwrap();
    s.apply_preset(Preset::Squash, Axis::V, 0.7).unwrap();
    let top = DVec3::new(0.2, 0.9, 0.3);
    s.drag(top, top + DVec3::new(0.1, 0.2, 0.0)).unwrap();
    update(&mut s).unwrap();
    let measured = volume(s.mesh(), s.positions());
    assert!(
        ((measured - rest) / rest).abs() < 1e-12,
        "{measured} vs {rest}"
    );
    assert!(drag_residual(&s, &s.drags()[0]) < 1e-9);
    let r = s.report().unwrap();
    assert_eq!(r.backend, Backend::Cpu);
    assert!(((r.corrected - measured) / rest).abs() < 1e-12);
    assert!(r.frame_ms > 0.0);
    let stages = r.stages.unwrap();
    assert!(stages.total_ms() > 0.0 && stages.total_ms() <= r.frame_ms);
    // The report's JSON is camelCase, stages as [name, ms] pairs.
    let j: serde_json::Value = serde_json::to_value(r).unwrap();
    for key in [
        "backend",
        "reference",
        "rest",
        "plainFfd",
        "corrected",
        "relativeError",
    ] {
        assert!(j.get(key).is_some(), "{key} in {j}");
    }
    assert_eq!(j["backend"], "cpu");
    assert_eq!(j["stageMs"][0][0], "ffd");
}

#[test]
fn a_reference_volume_and_an_axis_subset_hold_on_the_output() {
    let mut s = sphere_session(r#"{"dims": 5, "preserve": "y"}"#);
    let rest = volume(s.mesh(), &s.mesh().positions);
    s.set_reference_volume(Some(1.1 * rest)).unwrap();
    s.apply_preset(Preset::Taper, Axis::V, 0.6).unwrap();
    update(&mut s).unwrap();
    let measured = volume(s.mesh(), s.positions());
    assert!((measured / (1.1 * rest) - 1.0).abs() < 1e-12);
    assert!(matches!(
        s.set_reference_volume(Some(f64::NAN)),
        Err(Error::InvalidArgument { name, .. }) if name == "referenceVolume"
    ));
    assert_eq!(s.reference_volume(), Some(1.1 * rest));
}

#[test]
fn drags_and_pins_survive_every_lattice_change_and_the_fixed_mask_only_a_same_structure_one() {
    let mut s = sphere_session(r#"{"dims": 4}"#);
    let n = s.lattice().node_count();
    s.drag(DVec3::new(0.2, 0.9, 0.3), DVec3::new(0.3, 1.0, 0.3))
        .unwrap();
    s.pin(DVec3::new(0.2, -1.1, 0.3)).unwrap();
    let mut mask = vec![false; n];
    mask[0] = true;
    s.set_weights(None, Some(mask.clone())).unwrap();

    // Same structure, other points: everything stays.
    let mut moved = s.lattice().clone();
    moved.points_mut()[5] += DVec3::X * 0.1;
    s.load_lattice_json(&json::to_json(&moved)).unwrap();
    assert_eq!(s.drags().len(), 2);
    assert_eq!(s.fixed_nodes(), Some(&mask[..]));
    assert_eq!(s.lattice().points(), moved.points());

    // Other dims: the mesh is re-embedded, drags stay, the mask (old nodes) goes.
    s.configure(&SessionOptions::from_json(r#"{"dims": [5, 6, 4]}"#).unwrap())
        .unwrap();
    assert_eq!(s.lattice().dims(), [5, 6, 4]);
    assert_eq!(s.drags().len(), 2);
    assert_eq!(s.fixed_nodes(), None);
    update(&mut s).unwrap();
    for d in s.drags() {
        assert!(drag_residual(&s, d) < 1e-9);
    }

    // configure takes lattice options only; a failed change leaves everything as it was.
    let bad = SessionOptions::from_json(r#"{"preserve": "x"}"#).unwrap();
    assert_eq!(arg_name(s.configure(&bad).unwrap_err()), "options.preserve");
    let too_big = SessionOptions::from_json(r#"{"dims": 100}"#).unwrap();
    assert!(matches!(s.configure(&too_big), Err(Error::Lattice { .. })));
    assert!(s.load_lattice_json("not json").is_err());
    assert_eq!(s.lattice().dims(), [5, 6, 4]);

    // reset puts the points back and clears drags and pins.
    s.apply_preset(Preset::Bend, Axis::U, 30.0).unwrap();
    s.reset_lattice();
    assert!(s.lattice().is_at_rest());
    assert!(s.drags().is_empty());
}

#[test]
fn lattice_json_is_the_users_lattice_and_the_corrected_one_is_separate() {
    let mut s = sphere_session(r#"{"dims": 5}"#);
    s.apply_preset(Preset::Squash, Axis::W, 0.6).unwrap();
    update(&mut s).unwrap();
    let saved: Lattice = json::from_json(&s.lattice_json()).unwrap();
    assert_eq!(saved.points(), s.lattice().points());
    assert_ne!(s.corrected_lattice().points(), s.lattice().points());
    // Loading the saved lattice into a fresh session reproduces the frame bit for bit.
    let mut t = sphere_session(r#"{"dims": 5}"#);
    t.load_lattice_json(&s.lattice_json()).unwrap();
    update(&mut t).unwrap();
    assert_eq!(t.positions(), s.positions());
}

#[test]
fn weights_are_set_together_or_not_at_all() {
    let mut s = sphere_session(r#"{"dims": 4}"#);
    let falloff = Falloff {
        center: DVec3::new(0.2, 1.0, 0.3),
        radius: 0.5,
    };
    s.set_weights(Some(falloff), None).unwrap();
    let short = vec![true; 3];
    assert!(s.set_weights(None, Some(short)).is_err());
    assert_eq!(s.falloff(), Some(falloff));
    let zero = Falloff {
        radius: 0.0,
        ..falloff
    };
    assert!(s.set_weights(Some(zero), None).is_err());
    assert_eq!(s.falloff(), Some(falloff));
    // A falloff keeps the correction local: far nodes move less than near ones.
    s.apply_preset(Preset::Squash, Axis::V, 0.7).unwrap();
    update(&mut s).unwrap();
    let l = s.lattice();
    let offset = |n: usize| s.corrected_lattice().points()[n].distance(l.points()[n]);
    let near = l.index(1, 3, 1);
    let far = l.index(1, 0, 1);
    assert!(
        offset(near) > 10.0 * offset(far),
        "{} vs {}",
        offset(near),
        offset(far)
    );
}

#[test]
fn a_frame_dropped_unfinished_gives_the_session_back() {
    let mut s = sphere_session(r#"{"dims": 4}"#);
    let frame = s.begin_frame().unwrap();
    assert!(s.in_flight());
    drop(frame);
    assert!(!s.in_flight(), "the dropped frame is no longer in flight");
    s.apply_preset(Preset::Squash, Axis::V, 0.7).unwrap();
    update(&mut s).unwrap();
    let m = s.mesh();
    let rest = volume(m, &m.positions);
    let now = volume(m, s.positions());
    assert!(((now - rest) / rest).abs() < 1e-12, "{rest} -> {now}");
}

#[test]
fn a_frame_of_another_session_is_refused_and_its_own_session_is_free_again() {
    let mut a = sphere_session(r#"{"dims": 4}"#);
    let mut b = sphere_session(r#"{"dims": 4}"#);
    let frame = pollster::block_on(a.begin_frame().unwrap().run());
    assert!(a.in_flight());
    let e = b.finish_frame(frame).unwrap_err();
    assert_eq!(arg_name(e), "frame");
    assert!(!a.in_flight() && !b.in_flight());
    assert!(b.report().is_none(), "nothing of a's frame was stored in b");
    update(&mut a).unwrap();
    update(&mut b).unwrap();
}

#[test]
fn a_frame_in_flight_refuses_a_new_structure_and_takes_point_edits_for_the_next_frame() {
    let mut s = sphere_session(r#"{"dims": 4}"#);
    let frame = s.begin_frame().unwrap();
    assert!(s.in_flight());
    let opts = SessionOptions::from_json(r#"{"dims": 5}"#).unwrap();
    assert!(matches!(s.configure(&opts), Err(Error::Busy { .. })));
    assert!(matches!(s.begin_frame(), Err(Error::Busy { .. })));
    assert_eq!(Error::Busy { call: "x".into() }.code(), "busy");
    s.apply_preset(Preset::Squash, Axis::V, 0.5).unwrap();
    let frame = pollster::block_on(frame.run());
    s.finish_frame(frame).unwrap();
    // The frame ran on the lattice it started with (at rest): the output is the rest mesh.
    let rest = s.mesh().positions.clone();
    let moved = s
        .positions()
        .iter()
        .zip(&rest)
        .map(|(a, b)| a.distance(*b))
        .fold(0.0, f64::max);
    assert!(moved < 1e-12, "{moved}");
    s.configure(&opts).unwrap();
}

#[test]
fn open_meshes_and_inside_out_ones_behave_as_the_corrector_does() {
    let mut t = torus(1.0, 0.3, 24, 12);
    for tri in &mut t.triangles {
        tri.swap(1, 2);
    }
    let mut s = Session::new(t, &SessionOptions::from_json(r#"{"dims": 5}"#).unwrap()).unwrap();
    let rest = volume(s.mesh(), &s.mesh().positions);
    assert!(rest < 0.0);
    s.apply_preset(Preset::Twist, Axis::W, 90.0).unwrap();
    update(&mut s).unwrap();
    assert!((volume(s.mesh(), s.positions()) / rest - 1.0).abs() < 1e-12);
    assert!(s.fold_determinants().iter().all(|d| d.is_finite()));
    assert_eq!(s.output_mesh().positions, s.positions());
}

#[test]
fn bad_drags_and_nodes_name_their_argument() {
    let mut s = sphere_session(r#"{"dims": 4}"#);
    assert_eq!(
        arg_name(
            s.drag(DVec3::ZERO, DVec3::new(0.0, f64::NAN, 0.0))
                .unwrap_err()
        ),
        "target"
    );
    assert_eq!(
        arg_name(s.set_drag_target(0, DVec3::ONE).unwrap_err()),
        "index"
    );
    assert_eq!(
        arg_name(s.move_nodes(&[64], DVec3::ONE).unwrap_err()),
        "nodes"
    );
    assert_eq!(
        arg_name(s.move_nodes(&[1], DVec3::NAN).unwrap_err()),
        "delta"
    );
    assert_eq!(
        arg_name(
            s.apply_preset(Preset::Twist, Axis::U, f64::INFINITY)
                .unwrap_err()
        ),
        "amount"
    );
    assert_eq!(arg_name(Preset::from_name("spin").unwrap_err()), "preset");
    assert!(matches!(
        s.set_lattice_points(&[DVec3::ZERO]),
        Err(Error::Lattice { .. })
    ));
}

#[test]
fn backend_webgpu_without_a_gpu_is_refused_at_the_first_frame() {
    let mut s = sphere_session(r#"{"backend": "webgpu"}"#);
    assert!(s.wants_gpu());
    assert!(matches!(update(&mut s), Err(Error::GpuUnavailable(_))));
    assert!(!s.in_flight());
}
