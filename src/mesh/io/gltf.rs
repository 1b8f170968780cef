//! glTF 2.0 (`.gltf` JSON and `.glb` binary) via the `gltf` crate.
//!
//! Reading flattens the scene: every triangle primitive of every mesh instance reachable from
//! the default scene (or from all scenes, or from all root nodes when there is no scene; every
//! mesh once, untransformed, when there are no nodes at all) is placed with its node's world
//! matrix, composed down the hierarchy in `f64`. An instance
//! whose matrix has a negative determinant (a mirror) gets its triangles' winding flipped, so
//! faces stay counter-clockwise seen from outside. Triangle strips and fans become triangles,
//! `POINTS` primitives contribute vertices only, and line primitives are skipped. Morph targets
//! and skins are ignored (the rest pose is read).
//!
//! Compressed and quantized files (gltfpack's): `EXT_meshopt_compression` and
//! `KHR_meshopt_compression` buffer views are decoded first ([`super::gltf_meshopt`]), and
//! `KHR_mesh_quantization` positions (`i8`/`u8`/`i16`/`u16`, normalized or not) are read as
//! `f32` ([`super::gltf_accessor`]), dequantized by their node's transform like any other.
//! `KHR_draco_mesh_compression` is refused (no maintained pure-Rust decoder).
//!
//! glTF positions are `f32`: a mesh written here and read back matches the original only to
//! `f32` precision (about 7 significant digits).

use std::borrow::Cow;
use std::path::Path;

use ::gltf::accessor::{DataType, Dimensions};
use ::gltf::mesh::Mode;
use ::gltf::scene::Transform;
use ::gltf::{Document, Gltf, Node, Semantic};
use glam::{DMat4, DQuat, DVec3};

pub(super) use super::gltf_accessor::check_accessor;
use super::gltf_accessor::read_f32;
use super::gltf_buffers::load_buffers;
pub(super) use super::gltf_buffers::read_external;
use super::gltf_meshopt;
use super::{MAX_ELEMENTS, MeshFormat, check_count, triangulate_fan, triangulate_strip};
use crate::mesh::TriMesh;
use crate::{Error, Result};

pub(super) const FORMAT: &str = "glTF";

/// Parses a `.gltf` or `.glb` document. `base` is the directory external buffers are read from;
/// without it only embedded data is allowed.
pub(super) fn read(bytes: &[u8], format: MeshFormat, base: Option<&Path>) -> Result<TriMesh> {
    read_scene(bytes, format, base).map(|(mesh, _)| mesh)
}

/// [`read`], keeping the document: what [`super::gltf_scene::write`] needs to write it back.
pub(super) fn read_scene(
    bytes: &[u8],
    format: MeshFormat,
    base: Option<&Path>,
) -> Result<(TriMesh, Scene)> {
    if bytes.is_empty() {
        return Err(Error::parse(FORMAT, "empty input (0 bytes)"));
    }
    if format == MeshFormat::Glb || bytes.starts_with(b"glTF") {
        check_glb_header(bytes)?;
    }
    let json = raw_json(bytes)?;
    refuse_compression(&json)?;
    let gltf = parse_and_validate(bytes)?;
    let fallback = gltf_meshopt::fallback_buffers(&json, bytes.len())?;
    let mut buffers = load_buffers(&gltf.document, gltf.blob, base, &fallback)?;
    gltf_meshopt::decode_views(&json, &mut buffers, bytes.len())?;
    let mut mesh = TriMesh::default();
    let mut placed = Vec::new();
    if gltf.document.nodes().len() == 0 {
        // Nothing places the meshes (a bare geometry file): read each once, untransformed.
        for m in gltf.document.meshes() {
            placed.push((None, m, DMat4::IDENTITY));
        }
    }
    for (node, world) in instances(&gltf.document)? {
        if let Some(m) = node.mesh() {
            // The specification: a skinned mesh is drawn by its joints, its node's transform
            // ignored; at the bind pose that is the mesh's own coordinates.
            let world = if node.skin().is_some() {
                DMat4::IDENTITY
            } else {
                world
            };
            placed.push((Some(node.index()), m, world));
        }
    }
    let mut instances = Vec::with_capacity(placed.len());
    for (node, m, world) in placed {
        let start = mesh.positions.len();
        let primitives = append_mesh(&mut mesh, &m, world, &buffers, bytes.len())?;
        instances.push(Instance {
            node,
            mesh: m.index(),
            world,
            vertices: start..mesh.positions.len(),
            primitives,
        });
    }
    let scene = Scene {
        json,
        document: gltf.document,
        buffers,
        instances,
        base: base.map(Path::to_path_buf),
        input_len: bytes.len(),
    };
    Ok((mesh, scene))
}

