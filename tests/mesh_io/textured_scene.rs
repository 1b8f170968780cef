//! A textured glTF scene as modelling tools export it — every face with its own three vertices
//! (UV seams and hard normals), two primitives with two textured materials, a node hierarchy
//! with a non-uniform scale and a mirror, a mesh drawn by two nodes, a skinned mesh with an
//! animation, tangents — deformed and written back. The output is read with the `gltf` crate
//! and measured here: volumes from the file's own accessors and node transforms.

use glam::{DMat4, DQuat, DVec3};
use isovol::corrector::{Correction, Deformer};
use isovol::ffd::{Lattice, LatticeOptions, presets};
use isovol::mesh::io::{MeshFormat, ReadOptions, read_asset, read_asset_bytes};
use isovol::mesh::primitives::{icosphere, torus};
use isovol::mesh::{TriMesh, validate};
use isovol::{Axis, Error};
use serde_json::{Value, json};

/// A 1×1 PNG.
const PNG: [u8; 69] = [
    137, 80, 78, 71, 13, 10, 26, 10, 0, 0, 0, 13, 73, 72, 68, 82, 0, 0, 0, 1, 0, 0, 0, 1, 8, 2, 0,
    0, 0, 144, 119, 83, 222, 0, 0, 0, 12, 73, 68, 65, 84, 120, 156, 99, 56, 161, 161, 1, 0, 2, 212,
    1, 25, 5, 80, 143, 164, 0, 0, 0, 0, 73, 69, 78, 68, 174, 66, 96, 130,
];

/// Builds the document: buffer bytes and JSON.
#[derive(Default)]
struct Builder {
    bin: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

impl Builder {
    fn view(&mut self, bytes: &[u8], target: Option<u32>) -> usize {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let mut v = json!({"buffer": 0, "byteOffset": self.bin.len(), "byteLength": bytes.len()});
        if let Some(t) = target {
            v["target"] = t.into();
        }
        self.bin.extend_from_slice(bytes);
        self.views.push(v);
        self.views.len() - 1
    }

    /// Vertex data (a `target` of vertex attributes) unless `kind` is `MAT4` or `SCALAR`.
    fn floats(&mut self, values: &[f32], kind: &str, bounds: bool) -> usize {
        self.floats_for(values, kind, bounds, true)
    }

    fn floats_for(&mut self, values: &[f32], kind: &str, bounds: bool, vertex: bool) -> usize {
        let n = match kind {
            "SCALAR" => 1,
            "VEC2" => 2,
            "VEC3" => 3,
            "VEC4" => 4,
            _ => 16,
        };
        let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        let target = (vertex && n != 16 && n != 1).then_some(34962);
        let view = self.view(&bytes, target);
        let mut a = json!({"bufferView": view, "componentType": 5126, "count": values.len() / n, "type": kind});
        if bounds {
            let mut min = vec![f32::INFINITY; n];
            let mut max = vec![f32::NEG_INFINITY; n];
            for c in values.chunks(n) {
                for k in 0..n {
                    min[k] = min[k].min(c[k]);
                    max[k] = max[k].max(c[k]);
                }
            }
            a["min"] = json!(min);
            a["max"] = json!(max);
        }
        self.accessors.push(a);
        self.accessors.len() - 1
    }

    fn bytes(&mut self, values: &[u8], kind: &str, component: u32) -> usize {
        let view = self.view(values, Some(34962));
        let n = if kind == "VEC4" { 4 } else { 1 };
        self.accessors.push(json!({"bufferView": view, "componentType": component, "count": values.len() / n, "type": kind}));
        self.accessors.len() - 1
    }

    fn indices(&mut self, values: &[u32]) -> usize {
        let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        let view = self.view(&bytes, Some(34963));
        self.accessors.push(json!({"bufferView": view, "componentType": 5125, "count": values.len(), "type": "SCALAR"}));
        self.accessors.len() - 1
    }

