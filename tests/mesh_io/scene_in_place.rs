//! A glTF scene written back puts the deformed positions and recomputed normals into the
//! accessors only its mesh reads, so the buffer keeps its length; accessors something else also
//! reads (another mesh, a morph target, a later instance of the mesh) get appended copies. The
//! files are read back here with a small reader of their own (JSON, BIN chunk, byte strides).

use glam::DVec3;
use isovol::Axis;
use isovol::corrector::{Correction, Deformer};
use isovol::ffd::{Lattice, LatticeOptions, presets};
use isovol::mesh::io::{MeshFormat, ReadOptions, read_asset_bytes};
use isovol::mesh::primitives::icosphere;
use isovol::mesh::{TriMesh, validate};
use serde_json::{Value, json};

/// Per stored vertex: positions, normals, UVs.
type Attributes = (Vec<[f32; 3]>, Vec<[f32; 3]>, Vec<[f32; 2]>);

/// A face-split sphere (every face its own three vertices): flat normals, a UV per corner.
fn split_sphere() -> Attributes {
    let s = icosphere(3, 1.0, DVec3::new(0.1, -0.2, 0.3));
    let (mut pos, mut nor, mut uv) = (vec![], vec![], vec![]);
    for (f, t) in s.triangles.iter().enumerate() {
        let p = t.map(|i| s.positions[i as usize]);
        let n = (p[1] - p[0])
            .cross(p[2] - p[0])
            .normalize()
            .as_vec3()
            .to_array();
        for (c, q) in p.iter().enumerate() {
            pos.push(q.as_vec3().to_array());
            nor.push(n);
            uv.push([f as f32 / 1000.0 + c as f32 * 0.01, (f % 7) as f32 / 7.0]);
        }
    }
    (pos, nor, uv)
}

fn le(values: impl IntoIterator<Item = f32>) -> Vec<u8> {
    values.into_iter().flat_map(f32::to_le_bytes).collect()
}

fn bounds(p: &[[f32; 3]]) -> (Vec<f32>, Vec<f32>) {
    let lo = (0..3).map(|k| p.iter().map(|v| v[k]).fold(f32::INFINITY, f32::min));
    let hi = (0..3).map(|k| p.iter().map(|v| v[k]).fold(f32::NEG_INFINITY, f32::max));
    (lo.collect(), hi.collect())
}

fn glb(json: &Value, bin: &[u8]) -> Vec<u8> {
    gltf::binary::Glb {
        header: gltf::binary::Header {
            magic: *b"glTF",
            version: 2,
            length: 0,
        },
        json: serde_json::to_vec(json).unwrap().into(),
        bin: Some(bin.into()),
    }
    .to_vec()
    .unwrap()
}

/// The JSON and the one buffer of a GLB, or of a `.gltf` with a base64 data URI.
fn parse(bytes: &[u8]) -> (Value, Vec<u8>) {
    if bytes.starts_with(b"glTF") {
        let g = gltf::binary::Glb::from_slice(bytes).unwrap();
        (
            serde_json::from_slice(&g.json).unwrap(),
            g.bin.unwrap().to_vec(),
        )
    } else {
        let json: Value = serde_json::from_slice(bytes).unwrap();
        let uri = json["buffers"][0]["uri"].as_str().unwrap();
        let data = uri.split_once("base64,").unwrap().1;
        let bin = base64::decode(data).unwrap();
        (json, bin)
    }
}

/// Each element's bytes of accessor `a` (byte strides honoured).
fn elements<'b>(json: &Value, bin: &'b [u8], a: u64) -> Vec<&'b [u8]> {
    let acc = &json["accessors"][a as usize];
    let view = &json["bufferViews"][acc["bufferView"].as_u64().unwrap() as usize];
    let n = match acc["type"].as_str().unwrap() {
        "VEC2" => 2,
        "VEC3" => 3,
        "VEC4" => 4,
        _ => 1,
    };
    let size = 4 * n;
    let stride = view["byteStride"].as_u64().map_or(size, |s| s as usize);
    let start = view["byteOffset"].as_u64().unwrap_or(0) + acc["byteOffset"].as_u64().unwrap_or(0);
    (0..acc["count"].as_u64().unwrap() as usize)
        .map(|i| &bin[start as usize + i * stride..][..size])
        .collect()
}

