//! glTF as gltfpack writes it: meshopt-compressed buffer views (`EXT_meshopt_compression`, and
//! the ratified `KHR_meshopt_compression` with vertex codec version 1) and quantized attributes
//! (`KHR_mesh_quantization`: `i16` positions dequantized by their node's scale and translation,
//! octahedral-filtered `i8` normals, normalized `u16` UVs), built here with meshoptimizer-rs's
//! encoder, deformed and written back. Everything is measured from the written file with the
//! `gltf` crate, against the values the test quantized itself; and broken compressed views are
//! typed errors naming the field. (Quantized files without compression: `quantized.rs`.)

use glam::DVec3;
use isovol::Error;
use isovol::corrector::{Correction, Deformer};
use isovol::ffd::{Lattice, LatticeOptions, presets};
use isovol::mesh::io::{MeshFormat, ReadOptions, read_asset_bytes, read_mesh_bytes};
use isovol::mesh::primitives::icosphere;
use isovol::mesh::validate;
use isovol::{Axis, TriMesh};
use meshoptimizer_rs::Workspace;
use meshoptimizer_rs::codec::{
    IndexEncoding, VertexEncoding, encode_filter_oct, encode_index_buffer, encode_vertex_buffer,
};
use serde_json::{Value, json};

/// A 1×1 PNG.
const PNG: [u8; 69] = [
    137, 80, 78, 71, 13, 10, 26, 10, 0, 0, 0, 13, 73, 72, 68, 82, 0, 0, 0, 1, 0, 0, 0, 1, 8, 2, 0,
    0, 0, 144, 119, 83, 222, 0, 0, 0, 12, 73, 68, 65, 84, 120, 156, 99, 56, 161, 161, 1, 0, 2, 212,
    1, 25, 5, 80, 143, 164, 0, 0, 0, 0, 73, 69, 78, 68, 174, 66, 96, 130,
];

/// What the test quantized, before compression: the ground truth the file is measured against.
pub(super) struct Source {
    /// Quantized positions (`i16`, 14 bits), one per stored vertex.
    positions: Vec<[i16; 3]>,
    /// The dequantizing node transform (as `f32`, what the file stores).
    scale: f32,
    translation: [f32; 3],
    /// Normalized `u16` UVs, as bytes (4 per vertex).
    uv_bytes: Vec<u8>,
    indices: Vec<u32>,
}

impl Source {
    /// World positions as the specification dequantizes them (in f64).
    fn world(&self) -> Vec<DVec3> {
        let t = DVec3::from_array(self.translation.map(f64::from));
        self.positions
            .iter()
            .map(|q| DVec3::from_array(q.map(f64::from)) * f64::from(self.scale) + t)
            .collect()
    }

    fn volume(&self) -> f64 {
        soup_volume(&self.world(), &self.indices)
    }
}

/// Signed volume of a triangle soup (each closed surface counts once however its vertices are
/// split: a face-split closed surface encloses what the welded one does).
fn soup_volume(positions: &[DVec3], indices: &[u32]) -> f64 {
    indices
        .chunks(3)
        .map(|t| {
            let [a, b, c] = [0, 1, 2].map(|k| positions[t[k] as usize]);
            a.dot(b.cross(c)) / 6.0
        })
        .sum()
}

/// The file's pieces: the GLB's binary chunk (compressed streams and the image), the JSON, and
/// for each compressed view its index, so tests can break one.
pub(super) struct Packed {
    bin: Vec<u8>,
    json: Value,
}

impl Packed {
    pub(super) fn glb(&self) -> Vec<u8> {
        glb(&self.json, &self.bin)
    }
}

pub(super) fn glb(json: &Value, bin: &[u8]) -> Vec<u8> {
    gltf::binary::Glb {
        header: gltf::binary::Header {
            magic: *b"glTF",
            version: 2,
            length: 0,
        },
        json: serde_json::to_vec(json).unwrap().into(),
        bin: Some(bin.to_vec().into()),
    }
    .to_vec()
    .unwrap()
}

