//! Lattice files (`.lattice.json`) through the `isovol` command line: `deform --save-lattice` /
//! `--lattice` round trips, and a rotated lattice file deforming like the library.

use std::process::Command;

use crate::common::*;
use glam::{DQuat, EulerRot};
use isovol::corrector::Deformer;
use isovol::ffd::json::{from_json, to_json};
use isovol::ffd::{Frame, Lattice, presets};
use isovol::mesh::TriMesh;
use isovol::mesh::io::{read_mesh, write_mesh};
use isovol::mesh::primitives::icosphere;
use isovol::spline::{BasisKind, KnotKind};
use isovol::{Axis, DVec3};

/// The sphere of tests/lattice_json.rs.
fn sphere() -> TriMesh {
    icosphere(8, 1.0, DVec3::new(0.3, -0.2, 0.1))
}

/// The rotated frame of tests/lattice_json.rs (its box misses `sphere()`).
fn rotated_frame() -> Frame {
    let q = DQuat::from_euler(EulerRot::XYZ, 0.3, -0.5, 0.9);
    let axes = [q * DVec3::X, q * DVec3::Y, q * DVec3::Z];
    Frame {
        origin: DVec3::new(0.25, -1.75, 3.125) - (axes[0] + axes[1] + axes[2]) * 1.6,
        axes,
        size: DVec3::new(3.2, 2.9, 3.7),
    }
}

fn isovol(args: &[&std::ffi::OsStr]) -> std::process::Output {
    let out = Command::new(env!("CARGO_BIN_EXE_isovol"))
        .args(args)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    out
}

#[test]
fn cli_saved_lattice_loads_back_and_reproduces_the_output() {
    let dir = TempDir::new("lattice-json");
    let mesh = sphere();
    let input = dir.path("in.off");
    write_mesh(&mesh, &input).unwrap();
    for (basis_args, label) in [
        (vec!["--dims", "7"], "uniform cubic"),
        (
            vec!["--dims", "6,8,7", "--degree", "2", "--knots", "clamped"],
            "clamped quadratic",
        ),
        (vec!["--basis", "bernstein", "--dims", "5"], "bernstein"),
    ] {
        for preserve in ["none", "xyz"] {
            let out1 = dir.path("out1.ply");
            let out2 = dir.path("out2.ply");
            let saved = dir.path("saved.lattice.json");
            let mut args: Vec<&std::ffi::OsStr> = vec![
                "deform".as_ref(),
                input.as_os_str(),
                "-o".as_ref(),
                out1.as_os_str(),
                "--twist".as_ref(),
                "80".as_ref(),
                "--squash".as_ref(),
                "0.7".as_ref(),
                "--bend".as_ref(),
                "30".as_ref(),
                "--preserve".as_ref(),
                preserve.as_ref(),
                "--save-lattice".as_ref(),
                saved.as_os_str(),
            ];
            args.extend(basis_args.iter().map(|s| s.as_ref() as &std::ffi::OsStr));
            let r = isovol(&args);
            assert!(r.status.success(), "{label} {preserve}: {r:?}");
            let text = std::fs::read_to_string(&saved).unwrap();
            let lattice = from_json(&text).unwrap_or_else(|e| panic!("{label}: {e}"));
            // The library deforms the mesh with it exactly as the CLI did.
            let first = read_mesh(&out1).unwrap();
            let mut d = Deformer::new(&mesh, &lattice).unwrap();
            let lib = d.deform(&lattice).unwrap();
            let diag = diagonal(&mesh);
            let worst = max_distance(&lib, &first.positions);
            assert!(worst <= 1e-12 * diag, "{label} {preserve}: {worst:e}");
            if preserve == "none" {
                assert_eq!(lib, first.positions, "{label}: plain FFD must be bit-exact");
            }

            // And `--lattice` with no presets and no correction gives the same mesh.
            let r = isovol(&[
                "deform".as_ref(),
                input.as_os_str(),
                "-o".as_ref(),
                out2.as_os_str(),
                "--lattice".as_ref(),
                saved.as_os_str(),
                "--preserve".as_ref(),
                "none".as_ref(),
            ]);
            assert!(r.status.success(), "{label}: {r:?}");
            let second = read_mesh(&out2).unwrap();
            assert_eq!(second.positions, lib, "{label} {preserve}");
            if preserve == "xyz" {
                let v0 = mesh.signed_volume();
                let v = second.signed_volume();
                assert!((v - v0).abs() <= 1e-12 * v0, "{label}: {v} vs {v0}");
            }
        }
    }
}

