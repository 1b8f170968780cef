//! Writing a glTF document with a deformation baked in as morph targets and an animation.
//!
//! The document is written back as [`super::gltf_scene`] writes it (everything kept, every
//! buffer in one, meshes drawn by several nodes un-shared), except that the base positions and
//! normals stay the rest pose. Each drawn primitive gets one morph target per frame:
//!
//! - `POSITION`: the frame's positions minus the rest positions, in the node's local space
//!   (`f32`, with the `min`/`max` the specification requires); a target that moves no vertex is
//!   an accessor without data (all zeros), one that moves at most a quarter of them a sparse
//!   accessor (vertex indices and their deltas only: a local edit stays small).
//! - `NORMAL`, where the primitive has normals: the frame's normals, recomputed as the scene
//!   writer recomputes them (hard edges kept), minus the input's.
//!
//! Tangents are not morphed. Each baked mesh gets `weights` (all 0: the rest pose when nothing
//! plays) and `extras.targetNames` (read by three.js and Blender), and one animation is added
//! whose `weights` channel, one per drawn node, goes from frame to frame linearly: at frame
//! `k`'s time the weights are 1 for target `k` and 0 for the others. Morph targets apply
//! before skinning, so a skinned mesh keeps its skin and plays its own animations over them.
//!
//! A mesh that already has morph targets is refused: its own targets and weight animations
//! would share one `weights` vector with the baked ones.

use std::collections::{HashMap, HashSet};

use ::gltf::Semantic;
use glam::DVec3;
use serde_json::{Value, json};

use super::MeshFormat;
use super::gltf::Scene;
use super::gltf_output::{Output, array_mut};
use super::gltf_scene::{NormalGroups, input_normals, local_positions};
use crate::mesh::TriMesh;
use crate::mesh::weld::Weld;
use crate::{Error, Result};

/// The animation to write: one name and time per frame.
pub(super) struct Animation<'a> {
    /// The animation's name.
    pub name: &'a str,
    /// Each frame's time, seconds, increasing.
    pub times: &'a [f64],
    /// Each frame's target name.
    pub target_names: &'a [String],
}