    /// Primitives of `mesh` split per face (every face its own three vertices), faces
    /// `parts[k]` in primitive `k` with material `k`; `flat` gives hard (face) normals.
    fn split_mesh(
        &mut self,
        mesh: &TriMesh,
        parts: &[Vec<usize>],
        flat: bool,
        skinned: bool,
    ) -> Value {
        let mut prims = Vec::new();
        for (k, faces) in parts.iter().enumerate() {
            let (mut pos, mut nor, mut uv, mut tan) = (vec![], vec![], vec![], vec![]);
            for &f in faces {
                let t = mesh.triangles[f].map(|i| mesh.positions[i as usize]);
                let face_normal = (t[1] - t[0]).cross(t[2] - t[0]).normalize();
                for (c, p) in t.iter().enumerate() {
                    pos.extend(p.as_vec3().to_array());
                    let n = if flat {
                        face_normal
                    } else {
                        p.normalize_or_zero()
                    };
                    nor.extend(n.as_vec3().to_array());
                    // Each face its own UV island: seams everywhere.
                    uv.extend([
                        (f % 17) as f32 / 17.0 + 0.02 * (c == 1) as u8 as f32,
                        (f / 17) as f32 / 40.0 + 0.02 * (c == 2) as u8 as f32,
                    ]);
                    tan.extend([1.0, 0.0, 0.0, 1.0]);
                }
            }
            let indices: Vec<u32> = (0..pos.len() as u32 / 3).collect();
            let mut attributes = json!({
                "POSITION": self.floats(&pos, "VEC3", true),
                "NORMAL": self.floats(&nor, "VEC3", false),
                "TEXCOORD_0": self.floats(&uv, "VEC2", false),
                "TANGENT": self.floats(&tan, "VEC4", false),
            });
            if skinned {
                let n = pos.len() / 3;
                attributes["JOINTS_0"] = self.bytes(&vec![0u8; 4 * n], "VEC4", 5121).into();
                let w: Vec<f32> = (0..n).flat_map(|_| [1.0, 0.0, 0.0, 0.0]).collect();
                attributes["WEIGHTS_0"] = self.floats(&w, "VEC4", false).into();
            }
            prims.push(
                json!({"attributes": attributes, "indices": self.indices(&indices), "material": k}),
            );
        }
        json!({ "primitives": prims })
    }
}

/// The scene and its document. Mesh 0: a sphere in two primitives (flat, smooth), two
/// materials; mesh 1: a torus drawn by two mirrored/scaled nodes; mesh 2: a skinned sphere.
pub(super) fn textured_scene() -> (Vec<u8>, Value) {
    let mut b = Builder::default();
    let sphere = icosphere(2, 1.0, DVec3::new(0.2, -0.1, 0.3));
    let half = sphere.triangles.len() / 2;
    let parts = vec![
        (0..half).collect::<Vec<_>>(),
        (half..sphere.triangles.len()).collect(),
    ];
    let mesh0 = b.split_mesh(&sphere, &parts, true, false);
    let ring = torus(0.6, 0.2, 16, 8);
    let mesh1 = b.split_mesh(&ring, &[(0..ring.triangles.len()).collect()], false, false);
    let blob = icosphere(1, 0.5, DVec3::new(0.0, 0.0, -1.5));
    let mesh2 = b.split_mesh(&blob, &[(0..blob.triangles.len()).collect()], true, true);
    let ibm = b.floats(&DMat4::IDENTITY.as_mat4().to_cols_array(), "MAT4", false);
    let times = b.floats(&[0.0, 1.0], "SCALAR", true);
    let moves = b.floats_for(&[0.0, 0.0, 0.0, 0.0, 0.5, 0.0], "VEC3", false, false);
    let image0 = b.view(&PNG, None);
    let image1 = b.view(&PNG, None);
    let json = json!({
        "asset": {"version": "2.0", "generator": "isovol test"},
        "extensionsUsed": ["KHR_materials_emissive_strength"],
        "scene": 0,
        "scenes": [{"nodes": [0, 1, 5], "name": "Scene"}],
        "nodes": [
            {"name": "Sphere", "mesh": 0, "translation": [0.0, 0.0, 0.5]},
            {"name": "Rig", "scale": [1.0, 2.0, 0.5], "translation": [2.5, 0.0, 0.0], "children": [2, 3]},
            {"name": "RingMirrored", "mesh": 1, "scale": [-1.0, 1.0, 1.0], "rotation": [0.0, 0.0, 0.38268343, 0.92387953]},
            {"name": "RingCopy", "mesh": 1, "translation": [0.0, 1.5, 0.0], "extras": {"keep": "me"}},
            {"name": "Joint", "translation": [0.0, 0.0, 0.0]},
            {"name": "Skinned", "mesh": 2, "skin": 0, "translation": [9.0, 9.0, 9.0], "children": [4]},
        ],
        "meshes": [mesh0, mesh1, mesh2],
        "skins": [{"joints": [4], "inverseBindMatrices": ibm, "name": "Armature"}],
        "animations": [{"name": "Wobble", "channels": [{"sampler": 0, "target": {"node": 4, "path": "translation"}}],
                        "samplers": [{"input": times, "output": moves, "interpolation": "LINEAR"}]}],
        "materials": [
            {"name": "Red", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}, "normalTexture": {"index": 1}, "emissiveFactor": [0.1, 0.0, 0.0],
             "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 2.0}}},
            {"name": "Blue", "pbrMetallicRoughness": {"baseColorTexture": {"index": 1}, "baseColorFactor": [0.2, 0.3, 1.0, 1.0]}},
        ],
        "textures": [{"source": 0, "sampler": 0}, {"source": 1, "sampler": 0}],
        "images": [{"bufferView": image0, "mimeType": "image/png", "name": "red"},
                   {"bufferView": image1, "mimeType": "image/png", "name": "blue"}],
        "samplers": [{"magFilter": 9729, "minFilter": 9987, "wrapS": 10497, "wrapT": 33648}],
        "accessors": b.accessors,
        "bufferViews": b.views,
        "buffers": [{"byteLength": b.bin.len()}],
    });
    let glb = gltf::binary::Glb {
        header: gltf::binary::Header {
            magic: *b"glTF",
            version: 2,
            length: 0,
        },
        json: serde_json::to_vec(&json).unwrap().into(),
        bin: Some(b.bin.into()),
    };
    (glb.to_vec().unwrap(), json)
}

/// A node's local matrix in f64, from the file's TRS or matrix.
pub(super) fn local(node: &gltf::Node<'_>) -> DMat4 {
    match node.transform() {
        gltf::scene::Transform::Matrix { matrix } => {
            DMat4::from_cols_array_2d(&matrix.map(|c| c.map(f64::from)))
        }
        gltf::scene::Transform::Decomposed {
            translation,
            rotation,
            scale,
        } => {
            let w = |v: [f32; 3]| DVec3::from_array(v.map(f64::from));
            let [x, y, z, q] = rotation.map(f64::from);
            DMat4::from_scale_rotation_translation(
                w(scale),
                DQuat::from_xyzw(x, y, z, q).normalize(),
                w(translation),
            )
        }
    }
}

/// The file as the test reads it, independently of isovol's reader.
pub(super) struct Read {
    pub(super) doc: gltf::Document,
    pub(super) buffers: Vec<gltf::buffer::Data>,
}

pub(super) fn read(bytes: &[u8]) -> Read {
    let (doc, buffers, _images) = gltf::import_slice(bytes).expect("the gltf crate reads the file");
    Read { doc, buffers }
}

impl Read {
    /// Every drawn (node, world matrix), skinned nodes at their bind pose (the identity here).
    pub(super) fn drawn(&self) -> Vec<(gltf::Node<'_>, DMat4)> {
        let mut out = Vec::new();
        let mut stack: Vec<_> = self
            .doc
            .default_scene()
            .unwrap()
            .nodes()
            .map(|n| (n, DMat4::IDENTITY))
            .collect();
        while let Some((n, parent)) = stack.pop() {
            let world = parent * local(&n);
            stack.extend(n.children().map(|c| (c, world)));
            if n.mesh().is_some() {
                let world = if n.skin().is_some() {
                    DMat4::IDENTITY
                } else {
                    world
                };
                out.push((n, world));
            }
        }
        out.sort_by_key(|(n, _)| n.index());
        out
    }

