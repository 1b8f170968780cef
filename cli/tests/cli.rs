//! The `isovol` command line, run as a process: `info`, `deform` (every output format, axis
//! subsets, drags, weights, lattice files, open meshes, bad input and its error codes), `demo`
//! and `bench`. Every run's stderr is checked for panics.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use crate::common::*;
use isovol::DVec3;
use isovol::corrector::SurfacePoint;
use isovol::mesh::TriMesh;
use isovol::mesh::io::{read_mesh, write_mesh};
use isovol::mesh::primitives::{icosphere, split_faces};
use isovol::mesh::validate;
use serde_json::Value;

fn sphere() -> TriMesh {
    icosphere(10, 1.0, DVec3::new(0.3, -0.2, 0.1))
}

struct Run {
    code: i32,
    stdout: String,
    stderr: String,
}

impl Run {
    fn json(&self) -> Value {
        serde_json::from_str(&self.stdout)
            .unwrap_or_else(|e| panic!("stdout is not JSON ({e}):\n{}", self.stdout))
    }

    #[track_caller]
    fn ok(self) -> Self {
        assert_eq!(
            self.code, 0,
            "expected success\nstdout:\n{}\nstderr:\n{}",
            self.stdout, self.stderr
        );
        self
    }
}

/// Runs `isovol` with `args` in `cwd`; never tolerates a panic.
fn isovol_in(cwd: &Path, args: &[&str]) -> Run {
    let out: Output = Command::new(env!("CARGO_BIN_EXE_isovol"))
        .args(args)
        .current_dir(cwd)
        .output()
        .unwrap();
    let run = Run {
        code: out.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    };
    assert!(
        !run.stderr.contains("panicked") && !run.stdout.contains("panicked"),
        "isovol {args:?} panicked:\n{}",
        run.stderr
    );
    run
}

struct Env {
    dir: TempDir,
    input: PathBuf,
    mesh: TriMesh,
}

impl Env {
    fn new(tag: &str) -> Env {
        let dir = TempDir::new(&format!("cli-{tag}"));
        let mesh = sphere();
        let input = dir.path("in.off");
        write_mesh(&mesh, &input).unwrap();
        Env { dir, input, mesh }
    }

    fn p(&self, name: &str) -> String {
        self.dir.path(name).to_str().unwrap().to_owned()
    }

    fn run(&self, args: &[&str]) -> Run {
        isovol_in(&self.dir.0, args)
    }

    fn input(&self) -> &str {
        self.input.to_str().unwrap()
    }

    /// `deform in.off -o <out> <extra...>`.
    fn deform(&self, out: &str, extra: &[&str]) -> Run {
        let out = self.p(out);
        let mut args = vec!["deform", self.input(), "-o", &out];
        args.extend_from_slice(extra);
        self.run(&args)
    }
}