/// Writes `scene` with `frames` (one position per surface vertex, world space; `weld` maps the
/// flattened `rest` mesh's stored vertices to them) as morph targets animated by `animation`.
/// Each frame's targets are computed on their own (in parallel with the `parallel` feature),
/// then appended in frame order: the same file for every thread count.
pub(super) fn write(
    scene: &Scene,
    rest: &TriMesh,
    frames: &[Vec<DVec3>],
    weld: &Weld,
    animation: &Animation<'_>,
    format: MeshFormat,
) -> Result<Vec<u8>> {
    let n = rest.positions.len();
    if frames.iter().any(|f| f.len() != weld.welded)
        || weld.map.len() != n
        || animation.times.len() != frames.len()
        || animation.target_names.len() != frames.len()
        || frames.is_empty()
    {
        return Err(Error::Internal(format!(
            "{} frames, {} times and {} names for a glTF scene of {n} vertices",
            frames.len(),
            animation.times.len(),
            animation.target_names.len()
        )));
    }
    let meshes = scene.document.meshes().collect::<Vec<_>>();
    for inst in &scene.instances {
        let m = &meshes[inst.mesh];
        if m.primitives().any(|p| p.morph_targets().len() > 0) {
            return Err(Error::UnsupportedFormat(format!(
                "glTF meshes[{}] already has morph targets: a bake adds its own, and both would \
                 share the mesh's one weights vector (remove or apply them first)",
                inst.mesh
            )));
        }
    }
    let mut out = Output::new(scene)?;
    out.embed_images()?;
    if scene.document.nodes().len() == 0 {
        // Nothing places the meshes: give each a node, so an animation can target it.
        let nodes: Vec<Value> = (0..meshes.len()).map(|m| json!({ "mesh": m })).collect();
        out.json["scenes"] = json!([{ "nodes": (0..nodes.len()).collect::<Vec<_>>() }]);
        out.json["scene"] = 0.into();
        out.json["nodes"] = Value::Array(nodes);
    }

    let k = frames.len();
    let mut zeros = Zeros::default();
    let mut animated = Vec::new();
    let mut drawn_meshes = HashSet::new();
    let mut written_nodes = HashSet::new();
    for inst in &scene.instances {
        let node = inst.node.unwrap_or(inst.mesh);
        if !written_nodes.insert(node) {
            continue;
        }
        let target = if drawn_meshes.insert(inst.mesh) {
            inst.mesh
        } else {
            let copy = out.json["meshes"][inst.mesh].clone();
            let list = array_mut(&mut out.json, "meshes")?;
            list.push(copy);
            let index = list.len() - 1;
            out.json["nodes"][node]["mesh"] = index.into();
            index
        };
        animated.push(node);
        let singular = || {
            Error::InvalidMesh(format!(
                "glTF node {node}: its world matrix is singular, so deformed positions cannot \
                 be written back in its local space"
            ))
        };
        let range = inst.vertices.clone();
        let rest_local =
            local_positions(inst.world, &rest.positions[range.clone()]).ok_or_else(singular)?;
        let prims = meshes[inst.mesh].primitives().collect::<Vec<_>>();
        let old_normals = input_normals(scene, inst, &prims, rest_local.len())?;
        let has_normals = old_normals.iter().any(Option::is_some);
        let flip = inst.world.determinant() < 0.0;
        let base = range.start;
        let triangles: Vec<[usize; 3]> = inst
            .primitives
            .iter()
            .flat_map(|s| rest.triangles[s.triangles.clone()].iter())
            .map(|t| {
                let t = t.map(|i| i as usize - base);
                if flip { [t[0], t[2], t[1]] } else { t }
            })
            .collect();
        let rest_normals: Vec<DVec3> = old_normals
            .iter()
            .map(|n| n.map_or(DVec3::ZERO, |n| DVec3::from_array(n.map(f64::from))))
            .collect();

        // Targets per primitive, one per frame; primitives sharing a POSITION accessor share
        // their targets too: the first of them computes them.
        let mut first_of: HashMap<usize, usize> = HashMap::new();
        let owner: Vec<usize> = inst
            .primitives
            .iter()
            .enumerate()
            .map(|(i, span)| {
                let position = prims[span.index]
                    .get(&Semantic::Positions)
                    .map_or(usize::MAX - i, |a| a.index());
                *first_of.entry(position).or_insert(i)
            })
            .collect();
        let groups = has_normals.then(|| NormalGroups::new(&old_normals, &weld.map[range.clone()]));
        let frame_deltas = crate::par::map_each(k, |f| -> Result<Vec<Option<Targets>>> {
            let world: Vec<DVec3> = weld.map[range.clone()]
                .iter()
                .map(|&w| frames[f][w as usize])
                .collect();
            let local = local_positions(inst.world, &world).ok_or_else(singular)?;
            let normals = groups
                .as_ref()
                .map(|g| g.normals(&local, &old_normals, triangles.iter().copied()));
            inst.primitives
                .iter()
                .enumerate()
                .map(|(i, span)| {
                    if owner[i] != i {
                        return Ok(None);
                    }
                    let r = span.vertices.start - base..span.vertices.end - base;
                    let position = Delta::new(&local[r.clone()], &rest_local[r.clone()])?;
                    let normal = match (prims[span.index].get(&Semantic::Normals), &normals) {
                        (Some(_), Some(normals)) => {
                            Some(Delta::new(&normals[r.clone()], &rest_normals[r])?)
                        }
                        _ => None,
                    };
                    Ok(Some((position, normal)))
                })
                .collect()
        });
        let mut targets: Vec<Vec<Value>> = vec![Vec::with_capacity(k); prims.len()];
        for deltas in frame_deltas {
            let mut written: Vec<Option<Value>> = vec![None; inst.primitives.len()];
            for (i, delta) in deltas?.into_iter().enumerate() {
                let span = &inst.primitives[i];
                let t = match delta {
                    Some((position, normal)) => {
                        let mut t =
                            json!({ "POSITION": position.push(&mut out, &mut zeros, true)? });
                        if let Some(normal) = normal {
                            t["NORMAL"] = normal.push(&mut out, &mut zeros, false)?.into();
                        }
                        t
                    }
                    None => written[owner[i]].clone().unwrap_or(Value::Null),
                };
                written[i] = Some(t.clone());
                targets[span.index].push(t);
            }
        }
        // Primitives not read (lines) get empty targets: every primitive of a mesh must have
        // the same number.
        for (i, p) in prims.iter().enumerate() {
            if targets[i].is_empty() {
                let count = p.get(&Semantic::Positions).map_or(1, |a| a.count());
                let zero = push_zeros(&mut out, &mut zeros, count)?;
                targets[i] = vec![json!({ "POSITION": zero }); k];
            }
        }
        let mesh = &mut out.json["meshes"][target];
        for (i, t) in targets.into_iter().enumerate() {
            mesh["primitives"][i]["targets"] = Value::Array(t);
        }
        mesh["weights"] = json!(vec![0.0; k]);
        if mesh.get("extras").is_none_or(Value::is_object) {
            mesh["extras"]["targetNames"] = json!(animation.target_names);
        }
    }
    push_animation(&mut out, animation, &animated)?;
    // Decoded meshopt views are written plain; quantization is listed while still used.
    super::gltf_meshopt::clean_written_json(&mut out.json);
    out.finish(format)
}