/// A face-split (every face its own three vertices: UV seams and hard normals everywhere)
/// textured sphere, packed as gltfpack packs it, compressed under `extension` with vertex codec
/// `version`. Views 0–4: positions, normals, UVs, indices, tangents (octahedral `i8`, like the
/// normals), all compressed; view 5 the image.
pub(super) fn packed_sphere(extension: &str, version: u8) -> (Packed, Source) {
    let sphere = icosphere(3, 1.0, DVec3::new(0.2, -0.1, 0.3));
    let (mut world, mut normals, mut tangents, mut uv_bytes) = (vec![], vec![], vec![], vec![]);
    for (f, t) in sphere.triangles.iter().enumerate() {
        let p = t.map(|i| sphere.positions[i as usize]);
        let n = (p[1] - p[0]).cross(p[2] - p[0]).normalize();
        let t = (p[1] - p[0]).normalize();
        for (c, v) in p.iter().enumerate() {
            world.push(*v);
            normals.extend([n.x as f32, n.y as f32, n.z as f32, 0.0]);
            tangents.extend([t.x as f32, t.y as f32, t.z as f32, 1.0]);
            let u = (f % 17) as f64 / 17.0 + 0.02 * (c == 1) as u8 as f64;
            let w = (f / 17) as f64 / 12.0 + 0.02 * (c == 2) as u8 as f64;
            for x in [u, w] {
                uv_bytes.extend(((x * 65535.0).round() as u16).to_le_bytes());
            }
        }
    }
    let n = world.len();
    // gltfpack's position quantization: 14 bits over the largest extent, one scale for all
    // axes, offset by the minimum (the node's translation).
    let (lo, hi) = sphere.bounds().unwrap();
    let scale = ((hi - lo).max_element() / 16383.0) as f32;
    let translation = lo.as_vec3().to_array();
    let positions: Vec<[i16; 3]> = world
        .iter()
        .map(|p| {
            let q = (*p - DVec3::from_array(translation.map(f64::from))) / f64::from(scale);
            q.to_array().map(|c| c.round() as i16)
        })
        .collect();
    let indices: Vec<u32> = (0..n as u32).collect();
    let source = Source {
        positions,
        scale,
        translation,
        uv_bytes,
        indices,
    };

    let mut ws = Workspace::default();
    let encoding = VertexEncoding::new(version, 2).unwrap();
    let position_bytes: Vec<u8> = source
        .positions
        .iter()
        .flat_map(|q| [q[0], q[1], q[2], 0])
        .flat_map(i16::to_le_bytes)
        .collect();
    let normal_bytes = encode_filter_oct(n, 4, 8, &normals, &mut ws).unwrap();
    let tangent_bytes = encode_filter_oct(n, 4, 8, &tangents, &mut ws).unwrap();
    let index_bytes: Vec<u8> = source
        .indices
        .iter()
        .flat_map(|&i| (i as u16).to_le_bytes())
        .collect();
    // (decoded bytes, stride, mode, filter, compressed)
    let streams = [
        (
            &position_bytes,
            8,
            "ATTRIBUTES",
            "NONE",
            encode_vertex_buffer(&position_bytes, n, 8, encoding, &mut ws).unwrap(),
        ),
        (
            &normal_bytes,
            4,
            "ATTRIBUTES",
            "OCTAHEDRAL",
            encode_vertex_buffer(&normal_bytes, n, 4, encoding, &mut ws).unwrap(),
        ),
        (
            &source.uv_bytes,
            4,
            "ATTRIBUTES",
            "NONE",
            encode_vertex_buffer(&source.uv_bytes, n, 4, encoding, &mut ws).unwrap(),
        ),
        (
            &index_bytes,
            2,
            "TRIANGLES",
            "NONE",
            encode_index_buffer(&source.indices, IndexEncoding::DEFAULT, &mut ws).unwrap(),
        ),
        (
            &tangent_bytes,
            4,
            "ATTRIBUTES",
            "OCTAHEDRAL",
            encode_vertex_buffer(&tangent_bytes, n, 4, encoding, &mut ws).unwrap(),
        ),
    ];
    let (mut bin, mut views, mut fallback) = (Vec::new(), Vec::new(), 0usize);
    for (decoded, stride, mode, filter, compressed) in &streams {
        let align = |v: &mut Vec<u8>| v.resize(v.len().next_multiple_of(4), 0);
        align(&mut bin);
        let count = decoded.len() / stride;
        let mut ext = json!({"buffer": 0, "byteOffset": bin.len(), "byteLength": compressed.len(),
                             "byteStride": stride, "count": count, "mode": mode});
        if *filter != "NONE" {
            ext["filter"] = (*filter).into();
        }
        bin.extend_from_slice(compressed);
        let mut view = json!({"buffer": 1, "byteOffset": fallback, "byteLength": decoded.len(),
                              "extensions": {extension: ext}});
        if *mode == "ATTRIBUTES" {
            view["byteStride"] = (*stride).into();
            view["target"] = 34962.into();
        } else {
            view["target"] = 34963.into();
        }
        views.push(view);
        fallback = (fallback + decoded.len()).next_multiple_of(4);
    }
    bin.resize(bin.len().next_multiple_of(4), 0);
    views.push(json!({"buffer": 0, "byteOffset": bin.len(), "byteLength": PNG.len()}));
    bin.extend_from_slice(&PNG);
    bin.resize(bin.len().next_multiple_of(4), 0);

    let (qmin, qmax) = (0..3).fold(([i16::MAX; 3], [i16::MIN; 3]), |(mut a, mut b), k| {
        for q in &source.positions {
            a[k] = a[k].min(q[k]);
            b[k] = b[k].max(q[k]);
        }
        (a, b)
    });
    let json = json!({
        "asset": {"version": "2.0", "generator": "isovol test (gltfpack layout)"},
        "extensionsUsed": [extension, "KHR_mesh_quantization"],
        "extensionsRequired": [extension, "KHR_mesh_quantization"],
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"name": "Sphere", "mesh": 0, "translation": translation, "scale": [scale, scale, scale]}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2, "TANGENT": 4},
                                    "indices": 3, "material": 0}]}],
        "materials": [{"name": "Textured", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}],
        "textures": [{"source": 0}],
        "images": [{"bufferView": 5, "mimeType": "image/png"}],
        "accessors": [
            {"bufferView": 0, "componentType": 5122, "count": n, "type": "VEC3", "min": qmin, "max": qmax},
            {"bufferView": 1, "componentType": 5120, "normalized": true, "count": n, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5123, "normalized": true, "count": n, "type": "VEC2"},
            {"bufferView": 3, "componentType": 5123, "count": n, "type": "SCALAR"},
            {"bufferView": 4, "componentType": 5120, "normalized": true, "count": n, "type": "VEC4"},
        ],
        "bufferViews": views,
        "buffers": [
            {"byteLength": bin.len()},
            {"byteLength": fallback, "extensions": {extension: {"fallback": true}}},
        ],
    });
    (Packed { bin, json }, source)
}