/// A glTF document as read, with where each mesh instance's vertices went in the flattened
/// mesh: enough to write the deformed positions back into the document.
pub(super) struct Scene {
    /// The document's JSON as it is in the file, every extension and extra included.
    pub json: serde_json::Value,
    /// The same document, parsed and validated.
    pub document: Document,
    /// The bytes of every buffer.
    pub buffers: Vec<Vec<u8>>,
    /// Each drawn mesh instance, in the order its vertices were appended.
    pub instances: Vec<Instance>,
    /// The directory external files are read from (none: only embedded data).
    pub base: Option<std::path::PathBuf>,
    /// The size of the file read (bounds implicit accessors, as when reading).
    pub input_len: usize,
}

/// One mesh drawn by one node (or by no node, in a file without nodes).
pub(super) struct Instance {
    /// The node, if any.
    pub node: Option<usize>,
    /// The mesh it draws.
    pub mesh: usize,
    /// Mesh coordinates to the flattened (world) coordinates.
    pub world: DMat4,
    /// Its vertices in the flattened mesh.
    pub vertices: std::ops::Range<usize>,
    /// Its triangle and point primitives (line primitives are not read).
    pub primitives: Vec<PrimitiveSpan>,
}

/// Where one primitive went in the flattened mesh.
pub(super) struct PrimitiveSpan {
    /// Its index in the mesh.
    pub index: usize,
    /// Its vertices (the POSITION accessor's values, in order).
    pub vertices: std::ops::Range<usize>,
    /// Its triangles (flattened indices; winding flipped under a mirroring world matrix).
    pub triangles: std::ops::Range<usize>,
}

/// The document's JSON text as a value: the whole file, or a GLB's JSON chunk.
fn raw_json(bytes: &[u8]) -> Result<serde_json::Value> {
    let json: Cow<'_, [u8]> = if bytes.starts_with(b"glTF") {
        ::gltf::binary::Glb::from_slice(bytes)
            .map_err(|e| Error::parse(FORMAT, e.to_string()))?
            .json
    } else {
        Cow::Borrowed(bytes)
    };
    serde_json::from_slice(&json).map_err(|e| Error::parse(FORMAT, format!("JSON: {e}")))
}

/// Draco-compressed geometry cannot be read here (there is no maintained pure-Rust decoder):
/// its uncompressed fallback (if any) would be deformed while a viewer that decodes the
/// extension draws the old shape, so it is refused. (Meshopt compression is decoded.)
fn refuse_compression(json: &serde_json::Value) -> Result<()> {
    const COMPRESSED: [&str; 1] = ["KHR_draco_mesh_compression"];
    for list in ["extensionsUsed", "extensionsRequired"] {
        if let Some(names) = json.get(list).and_then(|v| v.as_array())
            && let Some(name) = names
                .iter()
                .filter_map(|v| v.as_str())
                .find(|n| COMPRESSED.contains(n))
        {
            return Err(Error::UnsupportedFormat(format!(
                "glTF {list} names {name}: Draco-compressed geometry is not supported; \
                 decompress the file first (e.g. `gltf-transform copy`), or compress it with \
                 meshopt (`gltfpack -cc`), which is read"
            )));
        }
    }
    Ok(())
}

