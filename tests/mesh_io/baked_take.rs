//! Takes baked into glTF animations, played back here from the file with the `gltf` crate: the
//! animation's weights sampled at a time (linear between keyframes, as players do), the morph
//! targets summed onto the base positions, and the volume measured from what that draws.

use glam::{DMat4, DVec3};
use isovol::corrector::{Correction, Deformer};
use isovol::ffd::presets::Preset;
use isovol::ffd::{Lattice, LatticeOptions};
use isovol::mesh::io::{Asset, MeshFormat, ReadOptions, read_asset_bytes};
use isovol::mesh::primitives::icosphere;
use isovol::take::bake::{Baked, bake};
use isovol::take::{Key, Pose, PresetStep, Take};
use isovol::{Axis, Error};
use serde_json::Value;

use super::textured_scene::{Read, read, textured_scene};

/// The weights the file's `weights` channel of `node` gives at `time` (LINEAR).
fn weights_at(r: &Read, node: usize, time: f32) -> Vec<f32> {
    let anim = r.doc.animations().last().expect("an animation");
    let channel = anim
        .channels()
        .find(|c| {
            c.target().node().index() == node
                && c.target().property() == gltf::animation::Property::MorphTargetWeights
        })
        .expect("a weights channel for the node");
    let reader = channel.reader(|b| Some(&r.buffers[b.index()]));
    let times: Vec<f32> = reader.read_inputs().unwrap().collect();
    let values: Vec<f32> = match reader.read_outputs().unwrap() {
        gltf::animation::util::ReadOutputs::MorphTargetWeights(w) => w.into_f32().collect(),
        _ => panic!("not weights"),
    };
    let k = values.len() / times.len();
    let row = |i: usize| values[i * k..(i + 1) * k].to_vec();
    if time <= times[0] {
        return row(0);
    }
    for i in 1..times.len() {
        if time <= times[i] {
            let s = (time - times[i - 1]) / (times[i] - times[i - 1]);
            return row(i - 1)
                .iter()
                .zip(row(i))
                .map(|(a, b)| a + (b - a) * s)
                .collect();
        }
    }
    row(times.len() - 1)
}

/// What a player draws for `node` at `time`: per primitive, local positions (base + Σ w·Δ;
/// `None`: the base, as when nothing plays).
fn played(r: &Read, node: &gltf::Node<'_>, time: Option<f32>) -> Vec<Vec<DVec3>> {
    let w = time.map_or_else(Vec::new, |t| weights_at(r, node.index(), t));
    node.mesh()
        .unwrap()
        .primitives()
        .map(|p| {
            let reader = p.reader(|b| Some(&r.buffers[b.index()]));
            let mut pos: Vec<DVec3> = reader
                .read_positions()
                .unwrap()
                .map(|v| DVec3::from_array(v.map(f64::from)))
                .collect();
            for (j, (deltas, _, _)) in reader.read_morph_targets().enumerate().take(w.len()) {
                for (p, d) in pos.iter_mut().zip(deltas.expect("a POSITION target")) {
                    *p += f64::from(w[j]) * DVec3::from_array(d.map(f64::from));
                }
            }
            pos
        })
        .collect()
}

/// The volume a player draws at `time`, over every drawn node (world space; the face-split
/// soups of closed surfaces enclose what their welded surfaces do).
fn played_volume(r: &Read, time: Option<f32>) -> f64 {
    let mut sum = 0.0;
    for (node, world) in r.drawn() {
        let flip = world.determinant() < 0.0;
        let positions = played(r, &node, time);
        for (p, pos) in node.mesh().unwrap().primitives().zip(positions) {
            let reader = p.reader(|b| Some(&r.buffers[b.index()]));
            let idx: Vec<u32> = reader.read_indices().unwrap().into_u32().collect();
            for t in idx.chunks(3) {
                let [a, b, c] = [0, 1, 2].map(|k| world.transform_point3(pos[t[k] as usize]));
                let v = a.dot(b.cross(c)) / 6.0;
                sum += if flip { -v } else { v };
            }
        }
    }
    sum
}

fn twist_key(time: f64, degrees: f64) -> Key {
    Key {
        time,
        pose: Pose::Presets(vec![
            PresetStep {
                preset: Preset::Twist,
                axis: Axis::W,
                amount: degrees,
            },
            PresetStep {
                preset: Preset::Squash,
                axis: Axis::U,
                amount: 1.0 - degrees / 450.0,
            },
        ]),
    }
}

