//! Mesh file I/O: round trips through every format, glTF scene graphs and external buffers, the
//! format variants readers meet in the wild, and malformed input.

use std::path::PathBuf;

use isovol::mesh::TriMesh;
use isovol::mesh::io::{
    MeshFormat, read_mesh, read_mesh_bytes, write_mesh, write_mesh_bytes, write_ply_ascii,
};
use isovol::mesh::primitives::{icosphere, torus};
use isovol::{DVec3, Error};

fn test_meshes() -> [(&'static str, TriMesh); 2] {
    [
        // Off-centre, so that positions use all of their bits.
        ("icosphere", icosphere(8, 1.3, DVec3::new(0.1, -0.2, 0.3))),
        ("torus", torus(2.0, 0.7, 48, 24)),
    ]
}

/// A fresh directory under the system temp dir, unique to this process and test.
fn temp_dir(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("isovol-mesh-io-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn relative_error(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn f64_formats_round_trip_bit_exactly() {
    for (name, mesh) in test_meshes() {
        let encodings: [(&str, Vec<u8>); 4] = [
            ("OBJ", write_mesh_bytes(&mesh, MeshFormat::Obj).unwrap()),
            ("OFF", write_mesh_bytes(&mesh, MeshFormat::Off).unwrap()),
            ("PLY", write_mesh_bytes(&mesh, MeshFormat::Ply).unwrap()),
            ("ASCII PLY", write_ply_ascii(&mesh).unwrap()),
        ];
        for (label, bytes) in encodings {
            let format = MeshFormat::detect(&bytes, None).unwrap();
            let back = read_mesh_bytes(&bytes, format).unwrap();
            assert_eq!(back.vertex_count(), mesh.vertex_count(), "{name} {label}");
            assert_eq!(back.face_count(), mesh.face_count(), "{name} {label}");
            assert_eq!(back.triangles, mesh.triangles, "{name} {label}");
            // Bit-exact: compare the bit patterns, so that even -0.0 vs 0.0 would show.
            let bits = |m: &TriMesh| {
                m.positions
                    .iter()
                    .map(|p| p.to_array().map(f64::to_bits))
                    .collect::<Vec<_>>()
            };
            assert_eq!(bits(&back), bits(&mesh), "{name} {label}");
            let (v0, v1) = (mesh.signed_volume(), back.signed_volume());
            assert!(
                relative_error(v1, v0) <= 1e-12,
                "{name} {label}: {v1} vs {v0}"
            );
        }
    }
}

#[test]
fn f32_formats_round_trip_to_f32_precision() {
    for (name, mesh) in test_meshes() {
        for format in [MeshFormat::Glb, MeshFormat::Gltf, MeshFormat::Stl] {
            let bytes = write_mesh_bytes(&mesh, format).unwrap();
            assert_eq!(
                MeshFormat::detect(&bytes, None).unwrap(),
                format,
                "{name} {format}"
            );
            let back = read_mesh_bytes(&bytes, format).unwrap();
            // Every test vertex has a distinct f32 position, so STL's welding restores the count.
            assert_eq!(back.vertex_count(), mesh.vertex_count(), "{name} {format}");
            assert_eq!(back.face_count(), mesh.face_count(), "{name} {format}");
            let (v0, v1) = (mesh.signed_volume(), back.signed_volume());
            assert!(
                relative_error(v1, v0) <= 1e-6,
                "{name} {format}: {v1} vs {v0}"
            );
            if format != MeshFormat::Stl {
                assert_eq!(back.triangles, mesh.triangles, "{name} {format}");
                for (a, b) in back.positions.iter().zip(&mesh.positions) {
                    assert_eq!(
                        *a,
                        b.as_vec3().as_dvec3(),
                        "{name} {format}: exactly the f32 rounding"
                    );
                }
            }
        }
    }
}

#[test]
fn files_round_trip_through_paths() {
    let dir = temp_dir("paths");
    let (_, mesh) = &test_meshes()[0];
    for format in MeshFormat::ALL {
        let path = dir.join(format!("mesh.{}", format.extension()));
        write_mesh(mesh, &path).unwrap();
        let back = read_mesh(&path).unwrap();
        assert_eq!(
            (back.vertex_count(), back.face_count()),
            (mesh.vertex_count(), mesh.face_count()),
            "{format}"
        );
    }
    // The content decides, not a misleading extension.
    let misnamed = dir.join("really-off.obj");
    std::fs::copy(dir.join("mesh.off"), &misnamed).unwrap();
    assert_eq!(
        read_mesh(&misnamed).unwrap(),
        read_mesh(&dir.join("mesh.off")).unwrap()
    );
    match write_mesh(mesh, &dir.join("mesh.xyz")) {
        Err(Error::UnsupportedFormat(m)) => assert!(m.contains("mesh.xyz"), "{m}"),
        other => panic!("{other:?}"),
    }
    match read_mesh(&dir.join("missing.obj")) {
        Err(Error::Io { path, .. }) => assert!(path.ends_with("missing.obj"), "{path}"),
        other => panic!("{other:?}"),
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The unit cube as glTF binary data: 8 f32 VEC3 positions, then 36 u16 indices.
fn cube_buffer() -> Vec<u8> {
    let cube = isovol::mesh::primitives::unit_cube();
    let mut bin = Vec::new();
    for p in &cube.positions {
        for c in p.to_array() {
            bin.extend_from_slice(&(c as f32).to_le_bytes());
        }
    }
    for i in cube.triangles.iter().flatten() {
        bin.extend_from_slice(&(*i as u16).to_le_bytes());
    }
    assert_eq!(bin.len(), 96 + 72);
    bin
}

/// A glTF document drawing the cube mesh once per node in `nodes` (a JSON array), with the
/// scene's roots `roots` and the buffer at `uri`.
fn cube_gltf(nodes: &str, roots: &str, uri: &str) -> String {
    format!(
        r#"{{
  "asset": {{ "version": "2.0" }},
  "scene": 0,
  "scenes": [{{ "nodes": {roots} }}],
  "nodes": {nodes},
  "meshes": [{{ "primitives": [{{ "attributes": {{ "POSITION": 0 }}, "indices": 1 }}] }}],
  "accessors": [
    {{ "bufferView": 0, "componentType": 5126, "count": 8, "type": "VEC3",
      "min": [0, 0, 0], "max": [1, 1, 1] }},
    {{ "bufferView": 1, "componentType": 5123, "count": 36, "type": "SCALAR" }}
  ],
  "bufferViews": [
    {{ "buffer": 0, "byteOffset": 0, "byteLength": 96 }},
    {{ "buffer": 0, "byteOffset": 96, "byteLength": 72 }}
  ],
  "buffers": [{{ "byteLength": 168, "uri": "{uri}" }}]
}}"#
    )
}

fn data_uri() -> String {
    format!(
        "data:application/octet-stream;base64,{}",
        base64::encode(cube_buffer())
    )
}

#[test]
fn gltf_node_hierarchy_places_every_instance() {
    // Node 0: scale 2, then 90° about z, then +10 in x: the cube becomes [8,10]×[0,2]×[0,2].
    // Node 2 (translation +5 in z) holds node 1 (a mirror in z): [0,1]×[0,1]×[4,5].
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let nodes = format!(
        r#"[
          {{ "mesh": 0, "translation": [10, 0, 0], "rotation": [0, 0, {h}, {h}], "scale": [2, 2, 2] }},
          {{ "mesh": 0, "scale": [1, 1, -1] }},
          {{ "translation": [0, 0, 5], "children": [1] }}
        ]"#
    );
    let json = cube_gltf(&nodes, "[0, 2]", &data_uri());
    let mesh = read_mesh_bytes(json.as_bytes(), MeshFormat::Gltf).unwrap();
    assert_eq!((mesh.vertex_count(), mesh.face_count()), (16, 24));
    let (lo, hi) = mesh.bounds().unwrap();
    assert!(lo.abs_diff_eq(DVec3::new(0.0, 0.0, 0.0), 1e-6), "{lo}");
    assert!(hi.abs_diff_eq(DVec3::new(10.0, 2.0, 5.0), 1e-6), "{hi}");
    let first = TriMesh {
        positions: mesh.positions[..8].to_vec(),
        triangles: mesh.triangles[..12].to_vec(),
    };
    let (lo, hi) = first.bounds().unwrap();
    assert!(
        lo.abs_diff_eq(DVec3::new(8.0, 0.0, 0.0), 1e-6)
            && hi.abs_diff_eq(DVec3::new(10.0, 2.0, 2.0), 1e-6)
    );
    // 8 for the scaled cube plus 1 for the mirrored one: the mirror's winding was flipped.
    let v = isovol::mesh::validate(&mesh);
    assert!(v.closed, "{v:?}");
    assert_eq!(v.shells, 2);
    assert!(
        (v.signed_volume.unwrap() - 9.0).abs() < 1e-5,
        "{:?}",
        v.signed_volume
    );
}

#[test]
fn gltf_mirror_matrix_keeps_volume_positive() {
    // A column-major matrix mirroring x and translating by (3, 0, 0).
    let nodes = r#"[{ "mesh": 0, "matrix": [-1,0,0,0, 0,1,0,0, 0,0,1,0, 3,0,0,1] }]"#;
    let mesh = read_mesh_bytes(
        cube_gltf(nodes, "[0]", &data_uri()).as_bytes(),
        MeshFormat::Gltf,
    )
    .unwrap();
    let (lo, hi) = mesh.bounds().unwrap();
    assert_eq!(
        (lo, hi),
        (DVec3::new(2.0, 0.0, 0.0), DVec3::new(3.0, 1.0, 1.0))
    );
    assert!(
        (mesh.signed_volume() - 1.0).abs() < 1e-12,
        "{}",
        mesh.signed_volume()
    );
}

#[test]
fn gltf_with_an_adjacent_bin_file() {
    let dir = temp_dir("gltf-bin");
    let json = cube_gltf(r#"[{ "mesh": 0 }]"#, "[0]", "cube%20data.bin");
    std::fs::write(dir.join("cube.gltf"), &json).unwrap();
    std::fs::write(dir.join("cube data.bin"), cube_buffer()).unwrap();
    let mesh = read_mesh(&dir.join("cube.gltf")).unwrap();
    assert_eq!((mesh.vertex_count(), mesh.face_count()), (8, 12));
    assert!((mesh.signed_volume() - 1.0).abs() < 1e-12);
    // From bytes there is no directory to resolve the buffer against.
    match read_mesh_bytes(json.as_bytes(), MeshFormat::Gltf) {
        Err(Error::Parse {
            format: "glTF",
            message,
        }) => {
            assert!(
                message.contains("external file \"cube%20data.bin\""),
                "{message}"
            )
        }
        other => panic!("{other:?}"),
    }
    std::fs::remove_file(dir.join("cube data.bin")).unwrap();
    match read_mesh(&dir.join("cube.gltf")) {
        Err(Error::Io { path, .. }) => assert!(path.contains("cube data.bin"), "{path}"),
        other => panic!("{other:?}"),
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn gltf_strips_fans_points_and_lines() {
    // Four vertices of a unit square; one primitive per mode, none indexed except the fan.
    let mut bin = Vec::new();
    for p in [[0f32, 0., 0.], [1., 0., 0.], [0., 1., 0.], [1., 1., 0.]] {
        for c in p {
            bin.extend_from_slice(&c.to_le_bytes());
        }
    }
    for i in [0u32, 1, 3, 2] {
        bin.extend_from_slice(&i.to_le_bytes());
    }
    let json = format!(
        r#"{{ "asset": {{ "version": "2.0" }},
  "meshes": [{{ "primitives": [
    {{ "attributes": {{ "POSITION": 0 }}, "mode": 5 }},
    {{ "attributes": {{ "POSITION": 0 }}, "mode": 6, "indices": 1 }},
    {{ "attributes": {{ "POSITION": 0 }}, "mode": 0 }},
    {{ "attributes": {{ "POSITION": 0 }}, "mode": 1 }}
  ] }}],
  "accessors": [
    {{ "bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0,0,0], "max": [1,1,0] }},
    {{ "bufferView": 1, "componentType": 5125, "count": 4, "type": "SCALAR" }}
  ],
  "bufferViews": [{{ "buffer": 0, "byteLength": 48 }}, {{ "buffer": 0, "byteOffset": 48, "byteLength": 16 }}],
  "buffers": [{{ "byteLength": 64, "uri": "data:application/octet-stream;base64,{}" }}]
}}"#,
        base64::encode(&bin)
    );
    // No scene and no nodes: every mesh is read untransformed.
    let mesh = read_mesh_bytes(json.as_bytes(), MeshFormat::Gltf).unwrap();
    // Strip and fan: 4 vertices and 2 triangles each; points: 4 vertices; lines: nothing.
    assert_eq!(mesh.vertex_count(), 12);
    assert_eq!(mesh.triangles, [[0, 1, 2], [1, 3, 2], [4, 5, 7], [4, 7, 6]]);
}

/// A binary STL of one triangle with the given 80-byte header prefix.
fn binary_stl(header: &[u8]) -> Vec<u8> {
    let mut b = vec![0u8; 80];
    b[..header.len()].copy_from_slice(header);
    b.extend_from_slice(&1u32.to_le_bytes());
    for v in [0f32, 0., 1., 0., 0., 0., 1., 0., 0., 0., 1., 0.] {
        b.extend_from_slice(&v.to_le_bytes());
    }
    b.extend_from_slice(&[0, 0]);
    b
}

#[test]
fn stl_ascii_and_binary() {
    let ascii = b"solid tri\n  facet normal 0 0 1\n    outer loop\n      vertex 0 0 0\n      vertex 1 0 0\n\
        vertex 0 1 0\n    endloop\n  endfacet\nendsolid tri\n";
    assert_eq!(MeshFormat::detect(ascii, None).unwrap(), MeshFormat::Stl);
    let a = read_mesh_bytes(ascii, MeshFormat::Stl).unwrap();
    assert_eq!(
        (a.vertex_count(), a.triangles.clone()),
        (3, vec![[0, 1, 2]])
    );
    for header in [&b"binary"[..], b"solid exported by a CAD tool"] {
        let bin = binary_stl(header);
        assert_eq!(MeshFormat::detect(&bin, None).unwrap(), MeshFormat::Stl);
        assert_eq!(
            read_mesh_bytes(&bin, MeshFormat::Stl).unwrap(),
            a,
            "{}",
            header.escape_ascii()
        );
    }
}

#[test]
fn stl_welds_a_closed_solid() {
    let mesh = isovol::mesh::primitives::unit_cube();
    let back = read_mesh_bytes(
        &write_mesh_bytes(&mesh, MeshFormat::Stl).unwrap(),
        MeshFormat::Stl,
    )
    .unwrap();
    let v = isovol::mesh::validate(&back);
    assert_eq!((v.vertices, v.faces), (8, 12));
    assert!(v.closed);
    assert!((v.signed_volume.unwrap() - 1.0).abs() < 1e-12);
}

fn ply_header(format: &str, coord: &str) -> String {
    format!(
        "ply\nformat {format} 1.0\nelement vertex 4\nproperty {coord} x\nproperty {coord} y\n\
         property {coord} z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n"
    )
}

const TETRA: [[f64; 3]; 4] = [
    [0.0, 0.0, 0.0],
    [1.0, 0.0, 0.0],
    [0.0, 1.0, 0.0],
    [0.1, 0.2, 1.0],
];
const TETRA_FACES: [[i32; 3]; 2] = [[0, 2, 1], [0, 1, 3]];

#[test]
fn ply_ascii_and_binary_float_and_double() {
    let mut ascii = ply_header("ascii", "float").into_bytes();
    ascii.extend_from_slice(b"0 0 0\n1 0 0\n0 1 0\n0.1 0.2 1\n3 0 2 1\n3 0 1 3\n");
    let mut le_float = ply_header("binary_little_endian", "float").into_bytes();
    let mut le_double = ply_header("binary_little_endian", "double").into_bytes();
    let mut be_float = ply_header("binary_big_endian", "float").into_bytes();
    for p in TETRA {
        for c in p {
            le_float.extend_from_slice(&(c as f32).to_le_bytes());
            le_double.extend_from_slice(&c.to_le_bytes());
            be_float.extend_from_slice(&(c as f32).to_be_bytes());
        }
    }
    for f in TETRA_FACES {
        le_float.push(3);
        le_double.push(3);
        be_float.push(3);
        for i in f {
            le_float.extend_from_slice(&i.to_le_bytes());
            le_double.extend_from_slice(&i.to_le_bytes());
            be_float.extend_from_slice(&i.to_be_bytes());
        }
    }
    let expected_f32 = TETRA.map(|p| DVec3::from_array(p.map(|c| f64::from(c as f32))));
    for (label, bytes, positions) in [
        ("ascii float", &ascii, expected_f32),
        ("binary LE float", &le_float, expected_f32),
        ("binary BE float", &be_float, expected_f32),
        ("binary LE double", &le_double, TETRA.map(DVec3::from_array)),
    ] {
        assert_eq!(
            MeshFormat::detect(bytes, None).unwrap(),
            MeshFormat::Ply,
            "{label}"
        );
        let m = read_mesh_bytes(bytes, MeshFormat::Ply).unwrap();
        assert_eq!(m.positions, positions, "{label}");
        assert_eq!(m.triangles, [[0, 2, 1], [0, 1, 3]], "{label}");
    }
}

#[test]
fn obj_quads_and_pentagon_are_triangulated() {
    let obj = b"# a box-ish shape\nmtllib none.mtl\no part\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n\
        v 0.5 1.5 0\nv 0 0 1\nv 1 0 1\nvn 0 0 1\nvt 0 0\nusemtl x\ns off\n\
        f 1/1/1 2/1/1 3/1/1 4/1/1\ng side\nf 1//1 2//1 7//1 6//1\nf 1 2 3 5 4\nf -1 -2 -3\n";
    let m = read_mesh_bytes(obj, MeshFormat::Obj).unwrap();
    assert_eq!(m.vertex_count(), 7);
    // Two quads (2 each), a pentagon (3) and a triangle (1).
    assert_eq!(m.face_count(), 8);
    assert_eq!(&m.triangles[4..7], [[0, 1, 2], [0, 2, 4], [0, 4, 3]]);
    assert_eq!(m.triangles[7], [6, 5, 4]);
}

#[test]
fn point_clouds_load() {
    let cases: [(MeshFormat, &[u8]); 3] = [
        (MeshFormat::Obj, b"v 1 2 3\nv 4 5 6\nv 7 8 9\n"),
        (MeshFormat::Off, b"OFF\n3 0 0\n1 2 3\n4 5 6\n7 8 9\n"),
        (
            MeshFormat::Ply,
            b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
              property float z\nend_header\n1 2 3\n4 5 6\n7 8 9\n",
        ),
    ];
    for (format, bytes) in cases {
        let m = read_mesh_bytes(bytes, format).unwrap();
        assert_eq!((m.vertex_count(), m.face_count()), (3, 0), "{format}");
        assert_eq!(m.positions[2], DVec3::new(7.0, 8.0, 9.0), "{format}");
    }
    let cloud = TriMesh {
        positions: vec![DVec3::X, DVec3::Y],
        triangles: vec![],
    };
    for format in MeshFormat::ALL {
        if format == MeshFormat::Stl {
            continue; // STL has no vertices without triangles.
        }
        let back = read_mesh_bytes(&write_mesh_bytes(&cloud, format).unwrap(), format).unwrap();
        assert_eq!(back, cloud, "{format}");
    }
}

/// The error's message, checking the variant.
fn parse_error(result: isovol::Result<TriMesh>) -> String {
    match result {
        Err(Error::Parse { message, .. }) => message,
        other => panic!("expected a parse error, got {other:?}"),
    }
}

fn invalid_mesh(result: isovol::Result<TriMesh>) -> String {
    match result {
        Err(Error::InvalidMesh(message)) => message,
        other => panic!("expected an invalid-mesh error, got {other:?}"),
    }
}

#[test]
fn empty_input_is_an_error_in_every_format() {
    for format in MeshFormat::ALL {
        let m = parse_error(read_mesh_bytes(b"", format));
        assert!(m.contains("empty input"), "{format}: {m}");
    }
    assert!(matches!(
        MeshFormat::detect(b"", None),
        Err(Error::UnsupportedFormat(_))
    ));
    assert!(matches!(
        MeshFormat::detect(b"\0\x01\x02 binary junk", Some("junk.bin")),
        Err(Error::UnsupportedFormat(_))
    ));
}

#[test]
fn truncated_glb() {
    let glb = write_mesh_bytes(&test_meshes()[0].1, MeshFormat::Glb).unwrap();
    for cut in [5, 30, glb.len() / 2, glb.len() - 4] {
        let m = parse_error(read_mesh_bytes(&glb[..cut], MeshFormat::Glb));
        assert!(
            m.contains("truncated") || m.contains("length"),
            "cut at {cut}: {m}"
        );
    }
}

#[test]
fn truncated_binary_stl() {
    let stl = write_mesh_bytes(&test_meshes()[1].1, MeshFormat::Stl).unwrap();
    let m = parse_error(read_mesh_bytes(&stl[..stl.len() - 10], MeshFormat::Stl));
    assert!(
        m.contains("header says 2304 triangles (115284 bytes) but the file has 115274 bytes"),
        "{m}"
    );
    let m = parse_error(read_mesh_bytes(&stl[..40], MeshFormat::Stl));
    assert!(m.contains("shorter than its 84-byte header"), "{m}");
}

#[test]
fn ply_face_index_out_of_range() {
    let mut ply = ply_header("ascii", "float").into_bytes();
    ply.extend_from_slice(b"0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 4\n");
    let m = invalid_mesh(read_mesh_bytes(&ply, MeshFormat::Ply));
    assert!(
        m.contains("`face` 1 refers to vertex 4 but the file has 4 vertices"),
        "{m}"
    );
}

#[test]
fn off_with_too_few_vertices() {
    let m = parse_error(read_mesh_bytes(
        b"OFF\n8 6 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n",
        MeshFormat::Off,
    ));
    assert!(
        m.contains("header says 8 vertices but file ends after 5"),
        "{m}"
    );
}

#[test]
fn obj_with_a_nan_coordinate() {
    let m = invalid_mesh(read_mesh_bytes(
        b"v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n",
        MeshFormat::Obj,
    ));
    assert!(m.contains("vertex 1 has a non-finite coordinate"), "{m}");
}

#[test]
fn off_header_claiming_four_billion_vertices() {
    // 18 bytes that would need ~96 GB if the count were trusted.
    let m = parse_error(read_mesh_bytes(b"OFF\n4000000000 1 0", MeshFormat::Off));
    assert!(
        m.contains("4000000000 vertices, more than the limit of 100000000"),
        "{m}"
    );
    // Just under the limit, the reservation is bounded by the input size instead.
    let m = parse_error(read_mesh_bytes(b"OFF\n99999999 1 0\n", MeshFormat::Off));
    assert!(
        m.contains("header says 99999999 vertices but file ends after 0"),
        "{m}"
    );
}

#[test]
fn garbage_never_panics() {
    // Deterministic pseudo-random bytes, and every prefix of a valid file of each format.
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut noise = vec![0u8; 4096];
    for b in &mut noise {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        *b = state as u8;
    }
    let small = isovol::mesh::primitives::unit_cube();
    for format in MeshFormat::ALL {
        let _ = read_mesh_bytes(&noise, format);
        let valid = match format {
            MeshFormat::Ply => write_ply_ascii(&small).unwrap(),
            _ => write_mesh_bytes(&small, format).unwrap(),
        };
        for cut in 0..valid.len() {
            let _ = read_mesh_bytes(&valid[..cut], format);
        }
        let binary_ply = write_mesh_bytes(&small, MeshFormat::Ply).unwrap();
        for cut in 0..binary_ply.len() {
            let _ = read_mesh_bytes(&binary_ply[..cut], MeshFormat::Ply);
        }
    }
}

#[test]
fn gltf_malformed_documents_are_errors() {
    let good = cube_gltf(r#"[{ "mesh": 0 }]"#, "[0]", &data_uri());
    assert!(read_mesh_bytes(good.as_bytes(), MeshFormat::Gltf).is_ok());
    let cases: [(&str, &str, &str); 11] = [
        (
            r#""count": 36"#,
            r#""count": 0"#,
            "indices accessor 1 has count 0",
        ),
        (
            r#""count": 8"#,
            r#""count": 1000"#,
            "lies outside its buffer",
        ),
        (
            r#""count": 36, "type": "SCALAR""#,
            r#""count": 36, "type": "SCALAR", "byteOffset": 4000"#,
            "outside its buffer",
        ),
        (
            r#""componentType": 5123"#,
            r#""componentType": 5126"#,
            "indices accessor 1 is Scalar F32",
        ),
        (
            r#""componentType": 5126"#,
            r#""componentType": 5125"#,
            "POSITION accessor 0 is Vec3 U32",
        ),
        (
            r#""byteLength": 96 }"#,
            r#""byteLength": 96, "byteStride": 4 }"#,
            "byteStride is smaller than one element",
        ),
        (
            r#"[{ "mesh": 0 }]"#,
            r#"[{ "mesh": 0, "rotation": [0, 0, 0, 0] }]"#,
            "not a unit quaternion",
        ),
        (
            r#"[{ "mesh": 0 }]"#,
            r#"[{ "mesh": 0, "children": [0] }]"#,
            "node 0 is reached twice",
        ),
        (
            r#""byteLength": 168"#,
            r#""byteLength": 400"#,
            "buffer 0 declares 400 bytes but has 168",
        ),
        (r#", "max": [1, 1, 1] "#, "", "max"),
        (
            r#""byteOffset": 96,"#,
            r#""byteOffset": 18446744073709551000,"#,
            "a byte offset or length exceeds",
        ),
    ];
    for (from, to, expected) in cases {
        assert!(good.contains(from), "{from}");
        let json = good.replacen(from, to, 1);
        let m = parse_error(read_mesh_bytes(json.as_bytes(), MeshFormat::Gltf));
        assert!(m.contains(expected), "{to}: {m}");
    }
    // An index past the vertices is an invalid mesh, named by primitive.
    let mut bin = cube_buffer();
    bin[96] = 9;
    let uri = format!(
        "data:application/octet-stream;base64,{}",
        base64::encode(&bin)
    );
    let json = cube_gltf(r#"[{ "mesh": 0 }]"#, "[0]", &uri);
    let m = invalid_mesh(read_mesh_bytes(json.as_bytes(), MeshFormat::Gltf));
    assert!(
        m.contains(
            "mesh 0 primitive 0: an index refers to vertex 9 but the primitive has 8 vertices"
        ),
        "{m}"
    );
}

mod baked_take;
mod meshopt_scene;
mod quantized;
mod scene_in_place;
mod textured_scene;
