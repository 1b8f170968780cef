//! Writing a glTF document back with its meshes deformed: the document as read, with only
//! what the deformation changes rewritten.
//!
//! - **Kept unchanged**: nodes (names, TRS, hierarchy), scenes, materials, textures, samplers,
//!   UV sets, vertex colours, joints and weights, skins, animations, morph targets (their
//!   deltas apply on top of the deformed base), cameras, lights, every extension and extra.
//! - **Rewritten**: each drawn primitive's `POSITION` (the deformed positions, in its node's
//!   local space, `f32` with the `min`/`max` the specification requires); `NORMAL` where the
//!   input had normals, recomputed from the deformed faces with the input's hard edges kept
//!   (stored vertices at one position share a normal only if they shared it in the input);
//!   `TANGENT` where the input had tangents, recomputed by MikkTSpace (`bevy_mikktspace`)
//!   from the deformed positions, the new normals and the UV set of the material's normal
//!   texture (a vertex MikkTSpace gives no tangent keeps its old one).
//! - **Un-shared**: a mesh drawn by several nodes is deformed per instance, so each later
//!   instance gets a copy of the mesh with its own accessors.
//! - **Embedded**: every buffer goes into one (the GLB binary chunk, or a base64 `data:` URI
//!   in `.gltf`), and images stored as external files (read from the glTF's directory only)
//!   become buffer views, so the written file stands alone.
//! - **Overwritten in place**: an `f32` accessor that only this mesh's drawn primitives read,
//!   and only as this attribute, whose bytes nothing else reads (no other accessor, sparse
//!   block, image or extension; interleaved attributes are fine), takes the new values where it
//!   was, its `min`/`max` updated (`gltf_owners`): a single-instance asset keeps its size.
//!   Anything else (a shared or sparse accessor, a later instance's copy) gets a new accessor
//!   appended, and the old one stays for whatever else reads it.
//! - **Decompressed**: buffer views that were meshopt-compressed (`EXT_`/`KHR_meshopt_compression`,
//!   decoded when read) are written uncompressed, the extension removed from the views, buffers
//!   and extension lists. Rewritten attributes are `f32` even where the input was quantized
//!   (`KHR_mesh_quantization`); the other quantized attributes (UVs, colours) stay as they were,
//!   and the extension stays listed while one does.
//! - **Not deformed**: line primitives (not read), and `EXT_mesh_gpu_instancing` copies (the
//!   base mesh is deformed; the per-copy transforms are kept).

use std::borrow::Cow;
use std::collections::{HashMap, HashSet};
use std::rc::Rc;

use ::gltf::Semantic;
use glam::{DMat4, DVec3};
use serde_json::Value;

use super::MeshFormat;
use super::gltf::{FORMAT, Scene};
use super::gltf_accessor::read_f32;
use super::gltf_output::{Bounds, Output, Values, array_mut};
use crate::mesh::TriMesh;
use crate::mesh::weld::Weld;
use crate::{Error, Result};

