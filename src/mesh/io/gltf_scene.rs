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
//!   become buffer views, so the written file stands alone. The old position, normal and
//!   tangent data stays in the buffer, unreferenced.
//! - **Decompressed**: buffer views that were meshopt-compressed (`EXT_`/`KHR_meshopt_compression`,
//!   decoded when read) are written uncompressed, the extension removed from the views, buffers
//!   and extension lists. Rewritten attributes are `f32` even where the input was quantized
//!   (`KHR_mesh_quantization`); the other quantized attributes (UVs, colours) stay as they were,
//!   and the extension stays listed while one does.
//! - **Not deformed**: line primitives (not read), and `EXT_mesh_gpu_instancing` copies (the
//!   base mesh is deformed; the per-copy transforms are kept).

use std::collections::{HashMap, HashSet};

use ::gltf::Semantic;
use glam::{DMat4, DVec3};
use serde_json::{Value, json};

use super::MeshFormat;
use super::gltf::{FORMAT, Scene, container, push_f32_vec3, read_external};
use super::gltf_accessor::read_f32;
use crate::mesh::TriMesh;
use crate::mesh::weld::Weld;
use crate::{Error, Result};

/// Writes `scene` with the flattened, deformed `mesh` (stored layout, world space, as
/// [`super::gltf::read_scene`] returned it) put back into its primitives. `weld` groups the
/// stored vertices for the recomputed normals.
pub(super) fn write(
    scene: &Scene,
    mesh: &TriMesh,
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
    out.embed_images(scene)?;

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
        let mut old_normals: Vec<Option<[f32; 3]>> = vec![None; local.len()];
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
            for (k, n) in values.into_iter().enumerate() {
                old_normals[span.vertices.start - base + k] = Some(n);
            }
        }
        let new_normals = recompute_normals(
            &local,
            &old_normals,
            &weld.map[inst.vertices.clone()],
            inst.primitives
                .iter()
                .flat_map(|s| mesh.triangles[s.triangles.clone()].iter())
                .map(|&t| local_triangle(t)),
        );

        // Accessors rewritten for this instance, by (attribute, input accessor): primitives
        // that share an accessor keep sharing its replacement.
        let mut rewritten: HashMap<(&str, usize), usize> = HashMap::new();
        for span in &inst.primitives {
            let p = &prims[span.index];
            let range = span.vertices.start - base..span.vertices.end - base;
            let position = p
                .get(&Semantic::Positions)
                .map_or(usize::MAX, |a| a.index());
            let new = match rewritten.get(&("POSITION", position)) {
                Some(&a) => a,
                None => out.push_vec3(&local[range.clone()], true)?,
            };
            rewritten.insert(("POSITION", position), new);
            set_attribute(&mut out.json, target, span.index, "POSITION", new);

            let normals = p
                .get(&Semantic::Normals)
                .map(|_| &new_normals[range.clone()]);
            if let (Some(acc), Some(n)) = (p.get(&Semantic::Normals), normals) {
                let new = match rewritten.get(&("NORMAL", acc.index())) {
                    Some(&a) => a,
                    None => out.push_vec3(n, false)?,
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
                        tangents.map(|t| out.push_vec4(&t)).transpose()?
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
fn set_attribute(json: &mut Value, mesh: usize, prim: usize, name: &str, accessor: usize) {
    json["meshes"][mesh]["primitives"][prim]["attributes"][name] = accessor.into();
}

/// World positions back in mesh coordinates; `None` for a singular matrix. The identity is
/// skipped so positions stay bit for bit what the deformation gave.
fn local_positions(world: DMat4, positions: &[DVec3]) -> Option<Vec<DVec3>> {
    if world == DMat4::IDENTITY {
        return Some(positions.to_vec());
    }
    let det = world.determinant();
    if !(det.is_finite() && det != 0.0) {
        return None;
    }
    let inverse = world.inverse();
    Some(
        positions
            .iter()
            .map(|&p| inverse.transform_point3(p))
            .collect(),
    )
}

/// Area-weighted vertex normals of the deformed faces, summed over every stored vertex at the
/// same surface vertex that had the same input normal: a UV seam stays smooth, a hard edge
/// (vertices split by their normals) stays hard. A vertex without an input normal, or whose
/// faces have no area, keeps its input normal (or `+z`).
fn recompute_normals(
    local: &[DVec3],
    old: &[Option<[f32; 3]>],
    welded: &[u32],
    triangles: impl Iterator<Item = [usize; 3]>,
) -> Vec<DVec3> {
    let (group, groups) = normal_groups(old, welded);
    let mut sums = vec![DVec3::ZERO; groups];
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

/// The JSON being written and the one buffer it will refer to.
struct Output {
    json: Value,
    bin: Vec<u8>,
}

impl Output {
    /// The document with every buffer view copied into one buffer.
    fn new(scene: &Scene) -> Result<Output> {
        let mut json = scene.json.clone();
        let views = scene.document.views().collect::<Vec<_>>();
        // Room for every view and the rewritten positions, normals and tangents (40 bytes a
        // vertex), so the buffer is not copied as it grows.
        let vertices = scene.instances.last().map_or(0, |i| i.vertices.end);
        let capacity = views.iter().map(|v| v.length() + 3).sum::<usize>() + 40 * vertices;
        let mut bin = Vec::with_capacity(capacity.min(super::MAX_FILE_BYTES as usize));
        if let Some(list) = json.get_mut("bufferViews").and_then(Value::as_array_mut) {
            for (i, view) in list.iter_mut().enumerate() {
                let v = &views[i];
                let data = &scene.buffers[v.buffer().index()];
                let bytes = v
                    .offset()
                    .checked_add(v.length())
                    .and_then(|end| data.get(v.offset()..end))
                    .ok_or_else(|| {
                        Error::parse(
                            FORMAT,
                            format!(
                                "bufferViews[{i}]: bytes {}..{} lie outside buffer {} ({} bytes)",
                                v.offset(),
                                v.offset().saturating_add(v.length()),
                                v.buffer().index(),
                                data.len()
                            ),
                        )
                    })?;
                align(&mut bin);
                view["buffer"] = 0.into();
                view["byteOffset"] = bin.len().into();
                bin.extend_from_slice(bytes);
            }
        }
        Ok(Output { json, bin })
    }

    /// Images stored as external files become buffer views (`data:` URIs stay as they are).
    fn embed_images(&mut self, scene: &Scene) -> Result<()> {
        let count = self
            .json
            .get("images")
            .and_then(Value::as_array)
            .map_or(0, Vec::len);
        for i in 0..count {
            let Some(uri) = self.json["images"][i]
                .get("uri")
                .and_then(Value::as_str)
                .map(str::to_owned)
            else {
                continue;
            };
            if uri.starts_with("data:") {
                continue;
            }
            let Some(base) = &scene.base else {
                return Err(Error::UnsupportedFormat(format!(
                    "glTF images[{i}].uri {uri:?} is an external file, which cannot be read \
                     when the glTF was given as bytes: embed the image (or use a .glb) so the \
                     written file keeps its texture"
                )));
            };
            let bytes = read_external(base, &uri, &format!("images[{i}].uri"))?;
            let mime = image_mime(&bytes, &uri).ok_or_else(|| {
                Error::UnsupportedFormat(format!(
                    "glTF images[{i}].uri {uri:?}: not a PNG, JPEG, WebP or KTX2 image"
                ))
            })?;
            let view = self.push_view(&bytes, None)?;
            let image = self.json["images"][i]
                .as_object_mut()
                .ok_or_else(|| Error::parse(FORMAT, format!("images[{i}] is not an object")))?;
            image.remove("uri");
            image.insert("bufferView".into(), view.into());
            image.insert("mimeType".into(), mime.into());
        }
        Ok(())
    }

    /// Appends a buffer view of `bytes` and returns its index.
    fn push_view(&mut self, bytes: &[u8], target: Option<u32>) -> Result<usize> {
        align(&mut self.bin);
        let mut view =
            json!({ "buffer": 0, "byteOffset": self.bin.len(), "byteLength": bytes.len() });
        if let Some(t) = target {
            view["target"] = t.into();
        }
        self.bin.extend_from_slice(bytes);
        let list = array_mut(&mut self.json, "bufferViews")?;
        list.push(view);
        Ok(list.len() - 1)
    }

    /// Appends an `f32` VEC3 vertex accessor (with `min`/`max` when `bounds`) and returns its index.
    fn push_vec3(&mut self, values: &[DVec3], bounds: bool) -> Result<usize> {
        let mut bytes = Vec::new();
        let (min, max) = push_f32_vec3(&mut bytes, values)?;
        let view = self.push_view(&bytes, Some(34962))?;
        let mut accessor = json!({
            "bufferView": view, "componentType": 5126, "count": values.len(), "type": "VEC3",
        });
        if bounds && !values.is_empty() {
            accessor["min"] = json!(min);
            accessor["max"] = json!(max);
        }
        let list = array_mut(&mut self.json, "accessors")?;
        list.push(accessor);
        Ok(list.len() - 1)
    }

    /// Appends an `f32` VEC4 vertex accessor and returns its index.
    fn push_vec4(&mut self, values: &[[f32; 4]]) -> Result<usize> {
        let bytes: Vec<u8> = values
            .iter()
            .flatten()
            .flat_map(|c| c.to_le_bytes())
            .collect();
        let view = self.push_view(&bytes, Some(34962))?;
        let list = array_mut(&mut self.json, "accessors")?;
        list.push(json!({
            "bufferView": view, "componentType": 5126, "count": values.len(), "type": "VEC4",
        }));
        Ok(list.len() - 1)
    }

    /// The file: the JSON with its one buffer, as GLB or as `.gltf` with a data URI.
    fn finish(mut self, format: MeshFormat) -> Result<Vec<u8>> {
        // The GLB container counts its length in a u32; keep well inside it.
        if self.bin.len() as u64 > u64::from(u32::MAX) - (1 << 20) {
            return Err(Error::InvalidMesh(format!(
                "{} bytes of buffer data exceed glTF's 4 GiB limit",
                self.bin.len()
            )));
        }
        align(&mut self.bin);
        let has_data = !self.bin.is_empty();
        if has_data {
            let mut buffer = json!({ "byteLength": self.bin.len() });
            if format == MeshFormat::Gltf {
                buffer["uri"] = format!(
                    "data:application/octet-stream;base64,{}",
                    base64::encode(&self.bin)
                )
                .into();
            }
            self.json["buffers"] = json!([buffer]);
        } else if let Some(root) = self.json.as_object_mut() {
            root.remove("buffers");
        }
        container(&self.json, has_data.then_some(self.bin), format)
    }
}

/// Pads to a multiple of 4 bytes: every accessor's component type then stays aligned.
fn align(bin: &mut Vec<u8>) {
    bin.resize(bin.len().next_multiple_of(4), 0);
}

/// The top-level array `name`, created if the document has none.
fn array_mut<'a>(json: &'a mut Value, name: &str) -> Result<&'a mut Vec<Value>> {
    let root = json
        .as_object_mut()
        .ok_or_else(|| Error::parse(FORMAT, "the document is not a JSON object"))?;
    root.entry(name)
        .or_insert_with(|| Value::Array(Vec::new()))
        .as_array_mut()
        .ok_or_else(|| Error::parse(FORMAT, format!("`{name}` is not an array")))
}

/// The MIME type glTF requires for an image in a buffer view, from its magic bytes (then from
/// the URI's extension).
fn image_mime(bytes: &[u8], uri: &str) -> Option<&'static str> {
    if bytes.starts_with(b"\x89PNG") {
        return Some("image/png");
    }
    if bytes.starts_with(b"\xFF\xD8\xFF") {
        return Some("image/jpeg");
    }
    if bytes.len() >= 12 && &bytes[..4] == b"RIFF" && &bytes[8..12] == b"WEBP" {
        return Some("image/webp");
    }
    if bytes.starts_with(b"\xABKTX 20\xBB") {
        return Some("image/ktx2");
    }
    let lower = uri.to_ascii_lowercase();
    [
        (".png", "image/png"),
        (".jpg", "image/jpeg"),
        (".jpeg", "image/jpeg"),
        (".webp", "image/webp"),
        (".ktx2", "image/ktx2"),
    ]
    .into_iter()
    .find(|(ext, _)| lower.ends_with(ext))
    .map(|(_, mime)| mime)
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