fn twisted(mesh: &TriMesh) -> Vec<DVec3> {
    let (lo, hi) = mesh.bounds().unwrap();
    let mut lattice = Lattice::fit(lo, hi, &LatticeOptions::default()).unwrap();
    presets::twist(&mut lattice, Axis::W, 60.0);
    presets::squash(&mut lattice, Axis::U, 0.8);
    Deformer::new(mesh, &lattice)
        .unwrap()
        .solve(&lattice, &Correction::default())
        .unwrap()
        .positions
}

/// The JSON of a written file.
fn json_of(bytes: &[u8], format: MeshFormat) -> Value {
    match format {
        MeshFormat::Glb => {
            serde_json::from_slice(&gltf::binary::Glb::from_slice(bytes).unwrap().json).unwrap()
        }
        _ => serde_json::from_slice(bytes).unwrap(),
    }
}

#[test]
fn a_meshopt_compressed_quantized_sphere_deforms_keeping_its_volume_vertex_count_and_uv_bits() {
    for (extension, version) in [
        ("EXT_meshopt_compression", 0),
        ("KHR_meshopt_compression", 1),
    ] {
        let (packed, source) = packed_sphere(extension, version);
        let input = packed.glb();
        let asset = read_asset_bytes(&input, MeshFormat::Glb, &ReadOptions::default())
            .unwrap_or_else(|e| panic!("{extension}: {e}"));
        let n = source.positions.len();
        assert_eq!(asset.stored().vertex_count(), n);
        assert_eq!(asset.stored().face_count(), n / 3);
        // Decoded and dequantized: the positions the test quantized, placed by the node.
        let expected = source.world();
        let worst = asset
            .stored()
            .positions
            .iter()
            .zip(&expected)
            .map(|(a, b)| (*a - *b).length())
            .fold(0.0, f64::max);
        assert!(worst < 1e-12, "{extension}: positions off by {worst}");
        assert!(validate(asset.surface()).closed);
        let before = source.volume();

        let positions = twisted(asset.surface());
        for format in [MeshFormat::Glb, MeshFormat::Gltf] {
            let output = asset.write_bytes(&positions, format).unwrap();
            if let Some(dir) = std::env::var_os("ISOVOL_TEST_ARTIFACTS") {
                let dir = std::path::Path::new(&dir);
                std::fs::write(dir.join(format!("meshopt-{extension}-in.glb")), &input).unwrap();
                let name = format!("meshopt-{extension}-out.{}", format.extension());
                std::fs::write(dir.join(name), &output).unwrap();
            }
            let text =
                String::from_utf8_lossy(&serde_json::to_vec(&json_of(&output, format)).unwrap())
                    .into_owned();
            assert!(!text.contains("meshopt"), "{extension} {format}: {text}");
            // POSITION and NORMAL are rewritten as f32, the UVs are core-allowed normalized
            // u16: nothing needs KHR_mesh_quantization any more.
            assert!(!text.contains("KHR_mesh_quantization"), "{text}");

            // Read by the gltf crate, which decodes neither extension.
            let (doc, buffers, _) = gltf::import_slice(&output).unwrap();
            let node = doc.nodes().next().unwrap();
            let world = {
                let (t, r, s) = node.transform().decomposed();
                glam::DMat4::from_scale_rotation_translation(
                    DVec3::from_array(s.map(f64::from)),
                    glam::DQuat::from_array(r.map(f64::from)),
                    DVec3::from_array(t.map(f64::from)),
                )
            };
            let prim = node.mesh().unwrap().primitives().next().unwrap();
            let reader = prim.reader(|b| Some(&buffers[b.index()]));
            let pos = prim.get(&gltf::Semantic::Positions).unwrap();
            assert_eq!(pos.data_type(), gltf::accessor::DataType::F32);
            let written: Vec<DVec3> = reader
                .read_positions()
                .unwrap()
                .map(|p| world.transform_point3(DVec3::from_array(p.map(f64::from))))
                .collect();
            assert_eq!(written.len(), n, "vertex count kept");
            let indices: Vec<u32> = reader.read_indices().unwrap().into_u32().collect();
            assert_eq!(indices, source.indices, "indices decoded bit for bit");
            let after = soup_volume(&written, &indices);
            let relative = (after - before).abs() / before.abs();
            assert!(
                relative < 1e-6,
                "{extension} {format}: volume {before} -> {after} ({relative:.2e})"
            );
            let moved = written
                .iter()
                .zip(&expected)
                .map(|(a, b)| (*a - *b).length())
                .fold(0.0, f64::max);
            assert!(moved > 1e-2, "positions moved ({moved})");

            // UVs: the same accessor type, the same bytes.
            let uv = prim.get(&gltf::Semantic::TexCoords(0)).unwrap();
            assert_eq!(uv.data_type(), gltf::accessor::DataType::U16);
            assert!(uv.normalized());
            let view = uv.view().unwrap();
            let data = &buffers[view.buffer().index()];
            let stride = view.stride().unwrap_or(4);
            let uv_bytes: Vec<u8> = (0..n)
                .flat_map(|i| {
                    let o = view.offset() + uv.offset() + i * stride;
                    data[o..o + 4].to_vec()
                })
                .collect();
            assert_eq!(uv_bytes, source.uv_bytes, "UVs bit-equal");
            // The image is kept.
            let image = doc.images().next().unwrap();
            let gltf::image::Source::View { view, .. } = image.source() else {
                panic!("image not in a view");
            };
            assert_eq!(
                &buffers[view.buffer().index()][view.offset()..view.offset() + view.length()],
                &PNG[..]
            );
            // Flat normals stay flat: each face's normals are its deformed face normal; the
            // tangents (read from quantized i8, recomputed by MikkTSpace) are unit, f32 and
            // orthogonal to them.
            let normals: Vec<[f32; 3]> = reader.read_normals().unwrap().collect();
            let tangent = prim.get(&gltf::Semantic::Tangents).unwrap();
            assert_eq!(tangent.data_type(), gltf::accessor::DataType::F32);
            let tangents: Vec<[f32; 4]> = reader.read_tangents().unwrap().collect();
            assert_eq!(tangents.len(), n);
            for (t, nl) in tangents.iter().zip(&normals) {
                let t3 = glam::Vec3::new(t[0], t[1], t[2]);
                assert!(
                    (t3.length() - 1.0).abs() < 1e-4 && t[3].abs() == 1.0,
                    "{t:?}"
                );
                assert!(t3.dot(glam::Vec3::from_array(*nl)).abs() < 1e-3);
            }
            for t in indices.chunks(3) {
                let p = [0, 1, 2].map(|k| written[t[k] as usize]);
                let face = (p[1] - p[0]).cross(p[2] - p[0]).normalize();
                for &i in t {
                    // Local normals to world: the node's scale is uniform.
                    let nl = DVec3::from_array(normals[i as usize].map(f64::from));
                    assert!((nl.length() - 1.0).abs() < 1e-5);
                    assert!(nl.dot(face) > 0.999, "normal {nl} vs face {face}");
                }
            }
            // And isovol reads its own output back, closed once welded.
            let again = read_asset_bytes(&output, format, &ReadOptions::default()).unwrap();
            assert_eq!(again.stored().vertex_count(), n);
            assert!(validate(again.surface()).closed);
        }
    }
}