/// `Gltf::from_slice`, except that the one index the `gltf-json` validator dereferences without
/// a bounds check (a primitive's `POSITION` accessor, in its min/max hook: a panic) is checked
/// first, and the required extensions read here (meshopt compression, mesh quantization) are
/// not reported as unsupported. Everything else is left to the crate's validation.
fn parse_and_validate(bytes: &[u8]) -> Result<Gltf> {
    const HANDLED: [&str; 3] = [
        "EXT_meshopt_compression",
        "KHR_meshopt_compression",
        "KHR_mesh_quantization",
    ];
    let parse = |e: ::gltf::Error| Error::parse(FORMAT, e.to_string());
    let Gltf { document, blob } = Gltf::from_slice_without_validation(bytes).map_err(parse)?;
    let mut root = document.into_json();
    root.extensions_required
        .retain(|e| !HANDLED.contains(&e.as_str()));
    let json = &root;
    let positions =
        ::gltf::json::validation::Checked::Valid(::gltf::json::mesh::Semantic::Positions);
    for (m, mesh) in json.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            if let Some(index) = primitive.attributes.get(&positions)
                && index.value() >= json.accessors.len()
            {
                return Err(Error::parse(
                    FORMAT,
                    format!(
                        "mesh {m} primitive {p}: POSITION refers to accessor {} but the file has {} \
                         accessor(s)",
                        index.value(),
                        json.accessors.len()
                    ),
                ));
            }
        }
    }
    let document = Document::from_json(root).map_err(parse)?;
    Ok(Gltf { document, blob })
}

/// The `gltf` crate subtracts the 12-byte header from the declared length without checking it
/// (an overflow panic in debug builds), so the header is checked here first.
fn check_glb_header(bytes: &[u8]) -> Result<()> {
    let Some(header) = bytes.get(..12) else {
        return Err(Error::parse(
            FORMAT,
            format!(
                "GLB is {} bytes, shorter than its 12-byte header (truncated?)",
                bytes.len()
            ),
        ));
    };
    let declared = u32::from_le_bytes([header[8], header[9], header[10], header[11]]) as usize;
    if declared < 20 || declared > bytes.len() {
        return Err(Error::parse(
            FORMAT,
            format!(
                "GLB header says the file is {declared} bytes but it has {} (truncated?)",
                bytes.len()
            ),
        ));
    }
    Ok(())
}

/// Every node to draw with its world matrix, depth first. The hierarchy must be a forest
/// (as the specification requires); a node reached twice from one root set is an error
/// rather than an endless loop.
fn instances(doc: &Document) -> Result<Vec<(Node<'_>, DMat4)>> {
    let root_sets: Vec<Vec<Node<'_>>> = if let Some(scene) = doc.default_scene() {
        vec![scene.nodes().collect()]
    } else if doc.scenes().len() > 0 {
        doc.scenes().map(|s| s.nodes().collect()).collect()
    } else {
        let mut is_child = vec![false; doc.nodes().len()];
        for node in doc.nodes() {
            for child in node.children() {
                is_child[child.index()] = true;
            }
        }
        vec![doc.nodes().filter(|n| !is_child[n.index()]).collect()]
    };
    let mut out = Vec::new();
    for roots in root_sets {
        let mut seen = vec![false; doc.nodes().len()];
        let mut stack: Vec<(Node<'_>, DMat4)> = roots
            .into_iter()
            .rev()
            .map(|n| (n, DMat4::IDENTITY))
            .collect();
        while let Some((node, parent)) = stack.pop() {
            if std::mem::replace(&mut seen[node.index()], true) {
                return Err(Error::parse(
                    FORMAT,
                    format!(
                        "node {} is reached twice: the node hierarchy must be a tree",
                        node.index()
                    ),
                ));
            }
            let world = parent * local_matrix(&node)?;
            let children: Vec<_> = node.children().collect();
            stack.extend(children.into_iter().rev().map(|c| (c, world)));
            out.push((node, world));
        }
    }
    Ok(out)
}