/// Writes `scene` with the flattened, deformed `mesh` (stored layout, world space, as
/// [`super::gltf::read_scene`] returned it) put back into its primitives. `weld` groups the
/// stored vertices for the recomputed normals.
pub(super) fn write<'a>(
    scene: &'a Scene,
    mesh: &'a TriMesh,
    weld: &Weld,
    format: MeshFormat,
) -> Result<Vec<u8>> {
    let expected = scene.instances.last().map_or(0, |i| i.vertices.end);
    if mesh.positions.len() != expected || weld.map.len() != expected {
        return Err(Error::Internal(format!(
            "{} positions and {} weld entries for a glTF scene of {expected} vertices",
            mesh.positions.len(),
            weld.map.len()
        )));
    }
    let mut out = Output::new(scene)?;
    out.embed_images()?;

    let mut drawn_meshes = HashSet::new();
    let mut written_nodes = HashSet::new();
    let meshes = scene.document.meshes().collect::<Vec<_>>();
    for inst in &scene.instances {
        if let Some(node) = inst.node
            && !written_nodes.insert(node)
        {
            // A node reached from two scenes: its first placement is the one written.
            continue;
        }
        let target = if drawn_meshes.insert(inst.mesh) {
            inst.mesh
        } else {
            let copy = out.json["meshes"][inst.mesh].clone();
            let list = array_mut(&mut out.json, "meshes")?;
            list.push(copy);
            let index = list.len() - 1;
            if let Some(node) = inst.node {
                out.json["nodes"][node]["mesh"] = index.into();
            }
            index
        };
        let local = local_positions(inst.world, &mesh.positions[inst.vertices.clone()])
            .ok_or_else(|| {
                Error::InvalidMesh(format!(
                    "glTF node {}: its world matrix is singular, so deformed positions cannot \
                     be written back in its local space",
                    inst.node.map_or("-".into(), |n| n.to_string())
                ))
            })?;
        // Shared with the writes, which convert to `f32` only as the file is assembled.
        let local = Rc::new(local);
        let m = &meshes[inst.mesh];
        let prims = m.primitives().collect::<Vec<_>>();
        let flip = inst.world.determinant() < 0.0;
        let base = inst.vertices.start;
        // Local winding of a flattened triangle, in instance-local vertex indices.
        let local_triangle = |t: [u32; 3]| {
            let t = t.map(|i| i as usize - base);
            if flip { [t[0], t[2], t[1]] } else { t }
        };

        // The input's normals, per instance vertex, where its primitive has them.
        let old_normals = input_normals(scene, inst, &prims, local.len())?;
        let new_normals = Rc::new(Cow::<[DVec3]>::Owned(recompute_normals(
            &local,
            &old_normals,
            &weld.map[inst.vertices.clone()],
            inst.primitives
                .iter()
                .flat_map(|s| mesh.triangles[s.triangles.clone()].iter())
                .map(|&t| local_triangle(t)),
        )));

        // The first instance of a mesh writes its new values into the accessors it alone
        // reads; a later instance (a copy) appends its own.
        let in_place = target == inst.mesh;
        let drawn: Vec<usize> = inst.primitives.iter().map(|s| s.index).collect();
        let put = |out: &mut Output<'a>,
                   acc: Option<usize>,
                   semantic: &str,
                   values: Values<'a>,
                   bounds: Bounds|
         -> Result<usize> {
            let place = acc.filter(|_| in_place).and_then(|a| {
                out.place(a, inst.mesh, &drawn, semantic, values.components())
                    .map(|p| (a, p))
            });
            match place {
                Some((a, place)) => out.overwrite(a, place, values, bounds).map(|()| a),
                None => out.push(values, bounds),
            }
        };

        // Accessors rewritten for this instance, by (attribute, input accessor): primitives
        // that share an accessor keep sharing its replacement.
        let mut rewritten: HashMap<(&str, usize), usize> = HashMap::new();
        for span in &inst.primitives {
            let p = &prims[span.index];
            let range = span.vertices.start - base..span.vertices.end - base;
            let position = p.get(&Semantic::Positions).map(|a| a.index());
            let key = ("POSITION", position.unwrap_or(usize::MAX));
            let new = match rewritten.get(&key) {
                Some(&a) => a,
                None => put(
                    &mut out,
                    position,
                    "POSITION",
                    Values::Vec3(local.clone(), range.clone()),
                    Bounds::Always,
                )?,
            };
            rewritten.insert(key, new);
            set_attribute(&mut out.json, target, span.index, "POSITION", new);

            let normals = p
                .get(&Semantic::Normals)
                .map(|_| &new_normals[range.clone()]);
            if let Some(acc) = p.get(&Semantic::Normals) {
                let new = match rewritten.get(&("NORMAL", acc.index())) {
                    Some(&a) => a,
                    None => put(
                        &mut out,
                        Some(acc.index()),
                        "NORMAL",
                        Values::Vec3(new_normals.clone(), range.clone()),
                        Bounds::IfPresent,
                    )?,
                };
                rewritten.insert(("NORMAL", acc.index()), new);
                set_attribute(&mut out.json, target, span.index, "NORMAL", new);
            }

            if let Some(acc) = p.get(&Semantic::Tangents) {
                let new = match rewritten.get(&("TANGENT", acc.index())) {
                    Some(&a) => Some(a),
                    None => {
                        let triangles: Vec<[usize; 3]> = mesh.triangles[span.triangles.clone()]
                            .iter()
                            .map(|&t| local_triangle(t).map(|i| i - range.start))
                            .collect();
                        let tangents = recompute_tangents(
                            scene,
                            p,
                            &acc,
                            &local[range.clone()],
                            normals,
                            &triangles,
                            inst.mesh,
                        )?;
                        tangents
                            .map(|t| {
                                let t = Values::Vec4(Rc::new(t));
                                put(&mut out, Some(acc.index()), "TANGENT", t, Bounds::IfPresent)
                            })
                            .transpose()?
                    }
                };
                if let Some(new) = new {
                    rewritten.insert(("TANGENT", acc.index()), new);
                    set_attribute(&mut out.json, target, span.index, "TANGENT", new);
                }
            }
        }
    }
    // Decoded meshopt views are written plain; quantization is listed while still used.
    super::gltf_meshopt::clean_written_json(&mut out.json);
    out.finish(format)
}