fn vec3s(json: &Value, bin: &[u8], a: u64) -> Vec<[f32; 3]> {
    elements(json, bin, a)
        .iter()
        .map(|e| [0, 1, 2].map(|k| f32::from_le_bytes(e[4 * k..4 * k + 4].try_into().unwrap())))
        .collect()
}

fn attribute(json: &Value, node: usize, prim: usize, name: &str) -> u64 {
    let mesh = json["nodes"][node]["mesh"].as_u64().unwrap() as usize;
    json["meshes"][mesh]["primitives"][prim]["attributes"][name]
        .as_u64()
        .unwrap()
}

/// The enclosed volume of every node (root nodes with a translation only), from the file.
fn file_volume(json: &Value, bin: &[u8]) -> f64 {
    let mut sum = 0.0;
    for (n, node) in json["nodes"].as_array().unwrap().iter().enumerate() {
        let t = node["translation"].as_array().map_or(DVec3::ZERO, |t| {
            DVec3::from_array([0, 1, 2].map(|k| t[k].as_f64().unwrap()))
        });
        let mesh = &json["meshes"][node["mesh"].as_u64().unwrap() as usize];
        for (p, prim) in mesh["primitives"].as_array().unwrap().iter().enumerate() {
            let pos = vec3s(json, bin, attribute(json, n, p, "POSITION"));
            let index: Vec<u32> = elements(json, bin, prim["indices"].as_u64().unwrap())
                .iter()
                .map(|e| u32::from_le_bytes((*e).try_into().unwrap()))
                .collect();
            for f in index.chunks(3) {
                let [a, b, c] =
                    [0, 1, 2].map(|k| DVec3::from_array(pos[f[k] as usize].map(f64::from)) + t);
                sum += a.dot(b.cross(c)) / 6.0;
            }
        }
    }
    sum
}

/// Twisted and squashed with the volume kept.
fn deformed(surface: &TriMesh) -> Vec<DVec3> {
    let (lo, hi) = surface.bounds().unwrap();
    let mut lattice = Lattice::fit(lo, hi, &LatticeOptions::default()).unwrap();
    presets::twist(&mut lattice, Axis::W, 50.0);
    presets::squash(&mut lattice, Axis::U, 0.8);
    Deformer::new(surface, &lattice)
        .unwrap()
        .solve(&lattice, &Correction::default())
        .unwrap()
        .positions
}

/// Reads `input`, deforms it and writes it back as `format`: (stored world positions after the
/// deformation, the output's JSON and buffer).
fn round_trip(input: &[u8], format: MeshFormat) -> (Vec<DVec3>, Value, Vec<u8>) {
    let asset = read_asset_bytes(input, MeshFormat::Glb, &ReadOptions::default()).unwrap();
    assert!(validate(asset.surface()).closed);
    let positions = deformed(asset.surface());
    let out = asset.write_bytes(&positions, format).unwrap();
    if let Some(dir) = std::env::var_os("ISOVOL_TEST_ARTIFACTS") {
        // For the glTF-Validator: one file per test thread's last write.
        let name = std::thread::current()
            .name()
            .unwrap_or("x")
            .replace("::", "-");
        let path = std::path::Path::new(&dir).join(format!("{name}.{}", format.extension()));
        std::fs::write(path, &out).unwrap();
    }
    let stored = asset.stored_mesh(&positions).unwrap().positions;
    let (json, bin) = parse(&out);
    (stored, json, bin)
}

/// Every face's three stored normals are unit and along its written face normal.
fn assert_flat_unit_normals(pos: &[[f32; 3]], nor: &[[f32; 3]]) {
    for (p, n) in pos.chunks(3).zip(nor.chunks(3)) {
        let [a, b, c] = [0, 1, 2].map(|k| glam::Vec3::from_array(p[k]));
        let face = (b - a).cross(c - a).normalize();
        for n in n {
            let n = glam::Vec3::from_array(*n);
            assert!(
                (n.length() - 1.0).abs() < 1e-5 && n.dot(face) > 0.9999,
                "{n} vs {face}"
            );
        }
    }
}