/// A node's local matrix in `f64` (the `gltf` crate composes decomposed transforms in `f32`).
fn local_matrix(node: &Node<'_>) -> Result<DMat4> {
    let wide = |v: [f32; 3]| DVec3::from_array(v.map(f64::from));
    Ok(match node.transform() {
        Transform::Matrix { matrix } => {
            // The specification's matrices are affine (last row 0 0 0 1: decomposable to TRS);
            // a projective one would be applied one way when read and another when written.
            let row = [matrix[0][3], matrix[1][3], matrix[2][3], matrix[3][3]];
            if row != [0.0, 0.0, 0.0, 1.0] {
                return Err(Error::parse(
                    FORMAT,
                    format!(
                        "node {} matrix has last row {row:?}, not [0, 0, 0, 1] (not affine)",
                        node.index()
                    ),
                ));
            }
            DMat4::from_cols_array_2d(&matrix.map(|c| c.map(f64::from)))
        }
        Transform::Decomposed {
            translation,
            rotation,
            scale,
        } => {
            let [x, y, z, w] = rotation.map(f64::from);
            let q = DQuat::from_xyzw(x, y, z, w);
            let len = q.length();
            if !(len.is_finite() && len > 0.0) {
                return Err(Error::parse(
                    FORMAT,
                    format!(
                        "node {} rotation {rotation:?} is not a unit quaternion",
                        node.index()
                    ),
                ));
            }
            // Stored quaternions are unit only to f32 precision; normalise in f64.
            DMat4::from_scale_rotation_translation(wide(scale), q / len, wide(translation))
        }
    })
}

/// Appends every primitive of `m` placed by `world`.
/// `input_len` (the document's size) bounds accessors whose values are implicit (no buffer view).
fn append_mesh(
    out: &mut TriMesh,
    m: &::gltf::Mesh<'_>,
    world: DMat4,
    buffers: &[Vec<u8>],
    input_len: usize,
) -> Result<Vec<PrimitiveSpan>> {
    let flip = world.determinant() < 0.0;
    let mut spans = Vec::new();
    for prim in m.primitives() {
        let at = |what: String| format!("mesh {} primitive {}: {what}", m.index(), prim.index());
        let mode = prim.mode();
        if matches!(mode, Mode::Lines | Mode::LineLoop | Mode::LineStrip) {
            continue;
        }
        let Some(pos) = prim.get(&Semantic::Positions) else {
            return Err(Error::parse(FORMAT, at("no POSITION attribute".into())));
        };
        let count = pos.count();
        if count as u64 > MAX_ELEMENTS {
            // The accessor's own limit first (as `read_f32` words it), then all instances'.
            return Err(Error::parse(
                FORMAT,
                at(format!(
                    "POSITION accessor {} has {count} values, more than the limit of \
                     {MAX_ELEMENTS}",
                    pos.index()
                )),
            ));
        }
        if (out.positions.len() + count) as u64 > MAX_ELEMENTS {
            check_count(
                FORMAT,
                "vertices in all mesh instances",
                (out.positions.len() + count) as u64,
            )?;
        }
        // f32 or quantized (KHR_mesh_quantization), dense, implicit or sparse.
        let positions: Vec<[f32; 3]> = read_f32(&pos, "POSITION", buffers, input_len)
            .map_err(|e| Error::parse(FORMAT, at(e)))?;
        let reader = prim.reader(|b| buffers.get(b.index()).map(Vec::as_slice));
        let base = out.positions.len() as u32;
        out.positions.extend(
            positions
                .iter()
                .map(|p| world.transform_point3(DVec3::from_array(p.map(f64::from)))),
        );
        if mode == Mode::Points {
            spans.push(PrimitiveSpan {
                index: prim.index(),
                vertices: base as usize..out.positions.len(),
                triangles: out.triangles.len()..out.triangles.len(),
            });
            continue;
        }

        let indices: Vec<u32> = match prim.indices() {
            None => (0..count as u32).collect(),
            Some(acc) => {
                check_accessor(
                    &acc,
                    "indices",
                    &[DataType::U8, DataType::U16, DataType::U32],
                    Dimensions::Scalar,
                    input_len,
                )
                .map_err(|e| Error::parse(FORMAT, at(e)))?;
                let read: Vec<u32> = match reader.read_indices() {
                    Some(iter) => iter.into_u32().collect(),
                    None => {
                        return Err(Error::parse(
                            FORMAT,
                            at(format!(
                                "indices accessor {} lies outside its buffer",
                                acc.index()
                            )),
                        ));
                    }
                };
                if read.len() != acc.count() {
                    return Err(Error::parse(
                        FORMAT,
                        at(format!(
                            "indices accessor {} has {} of its {} values",
                            acc.index(),
                            read.len(),
                            acc.count()
                        )),
                    ));
                }
                if let Some(bad) = read.iter().find(|&&i| i as usize >= count) {
                    return Err(Error::InvalidMesh(format!(
                        "glTF {}",
                        at(format!(
                            "an index refers to vertex {bad} but the primitive has {count} vertices"
                        ))
                    )));
                }
                read
            }
        };
        let first = out.triangles.len();
        match mode {
            Mode::Triangles => {
                if !indices.len().is_multiple_of(3) {
                    return Err(Error::parse(
                        FORMAT,
                        at(format!(
                            "TRIANGLES with {} indices, not a multiple of 3",
                            indices.len()
                        )),
                    ));
                }
                out.triangles
                    .extend(indices.chunks_exact(3).map(|t| [t[0], t[1], t[2]]));
            }
            Mode::TriangleStrip => triangulate_strip(&indices, &mut out.triangles),
            Mode::TriangleFan => triangulate_fan(&indices, &mut out.triangles),
            _ => {}
        }
        for t in &mut out.triangles[first..] {
            *t = t.map(|i| i + base);
            if flip {
                t.swap(1, 2);
            }
        }
        if out.triangles.len() as u64 > MAX_ELEMENTS {
            check_count(
                FORMAT,
                "triangles in all mesh instances",
                out.triangles.len() as u64,
            )?;
        }
        spans.push(PrimitiveSpan {
            index: prim.index(),
            vertices: base as usize..out.positions.len(),
            triangles: first..out.triangles.len(),
        });
    }
    Ok(spans)
}