/// The parse error message of reading `json` (with the sphere's binary chunk).
fn broken(packed: &Packed, edit: impl FnOnce(&mut Value)) -> String {
    let mut json = packed.json.clone();
    edit(&mut json);
    match read_mesh_bytes(&glb(&json, &packed.bin), MeshFormat::Glb) {
        Err(Error::Parse { message, .. }) => message,
        other => panic!("expected a parse error, got {other:?}"),
    }
}

#[test]
fn broken_compressed_views_are_parse_errors_naming_the_view_and_field() {
    let (packed, _) = packed_sphere("EXT_meshopt_compression", 0);
    let ext = "EXT_meshopt_compression";
    let field = |view: usize, f: &str| format!("bufferViews[{view}].extensions.{ext}.{f}");

    // A truncated stream: its byteLength cut to a half.
    let m = broken(&packed, |j| {
        let e = &mut j["bufferViews"][0]["extensions"][ext]["byteLength"];
        *e = (e.as_u64().unwrap() / 2).into();
    });
    assert!(
        m.contains(&field(0, "byteLength")) && m.contains("not a valid"),
        "{m}"
    );
    // The same, for the index stream.
    let m = broken(&packed, |j| {
        j["bufferViews"][3]["extensions"][ext]["byteLength"] = 3.into();
    });
    assert!(m.contains(&field(3, "byteLength")), "{m}");
    // Corrupt bytes: another stream's data (normals decoded as positions).
    let m = broken(&packed, |j| {
        let other = j["bufferViews"][1]["extensions"][ext].clone();
        let e = &mut j["bufferViews"][3]["extensions"][ext];
        e["byteOffset"] = other["byteOffset"].clone();
        e["byteLength"] = other["byteLength"].clone();
    });
    assert!(m.contains(&field(3, "byteLength")), "{m}");
    // Names the extension does not define.
    let m = broken(&packed, |j| {
        j["bufferViews"][0]["extensions"][ext]["mode"] = "QUADS".into();
    });
    assert!(m.contains(&field(0, "mode")) && m.contains("QUADS"), "{m}");
    let m = broken(&packed, |j| {
        j["bufferViews"][1]["extensions"][ext]["filter"] = "WAVELET".into();
    });
    assert!(
        m.contains(&field(1, "filter")) && m.contains("WAVELET"),
        "{m}"
    );
    // COLOR is KHR_meshopt_compression's only.
    let m = broken(&packed, |j| {
        j["bufferViews"][2]["extensions"][ext]["filter"] = "COLOR".into();
    });
    assert!(m.contains(&field(2, "filter")), "{m}");
    let m = broken(&packed, |j| {
        j["bufferViews"][3]["extensions"][ext]["filter"] = "OCTAHEDRAL".into();
    });
    assert!(
        m.contains(&field(3, "filter")) && m.contains("ATTRIBUTES only"),
        "{m}"
    );
    // A count the view's byteLength does not hold.
    let m = broken(&packed, |j| {
        let c = &mut j["bufferViews"][0]["extensions"][ext]["count"];
        *c = (c.as_u64().unwrap() + 1).into();
    });
    assert!(
        m.contains("bufferViews[0].byteLength") && m.contains(&field(0, "count")),
        "{m}"
    );
    let m = broken(&packed, |j| {
        j["bufferViews"][3]["extensions"][ext]["count"] = 100.into();
    });
    assert!(
        m.contains(&field(3, "count")) && m.contains("multiple of 3"),
        "{m}"
    );
    let m = broken(&packed, |j| {
        j["bufferViews"][2]["extensions"][ext]["count"] = 0.into();
    });
    assert!(m.contains(&field(2, "count")), "{m}");
    // Strides the codec does not have, or other than the view's.
    let m = broken(&packed, |j| {
        j["bufferViews"][0]["extensions"][ext]["byteStride"] = 6.into();
    });
    assert!(m.contains(&field(0, "byteStride")), "{m}");
    let m = broken(&packed, |j| {
        j["bufferViews"][1]["extensions"][ext]["byteStride"] = 12.into();
    });
    assert!(m.contains(&field(1, "byteStride")), "{m}");
    let m = broken(&packed, |j| {
        j["bufferViews"][0]["byteStride"] = 12.into();
    });
    assert!(m.contains("bufferViews[0].byteStride"), "{m}");
    // Missing, mistyped and out-of-range fields.
    let m = broken(&packed, |j| {
        j["bufferViews"][0]["extensions"][ext]
            .as_object_mut()
            .unwrap()
            .remove("mode");
    });
    assert!(
        m.contains(&field(0, "mode")) && m.contains("missing"),
        "{m}"
    );
    let m = broken(&packed, |j| {
        j["bufferViews"][0]["extensions"][ext]["count"] = "many".into();
    });
    assert!(m.contains(&field(0, "count")), "{m}");
    let m = broken(&packed, |j| {
        j["bufferViews"][0]["extensions"][ext]["buffer"] = 7.into();
    });
    assert!(m.contains(&field(0, "buffer")), "{m}");
    let m = broken(&packed, |j| {
        j["bufferViews"][0]["extensions"][ext]["byteOffset"] = 1_000_000.into();
    });
    assert!(
        m.contains(&field(0, "byteLength")) && m.contains("outside"),
        "{m}"
    );
    let m = broken(&packed, |j| {
        j["bufferViews"][0]["byteOffset"] = 1_000_000.into();
    });
    assert!(m.contains("bufferViews[0].byteOffset"), "{m}");
    // A huge fallback buffer: refused before it is allocated.
    let m = broken(&packed, |j| {
        j["buffers"][1]["byteLength"] = (1u64 << 30).into();
    });
    assert!(
        m.contains("buffers[1].byteLength") && m.contains("limit"),
        "{m}"
    );
    // Views that decode to far more than the file could hold.
    let m = broken(&packed, |j| {
        j["bufferViews"][0]["extensions"][ext]["count"] = 3_000_000.into();
        j["bufferViews"][0]["byteLength"] = 24_000_000.into();
    });
    assert!(m.contains(&field(0, "count")) && m.contains("limit"), "{m}");
    // Vertex codec version 1 is KHR_meshopt_compression's, not EXT's.
    let (v1, _) = packed_sphere("KHR_meshopt_compression", 1);
    let mut json = v1.json.clone();
    let text = serde_json::to_string(&json)
        .unwrap()
        .replace("KHR_meshopt_compression", ext);
    json = serde_json::from_str(&text).unwrap();
    let m = broken(&Packed { bin: v1.bin, json }, |_| {});
    assert!(
        m.contains(&format!("bufferViews[0].extensions.{ext}")) && m.contains("version"),
        "{m}"
    );
}