/// A 0→90° twist over 1 s at `rate` samples a second baked into `asset` (GLB, volume kept): the
/// rate's samples only, no refinement, so the blends' error is there to measure.
fn bake_twist(asset: &Asset, rate: f64) -> (Take, Lattice, Baked) {
    let mut take = Take::new(vec![twist_key(0.0, 0.0), twist_key(1.0, 90.0)]);
    take.rate = rate;
    take.tolerance = 0.0;
    let lattice = take.lattice_for(asset, &LatticeOptions::default()).unwrap();
    let baked = bake(
        asset,
        &take,
        &lattice,
        &Correction::default(),
        MeshFormat::Glb,
    )
    .unwrap();
    (take, lattice, baked)
}

#[test]
fn a_baked_twist_of_a_textured_scene_plays_back_exact_at_every_sample_and_within_the_reported_blend_error_between()
 {
    let (input, _) = textured_scene();
    let asset = read_asset_bytes(&input, MeshFormat::Glb, &ReadOptions::default()).unwrap();
    let (take, lattice, baked) = bake_twist(&asset, 20.0);
    assert_eq!(baked.report.samples, 21);
    if let Some(dir) = std::env::var_os("ISOVOL_TEST_ARTIFACTS") {
        std::fs::write(
            std::path::Path::new(&dir).join("textured-scene-baked.glb"),
            &baked.bytes,
        )
        .unwrap();
    }
    let (a, b) = (read(&input), read(&baked.bytes));

    // The scene is kept: nodes, materials, images, the skin and its own animation.
    assert_eq!(b.doc.nodes().count(), a.doc.nodes().count());
    assert_eq!(b.doc.materials().count(), 2);
    assert_eq!(b.doc.images().count(), 2);
    assert_eq!(b.doc.skins().count(), 1);
    assert_eq!(b.doc.animations().count(), 2);
    // One target per sample on every drawn primitive, named.
    let json: Value =
        serde_json::from_slice(&gltf::binary::Glb::from_slice(&baked.bytes).unwrap().json).unwrap();
    for (node, _) in b.drawn() {
        let mesh = node.mesh().unwrap();
        for p in mesh.primitives() {
            assert_eq!(p.morph_targets().count(), 21);
        }
        let names = &json["meshes"][mesh.index()]["extras"]["targetNames"];
        assert_eq!(names[0], "key 0 @ 0.000 s");
        assert_eq!(names[1], "0.050 s");
        assert_eq!(names[20], "key 1 @ 1.000 s");
    }

    // At every sample, the played volume is the rest volume to f32, and the played positions
    // are the exact frame's.
    let rest = played_volume(&a, None);
    let solve = |lattice: &Lattice| {
        Deformer::new(asset.surface(), &lattice.clone())
            .unwrap()
            .solve(lattice, &Correction::default())
            .unwrap()
            .positions
    };
    let samples = take.samples(&lattice).unwrap();
    for s in &samples {
        let v = played_volume(&b, Some(s.time as f32));
        assert!(
            ((v - rest) / rest).abs() < 1e-6,
            "t = {}: {v} vs {rest}",
            s.time
        );
    }
    let last = &samples[samples.len() - 1];
    let exact = asset.weld().expand(&solve(&last.lattice)).unwrap();
    let sphere = b
        .drawn()
        .into_iter()
        .find(|(n, _)| n.name() == Some("Sphere"))
        .unwrap();
    let world: DMat4 = sphere.1;
    let got: Vec<DVec3> = played(&b, &sphere.0, Some(1.0)).concat();
    let worst = got
        .iter()
        .zip(&exact)
        .map(|(p, e)| (world.transform_point3(*p) - *e).length())
        .fold(0.0, f64::max);
    assert!(worst < 2e-6, "played vs exact frame: {worst}");

    // Between samples, a player's linear blend misses by about what the report says (the
    // report probes quarter points; halfway is among them) and no more.
    let mut worst_mid: f64 = 0.0;
    for w in samples.windows(2) {
        let t = 0.5 * (w[0].time + w[1].time);
        worst_mid = worst_mid.max(((played_volume(&b, Some(t as f32)) - rest) / rest).abs());
    }
    let reported = baked.report.worst_blend_error;
    assert!(worst_mid <= reported + 1e-6, "{worst_mid} vs {reported}");
    assert!(worst_mid > 0.1 * reported, "{worst_mid} vs {reported}");
    assert!(reported < 1e-3, "{reported}");
}

