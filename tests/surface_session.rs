//! The surface editing session (what the npm package's `Surface` wraps): its edits agree with
//! the one-call `measured_edit`, its JSON requests name their fields, a refused edit changes
//! nothing, and its control nets have the scale's points and edges.

use glam::DVec3;
use isovol::Error;
use isovol::surface::examples::{cube, sphere_cube};
use isovol::surface::{EditOptions, EditTarget, Scale, SurfaceSession, measured_edit};

#[test]
fn a_session_edit_moves_the_points_as_measured_edit_does_and_reports_the_same_volume() {
    let target = EditTarget::SurfacePoint {
        patch: 0,
        u: 0.7,
        v: 0.8,
    };
    let displacement = DVec3::new(0.2, 0.2, 0.9);
    for scale in [Scale::Fine, Scale::Level(1), Scale::EveryNthKnot(3)] {
        let mut reference = cube(15, 3).unwrap();
        let mut options = EditOptions::default();
        options.scale = scale.clone();
        let expected = measured_edit(&mut reference, target, displacement, &options).unwrap();
        let mut session = SurfaceSession::new(cube(15, 3).unwrap()).unwrap();
        let text = match &scale {
            Scale::Fine => "\"fine\"".to_string(),
            Scale::Level(e) => format!("{{\"level\": {e}}}"),
            _ => "{\"coarseKnots\": \"every:3\"}".to_string(),
        };
        let edit = session
            .edit_from_json(&format!(
                "{{\"target\": {{\"patch\": \"top\", \"u\": 0.7, \"v\": 0.8}}, \
                 \"displacement\": [0.2, 0.2, 0.9], \"scale\": {text}}}"
            ))
            .unwrap();
        let report = session.edit(&edit).unwrap();
        assert_eq!(session.surface().points(), reference.points(), "{scale:?}");
        assert!((report.volume_after - expected.volume_after).abs() <= 1e-15);
        assert!(
            report.relative_error <= 1e-12 && report.reach_error <= 1e-9,
            "{report:?}"
        );
        // The volume now is measured from the points, independently of the solver.
        let measured = session.surface().volume().unwrap();
        assert!((measured - report.volume_after).abs() <= 1e-14);
        if let Scale::Level(_) = scale {
            assert!(report.max_detail_change.unwrap() <= 1e-12);
        }
    }
}

#[test]
fn requests_name_the_field_they_get_wrong_and_a_refused_edit_changes_nothing() {
    let mut session = SurfaceSession::new(sphere_cube(10, 3).unwrap()).unwrap();
    let before = session.surface().points().to_vec();
    let bad = [
        (
            "{\"target\": {\"patch\": 9, \"u\": 0, \"v\": 0}, \"displacement\": [0, 0, 1]}",
            "edit.target.patch",
        ),
        ("{\"target\": {\"patch\": 0, \"u\": 0, \"v\": 0}}", "edit"),
        (
            "{\"target\": {\"patch\": 0, \"u\": 0, \"v\": 0}, \"displacement\": [0, 0, 1], \"scale\": \"big\"}",
            "scale",
        ),
        (
            "{\"target\": {\"patch\": 0, \"u\": 0, \"v\": 0}, \"displacement\": [0, 0, 1], \"scale\": {\"coarseKnots\": \"every:0\"}}",
            "scale.coarseKnots",
        ),
        (
            "{\"target\": {\"patch\": 0, \"u\": 0, \"v\": 0}, \"displacement\": [0, 0, 1], \"extent\": \"near\"}",
            "edit.extent",
        ),
        (
            "{\"target\": {\"controlPoint\": {\"patch\": 0, \"i\": 99, \"j\": 0}}, \"displacement\": [0, 0, 1]}",
            "controlPoint",
        ),
        (
            "{\"target\": {\"patch\": 0, \"u\": 0, \"v\": 0}, \"displacement\": [0, 0, 1], \"pins\": [{\"patch\": \"x\", \"u\": 0, \"v\": 0}]}",
            "edit.pins[0].patch",
        ),
        (
            "{\"target\": {\"patch\": 0, \"u\": 0, \"v\": 0}, \"displacement\": [0, 0, 1], \"speed\": 1}",
            "edit.speed",
        ),
    ];
    for (text, field) in bad {
        match session.edit_from_json(text) {
            Err(Error::InvalidArgument { name, .. }) => assert_eq!(name, field, "{text}"),
            other => panic!("{text}: {other:?}"),
        }
    }
    // Parsed, but refused by the solver (no free point can change the volume): unchanged.
    let edit = session
        .edit_from_json(
            "{\"target\": {\"controlPoint\": 5}, \"displacement\": [0, 0, 1], \"extent\": {\"rings\": 0}}",
        )
        .unwrap();
    assert!(matches!(session.edit(&edit), Err(Error::Degenerate { .. })));
    assert_eq!(session.surface().points(), &before[..]);
}

#[test]
fn control_nets_have_one_point_per_coarse_index_and_each_edge_once() {
    let mut session = SurfaceSession::new(cube(15, 3).unwrap()).unwrap();
    let fine = session.control_net(&Scale::Fine).unwrap();
    assert_eq!(fine.points.len(), 1178);
    assert!(fine.exact);
    // Six 15×15 nets: 6·2·14·15 edges, minus the 12 cube edges' 14 segments counted twice.
    assert_eq!(fine.edges.len(), 6 * 2 * 14 * 15 - 12 * 14);
    let level = session.control_net(&Scale::Level(0)).unwrap();
    assert!(level.exact && level.points.iter().all(|p| p.is_finite()));
    let two = session.control_net(&Scale::EveryNthKnot(2)).unwrap();
    assert!(!two.exact && two.points.len() < fine.points.len());
}