#[test]
fn cli_deforms_with_a_rotated_lattice_file_like_the_library() {
    let dir = TempDir::new("lattice-rotated");
    let mesh = sphere();
    let input = dir.path("in.ply");
    write_mesh(&mesh, &input).unwrap();
    for (kind, degree, dims) in [
        (BasisKind::BSpline(KnotKind::Clamped), [3, 2, 4], [6, 5, 7]),
        (BasisKind::BSpline(KnotKind::Uniform), [3, 3, 3], [8, 8, 8]),
        (BasisKind::Bernstein, [4, 3, 5], [5, 4, 6]),
    ] {
        let lattice = Lattice::new(enclosing_rotated_frame(), dims, kind, degree).unwrap();
        let file = dir.path("rot.lattice.json");
        std::fs::write(&file, to_json(&lattice)).unwrap();
        let out = dir.path("out.ply");
        let r = isovol(&[
            "deform".as_ref(),
            input.as_os_str(),
            "-o".as_ref(),
            out.as_os_str(),
            "--lattice".as_ref(),
            file.as_os_str(),
            "--twist".as_ref(),
            "60".as_ref(),
            "--squash".as_ref(),
            "0.7".as_ref(),
            "--axis".as_ref(),
            "y".as_ref(),
        ]);
        assert!(r.status.success(), "{kind:?}: {r:?}");
        // The same steps in the library give the same mesh, bit for bit.
        let mut expected = from_json(&std::fs::read_to_string(&file).unwrap()).unwrap();
        presets::squash(&mut expected, Axis::V, 0.7);
        presets::twist(&mut expected, Axis::V, 60.0);
        let mut d = Deformer::new(&mesh, &expected).unwrap();
        let s = d
            .solve(&expected, &isovol::corrector::Correction::default())
            .unwrap();
        let got = read_mesh(&out).unwrap();
        assert_eq!(got.positions, s.positions, "{kind:?}");
        let v0 = mesh.signed_volume();
        assert!((got.signed_volume() - v0).abs() <= 1e-12 * v0, "{kind:?}");
        assert!(
            s.report.plain_volume < 0.9 * v0,
            "{kind:?}: the squash acted"
        );
        assert_eq!(s.report.inside_vertices, mesh.vertex_count());
    }
    // A lattice file whose box misses the mesh: nothing can change the volume, a typed error.
    let far = Lattice::new(
        rotated_frame(),
        [4, 4, 4],
        BasisKind::BSpline(KnotKind::Uniform),
        [3, 3, 3],
    )
    .unwrap();
    let file = dir.path("far.lattice.json");
    std::fs::write(&file, to_json(&far)).unwrap();
    let out = dir.path("far.ply");
    let r = isovol(&[
        "deform".as_ref(),
        input.as_os_str(),
        "-o".as_ref(),
        out.as_os_str(),
        "--lattice".as_ref(),
        file.as_os_str(),
        "--twist".as_ref(),
        "60".as_ref(),
    ]);
    assert_eq!(r.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert!(
        stderr.starts_with("error [degenerate]: ") && stderr.contains("alpha"),
        "{stderr}"
    );
}

/// A rotated box around `sphere()`.
fn enclosing_rotated_frame() -> Frame {
    let q = DQuat::from_euler(EulerRot::XYZ, 0.3, -0.5, 0.9);
    let axes = [q * DVec3::X, q * DVec3::Y, q * DVec3::Z];
    Frame {
        origin: DVec3::new(0.3, -0.2, 0.1) - (axes[0] + axes[1] + axes[2]) * 1.6,
        axes,
        size: DVec3::splat(3.2),
    }
}