#[test]
fn a_bake_refines_the_intervals_whose_played_blend_misses_the_tolerance() {
    let (input, _) = textured_scene();
    let asset = read_asset_bytes(&input, MeshFormat::Glb, &ReadOptions::default()).unwrap();
    let mut take = Take::new(vec![twist_key(0.0, 0.0), twist_key(1.0, 90.0)]);
    take.rate = 10.0;
    take.tolerance = 2e-5;
    let lattice = take
        .lattice_for(&asset, &LatticeOptions::default())
        .unwrap();
    let baked = bake(
        &asset,
        &take,
        &lattice,
        &Correction::default(),
        MeshFormat::Glb,
    )
    .unwrap();
    assert!(baked.report.samples > 11, "{}", baked.report.samples);
    let (a, b) = (read(&input), read(&baked.bytes));
    let rest = played_volume(&a, None);
    // Played at nine points of every interval of the file's own keyframe times.
    let worst = baked
        .report
        .times
        .windows(2)
        .flat_map(|w| (1..10).map(move |i| w[0] + (w[1] - w[0]) * f64::from(i) / 10.0))
        .map(|t| ((played_volume(&b, Some(t as f32)) - rest) / rest).abs())
        .fold(0.0, f64::max);
    assert!(worst <= 1.05 * take.tolerance, "{worst}");
}

#[test]
fn a_key_that_moves_few_vertices_is_a_sparse_target_and_a_still_one_reads_shared_zeros() {
    let mesh = icosphere(3, 1.0, DVec3::ZERO);
    let bytes = isovol::mesh::io::write_mesh_bytes(&mesh, MeshFormat::Obj).unwrap();
    let asset = read_asset_bytes(&bytes, MeshFormat::Obj, &ReadOptions::default()).unwrap();
    let mut options = LatticeOptions::default();
    options.dims = [8, 8, 8];
    let lattice = Lattice::fit(DVec3::splat(-1.0), DVec3::splat(1.0), &options).unwrap();
    // One corner node pulled out: only the vertices in its support move.
    let mut points = lattice.points().to_vec();
    let corner = lattice.index(6, 6, 6);
    points[corner] += DVec3::splat(0.3);
    let mut take = Take::new(vec![
        Key {
            time: 0.0,
            pose: Pose::Lattice,
        },
        Key {
            time: 0.5,
            pose: Pose::Points(points),
        },
    ]);
    take.rate = 0.0;
    let mut correction = Correction::default();
    correction.axes.clear();
    let baked = bake(&asset, &take, &lattice, &correction, MeshFormat::Glb).unwrap();
    let json: Value =
        serde_json::from_slice(&gltf::binary::Glb::from_slice(&baked.bytes).unwrap().json).unwrap();
    let targets = &json["meshes"][0]["primitives"][0]["targets"];
    let accessor = |t: usize| &json["accessors"][targets[t]["POSITION"].as_u64().unwrap() as usize];
    // The rest key moves nothing: it reads zeros, not a sparse or dense copy of its own.
    assert!(accessor(0).get("sparse").is_none());
    let zeros = &json["bufferViews"][accessor(0)["bufferView"].as_u64().unwrap() as usize];
    assert_eq!(zeros["byteLength"], 12 * mesh.vertex_count());
    let sparse = &accessor(1)["sparse"];
    let moved = sparse["count"].as_u64().unwrap() as usize;
    assert!(moved > 0 && moved * 4 <= mesh.vertex_count(), "{moved}");

    // Played back (the gltf crate fills in the sparse values), the key is the moved lattice's
    // deformation.
    let r = read(&baked.bytes);
    let node = r.doc.nodes().next().unwrap();
    let got = played(&r, &node, Some(0.5)).concat();
    let Pose::Points(p) = &take.keys[1].pose else {
        unreachable!()
    };
    let mut moved_lattice = lattice.clone();
    moved_lattice.set_points(p).unwrap();
    let worst = got
        .iter()
        .zip(&mesh.positions)
        .map(|(g, rest)| (*g - moved_lattice.deform_point(*rest)).length())
        .fold(0.0, f64::max);
    assert!(worst < 1e-6, "{worst}");
}

#[test]
fn baking_a_mesh_that_already_has_morph_targets_or_to_obj_is_refused() {
    let (input, mut json) = textured_scene();
    let asset = read_asset_bytes(&input, MeshFormat::Glb, &ReadOptions::default()).unwrap();
    let take = Take::new(vec![twist_key(0.0, 0.0)]);
    let lattice = take
        .lattice_for(&asset, &LatticeOptions::default())
        .unwrap();
    let correction = Correction::default();
    let e = bake(&asset, &take, &lattice, &correction, MeshFormat::Obj).unwrap_err();
    assert!(matches!(e, Error::UnsupportedFormat(_)), "{e}");

    let position = json["meshes"][0]["primitives"][0]["attributes"]["POSITION"].clone();
    json["meshes"][0]["primitives"][0]["targets"] = serde_json::json!([{ "POSITION": position }]);
    json["meshes"][0]["primitives"][1]["targets"] = serde_json::json!([{ "POSITION": position }]);
    let glb = gltf::binary::Glb::from_slice(&input).unwrap();
    let with_targets = gltf::binary::Glb {
        header: glb.header,
        json: serde_json::to_vec(&json).unwrap().into(),
        bin: glb.bin,
    }
    .to_vec()
    .unwrap();
    let asset = read_asset_bytes(&with_targets, MeshFormat::Glb, &ReadOptions::default()).unwrap();
    let e = bake(&asset, &take, &lattice, &correction, MeshFormat::Glb).unwrap_err();
    assert!(
        e.to_string()
            .contains("meshes[0] already has morph targets"),
        "{e}"
    );
}