/// Where the all-zero data of each vertex count already is: a still target (or a line
/// primitive's) reads one shared zero view rather than an accessor without data, which some
/// readers (the `gltf` crate, so Bevy) refuse although the specification allows it.
#[derive(Default)]
struct Zeros(HashMap<usize, usize>);

impl Zeros {
    /// The view of `count` zero VEC3s.
    fn view(&mut self, out: &mut Output, count: usize) -> Result<usize> {
        if let Some(&v) = self.0.get(&count) {
            return Ok(v);
        }
        let v = out.push_bytes(vec![0u8; 12 * count], Some(34962))?;
        // Several accessors read it: the specification then wants its stride stated.
        out.json["bufferViews"][v]["byteStride"] = 12.into();
        self.0.insert(count, v);
        Ok(v)
    }
}

/// One frame's target of one primitive: its POSITION deltas and, where it has normals, its
/// NORMAL deltas (`None` for a primitive that shares another's targets).
type Targets = (Delta, Option<Delta>);

/// A morph-target accessor's data: `a − b` (`f32` VEC3), computed apart from the document so
/// that frames can be computed in parallel. A vertex whose `f32` value is the same in `a` and
/// `b` has delta zero (what is left is below the `f32` spacing a player adds it to).
struct Delta {
    count: usize,
    min: [f32; 3],
    max: [f32; 3],
    data: DeltaData,
}

enum DeltaData {
    /// Every delta is zero: the shared zero view.
    Zero,
    /// At most a quarter of the deltas are not zero: their vertex indices (`u16`, or `u32`
    /// when `wide`) and values.
    Sparse {
        moved: usize,
        wide: bool,
        indices: Vec<u8>,
        values: Vec<u8>,
    },
    /// Every delta, little-endian `f32`s.
    Dense(Vec<u8>),
}

impl Delta {
    fn new(a: &[DVec3], b: &[DVec3]) -> Result<Delta> {
        let deltas: Vec<[f32; 3]> = a
            .iter()
            .zip(b)
            .map(|(a, b)| {
                let (fa, fb) = (a.as_vec3().to_array(), b.as_vec3().to_array());
                let d = (*a - *b).as_vec3().to_array();
                [0, 1, 2].map(|c| if fa[c] == fb[c] { 0.0 } else { d[c] })
            })
            .collect();
        if let Some(i) = deltas.iter().position(|d| !d.iter().all(|c| c.is_finite())) {
            return Err(Error::InvalidMesh(format!(
                "vertex {i} moves by {:?}, outside the f32 range glTF stores",
                (a[i] - b[i]).to_array()
            )));
        }
        let (mut min, mut max) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
        let mut moved = 0;
        for d in &deltas {
            for c in 0..3 {
                // `+ 0.0`: a zero delta is +0 in the bounds, as a reader sees the zeros it
                // fills in.
                min[c] = min[c].min(d[c] + 0.0);
                max[c] = max[c].max(d[c] + 0.0);
            }
            moved += usize::from(*d != [0.0; 3]);
        }
        let bytes = |d: &[f32; 3], out: &mut Vec<u8>| {
            for c in d {
                out.extend_from_slice(&c.to_le_bytes());
            }
        };
        let data = if moved == 0 {
            DeltaData::Zero
        } else if moved * 4 <= deltas.len() {
            let wide = deltas.len() > usize::from(u16::MAX);
            let mut indices = Vec::with_capacity(moved * if wide { 4 } else { 2 });
            let mut values = Vec::with_capacity(moved * 12);
            for (i, d) in deltas.iter().enumerate().filter(|(_, d)| **d != [0.0; 3]) {
                if wide {
                    indices.extend_from_slice(&(i as u32).to_le_bytes());
                } else {
                    indices.extend_from_slice(&(i as u16).to_le_bytes());
                }
                bytes(d, &mut values);
            }
            DeltaData::Sparse {
                moved,
                wide,
                indices,
                values,
            }
        } else {
            let mut out = Vec::with_capacity(deltas.len() * 12);
            for d in &deltas {
                bytes(d, &mut out);
            }
            DeltaData::Dense(out)
        };
        Ok(Delta {
            count: deltas.len(),
            min,
            max,
            data,
        })
    }