/// Appends `values` as little-endian `f32` triples and returns their `(min, max)`; a value
/// beyond the `f32` range is refused by vertex.
fn push_f32_vec3(out: &mut Vec<u8>, values: &[DVec3]) -> Result<([f32; 3], [f32; 3])> {
    let (mut min, mut max) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
    out.reserve(12 * values.len());
    for (i, p) in values.iter().enumerate() {
        let v = p.as_vec3().to_array();
        if !v.iter().all(|c| c.is_finite()) {
            return Err(Error::InvalidMesh(format!(
                "vertex {i} ({:?}) is outside the f32 range glTF stores",
                p.to_array()
            )));
        }
        for k in 0..3 {
            min[k] = min[k].min(v[k]);
            max[k] = max[k].max(v[k]);
            out.extend_from_slice(&v[k].to_le_bytes());
        }
    }
    Ok((min, max))
}

/// Writes a single mesh, node and scene: `f32` POSITION (with the `min`/`max` the specification
/// requires) and `u32` indices (a `POINTS` primitive for a point cloud). `.gltf` embeds the
/// buffer as a base64 data URI.
pub(super) fn write(mesh: &TriMesh, format: MeshFormat) -> Result<Vec<u8>> {
    let mut bin = Vec::with_capacity(12 * (mesh.positions.len() + mesh.triangles.len()));
    let (min, max) = push_f32_vec3(&mut bin, &mesh.positions)?;
    let positions_len = bin.len();
    for i in mesh.triangles.iter().flatten() {
        bin.extend_from_slice(&i.to_le_bytes());
    }
    let indices_len = bin.len() - positions_len;
    // The GLB container counts its length in a u32; keep well inside it.
    if bin.len() as u64 > u64::from(u32::MAX) - (1 << 20) {
        return Err(Error::InvalidMesh(format!(
            "{} bytes of vertex and index data exceed glTF's 4 GiB limit",
            bin.len()
        )));
    }

    let mut root = serde_json::json!({
        "asset": { "version": "2.0", "generator": concat!("isovol ", env!("CARGO_PKG_VERSION")) },
        "scene": 0,
        "scenes": [{ "nodes": [] }],
    });
    if !mesh.positions.is_empty() {
        let mut primitive = serde_json::json!({ "attributes": { "POSITION": 0 }, "mode": 0 });
        let mut views = vec![serde_json::json!({
            "buffer": 0, "byteOffset": 0, "byteLength": positions_len, "target": 34962,
        })];
        let mut accessors = vec![serde_json::json!({
            "bufferView": 0, "componentType": 5126, "count": mesh.positions.len(), "type": "VEC3",
            "min": min, "max": max,
        })];
        if !mesh.triangles.is_empty() {
            primitive["mode"] = 4.into();
            primitive["indices"] = 1.into();
            views.push(serde_json::json!({
                "buffer": 0, "byteOffset": positions_len, "byteLength": indices_len, "target": 34963,
            }));
            accessors.push(serde_json::json!({
                "bufferView": 1, "componentType": 5125, "count": 3 * mesh.triangles.len(), "type": "SCALAR",
            }));
        }
        let mut buffer = serde_json::json!({ "byteLength": bin.len() });
        if format == MeshFormat::Gltf {
            buffer["uri"] = format!(
                "data:application/octet-stream;base64,{}",
                base64::encode(&bin)
            )
            .into();
        }
        root["scenes"][0]["nodes"] = serde_json::json!([0]);
        root["nodes"] = serde_json::json!([{ "mesh": 0 }]);
        root["meshes"] = serde_json::json!([{ "primitives": [primitive] }]);
        root["accessors"] = accessors.into();
        root["bufferViews"] = views.into();
        root["buffers"] = serde_json::json!([buffer]);
    }
    container(&root, (!mesh.positions.is_empty()).then_some(bin), format)
}