/// An error run: exit code 2, one `error [code]: ...` line on stderr mentioning every needle.
#[track_caller]
fn assert_error(run: &Run, code: &str, needles: &[&str]) {
    assert_eq!(
        run.code, 2,
        "expected exit 2\nstdout:\n{}\nstderr:\n{}",
        run.stdout, run.stderr
    );
    let lines: Vec<&str> = run.stderr.lines().collect();
    assert_eq!(
        lines.len(),
        1,
        "one line expected on stderr:\n{}",
        run.stderr
    );
    let prefix = format!("error [{code}]: ");
    assert!(
        lines[0].starts_with(&prefix),
        "stderr should start with {prefix:?}: {}",
        lines[0]
    );
    for n in needles {
        assert!(
            lines[0].contains(n),
            "stderr should mention {n:?}: {}",
            lines[0]
        );
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

// ---------------------------------------------------------------------------------------------
// info

#[test]
fn info_json_matches_validate_and_text_says_closed() {
    let env = Env::new("info");
    let v = validate(&env.mesh);
    let r = env.run(&["info", env.input(), "--json"]).ok();
    let j = r.json();
    assert_eq!(j["vertices"], v.vertices);
    assert_eq!(j["faces"], v.faces);
    assert_eq!(j["edges"], v.edges);
    assert_eq!(j["boundary_edges"], v.boundary_edges);
    assert_eq!(j["non_manifold_edges"], v.non_manifold_edges);
    assert_eq!(j["inconsistent_edges"], v.inconsistent_edges);
    assert_eq!(j["shells"], v.shells);
    assert_eq!(j["closed"], v.closed);
    assert_eq!(j["closed"], true);
    assert_eq!(j["signed_volume"].as_f64(), v.signed_volume);
    assert_eq!(j["file"], env.input());
    let (lo, hi) = env.mesh.bounds().unwrap();
    assert_eq!(j["bounds"]["min"][0].as_f64(), Some(lo.x));
    assert_eq!(j["bounds"]["max"][2].as_f64(), Some(hi.z));

    let text = env.run(&["info", env.input()]).ok().stdout;
    let closed = text.lines().find(|l| l.contains("closed")).unwrap();
    assert!(closed.contains("yes"), "{closed}");
    assert!(text.contains(&format!("vertices              {}", v.vertices)));

    // An open mesh: the counts say why.
    let mut open = env.mesh.clone();
    open.triangles.pop();
    let path = env.p("open.ply");
    write_mesh(&open, Path::new(&path)).unwrap();
    let j = env.run(&["info", &path, "--json"]).ok().json();
    assert_eq!(j["boundary_edges"], 3);
    assert_eq!(j["closed"], false);
    let text = env.run(&["info", &path]).ok().stdout;
    assert!(text.contains("closed                no"), "{text}");
}

// ---------------------------------------------------------------------------------------------
// deform

#[test]
fn deform_report_json_and_every_output_format_keep_the_volume() {
    let env = Env::new("formats");
    let rest = env.mesh.signed_volume();
    for ext in ["ply", "off", "obj", "stl", "glb", "gltf"] {
        let name = format!("out.{ext}");
        let r = env
            .deform(
                &name,
                &[
                    "--twist", "90", "--squash", "0.7", "--axis", "z", "--report", "json",
                ],
            )
            .ok();
        let j = r.json();
        let f = |k: &str| {
            j[k].as_f64()
                .unwrap_or_else(|| panic!("{ext}: {k} missing: {j}"))
        };
        assert!(rel(f("rest_volume"), rest) <= 1e-14, "{ext}");
        assert_eq!(f("reference_volume"), f("rest_volume"));
        let plain_change = rel(f("plain_volume"), rest);
        assert!(
            (plain_change - 0.3).abs() < 0.01,
            "{ext}: squash 0.7 changes the volume by 30%, got {plain_change}"
        );
        assert!(
            f("relative_error") <= 1e-12,
            "{ext}: {}",
            f("relative_error")
        );
        assert!(rel(f("corrected_volume"), rest) <= 1e-12, "{ext}");
        assert_eq!(f("constraint_residual"), 0.0);
        let passes = j["passes"].as_array().unwrap();
        assert_eq!(passes.len(), 3, "{ext}");
        for (p, axis) in passes.iter().zip(["U", "V", "W"]) {
            assert_eq!(p["axis"], axis);
            assert_eq!(p["volume"], true);
        }
        let times = &j["times"];
        for k in ["ffd_ms", "measure_ms", "output_ms", "total_ms"] {
            assert!(times[k].as_f64().unwrap() >= 0.0, "{ext}: times.{k}");
        }
        assert_eq!(times["passes"].as_array().unwrap().len(), 3);
        assert_eq!(j["vertices"], env.mesh.vertex_count());
        assert_eq!(j["faces"], env.mesh.face_count());
        assert_eq!(j["inside_vertices"], env.mesh.vertex_count());
        assert_eq!(j["output"], env.p(&name));

        let out = read_mesh(&env.dir.path(&name)).unwrap();
        assert_eq!(out.vertex_count(), env.mesh.vertex_count(), "{ext}");
        assert_eq!(out.face_count(), env.mesh.face_count(), "{ext}");
        let tol = if matches!(ext, "stl" | "glb" | "gltf") {
            1e-6 // f32 coordinates
        } else {
            1e-12
        };
        let v = out.signed_volume();
        assert!(
            rel(v, rest) <= tol,
            "{ext}: output volume {v} vs rest {rest}: {:e}",
            rel(v, rest)
        );
        if tol == 1e-12 {
            // The double-precision formats hold exactly the report's corrected volume.
            assert!(rel(v, f("corrected_volume")) <= 1e-14, "{ext}");
        }
    }
    // The text report says the same.
    let r = env
        .deform("out.ply", &["--twist", "90", "--squash", "0.7"])
        .ok();
    assert!(r.stdout.contains("relative error"), "{}", r.stdout);
    assert!(r.stdout.contains("wrote"), "{}", r.stdout);
}

#[test]
fn preserve_xy_leaves_z_of_the_plain_ffd_exactly() {
    let env = Env::new("preserve");
    let common = ["--twist", "70", "--squash", "0.6", "--bend", "30"];
    let mut a = common.to_vec();
    a.extend(["--preserve", "none"]);
    env.deform("plain.ply", &a).ok();
    let mut a = common.to_vec();
    a.extend(["--preserve", "xy", "--report", "json"]);
    let j = env.deform("xy.ply", &a).ok().json();
    assert!(j["relative_error"].as_f64().unwrap() <= 1e-12);
    assert_eq!(j["passes"].as_array().unwrap().len(), 2);
    let plain = read_mesh(&env.dir.path("plain.ply")).unwrap();
    let xy = read_mesh(&env.dir.path("xy.ply")).unwrap();
    let mut moved_xy: f64 = 0.0;
    for (p, q) in plain.positions.iter().zip(&xy.positions) {
        assert_eq!(p.z.to_bits(), q.z.to_bits(), "z changed: {p} vs {q}");
        moved_xy = moved_xy.max(p.truncate().distance(q.truncate()));
    }
    assert!(moved_xy > 1e-3, "the xy passes moved nothing ({moved_xy})");
    let rest = env.mesh.signed_volume();
    assert!(rel(xy.signed_volume(), rest) <= 1e-12);
    assert!(rel(plain.signed_volume(), rest) > 0.1);

    // And a single axis keeps the other two.
    env.deform("z.ply", &[&common[..], &["--preserve", "z"]].concat())
        .ok();
    let z = read_mesh(&env.dir.path("z.ply")).unwrap();
    for (p, q) in plain.positions.iter().zip(&z.positions) {
        assert_eq!(p.x.to_bits(), q.x.to_bits());
        assert_eq!(p.y.to_bits(), q.y.to_bits());
    }
    assert!(rel(z.signed_volume(), rest) <= 1e-12);
}

fn drag_arg(from: DVec3, to: DVec3) -> String {
    format!(
        "--drag={},{},{}->{},{},{}",
        from.x, from.y, from.z, to.x, to.y, to.z
    )
}

#[test]
fn drag_moves_the_nearest_surface_point_to_the_target() {
    let env = Env::new("drag");
    let mesh = &env.mesh;
    let top = (0..mesh.vertex_count())
        .max_by(|&a, &b| mesh.positions[a].z.total_cmp(&mesh.positions[b].z))
        .unwrap();
    // A point on the surface (the middle of a face next to the top vertex) and one off it.
    let face = mesh
        .triangles
        .iter()
        .position(|t| t.contains(&(top as u32)))
        .unwrap();
    let t = mesh.triangles[face];
    let on_face = (mesh.positions[t[0] as usize]
        + mesh.positions[t[1] as usize]
        + mesh.positions[t[2] as usize])
        / 3.0;
    let rest = mesh.signed_volume();
    for (label, from, to, extra) in [
        (
            "vertex",
            mesh.positions[top],
            mesh.positions[top] + DVec3::new(0.15, -0.1, 0.25),
            vec![],
        ),
        (
            "face + twist",
            on_face,
            on_face + DVec3::new(-0.2, 0.1, 0.1),
            vec!["--twist", "45"],
        ),
        (
            "falloff weights",
            mesh.positions[top],
            mesh.positions[top] + DVec3::new(0.0, 0.0, 0.2),
            vec!["--weights", "falloff:0.3"],
        ),
        (
            "off-surface source, xy only",
            mesh.positions[top] * 1.05,
            mesh.positions[top] + DVec3::new(0.1, 0.1, 0.0),
            vec!["--preserve", "xy", "--squash", "0.8"],
        ),
    ] {
        let drag = drag_arg(from, to);
        let mut args = vec![drag.as_str(), "--report", "json"];
        args.extend(extra.iter().copied());
        let j = env.deform("drag.ply", &args).ok().json();
        let source = SurfacePoint::closest(mesh, from).unwrap();
        let out = read_mesh(&env.dir.path("drag.ply")).unwrap();
        let reached = source.position(mesh, &out.positions).unwrap();
        assert!(
            reached.distance(to) <= 1e-9,
            "{label}: surface point ended at {reached}, target {to} (off by {:e})",
            reached.distance(to)
        );
        assert!(
            j["constraint_residual"].as_f64().unwrap() <= 1e-12,
            "{label}"
        );
        assert!(rel(out.signed_volume(), rest) <= 1e-12, "{label}");
        assert!(j["relative_error"].as_f64().unwrap() <= 1e-12, "{label}");
        // The report names the source it used: the closest point of the rest surface.
        let src = &j["drag_sources"][0];
        let expect = source.position(mesh, &mesh.positions).unwrap();
        let got = DVec3::new(
            src[0].as_f64().unwrap(),
            src[1].as_f64().unwrap(),
            src[2].as_f64().unwrap(),
        );
        assert_eq!(got, expect, "{label}");
        if label == "vertex" {
            assert!(got.distance(from) < 1e-15);
        }
    }
    // Two drags at once.
    let d1 = drag_arg(mesh.positions[top], mesh.positions[top] + DVec3::Z * 0.2);
    let bottom = (0..mesh.vertex_count())
        .min_by(|&a, &b| mesh.positions[a].z.total_cmp(&mesh.positions[b].z))
        .unwrap();
    let d2 = drag_arg(
        mesh.positions[bottom],
        mesh.positions[bottom] + DVec3::X * 0.1,
    );
    let j = env
        .deform("two.ply", &[&d1, &d2, "--report", "json"])
        .ok()
        .json();
    assert_eq!(j["drag_sources"].as_array().unwrap().len(), 2);
    assert!(j["constraint_residual"].as_f64().unwrap() <= 1e-12);
}

#[test]
fn falloff_weights_need_a_centre() {
    let env = Env::new("weights");
    let r = env.deform("o.ply", &["--twist", "30", "--weights", "falloff:0.3"]);
    assert_error(&r, "invalid_argument", &["--weights", "centre"]);
    // With an explicit centre it works, and still keeps the volume.
    let j = env
        .deform(
            "o.ply",
            &[
                "--squash",
                "0.8",
                "--weights",
                "falloff:0.3@0.3,-0.2,1.1",
                "--report",
                "json",
            ],
        )
        .ok()
        .json();
    assert!(j["relative_error"].as_f64().unwrap() <= 1e-12);
    for bad in ["falloff:0", "falloff:-1", "gauss:1", "falloff:0.3@1,2"] {
        let r = env.deform("o.ply", &["--weights", bad]);
        assert_error(&r, "invalid_argument", &["--weights"]);
    }
}

#[test]
fn saved_lattice_reproduces_the_output() {
    let env = Env::new("save");
    let rest = env.mesh.signed_volume();
    let presets = ["--twist", "100", "--squash", "0.65", "--bend", "20"];
    // A plain FFD, saved and replayed: bit-exact.
    env.deform(
        "a.ply",
        &[
            &presets[..],
            &["--preserve", "none", "--save-lattice", "a.json"],
        ]
        .concat(),
    )
    .ok();
    env.deform("b.ply", &["--lattice", "a.json", "--preserve", "none"])
        .ok();
    let a = std::fs::read(env.dir.path("a.ply")).unwrap();
    let b = std::fs::read(env.dir.path("b.ply")).unwrap();
    assert!(a == b, "replaying the saved plain lattice changed the PLY");

    // The corrected lattice, replayed as a plain FFD, is the corrected mesh up to rounding (the
    // solve adds the offsets pass by pass; the replay evaluates their sum) and keeps the volume.
    env.deform(
        "c.ply",
        &[&presets[..], &["--save-lattice", "c.json"]].concat(),
    )
    .ok();
    env.deform("d.ply", &["--lattice", "c.json", "--preserve", "none"])
        .ok();
    let c = read_mesh(&env.dir.path("c.ply")).unwrap();
    let d = read_mesh(&env.dir.path("d.ply")).unwrap();
    let worst = max_distance(&c.positions, &d.positions);
    assert!(worst <= 1e-13 * diagonal(&env.mesh), "{worst:e}");
    let differing = c
        .positions
        .iter()
        .zip(&d.positions)
        .filter(|(p, q)| p != q)
        .count();
    println!(
        "corrected lattice replayed as a plain FFD: {differing} of {} vertices differ, by at most \
         {worst:.1e}",
        c.vertex_count()
    );
    assert!(rel(d.signed_volume(), rest) <= 1e-12);
    // Correcting the replayed lattice again changes (almost) nothing.
    let j = env
        .deform("e.ply", &["--lattice", "c.json", "--report", "json"])
        .ok()
        .json();
    assert!(rel(j["plain_volume"].as_f64().unwrap(), rest) <= 1e-12);
    for p in j["passes"].as_array().unwrap() {
        assert!(p["offset_norm"].as_f64().unwrap() < 1e-12, "{p}");
    }
    // Presets compose with a loaded lattice.
    env.deform(
        "f.ply",
        &[
            "--lattice",
            "a.json",
            "--twist",
            "-30",
            "--preserve",
            "none",
        ],
    )
    .ok();
    let f = read_mesh(&env.dir.path("f.ply")).unwrap();
    assert_ne!(
        f.positions,
        read_mesh(&env.dir.path("a.ply")).unwrap().positions
    );
}

#[test]
fn reference_volume_sets_the_target() {
    let env = Env::new("reference");
    let target = 1.25 * env.mesh.signed_volume();
    let t = format!("{target}");
    let j = env
        .deform(
            "o.ply",
            &[
                "--twist",
                "50",
                "--reference-volume",
                &t,
                "--report",
                "json",
            ],
        )
        .ok()
        .json();
    assert_eq!(j["reference_volume"].as_f64(), Some(target));
    assert!(j["relative_error"].as_f64().unwrap() <= 1e-12);
    let out = read_mesh(&env.dir.path("o.ply")).unwrap();
    assert!(rel(out.signed_volume(), target) <= 1e-12);
    let r = env.deform("o.ply", &["--reference-volume", "nan"]);
    assert_error(&r, "invalid_argument", &["reference_volume"]);
}

#[test]
fn open_meshes_need_preserve_none() {
    let env = Env::new("open");
    let mut open = env.mesh.clone();
    open.triangles.pop();
    let path = env.p("open.off");
    write_mesh(&open, Path::new(&path)).unwrap();
    let out = env.p("o.ply");
    let r = env.run(&["deform", &path, "-o", &out, "--twist", "40"]);
    assert_error(&r, "not_closed", &["3 boundary edge", "0 non-manifold"]);
    assert!(!Path::new(&out).exists(), "no output on error");
    let r = env.run(&[
        "deform", &path, "-o", &out, "--twist", "40", "--report", "json",
    ]);
    assert_eq!(r.code, 2);
    assert_eq!(r.json()["error"]["code"], "not_closed");
    env.run(&[
        "deform",
        &path,
        "-o",
        &out,
        "--twist",
        "40",
        "--preserve",
        "none",
    ])
    .ok();
    let o = read_mesh(Path::new(&out)).unwrap();
    assert_eq!(o.vertex_count(), open.vertex_count());
    assert_ne!(o.positions, open.positions);
}

#[test]
fn bad_input_is_a_one_line_error_with_a_code() {
    let env = Env::new("bad");
    std::fs::write(env.dir.path("empty.off"), b"").unwrap();
    std::fs::write(env.dir.path("empty.stl"), b"").unwrap();
    // Deterministic garbage that starts with no known magic.
    let mut rng = Lcg(42);
    let garbage: Vec<u8> = (0..777).map(|_| rng.below(256) as u8 | 0x80).collect();
    for name in [
        "garbage.stl",
        "garbage.glb",
        "garbage.ply",
        "garbage.obj",
        "garbage.off",
    ] {
        std::fs::write(env.dir.path(name), &garbage).unwrap();
    }
    std::fs::write(env.dir.path("trunc.ply"), b"ply\nformat binary_little_endian 1.0\nelement vertex 1000\nproperty double x\nproperty double y\nproperty double z\nend_header\n\x00\x01").unwrap();
    std::fs::write(env.dir.path("bad.lattice.json"), b"{\"basis\":\"nurbs\"}").unwrap();
    let out = env.p("o.ply");
    let input = env.input().to_owned();
    let cases: Vec<(Vec<String>, &str, Vec<&str>)> = vec![
        (
            vec![
                "deform".into(),
                env.p("missing.off"),
                "-o".into(),
                out.clone(),
            ],
            "io",
            vec!["missing.off"],
        ),
        (
            vec![
                "deform".into(),
                env.p("empty.off"),
                "-o".into(),
                out.clone(),
            ],
            "parse",
            vec!["OFF"],
        ),
        (
            vec![
                "deform".into(),
                env.p("empty.stl"),
                "-o".into(),
                out.clone(),
            ],
            "parse",
            vec!["STL"],
        ),
        (
            vec![
                "deform".into(),
                env.p("garbage.stl"),
                "-o".into(),
                out.clone(),
            ],
            "parse",
            vec!["STL"],
        ),
        (
            vec![
                "deform".into(),
                env.p("garbage.glb"),
                "-o".into(),
                out.clone(),
            ],
            "parse",
            vec!["GLB"],
        ),
        (
            vec![
                "deform".into(),
                env.p("garbage.ply"),
                "-o".into(),
                out.clone(),
            ],
            "parse",
            vec!["PLY"],
        ),
        (
            vec![
                "deform".into(),
                env.p("garbage.obj"),
                "-o".into(),
                out.clone(),
            ],
            "parse",
            vec!["OBJ"],
        ),
        (
            vec![
                "deform".into(),
                env.p("garbage.off"),
                "-o".into(),
                out.clone(),
            ],
            "parse",
            vec!["OFF"],
        ),
        (
            vec![
                "deform".into(),
                env.p("trunc.ply"),
                "-o".into(),
                out.clone(),
            ],
            "parse",
            vec!["PLY"],
        ),
        (
            vec!["info".into(), env.p("garbage.glb")],
            "parse",
            vec!["GLB"],
        ),
    ];
    let flag_cases: Vec<(Vec<&str>, &str, Vec<&str>)> = vec![
        (vec!["--dims", "1"], "invalid_lattice", vec!["dims[0]", "1"]),
        (
            vec!["--dims", "65"],
            "invalid_lattice",
            vec!["dims[0]", "65"],
        ),
        (
            vec!["--dims", "4,4,65"],
            "invalid_lattice",
            vec!["dims[2]", "65"],
        ),
        (vec!["--dims", "4,4"], "invalid_argument", vec!["--dims"]),
        (vec!["--dims", "x"], "invalid_argument", vec!["--dims", "x"]),
        (
            vec!["--degree", "7"],
            "invalid_lattice",
            vec!["degree[0]", "7"],
        ),
        (vec!["--degree", "0"], "invalid_lattice", vec!["degree[0]"]),
        (
            vec!["--degree", "5", "--dims", "5"],
            "invalid_lattice",
            vec!["dims[0]", "degree 5"],
        ),
        (
            vec!["--basis", "bernstein", "--dims", "65"],
            "invalid_lattice",
            vec!["dims[0]", "65"],
        ),
        (
            vec!["--preserve", "xq"],
            "invalid_argument",
            vec!["preserve", "xq"],
        ),
        (
            vec!["--preserve", "xx"],
            "invalid_argument",
            vec!["preserve", "twice"],
        ),
        (
            vec!["--drag", "1,2->3"],
            "invalid_argument",
            vec!["--drag", "1,2"],
        ),
        (
            vec!["--drag", "1,2,3"],
            "invalid_argument",
            vec!["--drag", "x,y,z->x,y,z"],
        ),
        (
            vec!["--drag", "1,2,3->4,nan,6"],
            "invalid_argument",
            vec!["--drag", "nan"],
        ),
        (vec!["--axis", "q"], "invalid_argument", vec!["--axis", "q"]),
        (vec!["--axis", "xy"], "invalid_argument", vec!["--axis"]),
        (vec!["--twist", "nan"], "invalid_argument", vec!["--twist"]),
        (
            vec!["--squash", "inf"],
            "invalid_argument",
            vec!["--squash"],
        ),
        (
            vec!["--lattice", "bad.lattice.json"],
            "parse",
            vec!["lattice JSON", "nurbs"],
        ),
        (
            vec!["--lattice", "nope.lattice.json"],
            "io",
            vec!["nope.lattice.json"],
        ),
    ];
    let mut all: Vec<(Vec<String>, &str, Vec<&str>)> = cases;
    for (flags, code, needles) in flag_cases {
        let mut args = vec!["deform".to_owned(), input.clone(), "-o".into(), out.clone()];
        args.extend(flags.iter().map(|s| s.to_string()));
        all.push((args, code, needles));
    }
    // An unwritable output.
    all.push((
        vec![
            "deform".into(),
            input.clone(),
            "-o".into(),
            env.p("no/such/dir/o.ply"),
        ],
        "io",
        vec!["no/such/dir"],
    ));
    all.push((
        vec!["deform".into(), input.clone(), "-o".into(), env.p("o.xyz")],
        "unsupported_format",
        vec!["o.xyz"],
    ));
    for (args, code, needles) in &all {
        let argv: Vec<&str> = args.iter().map(String::as_str).collect();
        let r = env.run(&argv);
        assert_error(&r, code, needles);
        assert!(r.stdout.is_empty(), "{argv:?}: {}", r.stdout);
        // JSON mode: the error goes to stdout as one JSON object, nothing on stderr.
        let mut json_args = argv.clone();
        json_args.push(if argv[0] == "info" {
            "--json"
        } else {
            "--report=json"
        });
        let r = env.run(&json_args);
        assert_eq!(r.code, 2, "{json_args:?}");
        assert!(r.stderr.is_empty(), "{json_args:?}: {}", r.stderr);
        assert_eq!(r.stdout.lines().count(), 1, "{}", r.stdout);
        let j = r.json();
        assert_eq!(j["error"]["code"], *code, "{json_args:?}: {j}");
        let message = j["error"]["message"].as_str().unwrap();
        for n in needles {
            assert!(message.contains(n), "{json_args:?}: {message}");
        }
        assert_eq!(j.as_object().unwrap().len(), 1);
    }
    assert!(!Path::new(&out).exists(), "an error run wrote an output");
}

#[test]
fn bernstein_takes_its_degree_from_the_dims() {
    // `--basis bernstein --dims 4` is a valid cubic Bézier lattice (degree = dims - 1; the
    // default `--degree 3` is not consulted), so it succeeds.
    let env = Env::new("bernstein");
    let j = env
        .deform(
            "o.ply",
            &[
                "--basis",
                "bernstein",
                "--dims",
                "4",
                "--twist",
                "60",
                "--squash",
                "0.7",
                "--save-lattice",
                "l.json",
                "--report",
                "json",
            ],
        )
        .ok()
        .json();
    assert!(j["relative_error"].as_f64().unwrap() <= 1e-12);
    let l = isovol::ffd::json::from_json(&std::fs::read_to_string(env.dir.path("l.json")).unwrap())
        .unwrap();
    assert_eq!(l.kind(), isovol::spline::BasisKind::Bernstein);
    assert_eq!(l.degree(), [3, 3, 3]);
    assert_eq!(l.dims(), [4, 4, 4]);
    // Mixed dims give mixed degrees; an explicit --degree is ignored for Bernstein.
    env.deform(
        "o.ply",
        &[
            "--basis",
            "bernstein",
            "--dims",
            "3,5,6",
            "--degree",
            "2",
            "--twist",
            "60",
            "--save-lattice",
            "l.json",
        ],
    )
    .ok();
    let l = isovol::ffd::json::from_json(&std::fs::read_to_string(env.dir.path("l.json")).unwrap())
        .unwrap();
    assert_eq!(l.degree(), [2, 4, 5]);
}

/// Squashing to zero thickness makes the volume gradient along the other axes pure rounding
/// noise (Σα² tiny but not exactly 0), which `solve_gram` accepts (it only refuses Σα²/ω <= 0):
/// the x pass divides by it and moves the lattice by ~1e16. On this icosphere the report then
/// claims relative error 0 for an output whose bounding diagonal is ~3e15; on the embedded bunny
/// (`--squash 0` on `assets/bunny.off`) the x pass has |delta| 3.3e16 and the result misses the
/// volume by 0.6% (`relative_error` 5.8e-3). Both exit 0. A scale-relative
/// `ZeroVolumeGradient` (`degenerate`) error or a sane exact result is acceptable; garbage with
/// exit 0 is not.
#[test]
fn squash_to_zero_is_degenerate_not_garbage() {
    let env = Env::new("squash0");
    let r = env.deform(
        "o.ply",
        &["--squash", "0", "--axis", "z", "--report", "json"],
    );
    if r.code == 2 {
        assert_eq!(r.json()["error"]["code"], "degenerate", "{}", r.stdout);
        return;
    }
    let j = r.ok().json();
    let err = j["relative_error"].as_f64().unwrap();
    let out = read_mesh(&env.dir.path("o.ply")).unwrap();
    let size = diagonal(&out);
    assert!(
        err <= 1e-12 && size < 100.0 * diagonal(&env.mesh),
        "exit 0 with relative error {err:e} and an output of diagonal {size:e}"
    );
}

/// `--drag` values that start with a minus sign (any drag from a point with negative x) are
/// taken by clap for an unknown flag: `--drag -0.5,0,1->0,0,0` fails with
/// "unexpected argument '-0'" and a clap usage message instead of deforming; only the
/// `--drag=-0.5,...` spelling works. `--drag` needs `allow_hyphen_values`.
#[test]
fn drag_from_a_negative_coordinate() {
    let env = Env::new("drag-neg");
    let value = "-0.5,-0.2,0.1->-0.6,-0.2,0.1";
    let r = env.deform("o.ply", &["--drag", value, "--report", "json"]);
    assert_eq!(r.code, 0, "stderr: {}", r.stderr);
    assert!(r.json()["constraint_residual"].as_f64().unwrap() <= 1e-12);
}

// ---------------------------------------------------------------------------------------------
// demo, bench

#[test]
fn demo_prints_relative_errors() {
    let env = Env::new("demo");
    let r = env.run(&["demo"]).ok();
    assert!(r.stdout.contains("relative error"), "{}", r.stdout);
    for p in ["--preserve xyz", "--preserve xz", "--preserve none"] {
        assert!(r.stdout.contains(p), "{p}: {}", r.stdout);
    }
    // The xyz run is exact.
    let xyz = r.stdout.split("--preserve xz").next().unwrap();
    let line = xyz.lines().find(|l| l.contains("relative error")).unwrap();
    let err: f64 = line.split_whitespace().last().unwrap().parse().unwrap();
    assert!(err <= 1e-12, "{line}");
    let out = env.p("demo.glb");
    env.run(&["demo", "-o", &out]).ok();
    let m = read_mesh(Path::new(&out)).unwrap();
    assert_eq!(m.vertex_count(), 1839);
}

#[test]
fn bench_prints_a_markdown_row() {
    let env = Env::new("bench");
    let json = env.p("bench.json");
    let r = env
        .run(&[
            "bench",
            "--vertices",
            "2562",
            "--frames",
            "2",
            "--no-baseline",
            "--json",
            &json,
        ])
        .ok();
    let row = r
        .stdout
        .lines()
        .find(|l| l.starts_with("| icosphere"))
        .unwrap_or_else(|| panic!("no icosphere row:\n{}", r.stdout));
    let cells: Vec<&str> = row.trim_matches('|').split('|').map(str::trim).collect();
    assert_eq!(cells[1], "2562", "{row}");
    let err: f64 = cells[10].parse().unwrap();
    assert!(err <= 1e-12, "{row}");
    assert_eq!(cells[11], "–");
    // Run outside the repository, the real mesh is the embedded bunny.
    assert!(
        r.stdout.contains("| bunny (embedded) | 1839 |"),
        "{}",
        r.stdout
    );
    let j: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(j.as_array().unwrap().len(), 2);
    assert_eq!(j[0]["vertices"], 2562);
    assert!(j[0]["baseline"].is_null());
    let r = env.run(&["bench", "--vertices", "abc", "--frames", "1"]);
    assert_error(&r, "invalid_argument", &["--vertices", "abc"]);
}

/// PLY errors come from ply-rs with embedded newlines and tabs (`Couldn't parse line.\n\tString:
/// '...'\n\tError: ...`), so `error [parse]: ...` spans four lines on stderr; and OFF/PLY errors
/// quote the offending line or token whole, so a 100 kB garbage line gives a 100 kB message
/// (OBJ truncates its quote).
#[test]
fn parse_errors_are_one_short_line() {
    let env = Env::new("long-errors");
    let long = "9".repeat(100_000);
    let files: [(&str, String); 4] = [
        (
            "header.ply",
            "ply\nformat ascii 1.0\nelement vertex x\nend_header\n".into(),
        ),
        (
            "body.ply",
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
             property float z\nelement face 1\nproperty list uchar int vertex_indices\n\
             end_header\n0 0 0\n1 0 a\n0 1 0\n3 0 1 2\n"
                .into(),
        ),
        ("keyword.off", "X".repeat(100_000)),
        (
            "index.off",
            format!("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 {long}\n"),
        ),
    ];
    let mut failures = Vec::new();
    for (name, text) in &files {
        std::fs::write(env.dir.path(name), text).unwrap();
        let path = env.p(name);
        let out = env.p("o.ply");
        let r = env.run(&["deform", &path, "-o", &out]);
        assert_eq!(r.code, 2, "{name}");
        let lines = r.stderr.lines().count();
        if lines != 1 || r.stderr.len() > 1000 {
            failures.push(format!(
                "{name}: {lines} line(s), {} bytes: {:?}",
                r.stderr.len(),
                &r.stderr[..r.stderr.len().min(160)]
            ));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn fixed_layers_stay_where_the_lattice_put_them() {
    let env = Env::new("fix");
    let plain = env.p("plain.json");
    let fixed = env.p("fixed.json");
    env.deform(
        "a.ply",
        &[
            "--squash",
            "0.6",
            "--preserve",
            "none",
            "--save-lattice",
            &plain,
        ],
    )
    .ok();
    let j = env
        .deform(
            "b.ply",
            &[
                "--squash",
                "0.6",
                "--fix",
                "z:0..1",
                "--save-lattice",
                &fixed,
                "--report",
                "json",
            ],
        )
        .ok()
        .json();
    assert!(j["relative_error"].as_f64().unwrap() <= 1e-12);
    let read =
        |p: &str| isovol::ffd::json::from_json(&std::fs::read_to_string(p).unwrap()).unwrap();
    let (a, b) = (read(&plain), read(&fixed));
    let mut moved = 0;
    for n in 0..a.node_count() {
        if a.ijk(n)[2] <= 1 {
            assert_eq!(a.points()[n], b.points()[n], "fixed node {n} moved");
        } else if a.points()[n] != b.points()[n] {
            moved += 1;
        }
    }
    assert!(moved > 0, "the free nodes did the correction");
    let r = env.deform("c.ply", &["--fix", "z:5..2"]);
    assert_error(&r, "invalid_argument", &["--fix"]);
}

/// A `.lattice.json` whose box covers 60 % of the bunny along y, with its top layer sheared:
/// `--backend gpu` must write the CPU's mesh (within f32), with the volume kept, measured here
/// from the files.
#[test]
fn a_partial_lattice_file_gives_the_cpus_answer_on_the_gpu() {
    let env = Env::new("partial");
    let bunny = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/bunny.off");
    let mesh = read_mesh(&bunny).unwrap();
    let (lo, hi) = mesh.bounds().unwrap();
    let mut frame = isovol::ffd::Frame::fit(lo, hi, 0.02);
    frame.size.y *= 0.6;
    let mut lattice = isovol::ffd::Lattice::new(
        frame,
        [5; 3],
        isovol::spline::BasisKind::BSpline(isovol::spline::KnotKind::Uniform),
        [3; 3],
    )
    .unwrap();
    for n in 0..lattice.node_count() {
        if lattice.ijk(n)[1] == 4 {
            lattice.points_mut()[n].x += 0.15 * frame.size.x;
        }
    }
    std::fs::write(
        env.dir.path("partial.lattice.json"),
        isovol::ffd::json::to_json(&lattice),
    )
    .unwrap();
    let input = bunny.to_str().unwrap();
    let rest = mesh.signed_volume();
    let mut outputs = Vec::new();
    for backend in ["cpu", "gpu"] {
        let out = env.p(&format!("{backend}.ply"));
        let args = [
            "deform",
            input,
            "-o",
            &out,
            "--lattice",
            "partial.lattice.json",
            "--backend",
            backend,
        ];
        env.run(&args).ok();
        let m = read_mesh(std::path::Path::new(&out)).unwrap();
        let err = rel(m.signed_volume(), rest);
        println!("{backend}: relative volume error {err:.2e} (measured from the file)");
        assert!(
            err <= if backend == "cpu" { 1e-12 } else { 1e-6 },
            "{err:e}"
        );
        outputs.push(m);
    }
    let worst = max_distance(&outputs[0].positions, &outputs[1].positions) / diagonal(&mesh);
    println!("max |gpu - cpu| = {worst:.2e} × diagonal");
    assert!(worst <= 1e-6, "{worst:e}");
}

/// A GPU frame that fails its volume check (forced by the testing hook) is a one-line
/// `gpu_inaccurate` error with exit code 2, and no output file is written.
#[test]
fn an_inaccurate_gpu_frame_exits_2_and_writes_nothing() {
    let env = Env::new("gpu-fault");
    let out = env.p("out.ply");
    let run = Command::new(env!("CARGO_BIN_EXE_isovol"))
        .args(["deform", env.input(), "-o", &out, "--squash", "0.7"])
        .args(["--backend", "gpu"])
        .env("ISOVOL_TEST_GPU_FAULT", "100:0.05")
        .output()
        .unwrap();
    let run = Run {
        code: run.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&run.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&run.stderr)
            .lines()
            .filter(|l| !l.contains("XDG_RUNTIME_DIR"))
            .collect::<Vec<_>>()
            .join("\n"),
    };
    assert_error(
        &run,
        "gpu_inaccurate",
        &["relative volume error", "above the bound"],
    );
    assert!(!std::path::Path::new(&out).exists());
}

/// A point cloud (no faces) deforms with preservation off; the text report has no NaN where it
/// has no volume to compare against.
#[test]
fn a_point_cloud_report_prints_no_nan() {
    let env = Env::new("points");
    std::fs::write(
        env.dir.path("points.off"),
        "OFF\n4 0 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n",
    )
    .unwrap();
    let run = env
        .run(&[
            "deform",
            "points.off",
            "-o",
            "out.ply",
            "--preserve",
            "none",
            "--twist",
            "30",
        ])
        .ok();
    assert!(run.stdout.contains("plain FFD"), "{}", run.stdout);
    assert!(!run.stdout.contains("NaN"), "{}", run.stdout);
}

#[test]
fn a_face_split_glb_is_welded_for_info_and_deform_and_written_in_its_own_layout() {
    let env = Env::new("face-split");
    let split = split_faces(&icosphere(6, 1.0, DVec3::new(0.3, -0.2, 0.1)));
    let input = env.p("split.glb");
    write_mesh(&split, Path::new(&input)).unwrap();

    let info = env.run(&["info", &input]).ok();
    assert!(
        info.stdout.contains("closed                yes"),
        "{}",
        info.stdout
    );
    assert!(
        info.stdout
            .contains(&format!("{} as stored", split.vertex_count())),
        "{}",
        info.stdout
    );
    let j = env.run(&["info", &input, "--json"]).ok().json();
    assert_eq!(j["stored_vertices"], split.vertex_count());
    assert!(j["vertices"].as_u64().unwrap() < split.vertex_count() as u64 / 4);

    for ext in ["glb", "ply"] {
        let out = env.p(&format!("split-out.{ext}"));
        env.run(&["deform", &input, "-o", &out, "--twist", "60", "--dims", "6"])
            .ok();
        // Measured from the written file: its own (split) layout, a soup whose triangles
        // enclose the deformed volume.
        let written = read_mesh(Path::new(&out)).unwrap();
        assert_eq!(written.vertex_count(), split.vertex_count(), "{ext}");
        let stored = read_mesh(Path::new(&input)).unwrap();
        let (before, after) = (stored.signed_volume(), written.signed_volume());
        let bound = if ext == "glb" { 1e-6 } else { 1e-12 };
        assert!(rel(after, before) < bound, "{ext}: {before} -> {after}");
        assert!(written.positions != split.positions);
    }
    let bad = env.run(&["deform", &input, "-o", &env.p("x.glb"), "--weld", "0.5"]);
    assert_error(&bad, "invalid_argument", &["weld", "0.5"]);
}

#[test]
fn volume_each_keeps_each_sphere_and_the_gpu_refuses_it_by_name() {
    let env = Env::new("volume-each");
    let mut mesh = icosphere(5, 1.0, DVec3::new(-1.3, 0.0, 0.0));
    let other = icosphere(4, 0.5, DVec3::new(1.0, 0.1, 0.0));
    let (offset, faces_a) = (mesh.positions.len() as u32, mesh.triangles.len());
    mesh.positions.extend(other.positions);
    mesh.triangles
        .extend(other.triangles.iter().map(|t| t.map(|i| i + offset)));
    let input = env.p("two.off");
    write_mesh(&mesh, Path::new(&input)).unwrap();
    let out = env.p("two-out.off");
    let volumes = |m: &TriMesh| {
        let part = |faces: &[[u32; 3]]| TriMesh {
            positions: m.positions.clone(),
            triangles: faces.to_vec(),
        };
        [
            part(&m.triangles[..faces_a]).signed_volume(),
            part(&m.triangles[faces_a..]).signed_volume(),
        ]
    };
    let rest = volumes(&mesh);
    env.run(&[
        "deform", &input, "-o", &out, "--taper", "1.8", "--axis", "x", "--volume", "each",
    ])
    .ok();
    let after = volumes(&read_mesh(Path::new(&out)).unwrap());
    for k in 0..2 {
        assert!(
            rel(after[k], rest[k]) < 1e-12,
            "object {k}: {after:?} vs {rest:?}"
        );
    }
    let gpu = env.run(&[
        "deform",
        &input,
        "-o",
        &out,
        "--volume",
        "each",
        "--backend",
        "gpu",
    ]);
    assert_error(&gpu, "invalid_argument", &["volume", "2 objects", "CPU"]);
    let bad = env.run(&["deform", &input, "-o", &out, "--volume", "every"]);
    assert_error(&bad, "invalid_argument", &["--volume", "every"]);
}