#[test]
fn a_quantized_attribute_left_as_it_was_keeps_khr_mesh_quantization_listed() {
    let (mut packed, _) = packed_sphere("EXT_meshopt_compression", 0);
    // TEXCOORD_1: the UV bytes read as signed normalized i16, a type only
    // KHR_mesh_quantization allows for UVs; it is not rewritten.
    let n = packed.json["accessors"][2]["count"].clone();
    let accessors = packed.json["accessors"].as_array_mut().unwrap();
    accessors.push(json!({"bufferView": 2, "componentType": 5122, "normalized": true, "count": n, "type": "VEC2"}));
    let uv1 = accessors.len() - 1;
    packed.json["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_1"] = uv1.into();
    let asset = read_asset_bytes(&packed.glb(), MeshFormat::Glb, &ReadOptions::default()).unwrap();
    let output = asset
        .write_bytes(&twisted(asset.surface()), MeshFormat::Glb)
        .unwrap();
    let json = json_of(&output, MeshFormat::Glb);
    for list in ["extensionsUsed", "extensionsRequired"] {
        assert_eq!(json[list], json!(["KHR_mesh_quantization"]), "{list}");
    }
    let attributes = &json["meshes"][0]["primitives"][0]["attributes"];
    for name in ["POSITION", "NORMAL", "TANGENT"] {
        let a = attributes[name].as_u64().unwrap() as usize;
        assert_eq!(
            json["accessors"][a]["componentType"], 5126,
            "{name} written as f32"
        );
    }
    assert_eq!(attributes["TEXCOORD_1"], uv1);
    assert_eq!(json["accessors"][uv1]["componentType"], 5122);
}