    /// The enclosed volume of one drawn node's mesh, in world space, from its triangles (a
    /// face-split soup of a closed surface encloses the same volume as the welded surface).
    fn volume(&self, node: &gltf::Node<'_>, world: DMat4) -> f64 {
        let mut sum = 0.0;
        let flip = world.determinant() < 0.0;
        for p in node.mesh().unwrap().primitives() {
            let r = p.reader(|b| Some(&self.buffers[b.index()]));
            let pos: Vec<DVec3> = r
                .read_positions()
                .unwrap()
                .map(|v| world.transform_point3(DVec3::from_array(v.map(f64::from))))
                .collect();
            let idx: Vec<u32> = r.read_indices().unwrap().into_u32().collect();
            for t in idx.chunks(3) {
                let [a, b, c] = [0, 1, 2].map(|k| pos[t[k] as usize]);
                let v = a.dot(b.cross(c)) / 6.0;
                sum += if flip { -v } else { v };
            }
        }
        sum
    }

    fn attribute_bytes(&self, p: &gltf::Primitive<'_>, s: gltf::Semantic) -> Vec<u8> {
        let acc = p.get(&s).unwrap();
        let view = acc.view().unwrap();
        let data = &self.buffers[view.buffer().index()];
        let size = acc.size();
        let stride = view.stride().unwrap_or(size);
        (0..acc.count())
            .flat_map(|i| {
                let o = view.offset() + acc.offset() + i * stride;
                data[o..o + size].to_vec()
            })
            .collect()
    }
}

fn twisted(asset_mesh: &TriMesh) -> Vec<DVec3> {
    let (lo, hi) = asset_mesh.bounds().unwrap();
    let mut lattice = Lattice::fit(lo, hi, &LatticeOptions::default()).unwrap();
    presets::twist(&mut lattice, Axis::W, 60.0);
    presets::squash(&mut lattice, Axis::U, 0.8);
    let solution = Deformer::new(asset_mesh, &lattice)
        .unwrap()
        .solve(&lattice, &Correction::default())
        .unwrap();
    solution.positions
}

#[test]
fn a_face_split_textured_scene_welds_into_closed_objects_and_keeps_its_volume_materials_uvs_and_nodes()
 {
    let (input, json) = textured_scene();
    let asset = read_asset_bytes(&input, MeshFormat::Glb, &ReadOptions::default()).unwrap();
    // Stored: every face its own vertices (an open soup); welded: closed surfaces.
    assert_eq!(
        asset.stored().vertex_count(),
        3 * asset.stored().face_count()
    );
    assert!(!validate(asset.stored()).closed);
    let v = validate(asset.surface());
    assert!(v.closed, "{v:?}");
    // Four objects: the sphere, two rings, the skinned blob.
    assert_eq!(v.shells, 4);

    let positions = twisted(asset.surface());
    for format in [MeshFormat::Glb, MeshFormat::Gltf] {
        let output = asset.write_bytes(&positions, format).unwrap();
        if let Some(dir) = std::env::var_os("ISOVOL_TEST_ARTIFACTS") {
            // For a look in other tools (and the glTF-Validator): the input and each output.
            std::fs::write(
                std::path::Path::new(&dir).join("textured-scene-in.glb"),
                &input,
            )
            .unwrap();
            let name = format!("textured-scene-out.{}", format.extension());
            std::fs::write(std::path::Path::new(&dir).join(name), &output).unwrap();
        }
        let (a, b) = (read(&input), read(&output));
        // Names, materials, textures, images, skins and animations as they were.
        let names = |r: &Read| {
            r.doc
                .nodes()
                .map(|n| n.name().map(str::to_owned))
                .collect::<Vec<_>>()
        };
        assert_eq!(names(&a), names(&b));
        let materials = |r: &Read| {
            r.doc
                .materials()
                .map(|m| m.name().map(str::to_owned))
                .collect::<Vec<_>>()
        };
        assert_eq!(materials(&a), materials(&b));
        assert_eq!(b.doc.textures().count(), 2);
        assert_eq!(b.doc.images().count(), 2);
        assert_eq!(b.doc.skins().count(), 1);
        assert_eq!(b.doc.animations().count(), 1);
        let out_json: Value = serde_json::from_slice(&match format {
            MeshFormat::Glb => gltf::binary::Glb::from_slice(&output)
                .unwrap()
                .json
                .to_vec(),
            _ => output.clone(),
        })
        .unwrap();
        assert_eq!(out_json["nodes"][3]["extras"], json["nodes"][3]["extras"]);
        assert_eq!(
            out_json["materials"][0]["extensions"],
            json["materials"][0]["extensions"]
        );
        assert_eq!(out_json["extensionsUsed"], json["extensionsUsed"]);
        assert_eq!(out_json["samplers"], json["samplers"]);
        assert_eq!(out_json["animations"], json["animations"]);
        // The image bytes are kept.
        for (ia, ib) in a.doc.images().zip(b.doc.images()) {
            let bytes = |r: &Read, i: &gltf::Image<'_>| match i.source() {
                gltf::image::Source::View { view, .. } => r.buffers[view.buffer().index()]
                    [view.offset()..view.offset() + view.length()]
                    .to_vec(),
                _ => panic!("image not in a buffer view"),
            };
            assert_eq!(bytes(&a, &ia), bytes(&b, &ib));
        }

        // The mesh drawn twice is un-shared: each node draws its own deformed copy.
        let (da, db) = (a.drawn(), b.drawn());
        assert_eq!(da.len(), 4);
        let meshes: Vec<usize> = db.iter().map(|(n, _)| n.mesh().unwrap().index()).collect();
        let mut unique = meshes.clone();
        unique.sort();
        unique.dedup();
        assert_eq!(unique.len(), 4, "{meshes:?}");

        let (mut before, mut after) = (0.0, 0.0);
        for ((na, wa), (nb, wb)) in da.iter().zip(&db) {
            assert_eq!(wa, wb, "node transforms are kept");
            before += a.volume(na, *wa);
            after += b.volume(nb, *wb);
            for (pa, pb) in na
                .mesh()
                .unwrap()
                .primitives()
                .zip(nb.mesh().unwrap().primitives())
            {
                assert_eq!(pa.material().index(), pb.material().index());
                let ra = pa.reader(|x| Some(&a.buffers[x.index()]));
                let rb = pb.reader(|x| Some(&b.buffers[x.index()]));
                let (old, new): (Vec<_>, Vec<_>) = (
                    ra.read_positions().unwrap().collect(),
                    rb.read_positions().unwrap().collect(),
                );
                assert_eq!(old.len(), new.len(), "vertex count kept");
                let moved = old
                    .iter()
                    .zip(&new)
                    .map(|(o, n)| {
                        (DVec3::from_array(o.map(f64::from)) - DVec3::from_array(n.map(f64::from)))
                            .length()
                    })
                    .fold(0.0, f64::max);
                assert!(moved > 1e-3, "positions moved ({moved})");
                assert_eq!(
                    a.attribute_bytes(&pa, gltf::Semantic::TexCoords(0)),
                    b.attribute_bytes(&pb, gltf::Semantic::TexCoords(0)),
                    "UVs bit-equal"
                );
                if pa.get(&gltf::Semantic::Joints(0)).is_some() {
                    assert_eq!(
                        a.attribute_bytes(&pa, gltf::Semantic::Joints(0)),
                        b.attribute_bytes(&pb, gltf::Semantic::Joints(0))
                    );
                    assert_eq!(
                        a.attribute_bytes(&pa, gltf::Semantic::Weights(0)),
                        b.attribute_bytes(&pb, gltf::Semantic::Weights(0))
                    );
                }
                let normals: Vec<[f32; 3]> = rb.read_normals().unwrap().collect();
                let tangents: Vec<[f32; 4]> = rb.read_tangents().unwrap().collect();
                assert_eq!(normals.len(), new.len());
                for (n, t) in normals.iter().zip(&tangents) {
                    let n = glam::Vec3::from_array(*n);
                    let t3 = glam::Vec3::new(t[0], t[1], t[2]);
                    assert!((n.length() - 1.0).abs() < 1e-5, "unit normal {n}");
                    assert!(
                        (t3.length() - 1.0).abs() < 1e-4 && t[3].abs() == 1.0,
                        "tangent {t:?}"
                    );
                    assert!(n.dot(t3).abs() < 1e-3, "tangent orthogonal to normal");
                }
                // Flat primitives stay flat: each face's three normals are its deformed face
                // normal (the hard edges are kept).
                let flat = na.name() != Some("RingMirrored") && na.name() != Some("RingCopy");
                if flat {
                    let idx: Vec<u32> = rb.read_indices().unwrap().into_u32().collect();
                    for t in idx.chunks(3) {
                        let p = [0, 1, 2].map(|k| glam::Vec3::from_array(new[t[k] as usize]));
                        let face = (p[1] - p[0]).cross(p[2] - p[0]).normalize();
                        for &i in t {
                            let n = glam::Vec3::from_array(normals[i as usize]);
                            assert!(n.dot(face) > 0.999, "flat normal {n} vs face {face}");
                        }
                    }
                }
            }
        }
        let relative = (after - before).abs() / before.abs();
        assert!(
            relative < 1e-6,
            "{format}: volume {before} -> {after} ({relative:.2e})"
        );
        // And isovol's own reader agrees the output is closed once welded.
        let again = read_asset_bytes(&output, format, &ReadOptions::default()).unwrap();
        assert!(validate(again.surface()).closed);
        assert_eq!(again.stored().vertex_count(), asset.stored().vertex_count());
    }
}