fn f32s(p: &[DVec3]) -> Vec<[f32; 3]> {
    p.iter().map(|p| p.as_vec3().to_array()).collect()
}

#[test]
fn a_single_instance_asset_is_written_back_in_place_with_its_buffer_length_kept() {
    let (pos, nor, uv) = split_sphere();
    let n = pos.len();
    let (lo, hi) = bounds(&pos);
    let mut bin = le(pos.iter().flatten().copied());
    bin.extend(le(nor.iter().flatten().copied()));
    bin.extend(le(uv.iter().flatten().copied()));
    bin.extend((0..n as u32).flat_map(u32::to_le_bytes));
    let json = json!({
        "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0, "name": "Ball"}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 3}]}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": n, "type": "VEC3", "min": lo, "max": hi},
            {"bufferView": 1, "componentType": 5126, "count": n, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5126, "count": n, "type": "VEC2"},
            {"bufferView": 3, "componentType": 5125, "count": n, "type": "SCALAR"},
        ],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 12 * n, "target": 34962},
            {"buffer": 0, "byteOffset": 12 * n, "byteLength": 12 * n, "target": 34962},
            {"buffer": 0, "byteOffset": 24 * n, "byteLength": 8 * n, "target": 34962},
            {"buffer": 0, "byteOffset": 32 * n, "byteLength": 4 * n, "target": 34963},
        ],
        "buffers": [{"byteLength": bin.len()}],
    });
    let input = glb(&json, &bin);
    let before = file_volume(&json, &bin);
    for format in [MeshFormat::Glb, MeshFormat::Gltf] {
        let (stored, out, out_bin) = round_trip(&input, format);
        assert_eq!(out_bin.len(), bin.len(), "{format}: nothing appended");
        assert_eq!(out["accessors"].as_array().unwrap().len(), 4);
        assert_eq!(out["bufferViews"].as_array().unwrap().len(), 4);
        let written = vec3s(&out, &out_bin, attribute(&out, 0, 0, "POSITION"));
        assert_eq!(
            written,
            f32s(&stored),
            "{format}: positions are the deformed ones in f32"
        );
        assert_ne!(written, pos, "moved");
        let (lo, hi) = bounds(&written);
        assert_eq!(out["accessors"][0]["min"], json!(lo));
        assert_eq!(out["accessors"][0]["max"], json!(hi));
        assert_flat_unit_normals(
            &written,
            &vec3s(&out, &out_bin, attribute(&out, 0, 0, "NORMAL")),
        );
        assert_eq!(
            out_bin[24 * n..36 * n],
            bin[24 * n..36 * n],
            "UVs and indices kept"
        );
        let after = file_volume(&out, &out_bin);
        assert!(
            (after - before).abs() / before < 1e-6,
            "{format}: volume {before} -> {after}"
        );
    }
}

#[test]
fn an_interleaved_view_keeps_its_uvs_bit_equal_when_positions_and_normals_are_overwritten() {
    let (pos, nor, uv) = split_sphere();
    let n = pos.len();
    let (lo, hi) = bounds(&pos);
    // One view, 32 bytes a vertex: position, normal, UV.
    let mut bin: Vec<u8> = (0..n)
        .flat_map(|i| le(pos[i].into_iter().chain(nor[i]).chain(uv[i])))
        .collect();
    bin.extend((0..n as u32).flat_map(u32::to_le_bytes));
    let json = json!({
        "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 3}]}],
        "accessors": [
            {"bufferView": 0, "byteOffset": 0, "componentType": 5126, "count": n, "type": "VEC3", "min": lo, "max": hi},
            {"bufferView": 0, "byteOffset": 12, "componentType": 5126, "count": n, "type": "VEC3"},
            {"bufferView": 0, "byteOffset": 24, "componentType": 5126, "count": n, "type": "VEC2"},
            {"bufferView": 1, "componentType": 5125, "count": n, "type": "SCALAR"},
        ],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 32 * n, "byteStride": 32, "target": 34962},
            {"buffer": 0, "byteOffset": 32 * n, "byteLength": 4 * n, "target": 34963},
        ],
        "buffers": [{"byteLength": bin.len()}],
    });
    let input = glb(&json, &bin);
    let before = file_volume(&json, &bin);
    let (stored, out, out_bin) = round_trip(&input, MeshFormat::Glb);
    assert_eq!(out_bin.len(), bin.len(), "nothing appended");
    assert_eq!(attribute(&out, 0, 0, "POSITION"), 0, "overwritten in place");
    assert_eq!(attribute(&out, 0, 0, "NORMAL"), 1, "overwritten in place");
    assert_eq!(
        elements(&out, &out_bin, 2),
        elements(&json, &bin, 2),
        "UVs bit-equal"
    );
    let written = vec3s(&out, &out_bin, 0);
    assert_eq!(written, f32s(&stored));
    assert_flat_unit_normals(&written, &vec3s(&out, &out_bin, 1));
    let after = file_volume(&out, &out_bin);
    assert!(
        (after - before).abs() / before < 1e-6,
        "volume {before} -> {after}"
    );
}

