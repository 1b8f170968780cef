//! The documented limits (docs/limits.md, "Security and limits"), each refused with an error that names
//! the limit and the value; and a 2M-vertex mesh, which runs (or is refused cleanly) on the CPU
//! and on the GPU.
//!
//! The over-limit meshes here are zero-filled allocations of 1.2–2.4 GB that are never touched:
//! `vec![0; n]` of zeroable types is `calloc`, i.e. untouched zero pages, so they cost address
//! space but (almost) no memory, and the checks refuse them by length before reading them.

use std::sync::OnceLock;

use crate::common::*;
use isovol::corrector::{Correction, Deformer, MAX_CONSTRAINTS, PointConstraint, SurfacePoint};
use isovol::ffd::{Lattice, LatticeOptions, json, presets};
use isovol::mesh::io::{MAX_ELEMENTS, MAX_FILE_BYTES, MeshFormat, read_mesh_bytes};
use isovol::mesh::primitives::icosphere;
use isovol::mesh::{MAX_FACES, MAX_VERTICES, TriMesh};
use isovol::spline::{BasisKind, KnotKind, MAX_BSPLINE_DEGREE, MAX_POINTS, MIN_POINTS};
use isovol::{Axis, DVec3, Error};

/// `n` zero positions without touching their memory: `[f64; 3]` zeros are `calloc`ed, and
/// `DVec3` (`#[repr(C)]` x, y, z) has the same layout.
fn untouched_positions(n: usize) -> Vec<DVec3> {
    let zeros: Vec<[f64; 3]> = vec![[0.0; 3]; n];
    let mut zeros = std::mem::ManuallyDrop::new(zeros);
    assert_eq!(
        std::mem::size_of::<DVec3>(),
        std::mem::size_of::<[f64; 3]>()
    );
    assert_eq!(
        std::mem::align_of::<DVec3>(),
        std::mem::align_of::<[f64; 3]>()
    );
    // SAFETY: same size and alignment, every bit pattern of three f64 is a valid DVec3, and the
    // allocation is handed over whole (pointer, length, capacity).
    unsafe {
        Vec::from_raw_parts(
            zeros.as_mut_ptr().cast::<DVec3>(),
            zeros.len(),
            zeros.capacity(),
        )
    }
}

fn limit_error(result: isovol::Result<impl std::fmt::Debug>) -> (String, u64, u64) {
    match result {
        Err(Error::LimitExceeded { what, value, limit }) => (what, value, limit),
        other => panic!("expected LimitExceeded, got {other:?}"),
    }
}

#[test]
fn in_memory_meshes_past_the_counts_are_refused_by_name() {
    assert_eq!((MAX_VERTICES, MAX_FACES), (100_000_000, 100_000_000));
    assert_eq!(MAX_ELEMENTS, 100_000_000);

    let faces = TriMesh {
        positions: vec![DVec3::ZERO, DVec3::X, DVec3::Y],
        triangles: vec![[0u32; 3]; MAX_FACES + 1],
    };
    let expected = (
        "mesh faces".to_owned(),
        MAX_FACES as u64 + 1,
        MAX_FACES as u64,
    );
    assert_eq!(limit_error(faces.check()), expected);
    let message = faces.check().unwrap_err().to_string();
    assert_eq!(
        message,
        "mesh faces: 100000001 exceeds the limit of 100000000"
    );
    let lattice = Lattice::fit(DVec3::ZERO, DVec3::ONE, &LatticeOptions::default()).unwrap();
    assert_eq!(limit_error(Deformer::new(&faces, &lattice)), expected);
    assert_eq!(
        limit_error(isovol::mesh::io::write_mesh_bytes(&faces, MeshFormat::Obj)),
        expected
    );
    drop(faces);

    let vertices = TriMesh {
        positions: untouched_positions(MAX_VERTICES + 1),
        triangles: Vec::new(),
    };
    let expected = (
        "mesh vertices".to_owned(),
        MAX_VERTICES as u64 + 1,
        MAX_VERTICES as u64,
    );
    assert_eq!(limit_error(vertices.check()), expected);
    assert_eq!(limit_error(Deformer::new(&vertices, &lattice)), expected);
    assert_eq!(
        limit_error(TriMesh::new(vertices.positions, Vec::new())),
        expected
    );
}

fn parse_message(result: isovol::Result<TriMesh>) -> String {
    match result {
        Err(Error::Parse { message, .. }) => message,
        other => panic!("expected a parse error, got {other:?}"),
    }
}