#[test]
fn a_mirrored_instance_keeps_outward_normals() {
    let (input, _) = textured_scene();
    let asset = read_asset_bytes(&input, MeshFormat::Glb, &ReadOptions::default()).unwrap();
    let output = asset
        .write_bytes(&twisted(asset.surface()), MeshFormat::Glb)
        .unwrap();
    let b = read(&output);
    for (node, world) in b.drawn() {
        let normal_matrix = glam::DMat3::from_mat4(world).inverse().transpose();
        let center = {
            let (mut c, mut n) = (DVec3::ZERO, 0.0);
            for p in node.mesh().unwrap().primitives() {
                for v in p
                    .reader(|x| Some(&b.buffers[x.index()]))
                    .read_positions()
                    .unwrap()
                {
                    c += world.transform_point3(DVec3::from_array(v.map(f64::from)));
                    n += 1.0;
                }
            }
            c / n
        };
        // Outward on average: normals point away from the object's centre.
        let mut outward = 0.0;
        for p in node.mesh().unwrap().primitives() {
            let r = p.reader(|x| Some(&b.buffers[x.index()]));
            for (v, n) in r.read_positions().unwrap().zip(r.read_normals().unwrap()) {
                let pw = world.transform_point3(DVec3::from_array(v.map(f64::from)));
                let nw = normal_matrix * DVec3::from_array(n.map(f64::from));
                outward += nw.normalize().dot((pw - center).normalize());
            }
        }
        assert!(
            outward > 0.0,
            "node {:?}: normals point inward",
            node.name()
        );
    }
}