/// Two nodes apart along x; `meshes` and the accessors given by the caller.
fn two_node_scene(meshes: Value, extra_accessors: &[Value]) -> (Vec<u8>, Value, Vec<u8>, usize) {
    let (pos, nor, _) = split_sphere();
    let n = pos.len();
    let (lo, hi) = bounds(&pos);
    let mut bin = le(pos.iter().flatten().copied());
    bin.extend(le(nor.iter().flatten().copied()));
    bin.extend((0..n as u32).flat_map(u32::to_le_bytes));
    let mut accessors = vec![
        json!({"bufferView": 0, "componentType": 5126, "count": n, "type": "VEC3", "min": lo, "max": hi}),
        json!({"bufferView": 1, "componentType": 5126, "count": n, "type": "VEC3"}),
        json!({"bufferView": 2, "componentType": 5125, "count": n, "type": "SCALAR"}),
    ];
    accessors.extend_from_slice(extra_accessors);
    let json = json!({
        "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0, 1]}],
        "nodes": [{"mesh": 0}, {"mesh": meshes.as_array().unwrap().len() - 1, "translation": [3.0, 0.0, 0.0]}],
        "meshes": meshes,
        "accessors": accessors,
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 12 * n, "target": 34962},
            {"buffer": 0, "byteOffset": 12 * n, "byteLength": 12 * n, "target": 34962},
            {"buffer": 0, "byteOffset": 24 * n, "byteLength": 4 * n, "target": 34963},
        ],
        "buffers": [{"byteLength": bin.len()}],
    });
    (glb(&json, &bin), json, bin, n)
}

/// Node `node` (translated by `x` along x) draws `stored` (deformed, world space), its
/// `prims` primitives one after the other.
fn assert_node_positions(
    out: &Value,
    bin: &[u8],
    node: usize,
    prims: usize,
    stored: &[DVec3],
    x: f64,
) {
    let n = stored.len() / prims;
    for p in 0..prims {
        let written = vec3s(out, bin, attribute(out, node, p, "POSITION"));
        assert_eq!(written.len(), n);
        for (w, s) in written.iter().zip(&stored[p * n..(p + 1) * n]) {
            let expected = *s - DVec3::new(x, 0.0, 0.0);
            let got = DVec3::from_array(w.map(f64::from));
            assert!(
                (got - expected).length() < 1e-6,
                "node {node}: {got} vs {expected}"
            );
        }
    }
}

