//! `isovol info` and `isovol deform` on hostile meshes: several shells, one inside out,
//! overlapping shells, and a lattice that folds.

use crate::common::*;
use isovol::DVec3;
use isovol::mesh::io::write_mesh;
use isovol::mesh::primitives::icosphere;

#[test]
fn cli_reports_shells_inside_out_and_folds() {
    let dir = TempDir::new("nasty");
    let exe = env!("CARGO_BIN_EXE_isovol");
    let run = |args: &[&str]| {
        let out = std::process::Command::new(exe).args(args).output().unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8(out.stdout).unwrap()
    };

    // Two intersecting spheres and an inside-out one.
    let a = icosphere(4, 1.0, DVec3::ZERO);
    let b = flipped(&icosphere(4, 1.0, DVec3::new(1.0, 0.0, 0.0)));
    let path = dir.path("two.obj");
    write_mesh(&join(&a, &b), &path).unwrap();
    let text = run(&["info", path.to_str().unwrap()]);
    assert!(text.contains("shells                2"), "{text}");
    assert!(text.contains("shell 0   "), "{text}");
    assert!(text.contains("1 shell(s) have negative volume"), "{text}");
    assert!(
        text.contains("shells 0&1 have overlapping bounds"),
        "{text}"
    );
    let json: serde_json::Value =
        serde_json::from_str(&run(&["info", path.to_str().unwrap(), "--json"])).unwrap();
    let volumes = json["shell_volumes"].as_array().unwrap();
    assert_eq!(volumes.len(), 2);
    assert!(volumes[0].as_f64().unwrap() > 4.0 && volumes[1].as_f64().unwrap() < -4.0);
    assert_eq!(json["overlapping_shells"], serde_json::json!([[0, 1]]));

    let inverted = dir.path("inv.off");
    write_mesh(&flipped(&a), &inverted).unwrap();
    let text = run(&["info", inverted.to_str().unwrap()]);
    assert!(
        text.contains("negative volume: the faces point inward"),
        "{text}"
    );

    // A bend of 300° folds the lattice somewhere: folded_vertices counts it.
    let out = dir.path("out.ply");
    let report = |extra: &[&str]| -> serde_json::Value {
        let mut args = vec![
            "deform",
            inverted.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        args.extend_from_slice(&["--report", "json"]);
        serde_json::from_str(&run(&args)).unwrap()
    };
    let plain = report(&["--squash", "0.8"]);
    assert_eq!(plain["folded_vertices"], 0);
    assert!(plain["corrected_volume"].as_f64().unwrap() < 0.0);
    assert!(plain["relative_error"].as_f64().unwrap() <= 1e-12);
    let folded = report(&["--squash=-0.5", "--preserve", "none"]);
    assert_eq!(
        folded["folded_vertices"].as_u64().unwrap(),
        a.vertex_count() as u64
    );
}