/// The file: `root` as `.gltf` JSON, or as GLB with `bin` as its binary chunk.
pub(super) fn container(
    root: &serde_json::Value,
    bin: Option<Vec<u8>>,
    format: MeshFormat,
) -> Result<Vec<u8>> {
    let json = serde_json::to_vec(root).map_err(|e| Error::Internal(format!("glTF JSON: {e}")))?;
    if format == MeshFormat::Gltf {
        return Ok(json);
    }
    let mut out = glb_start(&json, bin.as_ref().map(|b| b.len().next_multiple_of(4)));
    if let Some(bin) = bin {
        let end = out.len() + bin.len().next_multiple_of(4);
        out.extend_from_slice(&bin);
        out.resize(end, 0);
    }
    Ok(out)
}

/// The start of a GLB: its header and JSON chunk (padded with spaces), and the header of a
/// binary chunk of `bin_len` bytes (a multiple of 4) when there is one, in a vector with room
/// for those bytes, so that the caller writes them once, in place.
pub(super) fn glb_start(json: &[u8], bin_len: Option<usize>) -> Vec<u8> {
    let json_len = json.len().next_multiple_of(4);
    let total = 12 + 8 + json_len + bin_len.map_or(0, |n| 8 + n);
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json_len as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(json);
    out.resize(20 + json_len, b' ');
    if let Some(n) = bin_len {
        out.extend_from_slice(&(n as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn glb_header_checks() {
        let e = read(b"glTF\x02\0\0\0", MeshFormat::Glb, None)
            .unwrap_err()
            .to_string();
        assert!(e.contains("shorter than its 12-byte header"), "{e}");
        let e = read(b"glTF\x02\0\0\0\x04\0\0\0", MeshFormat::Glb, None)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("header says the file is 4 bytes but it has 12"),
            "{e}"
        );
    }

    #[test]
    fn point_cloud_and_empty_round_trip() {
        let cloud = TriMesh {
            positions: vec![DVec3::new(1.0, 2.0, 3.0), DVec3::ZERO],
            triangles: vec![],
        };
        for format in [MeshFormat::Glb, MeshFormat::Gltf] {
            assert_eq!(
                read(&write(&cloud, format).unwrap(), format, None).unwrap(),
                cloud
            );
            let empty = TriMesh::default();
            assert_eq!(
                read(&write(&empty, format).unwrap(), format, None).unwrap(),
                empty
            );
        }
    }
}