#[test]
fn a_position_accessor_shared_by_two_meshes_is_left_as_it_was_and_each_mesh_gets_its_own() {
    let prim = json!({"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2});
    let meshes = json!([{"primitives": [prim]}, {"primitives": [prim]}]);
    let (input, json, bin, n) = two_node_scene(meshes, &[]);
    let before = file_volume(&json, &bin);
    let (stored, out, out_bin) = round_trip(&input, MeshFormat::Glb);
    // Both meshes append positions and normals: the shared accessors stay for nobody else.
    assert_eq!(out_bin.len(), bin.len() + 2 * 24 * n);
    assert_eq!(
        out_bin[..bin.len()],
        bin[..],
        "the shared bytes are untouched"
    );
    assert_node_positions(&out, &out_bin, 0, 1, &stored[..n], 0.0);
    assert_node_positions(&out, &out_bin, 1, 1, &stored[n..], 3.0);
    let after = file_volume(&out, &out_bin);
    assert!(
        (after - before).abs() / before < 1e-6,
        "volume {before} -> {after}"
    );
}

#[test]
fn a_mesh_drawn_twice_with_two_primitives_sharing_accessors_overwrites_once_and_copies_once() {
    // One mesh, its sphere halved into two primitives that share POSITION and NORMAL.
    let (pos, _, _) = split_sphere();
    let n = pos.len();
    let m = n / 3 / 2 * 3;
    let extra = [
        json!({"bufferView": 2, "componentType": 5125, "count": m, "type": "SCALAR"}),
        json!({"bufferView": 2, "byteOffset": 4 * m, "componentType": 5125, "count": n - m, "type": "SCALAR"}),
    ];
    let prims = json!([
        {"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 3},
        {"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 4},
    ]);
    let (input, json, bin, _) = two_node_scene(json!([{"primitives": prims}]), &extra);
    let before = file_volume(&json, &bin);
    let (stored, out, out_bin) = round_trip(&input, MeshFormat::Glb);
    // The first node's mesh is written in place; the second node's copy appends one set of
    // positions and normals that its two primitives share.
    assert_eq!(out_bin.len(), bin.len() + 24 * n);
    assert_eq!(out["nodes"][0]["mesh"], 0);
    assert_eq!(attribute(&out, 0, 0, "POSITION"), 0);
    assert_eq!(attribute(&out, 0, 1, "POSITION"), 0);
    let copy = attribute(&out, 1, 0, "POSITION");
    assert!(copy > 4 && attribute(&out, 1, 1, "POSITION") == copy);
    // Each primitive of an instance stored the whole accessor: four spans of n.
    assert_node_positions(&out, &out_bin, 0, 2, &stored[..2 * n], 0.0);
    assert_node_positions(&out, &out_bin, 1, 2, &stored[2 * n..], 3.0);
    let after = file_volume(&out, &out_bin);
    assert!(
        (after - before).abs() / before < 1e-6,
        "volume {before} -> {after}"
    );
}

#[test]
fn an_accessor_a_morph_target_also_reads_keeps_its_bytes_and_the_positions_are_appended() {
    let prim = json!({"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2, "targets": [{"POSITION": 0}]});
    let other = json!({"attributes": {"POSITION": 3, "NORMAL": 4}, "indices": 2});
    let (pos, _, _) = split_sphere();
    let n = pos.len();
    let (lo, hi) = bounds(&pos);
    // The second node's mesh reads the same bytes through accessors of its own.
    let extra = [
        json!({"bufferView": 0, "componentType": 5126, "count": n, "type": "VEC3", "min": lo, "max": hi}),
        json!({"bufferView": 1, "componentType": 5126, "count": n, "type": "VEC3"}),
    ];
    let (input, json, bin, _) = two_node_scene(
        json!([{"primitives": [prim]}, {"primitives": [other]}]),
        &extra,
    );
    let (stored, out, out_bin) = round_trip(&input, MeshFormat::Glb);
    let target = out["meshes"][0]["primitives"][0]["targets"][0]["POSITION"]
        .as_u64()
        .unwrap();
    assert_eq!(target, 0);
    assert_eq!(
        elements(&out, &out_bin, 0),
        elements(&json, &bin, 0),
        "morph target kept"
    );
    assert_ne!(attribute(&out, 0, 0, "POSITION"), 0, "appended");
    // Accessors 3 and 4 are exclusive but share view 0 and 1 with accessors 0 and 1, which
    // read the same bytes: they are appended too.
    assert_ne!(attribute(&out, 1, 0, "POSITION"), 3);
    assert_eq!(out_bin[..bin.len()], bin[..], "no input byte overwritten");
    assert_node_positions(&out, &out_bin, 0, 1, &stored[..n], 0.0);
    assert_node_positions(&out, &out_bin, 1, 1, &stored[n..], 3.0);
}