#[test]
fn files_and_headers_past_the_limits_are_refused_by_name() {
    assert_eq!(MAX_FILE_BYTES, 2 << 30);
    // 2 GiB + 1 of untouched zeros: refused by size before any parsing, for every format.
    let huge = vec![0u8; MAX_FILE_BYTES as usize + 1];
    for format in MeshFormat::ALL {
        let m = parse_message(read_mesh_bytes(&huge, format));
        assert!(
            m.contains("file is 2147483649 bytes, larger than the limit of 2147483648 bytes"),
            "{format}: {m}"
        );
    }
    drop(huge);

    let over = MAX_ELEMENTS + 1;
    let m = parse_message(read_mesh_bytes(
        format!("OFF\n{over} 1 0\n").as_bytes(),
        MeshFormat::Off,
    ));
    assert!(
        m.contains("header declares 100000001 vertices, more than the limit of 100000000"),
        "{m}"
    );
    let m = parse_message(read_mesh_bytes(
        format!("OFF\n3 {over} 0\n").as_bytes(),
        MeshFormat::Off,
    ));
    assert!(
        m.contains("100000001 faces, more than the limit of 100000000"),
        "{m}"
    );
    let ply = format!(
        "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
         property float z\nelement face {over}\nproperty list uchar int vertex_indices\nend_header\n"
    );
    let m = parse_message(read_mesh_bytes(ply.as_bytes(), MeshFormat::Ply));
    assert!(
        m.contains("100000001 `face` elements, more than the limit of 100000000"),
        "{m}"
    );
    let mut stl = vec![0u8; 84];
    stl[80..].copy_from_slice(&(over as u32).to_le_bytes());
    let m = parse_message(read_mesh_bytes(&stl, MeshFormat::Stl));
    assert!(
        m.contains("100000001 triangles, more than the limit of 100000000"),
        "{m}"
    );
    let gltf = format!(
        r#"{{"asset":{{"version":"2.0"}},"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}}}}]}}],
        "accessors":[{{"bufferView":0,"componentType":5126,"count":{over},"type":"VEC3","min":[0,0,0],"max":[0,0,0]}}],
        "bufferViews":[{{"buffer":0,"byteLength":12}}],
        "buffers":[{{"byteLength":12,"uri":"data:application/octet-stream;base64,AAAAAAAAAAAAAAAA"}}]}}"#
    );
    let m = parse_message(read_mesh_bytes(gltf.as_bytes(), MeshFormat::Gltf));
    assert!(
        m.contains("POSITION accessor 0 has 100000001 values, more than the limit of 100000000"),
        "{m}"
    );
}

#[test]
fn gltf_external_buffers_stay_in_the_files_directory() {
    let dir = TempDir::new("limits-gltf");
    std::fs::create_dir_all(dir.path("sub")).unwrap();
    // A valid 12-byte buffer (one vertex at the origin) next to, below and above the file.
    for place in ["b.bin", "sub/b.bin"] {
        std::fs::write(dir.path(place), [0u8; 12]).unwrap();
    }
    let gltf = |uri: &str| {
        format!(
            r#"{{"asset":{{"version":"2.0"}},"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}},"mode":0}}]}}],
            "accessors":[{{"bufferView":0,"componentType":5126,"count":1,"type":"VEC3","min":[0,0,0],"max":[0,0,0]}}],
            "bufferViews":[{{"buffer":0,"byteLength":12}}],"buffers":[{{"byteLength":12,"uri":"{uri}"}}]}}"#
        )
    };
    let read = |uri: &str| {
        let path = dir.path("sub/m.gltf");
        std::fs::write(&path, gltf(uri)).unwrap();
        isovol::mesh::io::read_mesh(&path)
    };
    assert_eq!(read("b.bin").unwrap().vertex_count(), 1);
    assert_eq!(read("./b.bin").unwrap().vertex_count(), 1);
    let outside = dir.path("b.bin").display().to_string();
    for uri in [
        "../b.bin",
        "sub/../../b.bin",
        &outside,
        &format!("file://{outside}"),
        "%2E%2E/b.bin",
    ] {
        let m = parse_message(read(uri));
        assert!(
            m.contains(
                "is not inside the glTF file's directory (absolute paths and `..` are refused)"
            ),
            "{uri}: {m}"
        );
    }
}