#[test]
fn compressed_geometry_is_refused_naming_the_extension() {
    let (_, mut json) = textured_scene();
    json["extensionsUsed"] = json!(["KHR_draco_mesh_compression"]);
    json["buffers"] = json!([]);
    json["bufferViews"] = json!([]);
    json["accessors"] = json!([]);
    let bytes = serde_json::to_vec(&json).unwrap();
    match read_asset_bytes(&bytes, MeshFormat::Gltf, &ReadOptions::default()) {
        Err(Error::UnsupportedFormat(m)) => {
            assert!(m.contains("KHR_draco_mesh_compression"), "{m}")
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn an_external_image_is_embedded_from_the_files_directory_and_refused_from_bytes() {
    let (glb, _) = textured_scene();
    let (doc, blob) = {
        let g = gltf::binary::Glb::from_slice(&glb).unwrap();
        (
            serde_json::from_slice::<Value>(&g.json).unwrap(),
            g.bin.unwrap().to_vec(),
        )
    };
    let dir = super::temp_dir("external-image");
    let mut json = doc.clone();
    json["images"][1] = json!({"uri": "tex%20blue.png", "name": "blue"});
    json["buffers"][0]["uri"] = "scene.bin".into();
    std::fs::write(dir.join("scene.bin"), &blob).unwrap();
    std::fs::write(dir.join("tex blue.png"), PNG).unwrap();
    let path = dir.join("scene.gltf");
    std::fs::write(&path, serde_json::to_vec(&json).unwrap()).unwrap();

    let asset = read_asset(&path, &ReadOptions::default()).unwrap();
    let out = asset
        .write_bytes(&asset.surface().positions, MeshFormat::Glb)
        .unwrap();
    let b = read(&out);
    let image = b.doc.images().nth(1).unwrap();
    match image.source() {
        gltf::image::Source::View { view, mime_type } => {
            assert_eq!(mime_type, "image/png");
            assert_eq!(
                &b.buffers[view.buffer().index()][view.offset()..view.offset() + view.length()],
                &PNG[..]
            );
        }
        _ => panic!("not embedded"),
    }

    // From bytes there is no directory: writing refuses, naming the field.
    json["buffers"][0]["uri"] = format!(
        "data:application/octet-stream;base64,{}",
        base64::encode(&blob)
    )
    .into();
    let asset = read_asset_bytes(
        &serde_json::to_vec(&json).unwrap(),
        MeshFormat::Gltf,
        &ReadOptions::default(),
    )
    .unwrap();
    match asset.write_bytes(&asset.surface().positions, MeshFormat::Glb) {
        Err(Error::UnsupportedFormat(m)) => assert!(m.contains("images[1].uri"), "{m}"),
        other => panic!("{other:?}"),
    }
    // An image outside the directory is refused.
    json["images"][1]["uri"] = "../secret.png".into();
    let path = dir.join("escape.gltf");
    std::fs::write(&path, serde_json::to_vec(&json).unwrap()).unwrap();
    let asset = read_asset(&path, &ReadOptions::default()).unwrap();
    let e = asset
        .write_bytes(&asset.surface().positions, MeshFormat::Glb)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("images[1].uri") && e.contains("not inside"),
        "{e}"
    );
}

#[test]
fn other_formats_keep_the_stored_vertex_layout_and_f64_bits() {
    let (input, _) = textured_scene();
    let asset = read_asset_bytes(&input, MeshFormat::Glb, &ReadOptions::default()).unwrap();
    let positions = twisted(asset.surface());
    let bytes = asset.write_bytes(&positions, MeshFormat::Ply).unwrap();
    let ply = isovol::mesh::io::read_mesh_bytes(&bytes, MeshFormat::Ply).unwrap();
    assert_eq!(ply.vertex_count(), asset.stored().vertex_count());
    assert_eq!(
        ply.positions,
        asset.stored_mesh(&positions).unwrap().positions
    );
}