/// Sets `meshes[mesh].primitives[prim].attributes[name] = accessor`.
pub(super) fn set_attribute(
    json: &mut Value,
    mesh: usize,
    prim: usize,
    name: &str,
    accessor: usize,
) {
    json["meshes"][mesh]["primitives"][prim]["attributes"][name] = accessor.into();
}

/// The input's normals of one instance, per instance vertex, where its primitive has them.
pub(super) fn input_normals(
    scene: &Scene,
    inst: &super::gltf::Instance,
    prims: &[::gltf::Primitive<'_>],
    count: usize,
) -> Result<Vec<Option<[f32; 3]>>> {
    let mut old = vec![None; count];
    for span in &inst.primitives {
        let p = &prims[span.index];
        let Some(acc) = p.get(&Semantic::Normals) else {
            continue;
        };
        let at = |e: String| {
            Error::parse(
                FORMAT,
                format!("mesh {} primitive {}: {e}", inst.mesh, span.index),
            )
        };
        let values: Vec<[f32; 3]> =
            read_f32(&acc, "NORMAL", &scene.buffers, scene.input_len).map_err(at)?;
        if values.len() != span.vertices.len() {
            return Err(at(format!(
                "NORMAL accessor {} has {} values for {} vertices",
                acc.index(),
                values.len(),
                span.vertices.len()
            )));
        }
        let start = span.vertices.start - inst.vertices.start;
        for (i, n) in values.into_iter().enumerate() {
            old[start + i] = Some(n);
        }
    }
    Ok(old)
}

/// World positions back in mesh coordinates; `None` for a singular matrix. The identity is
/// skipped so positions stay bit for bit what the deformation gave.
pub(super) fn local_positions(world: DMat4, positions: &[DVec3]) -> Option<Cow<'_, [DVec3]>> {
    if world == DMat4::IDENTITY {
        return Some(Cow::Borrowed(positions));
    }
    let det = world.determinant();
    if !(det.is_finite() && det != 0.0) {
        return None;
    }
    let inverse = world.inverse();
    Some(Cow::Owned(
        positions
            .iter()
            .map(|&p| inverse.transform_point3(p))
            .collect(),
    ))
}

/// Area-weighted vertex normals of the deformed faces, summed over every stored vertex at the
/// same surface vertex that had the same input normal: a UV seam stays smooth, a hard edge
/// (vertices split by their normals) stays hard. A vertex without an input normal, or whose
/// faces have no area, keeps its input normal (or `+z`).
pub(super) fn recompute_normals(
    local: &[DVec3],
    old: &[Option<[f32; 3]>],
    welded: &[u32],
    triangles: impl Iterator<Item = [usize; 3]>,
) -> Vec<DVec3> {
    NormalGroups::new(old, welded).normals(local, old, triangles)
}

/// Which stored vertices share a recomputed normal ([`recompute_normals`]): worked out once for
/// many frames of the same vertices.
pub(super) struct NormalGroups {
    group: Vec<u32>,
    groups: usize,
}

impl NormalGroups {
    pub(super) fn new(old: &[Option<[f32; 3]>], welded: &[u32]) -> NormalGroups {
        let (group, groups) = normal_groups(old, welded);
        NormalGroups { group, groups }
    }