/// A `POSITION` accessor without a buffer view is implicit zeros plus sparse substitutions: a
/// 478-byte document asked for 50M vertices (1.8 GB resident when read). Implicit values are
/// now limited to one per byte of the document; a small one still reads.
#[test]
fn gltf_implicit_values_are_bounded_by_the_file() {
    let doc = |count: usize| {
        format!(
            r#"{{"asset":{{"version":"2.0"}},"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}},"mode":0}}]}}],
"accessors":[{{"componentType":5126,"count":{count},"type":"VEC3","min":[0,0,0],"max":[1,2,3],
 "sparse":{{"count":1,"indices":{{"bufferView":0,"componentType":5125}},"values":{{"bufferView":1}}}}}}],
"bufferViews":[{{"buffer":0,"byteLength":4}},{{"buffer":0,"byteOffset":4,"byteLength":12}}],
"buffers":[{{"byteLength":16,"uri":"data:application/octet-stream;base64,AAAAAAAAgD8AAABAAABAQA=="}}]}}"#
        )
    };
    let big = doc(50_000_000);
    let m = parse_message(read_mesh_bytes(big.as_bytes(), MeshFormat::Gltf));
    assert!(
        m.contains(&format!(
            "POSITION accessor 0 has 50000000 implicit (zero) values, no bufferView: more than one \
             per byte of the {}-byte file",
            big.len()
        )),
        "{m}"
    );
    let small = read_mesh_bytes(doc(100).as_bytes(), MeshFormat::Gltf).unwrap();
    assert_eq!(small.vertex_count(), 100);
    assert_eq!(small.positions[0], DVec3::new(1.0, 2.0, 3.0));
    assert_eq!(small.positions[99], DVec3::ZERO);
}

fn lattice_field(result: isovol::Result<Lattice>) -> (String, String) {
    match result {
        Err(Error::Lattice { field, message }) => (field, message),
        other => panic!("expected a lattice error, got {other:?}"),
    }
}

#[test]
fn lattice_dims_and_degrees_past_the_limits_are_refused_by_name() {
    assert_eq!((MIN_POINTS, MAX_POINTS, MAX_BSPLINE_DEGREE), (2, 64, 5));
    let frame = isovol::ffd::Frame::axis_aligned(DVec3::ZERO, DVec3::ONE);
    let bspline = BasisKind::BSpline(KnotKind::Uniform);
    for (dims, field, value) in [
        ([1, 4, 4], "dims[0]", "1"),
        ([4, 65, 4], "dims[1]", "65"),
        ([4, 4, 1000], "dims[2]", "1000"),
    ] {
        let (f, m) = lattice_field(Lattice::new(frame, dims, bspline, [1; 3]));
        assert_eq!(f, field);
        assert!(
            m.starts_with(&format!("{value} control points; each axis takes 2..=64")),
            "{m}"
        );
    }
    for (degree, field, value) in [([0, 3, 3], "degree[0]", 0), ([3, 3, 6], "degree[2]", 6)] {
        let (f, m) = lattice_field(Lattice::new(frame, [8; 3], bspline, degree));
        assert_eq!(f, field);
        assert_eq!(m, format!("B-spline degree {value}; supported are 1..=5"));
    }
    let (f, m) = lattice_field(Lattice::new(frame, [4, 8, 4], bspline, [3, 5, 5]));
    assert_eq!(
        (f.as_str(), m.as_str()),
        (
            "dims[2]",
            "4 control points are too few for degree 5 (need at least 6)"
        )
    );
    // Bernstein: degree = points − 1, so at most 64 points (degree 63) per axis.
    let (f, m) = lattice_field(Lattice::new(
        frame,
        [4, 4, 4],
        BasisKind::Bernstein,
        [3, 2, 3],
    ));
    assert_eq!(
        (f.as_str(), m.as_str()),
        (
            "degree[1]",
            "Bernstein degree must be points - 1 = 3, got 2"
        )
    );
    let (f, _) = lattice_field(Lattice::new(
        frame,
        [65, 2, 2],
        BasisKind::Bernstein,
        [64, 1, 1],
    ));
    assert_eq!(f, "dims[0]");

    // The extremes that are allowed work: 64 points per axis of every kind, and a degree-63
    // Bernstein axis is still the identity at rest and a partition of unity.
    let at_limit = Lattice::new(frame, [64, 2, 2], BasisKind::Bernstein, [63, 1, 1]).unwrap();
    for t in [0.0, 0.013, 0.5, 0.77, 1.0] {
        let p = DVec3::new(t, 0.5, 0.5);
        assert_eq!(at_limit.deform_point(p), p);
        let sum: f64 = at_limit.basis_row(p).iter().map(|(_, b)| b).sum();
        assert!((sum - 1.0).abs() < 1e-13, "{sum}");
        let j = at_limit.jacobian(p);
        assert!((j.determinant() - 1.0).abs() < 1e-9, "{}", j.determinant());
    }
    let big = Lattice::new(
        frame,
        [64; 3],
        BasisKind::BSpline(KnotKind::Clamped),
        [5; 3],
    )
    .unwrap();
    assert_eq!(big.node_count(), 262_144);

    // The same limits through the file format, by JSON field.
    let mut text = json::to_json(&Lattice::new(frame, [2; 3], bspline, [1; 3]).unwrap());
    text = text.replacen("\"dims\":[2,2,2]", "\"dims\":[2,65,2]", 1);
    let (f, m) = lattice_field(json::from_json(&text));
    assert_eq!(
        (f.as_str(), m.as_str()),
        ("dims[1]", "65 control points; each axis takes 2..=64")
    );
}