    /// Appends the accessor (with `min`/`max` when `bounds`) and returns its index.
    fn push(self, out: &mut Output, zeros: &mut Zeros, bounds: bool) -> Result<usize> {
        let mut accessor = json!({ "componentType": 5126, "count": self.count, "type": "VEC3" });
        match self.data {
            DeltaData::Zero => accessor["bufferView"] = zeros.view(out, self.count)?.into(),
            DeltaData::Sparse {
                moved,
                wide,
                indices,
                values,
            } => {
                let indices = out.push_bytes(indices, None)?;
                let values = out.push_bytes(values, None)?;
                accessor["sparse"] = json!({
                    "count": moved,
                    "indices": { "bufferView": indices, "componentType": if wide { 5125 } else { 5123 } },
                    "values": { "bufferView": values },
                });
            }
            DeltaData::Dense(bytes) => {
                accessor["bufferView"] = out.push_bytes(bytes, Some(34962))?.into();
            }
        }
        if bounds {
            accessor["min"] = json!(self.min);
            accessor["max"] = json!(self.max);
        }
        let list = array_mut(&mut out.json, "accessors")?;
        list.push(accessor);
        Ok(list.len() - 1)
    }
}

/// Appends an all-zero VEC3 accessor of `count` values, with its bounds.
fn push_zeros(out: &mut Output, zeros: &mut Zeros, count: usize) -> Result<usize> {
    let view = zeros.view(out, count)?;
    let list = array_mut(&mut out.json, "accessors")?;
    list.push(json!({
        "bufferView": view, "componentType": 5126, "count": count, "type": "VEC3",
        "min": [0.0, 0.0, 0.0], "max": [0.0, 0.0, 0.0],
    }));
    Ok(list.len() - 1)
}

/// Appends the animation: at frame `k`'s time, weight 1 on target `k` (LINEAR between), on the
/// `weights` of every node in `nodes`.
fn push_animation(out: &mut Output, animation: &Animation<'_>, nodes: &[usize]) -> Result<()> {
    let k = animation.times.len();
    let times: Vec<f32> = animation.times.iter().map(|&t| t as f32).collect();
    if times.windows(2).any(|w| w[1] <= w[0]) {
        return Err(Error::arg(
            "times",
            "two frames are closer in time than f32 seconds can tell apart",
        ));
    }
    let bytes: Vec<u8> = times.iter().flat_map(|t| t.to_le_bytes()).collect();
    let view = out.push_bytes(bytes, None)?;
    let mut weights = vec![0.0f32; k * k];
    for i in 0..k {
        weights[i * k + i] = 1.0;
    }
    let bytes: Vec<u8> = weights.iter().flat_map(|w| w.to_le_bytes()).collect();
    let weights_view = out.push_bytes(bytes, None)?;
    let accessors = array_mut(&mut out.json, "accessors")?;
    accessors.push(json!({
        "bufferView": view, "componentType": 5126, "count": k, "type": "SCALAR",
        "min": [times[0]], "max": [times[k - 1]],
    }));
    let input = accessors.len() - 1;
    accessors.push(json!({
        "bufferView": weights_view, "componentType": 5126, "count": k * k, "type": "SCALAR",
    }));
    let output = accessors.len() - 1;
    let channels: Vec<Value> = nodes
        .iter()
        .map(|&n| json!({ "sampler": 0, "target": { "node": n, "path": "weights" } }))
        .collect();
    array_mut(&mut out.json, "animations")?.push(json!({
        "name": animation.name,
        "samplers": [{ "input": input, "output": output, "interpolation": "LINEAR" }],
        "channels": channels,
    }));
    Ok(())
}
