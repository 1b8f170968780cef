//! `isovol bake`: presets over time and take files baked into GLB animations, each sample's
//! volume measured here from the file (base positions plus that sample's morph target), and
//! bad takes refused with a typed error naming the key, nothing written.

use std::process::Command;

use crate::common::TempDir;
use isovol::DVec3;
use isovol::mesh::io::write_mesh;
use isovol::mesh::primitives::icosphere;
use serde_json::Value;

fn isovol(dir: &TempDir, args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_isovol"))
        .args(args)
        .current_dir(&dir.0)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(
        !stderr.contains("panicked"),
        "isovol {args:?} panicked:\n{stderr}"
    );
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr,
    )
}

/// The volume of the file's one mesh with target `k` at weight 1 (none: the base).
fn volume_with_target(bytes: &[u8], k: Option<usize>) -> f64 {
    let (doc, buffers, _) = gltf::import_slice(bytes).unwrap();
    let p = doc.meshes().next().unwrap().primitives().next().unwrap();
    let r = p.reader(|b| Some(&buffers[b.index()]));
    let mut pos: Vec<DVec3> = r
        .read_positions()
        .unwrap()
        .map(|v| DVec3::from_array(v.map(f64::from)))
        .collect();
    if let Some(k) = k {
        let (deltas, _, _) = r.read_morph_targets().nth(k).unwrap();
        for (p, d) in pos.iter_mut().zip(deltas.unwrap()) {
            *p += DVec3::from_array(d.map(f64::from));
        }
    }
    let idx: Vec<u32> = r.read_indices().unwrap().into_u32().collect();
    idx.chunks(3)
        .map(|t| pos[t[0] as usize].dot(pos[t[1] as usize].cross(pos[t[2] as usize])) / 6.0)
        .sum()
}

#[test]
fn bake_presets_writes_a_glb_whose_every_sample_keeps_the_volume_and_its_saved_take_bakes_the_same()
{
    let dir = TempDir::new("bake");
    let input = dir.path("in.off");
    write_mesh(&icosphere(4, 1.0, DVec3::new(0.2, 0.1, -0.3)), &input).unwrap();
    let input = input.to_str().unwrap();
    let (code, stdout, stderr) = isovol(
        &dir,
        &[
            "bake",
            input,
            "-o",
            "out.glb",
            "--twist",
            "0:80",
            "--squash",
            "0.8",
            "--axis",
            "y",
            "--duration",
            "0.5",
            "--report",
            "json",
            "--save-take",
            "saved.take.json",
        ],
    );
    assert_eq!(code, 0, "{stderr}");
    let report: Value = serde_json::from_str(&stdout).unwrap();
    let samples = report["samples"].as_u64().unwrap() as usize;
    assert!(
        samples >= 16,
        "{samples} samples for 0.5 s at 30 per second"
    );
    let bytes = std::fs::read(dir.path("out.glb")).unwrap();
    let rest = volume_with_target(&bytes, None);
    for k in 0..samples {
        let v = volume_with_target(&bytes, Some(k));
        assert!(
            ((v - rest) / rest).abs() < 1e-6,
            "sample {k}: {v} vs {rest}"
        );
    }
    // The last sample is the full twist: it moved.
    let (doc, buffers, _) = gltf::import_slice(&bytes).unwrap();
    let p = doc.meshes().next().unwrap().primitives().next().unwrap();
    let r = p.reader(|b| Some(&buffers[b.index()]));
    let (last, _, _) = r.read_morph_targets().last().unwrap();
    assert!(last.unwrap().any(|d| d.iter().any(|c| c.abs() > 1e-2)));

    // The take written beside it bakes the same file.
    let (code, _, stderr) = isovol(
        &dir,
        &[
            "bake",
            input,
            "-o",
            "again.glb",
            "--take",
            "saved.take.json",
        ],
    );
    assert_eq!(code, 0, "{stderr}");
    assert_eq!(std::fs::read(dir.path("again.glb")).unwrap(), bytes);
}

#[test]
fn bake_refuses_bad_takes_with_a_typed_error_naming_the_key_and_writes_nothing() {
    let dir = TempDir::new("bake-bad");
    let input = dir.path("in.off");
    write_mesh(&icosphere(2, 1.0, DVec3::ZERO), &input).unwrap();
    let input = input.to_str().unwrap();
    let take = |keys: &str, extra: &str| {
        format!(r#"{{"format": "isovol.take", "version": 1{extra}, "keys": [{keys}]}}"#)
    };
    let twist = |t: &str, a: &str| {
        format!(
            r#"{{"time": {t}, "presets": [{{"preset": "twist", "axis": "z", "amount": {a}}}]}}"#
        )
    };
    let cases = [
        (
            take(&format!("{},{}", twist("1", "0"), twist("0.5", "9")), ""),
            "invalid_argument",
            "keys[1].time",
        ),
        (
            take(&format!("{},{}", twist("0", "0"), twist("0", "9")), ""),
            "invalid_argument",
            "keys[1].time",
        ),
        (
            take(&twist("-1", "0"), ""),
            "invalid_argument",
            "keys[0].time",
        ),
        (
            take(r#"{"time": 0, "points": [[0, 0, 0]]}"#, ""),
            "invalid_argument",
            "keys[0].points",
        ),
        (
            take(
                &format!("{},{}", twist("0", "0"), twist("20", "9")),
                r#", "rate": 100"#,
            ),
            "invalid_argument",
            "limit of 1200",
        ),
        (take(&twist("0", "1e999"), ""), "parse", "take JSON"),
        (
            take(&twist("0", "0"), r#", "version": 2"#).replace(r#""version": 1, "#, ""),
            "parse",
            "version 2",
        ),
        (
            take(&twist("0", "0"), r#", "tolerance": -1"#),
            "invalid_argument",
            "tolerance",
        ),
        (take("", ""), "invalid_argument", "at least one key"),
    ];
    for (i, (text, code, needle)) in cases.iter().enumerate() {
        std::fs::write(dir.path("bad.take.json"), text).unwrap();
        let out = format!("out{i}.glb");
        let (exit, _, stderr) = isovol(
            &dir,
            &["bake", input, "-o", &out, "--take", "bad.take.json"],
        );
        assert_eq!(exit, 2, "case {i}: {text}\n{stderr}");
        assert!(
            stderr.starts_with(&format!("error [{code}]: ")) && stderr.contains(needle),
            "case {i}: {stderr}"
        );
        assert!(!dir.path(&out).exists(), "case {i}: nothing is written");
    }
    // Not glTF: an animation has nowhere to go.
    let (exit, _, stderr) = isovol(&dir, &["bake", input, "-o", "out.obj", "--twist", "30"]);
    assert_eq!(exit, 2);
    assert!(
        stderr.contains("unsupported_format") && stderr.contains("glTF"),
        "{stderr}"
    );
    // One source only.
    let (exit, _, stderr) = isovol(
        &dir,
        &["bake", input, "-o", "x.glb", "--twist", "30", "--bounce"],
    );
    assert_eq!(exit, 2);
    assert!(stderr.contains("--take"), "{stderr}");
}