#[test]
fn too_many_drags_are_refused_by_name() {
    let mesh = icosphere(8, 1.0, DVec3::ZERO);
    let lattice = fit(&mesh, &LatticeOptions::default());
    let mut correction = Correction::default();
    for k in 0..=MAX_CONSTRAINTS {
        let source = SurfacePoint::Vertex(k as u32);
        correction.constraints.push(PointConstraint {
            source,
            target: mesh.positions[k],
        });
    }
    let mut d = Deformer::new(&mesh, &lattice).unwrap();
    assert_eq!(
        limit_error(d.solve(&lattice, &correction)),
        ("drag constraints".to_owned(), 65, 64)
    );
}

/// The ~2M-vertex icosphere (frequency 448: 2,007,042 vertices, 4,014,080 faces), built once.
fn two_million() -> &'static TriMesh {
    static MESH: OnceLock<TriMesh> = OnceLock::new();
    MESH.get_or_init(|| {
        let m = icosphere(448, 1.0, DVec3::ZERO);
        assert_eq!((m.vertex_count(), m.face_count()), (2_007_042, 4_014_080));
        m
    })
}

fn two_million_lattice(mesh: &TriMesh) -> Lattice {
    let mut lattice = fit(mesh, &LatticeOptions::default());
    presets::squash(&mut lattice, Axis::W, 0.7);
    presets::twist(&mut lattice, Axis::W, 60.0);
    lattice
}

#[test]
fn two_million_vertices_on_the_cpu() {
    let mesh = two_million();
    let lattice = two_million_lattice(mesh);
    let t = std::time::Instant::now();
    let mut d = Deformer::new(mesh, &lattice).unwrap();
    let setup = t.elapsed();
    let s = d.solve(&lattice, &Correction::default()).unwrap();
    eprintln!(
        "2M vertices, CPU: setup {:.0} ms, frame {:.1} ms, relative error {:.1e}",
        setup.as_secs_f64() * 1e3,
        s.report.times.total_ms,
        s.report.relative_error
    );
    assert!((s.report.plain_volume / s.report.rest_volume - 0.7).abs() < 0.01);
    assert!(
        s.report.relative_error <= 1e-12,
        "{:e}",
        s.report.relative_error
    );
    assert_eq!(s.report.inside_vertices, mesh.vertex_count());
}

/// The same mesh on the GPU: on lavapipe in CI (the adapter `.ci/run` installs; like every GPU
/// test it fails without an adapter unless ISOVOL_ALLOW_NO_GPU=1). It must either run within
/// the GPU accuracy bound or be refused up front with `GpuLimit` (an adapter whose storage
/// bindings cannot hold it).
#[cfg(all(feature = "gpu", not(target_arch = "wasm32")))]
#[test]
fn gpu_two_million_vertices_run_or_are_refused() {
    let ctx = match pollster::block_on(isovol::gpu::request_device()) {
        Ok(c) => c,
        Err(e) if std::env::var_os("ISOVOL_ALLOW_NO_GPU").is_some() => {
            eprintln!("skipping GPU test: {e}");
            return;
        }
        Err(e) => panic!(
            "no GPU adapter ({e}); install mesa-vulkan-drivers (lavapipe) or set ISOVOL_ALLOW_NO_GPU=1"
        ),
    };
    let mesh = two_million();
    let lattice = two_million_lattice(mesh);
    match isovol::gpu::GpuDeformer::new(&ctx.device, &ctx.queue, mesh, &lattice) {
        Ok(mut gpu) => {
            let s = pollster::block_on(gpu.solve(&lattice, &Correction::default())).unwrap();
            eprintln!(
                "2M vertices, GPU ({}): relative error {:.1e}",
                ctx.adapter.name, s.report.relative_error
            );
            assert!(
                s.report.relative_error <= 1e-5,
                "{:e}",
                s.report.relative_error
            );
            assert!(s.positions.iter().all(|p| p.is_finite()));
        }
        Err(Error::GpuLimit {
            what,
            needed,
            limit,
        }) => {
            eprintln!(
                "2M vertices refused by {}: {what} needs {needed}, limit {limit}",
                ctx.adapter.name
            );
            assert!(needed > limit);
        }
        Err(e) => panic!("neither ran nor refused cleanly: {e}"),
    }
}