    /// [`recompute_normals`] of `local` with these groups.
    pub(super) fn normals(
        &self,
        local: &[DVec3],
        old: &[Option<[f32; 3]>],
        triangles: impl Iterator<Item = [usize; 3]>,
    ) -> Vec<DVec3> {
        let group = &self.group;
        let mut sums = vec![DVec3::ZERO; self.groups];
        for t in triangles {
            let [a, b, c] = t.map(|i| local[i]);
            let f = (b - a).cross(c - a);
            for v in t {
                sums[group[v] as usize] += f;
            }
        }
        (0..local.len())
            .map(|v| {
                let fallback = old[v].map_or(DVec3::Z, |n| DVec3::from_array(n.map(f64::from)));
                match old[v] {
                    None => fallback,
                    Some(_) => sums[group[v] as usize].try_normalize().unwrap_or(fallback),
                }
            })
            .collect()
    }
}

/// Numbers the vertices by (surface vertex, input normal bits), ids in order of first
/// occurrence; a vertex without an input normal is a group of its own. The vertices of one
/// instance map to a contiguous range of surface ids (each instance welds as one group, in
/// order), so they are bucketed by surface id with a counting sort and each bucket is split by
/// normal: no hash table over a million vertices.
fn normal_groups(old: &[Option<[f32; 3]>], welded: &[u32]) -> (Vec<u32>, usize) {
    let n = welded.len();
    let lo = welded.iter().copied().min().unwrap_or(0);
    let span = welded
        .iter()
        .map(|&w| (w - lo) as usize + 1)
        .max()
        .unwrap_or(0);
    let mut start = vec![0u32; span + 1];
    for &w in welded {
        start[(w - lo) as usize + 1] += 1;
    }
    for i in 0..span {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut members = vec![0u32; n];
    for (v, &w) in welded.iter().enumerate() {
        let slot = &mut fill[(w - lo) as usize];
        members[*slot as usize] = v as u32;
        *slot += 1;
    }
    const NONE: u32 = u32::MAX;
    let bits = |v: usize| old[v].map(|n| n.map(|c| (c + 0.0).to_bits()));
    let mut group = vec![NONE; n];
    let mut count = 0u32;
    // The first vertex of a bucket numbers the whole bucket: a linear scan when it is small, a
    // sort when it is large (a cone's apex with thousands of flat faces).
    for v in 0..n {
        if group[v] != NONE {
            continue;
        }
        let b = (welded[v] - lo) as usize;
        let bucket = &members[start[b] as usize..start[b + 1] as usize];
        if bucket.len() <= 32 {
            for (i, &m) in bucket.iter().enumerate() {
                let m = m as usize;
                if group[m] != NONE {
                    continue;
                }
                group[m] = count;
                if let Some(key) = bits(m) {
                    for &o in &bucket[i + 1..] {
                        if group[o as usize] == NONE && bits(o as usize) == Some(key) {
                            group[o as usize] = count;
                        }
                    }
                }
                count += 1;
            }
        } else {
            let mut sorted: Vec<(Option<[u32; 3]>, u32)> =
                bucket.iter().map(|&m| (bits(m as usize), m)).collect();
            sorted.sort_unstable();
            for run in sorted.chunk_by(|a, b| a.0.is_some() && a.0 == b.0) {
                for &(_, m) in run {
                    group[m as usize] = count;
                }
                count += 1;
            }
        }
    }
    (group, count as usize)
}

/// MikkTSpace tangents of one primitive, or `None` when it has no UVs or normals to build them
/// from (its tangents are then kept as they are).
fn recompute_tangents(
    scene: &Scene,
    p: &::gltf::Primitive<'_>,
    acc: &::gltf::Accessor<'_>,
    positions: &[DVec3],
    normals: Option<&[DVec3]>,
    triangles: &[[usize; 3]],
    mesh: usize,
) -> Result<Option<Vec<[f32; 4]>>> {
    let at = |e: String| Error::parse(FORMAT, format!("mesh {mesh} primitive {}: {e}", p.index()));
    let Some(normals) = normals else {
        return Ok(None);
    };
    let set = p.material().normal_texture().map_or(0, |t| t.tex_coord());
    let Some(uv_acc) = p.get(&Semantic::TexCoords(set)) else {
        return Ok(None);
    };
    let uvs: Vec<[f32; 2]> = read_f32(
        &uv_acc,
        &format!("TEXCOORD_{set}"),
        &scene.buffers,
        scene.input_len,
    )
    .map_err(at)?;
    let old: Vec<[f32; 4]> =
        read_f32(acc, "TANGENT", &scene.buffers, scene.input_len).map_err(at)?;
    if uvs.len() != positions.len() || old.len() != positions.len() {
        return Err(at(format!(
            "TEXCOORD_{set} has {} and TANGENT {} values for {} vertices",
            uvs.len(),
            old.len(),
            positions.len()
        )));
    }
    let mut geometry = Tangents {
        positions,
        normals,
        uvs: &uvs,
        triangles,
        out: old,
    };
    // Vertices MikkTSpace leaves alone (no face with UV area) keep their old tangent, made
    // orthogonal to the new normal.
    for (t, n) in geometry.out.iter_mut().zip(normals) {
        let old = DVec3::new(t[0].into(), t[1].into(), t[2].into());
        let fixed = (old - *n * old.dot(*n))
            .try_normalize()
            .or_else(|| n.any_orthonormal_vector().try_normalize())
            .unwrap_or(DVec3::X);
        let w = if t[3] < 0.0 { -1.0 } else { 1.0 };
        *t = [fixed.x as f32, fixed.y as f32, fixed.z as f32, w];
    }
    bevy_mikktspace::generate_tangents(&mut geometry)
        .map_err(|e| Error::Internal(format!("MikkTSpace: {e}")))?;
    Ok(Some(geometry.out))
}

/// One primitive as MikkTSpace sees it.
struct Tangents<'a> {
    positions: &'a [DVec3],
    normals: &'a [DVec3],
    uvs: &'a [[f32; 2]],
    triangles: &'a [[usize; 3]],
    out: Vec<[f32; 4]>,
}