#[test]
fn a_meshopt_compressed_quantized_sphere_bakes_to_targets_that_play_back_exact_on_its_quantized_base()
 {
    let (packed, _) = super::meshopt_scene::packed_sphere("EXT_meshopt_compression", 0);
    let input = packed.glb();
    let asset = read_asset_bytes(&input, MeshFormat::Glb, &ReadOptions::default()).unwrap();
    let (_, _, baked) = bake_twist(&asset, 10.0);
    if let Some(dir) = std::env::var_os("ISOVOL_TEST_ARTIFACTS") {
        std::fs::write(
            std::path::Path::new(&dir).join("quantized-sphere-baked.glb"),
            &baked.bytes,
        )
        .unwrap();
    }
    // Written uncompressed; the base stays quantized, so the extension stays required.
    let json: Value =
        serde_json::from_slice(&gltf::binary::Glb::from_slice(&baked.bytes).unwrap().json).unwrap();
    let used = json["extensionsUsed"].to_string();
    assert!(!used.contains("meshopt"), "{used}");
    assert!(used.contains("KHR_mesh_quantization"), "{used}");
    let base_position = &json["accessors"]
        [json["meshes"][0]["primitives"][0]["attributes"]["POSITION"]
            .as_u64()
            .unwrap() as usize];
    assert_eq!(
        base_position["componentType"], 5122,
        "the base is still i16"
    );

    // The base as dequantized and placed by the node (the reader's spec formulas are tested in
    // `quantized`), plus the targets as a player adds them: the node's linear part times
    // Σ w·Δ, with Δ read by the gltf crate.
    let back = read_asset_bytes(&baked.bytes, MeshFormat::Glb, &ReadOptions::default()).unwrap();
    let base = &back.stored().positions;
    // The gltf crate refuses a required extension it does not know: read the targets (f32)
    // from the file with that list emptied.
    let glb = gltf::binary::Glb::from_slice(&baked.bytes).unwrap();
    let mut lenient = json.clone();
    lenient
        .as_object_mut()
        .unwrap()
        .remove("extensionsRequired");
    let r = read(&super::meshopt_scene::glb(&lenient, &glb.bin.unwrap()));
    let (node, world) = r.drawn().into_iter().next().unwrap();
    let prim = node.mesh().unwrap().primitives().next().unwrap();
    let reader = prim.reader(|b| Some(&r.buffers[b.index()]));
    let targets: Vec<Vec<DVec3>> = reader
        .read_morph_targets()
        .map(|(d, _, _)| {
            d.unwrap()
                .map(|v| DVec3::from_array(v.map(f64::from)))
                .collect()
        })
        .collect();
    assert_eq!(targets.len(), baked.report.samples);
    let triangles = &back.stored().triangles;
    let volume_at = |time: f32| {
        let w = weights_at(&r, node.index(), time);
        let played: Vec<DVec3> = (0..base.len())
            .map(|v| {
                let d: DVec3 = (0..w.len()).map(|j| f64::from(w[j]) * targets[j][v]).sum();
                base[v] + world.transform_vector3(d)
            })
            .collect();
        isovol::mesh::signed_volume(&played, triangles, DVec3::ZERO)
    };
    let rest = isovol::mesh::signed_volume(base, triangles, DVec3::ZERO);
    let mut worst_mid: f64 = 0.0;
    for (i, &t) in baked.report.times.iter().enumerate() {
        let v = volume_at(t as f32);
        assert!(((v - rest) / rest).abs() < 1e-6, "t = {t}: {v} vs {rest}");
        if let Some(&next) = baked.report.times.get(i + 1) {
            let mid = volume_at((0.5 * (t + next)) as f32);
            worst_mid = worst_mid.max(((mid - rest) / rest).abs());
        }
    }
    let reported = baked.report.worst_blend_error;
    assert!(worst_mid <= reported + 1e-6, "{worst_mid} vs {reported}");
    assert!(worst_mid > 0.1 * reported, "{worst_mid} vs {reported}");
    // The last key is a 90° twist, not the rest shape.
    let last = *baked.report.times.last().unwrap() as f32;
    let w = weights_at(&r, node.index(), last);
    assert!(w[w.len() - 1] == 1.0 && targets[w.len() - 1].iter().any(|d| d.length() > 1.0));
}
