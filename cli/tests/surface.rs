//! `isovol surface …` run as a process: writing the examples, edits (surface points, control
//! points, two-scale knots, pins by patch index or name), `info`, and one-line errors with a code.

use std::path::PathBuf;
use std::process::Command;

use crate::quadrature::quadrature_volume;
use isovol::surface::examples::cube;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_isovol"))
}

/// A file in this test binary's scratch folder.
fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("isovol-cli-surface-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn cli_example_edit_info() {
    let cube_path = tmp("cube.surface.json");
    let out = bin()
        .args(["surface", "example", "cube", "-o"])
        .arg(&cube_path)
        .arg("--mesh")
        .arg(tmp("cube.ply"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        isovol::surface::json::read_surface(&cube_path).unwrap(),
        cube(15, 3).unwrap()
    );
    let edited = tmp("cube-edited.surface.json");
    let out = bin()
        .args(["surface", "edit"])
        .arg(&cube_path)
        .args([
            "--patch",
            "top",
            "--uv",
            "0.7,0.8",
            "--displace",
            "0.2,0.2,0.9",
            "--level",
            "1",
            "--extent",
            "2",
            "-o",
        ])
        .arg(&edited)
        .arg("--mesh")
        .arg(tmp("cube-edited.glb"))
        .args(["--report", "json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v["relative_error"].as_f64().unwrap() <= 1e-12);
    assert!(v["reach_error"].as_f64().unwrap() <= 1e-12);
    assert!(v["max_detail_change"].as_f64().unwrap() <= 1e-14);
    assert!((v["volume_before"].as_f64().unwrap() - 1.0).abs() < 1e-14);
    assert_eq!(v["passes"][2]["axis"], "z");
    let reached = v["position_after"].as_array().unwrap();
    assert!((reached[2].as_f64().unwrap() - 1.9).abs() < 1e-12);
    assert!(v["edit"]["total_ms"].as_f64().unwrap() > 0.0);
    let s = isovol::surface::json::read_surface(&edited).unwrap();
    assert!((s.volume().unwrap() - 1.0).abs() < 1e-12);
    // A control point, the vase, two-scale knots, text report, --no-preserve.
    let vase_path = tmp("vase.surface.json");
    assert!(
        bin()
            .args(["surface", "example", "vase", "-o"])
            .arg(&vase_path)
            .status()
            .unwrap()
            .success()
    );
    for extra in [
        vec!["--control-point", "3,4", "--patch", "front", "--level", "1"],
        vec![
            "--patch",
            "back",
            "--uv",
            "0.5,0.5",
            "--coarse-knots",
            "every:2",
        ],
        vec![
            "--patch",
            "2",
            "--uv",
            "0.5,0.5",
            "--coarse-knots",
            "keep:0.25,0.5,0.75",
            "--extent",
            "3",
        ],
        vec!["--control-point", "17", "--no-preserve"],
    ] {
        let out = bin()
            .args(["surface", "edit"])
            .arg(&vase_path)
            .args(["--displace", "0.05,-0.02,0.1", "-o"])
            .arg(tmp("vase-edited.surface.json"))
            .args(&extra)
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success(),
            "{extra:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(text.contains("relative error"), "{text}");
        if !extra.contains(&"--no-preserve") {
            let err: f64 = text
                .lines()
                .find(|l| l.contains("relative error"))
                .and_then(|l| l.split_whitespace().nth(2))
                .and_then(|x| x.parse().ok())
                .unwrap();
            assert!(err <= 1e-12, "{extra:?}: {text}");
        }
    }
    let out = bin()
        .args(["surface", "info"])
        .arg(&vase_path)
        .arg("--json")
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["closed"], true);
    assert_eq!(v["levels"], 3);
    assert_eq!(v["patches"].as_array().unwrap().len(), 3);
}

#[test]
fn cli_errors_are_one_line_with_a_code() {
    let cube_path = tmp("cube-errors.surface.json");
    assert!(
        bin()
            .args(["surface", "example", "cube", "-o"])
            .arg(&cube_path)
            .status()
            .unwrap()
            .success()
    );
    for (args, needle) in [
        (
            vec!["--patch", "side", "--uv", "0.5,0.5"],
            "no patch `side`",
        ),
        (vec!["--patch", "top", "--uv", "0.5"], "--uv"),
        (
            vec!["--patch", "top", "--uv", "0.5,0.5", "--level", "7"],
            "level 7",
        ),
        (
            vec!["--patch", "top", "--uv", "0.5,0.5", "--extent", "wide"],
            "--extent",
        ),
        (
            vec!["--patch", "top", "--uv", "0.5,0.5", "--extent", "0"],
            "cause 2",
        ),
        (vec!["--uv", "0.5,0.5"], "--patch"),
    ] {
        let out = bin()
            .args(["surface", "edit"])
            .arg(&cube_path)
            .args(["--displace", "0.1,0.1,0.1", "-o"])
            .arg(tmp("never.surface.json"))
            .args(&args)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.starts_with("error [") && err.trim_end().lines().count() == 1,
            "{err}"
        );
        assert!(err.contains(needle), "{args:?}: {err}");
    }
    let out = bin()
        .args(["surface", "edit"])
        .arg(&cube_path)
        .args([
            "--displace",
            "0.1,0.1,0.1",
            "--patch",
            "top",
            "--uv",
            "0.5,0.5",
            "--extent",
            "0",
            "--report",
            "json",
            "-o",
        ])
        .arg(tmp("never.surface.json"))
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["error"]["code"], "degenerate");
}

/// A file in the pins test's scratch folder.
fn pins_tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("isovol-cli-pins-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn the_cli_holds_pins_given_by_patch_index_or_name() {
    let input = pins_tmp("cube.surface.json");
    isovol::surface::json::write_surface(&cube(15, 3).unwrap(), &input).unwrap();
    // `surface edit` of the cube's top at (0.7, 0.8), the pins and the rest added by each run.
    let edit = || {
        let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_isovol"));
        c.args(["surface", "edit"]).arg(&input).args([
            "--patch",
            "top",
            "--uv",
            "0.7,0.8",
            "--displace",
            "0.1,0,0.3",
        ]);
        c
    };
    let output = pins_tmp("pinned.surface.json");
    let out = edit()
        .args([
            "--pin",
            "top,0.3,0.35",
            "--pin",
            "2,0.5,0.6",
            "--level",
            "1",
        ])
        .arg("-o")
        .arg(&output)
        .args(["--report", "json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v["pin_error"].as_f64().unwrap() <= 1e-9);
    assert_eq!(v["pins"].as_array().unwrap().len(), 2);
    assert_eq!(v["pins"][0]["patch"], 0);
    let s = isovol::surface::json::read_surface(&output).unwrap();
    let s0 = cube(15, 3).unwrap();
    assert!(
        s.eval(2, 0.5, 0.6)
            .unwrap()
            .distance(s0.eval(2, 0.5, 0.6).unwrap())
            <= 1e-9
    );
    assert!(((quadrature_volume(&s) - 1.0) / 1.0).abs() <= 1e-12);
    // Errors name the option.
    for (pin, needle) in [
        ("nowhere,0.5,0.5", "no patch `nowhere`"),
        ("top,0.5", "two comma-separated numbers"),
        ("top", "PATCH,U,V"),
        ("top,2,0.5", "pins[0]"),
        ("top,0.7,0.8", "pin 0 depends on the displaced point"),
    ] {
        let out = edit()
            .args(["--pin", pin, "-o"])
            .arg(pins_tmp("bad.surface.json"))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success() && err.contains(needle),
            "{pin}: {err}"
        );
    }
}