impl bevy_mikktspace::Geometry for Tangents<'_> {
    fn num_faces(&self) -> usize {
        self.triangles.len()
    }
    fn num_vertices_of_face(&self, _face: usize) -> usize {
        3
    }
    fn position(&self, face: usize, vert: usize) -> [f32; 3] {
        self.positions[self.triangles[face][vert]]
            .as_vec3()
            .to_array()
    }
    fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
        self.normals[self.triangles[face][vert]]
            .as_vec3()
            .to_array()
    }
    fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
        self.uvs[self.triangles[face][vert]]
    }
    fn set_tangent(
        &mut self,
        tangent: Option<bevy_mikktspace::TangentSpace>,
        face: usize,
        vert: usize,
    ) {
        if let Some(t) = tangent {
            self.out[self.triangles[face][vert]] = t.tangent_encoded();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::normal_groups;

    #[test]
    fn normal_groups_split_each_surface_vertex_by_its_input_normal_small_or_large() {
        for copies in [6u32, 200] {
            // Surface vertex 0 stored `copies` times with two normals alternating, then vertex
            // 1 once, then one copy of vertex 0 with no normal.
            let mut welded: Vec<u32> = vec![0; copies as usize];
            let mut old: Vec<Option<[f32; 3]>> = (0..copies)
                .map(|i| {
                    Some(if i % 2 == 0 {
                        [0.0, 0.0, 1.0]
                    } else {
                        [-0.0, 1.0, 0.0]
                    })
                })
                .collect();
            welded.push(1);
            old.push(Some([0.0, 0.0, 1.0]));
            welded.push(0);
            old.push(None);
            let (group, count) = normal_groups(&old, &welded);
            assert_eq!(count, 4, "{copies}");
            let n = copies as usize;
            assert!((0..n).all(|i| group[i] == group[i % 2]));
            assert_ne!(group[0], group[1]);
            assert_ne!(group[n], group[0], "another surface vertex, same normal");
            assert!(group[n + 1] != group[0] && group[n + 1] != group[1]);
        }
    }
}
