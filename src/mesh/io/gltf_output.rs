//! The document a scene write-back produces: the input JSON and the one buffer it will refer
//! to. The buffer is assembled once, into the file itself: the input's buffer views are
//! borrowed, new values (overwriting an accessor in place, or appended) are kept as they are
//! and converted to `f32` where they land, so no buffer byte is copied twice.

use std::borrow::Cow;
use std::ops::Range;
use std::rc::Rc;

use glam::DVec3;
use serde_json::{Value, json};

use super::MeshFormat;
use super::gltf::{FORMAT, Scene, glb_start, read_external};
use super::gltf_owners::{Owners, Place};
use crate::{Error, Result};

/// A piece of the output buffer; each starts at a 4-byte aligned offset.
enum Part<'a> {
    /// An input buffer view.
    Input(&'a [u8]),
    /// Bytes read from elsewhere (an external image).
    Owned(Vec<u8>),
    /// An appended accessor of this many bytes, filled from its [`Values`].
    New(usize),
}

impl Part<'_> {
    fn len(&self) -> usize {
        match self {
            Part::Input(b) => b.len(),
            Part::Owned(b) => b.len(),
            Part::New(n) => *n,
        }
    }
}

/// New values for one accessor, converted to `f32` as the file is assembled.
#[derive(Clone)]
pub(super) enum Values<'a> {
    /// `f64` vectors (positions, normals): `all[range]`.
    Vec3(Rc<Cow<'a, [DVec3]>>, Range<usize>),
    /// Tangents.
    Vec4(Rc<Vec<[f32; 4]>>),
}

impl Values<'_> {
    fn len(&self) -> usize {
        match self {
            Values::Vec3(_, r) => r.len(),
            Values::Vec4(v) => v.len(),
        }
    }

    pub fn components(&self) -> usize {
        match self {
            Values::Vec3(..) => 3,
            Values::Vec4(_) => 4,
        }
    }

    /// Per-component `(min, max)` of the stored `f32` values; a vector beyond the `f32` range
    /// is refused by vertex.
    fn bounds(&self) -> Result<(Vec<f32>, Vec<f32>)> {
        let n = self.components();
        let (mut min, mut max) = (vec![f32::INFINITY; n], vec![f32::NEG_INFINITY; n]);
        let mut add = |v: &[f32]| {
            for k in 0..n {
                min[k] = min[k].min(v[k]);
                max[k] = max[k].max(v[k]);
            }
        };
        match self {
            Values::Vec3(all, range) => {
                for (i, p) in all[range.clone()].iter().enumerate() {
                    let v = p.as_vec3().to_array();
                    if !v.iter().all(|c| c.is_finite()) {
                        return Err(Error::InvalidMesh(format!(
                            "vertex {i} ({:?}) is outside the f32 range glTF stores",
                            p.to_array()
                        )));
                    }
                    add(&v);
                }
            }
            Values::Vec4(all) => all.iter().for_each(|v| add(v)),
        }
        Ok((min, max))
    }

    /// Writes the values as little-endian `f32`, `stride` bytes apart, from the start of `dst`.
    fn write(&self, dst: &mut [u8], stride: usize) {
        fn put<const N: usize>(dst: &mut [u8], stride: usize, v: impl Iterator<Item = [f32; N]>) {
            for (at, v) in dst.chunks_mut(stride).zip(v) {
                for (out, c) in at[..4 * N].chunks_exact_mut(4).zip(v) {
                    out.copy_from_slice(&c.to_le_bytes());
                }
            }
        }
        match self {
            Values::Vec3(all, range) => put(
                dst,
                stride,
                all[range.clone()].iter().map(|p| p.as_vec3().to_array()),
            ),
            Values::Vec4(all) => put(dst, stride, all.iter().copied()),
        }
    }
}

/// Which `min`/`max` an accessor gets.
#[derive(Clone, Copy, PartialEq)]
pub(super) enum Bounds {
    /// Always (POSITION: the specification requires them).
    Always,
    /// Only where the input accessor had them (they must match the new values); none on an
    /// appended accessor.
    IfPresent,
}

/// The JSON being written and the one buffer it will refer to.
pub(super) struct Output<'a> {
    pub json: Value,
    parts: Vec<Part<'a>>,
    /// New values and where they go: (part, place in it, values).
    writes: Vec<(usize, Place, Values<'a>)>,
    /// Bytes of the buffer so far (each part aligned).
    len: usize,
    owners: Owners,
    scene: &'a Scene,
}

impl<'a> Output<'a> {
    /// The document with every buffer view in one buffer (part `i` is view `i`).
    pub fn new(scene: &'a Scene) -> Result<Output<'a>> {
        let mut json = scene.json.clone();
        let mut parts = Vec::with_capacity(scene.document.views().len() + 8);
        let mut len = 0usize;
        if let Some(list) = json.get_mut("bufferViews").and_then(Value::as_array_mut) {
            for (v, view) in scene.document.views().zip(list.iter_mut()) {
                let i = v.index();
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
                len = len.next_multiple_of(4);
                view["buffer"] = 0.into();
                view["byteOffset"] = len.into();
                len += bytes.len();
                parts.push(Part::Input(bytes));
            }
        }
        let owners = Owners::new(&scene.json, &scene.document);
        Ok(Output {
            json,
            parts,
            writes: Vec::new(),
            len,
            owners,
            scene,
        })
    }

    /// Where input accessor `accessor` can take new values in place (see [`Owners::place`]).
    pub fn place(
        &self,
        accessor: usize,
        mesh: usize,
        primitives: &[usize],
        semantic: &str,
        components: usize,
    ) -> Option<Place> {
        self.owners.place(
            &self.scene.document,
            accessor,
            mesh,
            primitives,
            semantic,
            components,
        )
    }

    /// Puts `values` into input accessor `accessor` at `place` and sets its `min`/`max` per
    /// `bounds`.
    pub fn overwrite(
        &mut self,
        accessor: usize,
        place: Place,
        values: Values<'a>,
        bounds: Bounds,
    ) -> Result<()> {
        if values.len() != place.count {
            return Err(Error::Internal(format!(
                "{} values for accessor {accessor} of {}",
                values.len(),
                place.count
            )));
        }
        let (min, max) = values.bounds()?;
        let acc = &mut self.json["accessors"][accessor];
        if bounds == Bounds::Always || acc.get("min").is_some() || acc.get("max").is_some() {
            acc["min"] = json!(min);
            acc["max"] = json!(max);
        }
        self.writes.push((place.view, place, values));
        Ok(())
    }

    /// Appends an `f32` vertex accessor of `values` (with `min`/`max` for [`Bounds::Always`])
    /// and returns its index.
    pub fn push(&mut self, values: Values<'a>, bounds: Bounds) -> Result<usize> {
        let (min, max) = values.bounds()?;
        let (count, components) = (values.len(), values.components());
        let view = self.push_part(Part::New(4 * components * count), Some(34962))?;
        self.writes.push((
            self.parts.len() - 1,
            Place {
                view,
                offset: 0,
                stride: 4 * components,
                count,
            },
            values,
        ));
        let mut accessor = json!({
            "bufferView": view, "componentType": 5126, "count": count,
            "type": if components == 3 { "VEC3" } else { "VEC4" },
        });
        if bounds == Bounds::Always && count > 0 {
            accessor["min"] = json!(min);
            accessor["max"] = json!(max);
        }
        let list = array_mut(&mut self.json, "accessors")?;
        list.push(accessor);
        Ok(list.len() - 1)
    }

    /// Images stored as external files become buffer views (`data:` URIs stay as they are).
    pub fn embed_images(&mut self) -> Result<()> {
        let scene = self.scene;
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
            let view = self.push_part(Part::Owned(bytes), None)?;
            let image = self.json["images"][i]
                .as_object_mut()
                .ok_or_else(|| Error::parse(FORMAT, format!("images[{i}] is not an object")))?;
            image.remove("uri");
            image.insert("bufferView".into(), view.into());
            image.insert("mimeType".into(), mime.into());
        }
        Ok(())
    }

    /// Appends a buffer view of `bytes` (a bake's morph targets and animation) and returns its
    /// index.
    pub fn push_bytes(&mut self, bytes: Vec<u8>, target: Option<u32>) -> Result<usize> {
        self.push_part(Part::Owned(bytes), target)
    }

    /// Appends a buffer view of `part` and returns its index.
    fn push_part(&mut self, part: Part<'a>, target: Option<u32>) -> Result<usize> {
        self.len = self.len.next_multiple_of(4);
        let mut view = json!({ "buffer": 0, "byteOffset": self.len, "byteLength": part.len() });
        if let Some(t) = target {
            view["target"] = t.into();
        }
        self.len += part.len();
        self.parts.push(part);
        let list = array_mut(&mut self.json, "bufferViews")?;
        list.push(view);
        Ok(list.len() - 1)
    }

    /// Appends the buffer to `out`: every part at its offset, the new values written over it.
    fn assemble(&self, out: &mut Vec<u8>) {
        let mut writes: Vec<Vec<usize>> = vec![Vec::new(); self.parts.len()];
        for (i, (part, ..)) in self.writes.iter().enumerate() {
            writes[*part].push(i);
        }
        let start = out.len();
        for (part, mine) in self.parts.iter().zip(&writes) {
            out.resize(start + (out.len() - start).next_multiple_of(4), 0);
            let at = out.len();
            let len = part.len();
            // Input bytes that new values cover entirely are not copied first.
            let covered = mine.iter().any(|&w| {
                let (_, p, v) = &self.writes[w];
                let size = 4 * v.components();
                p.offset == 0 && p.stride == size && p.count * size == len
            });
            match part {
                Part::Input(b) if !covered => out.extend_from_slice(b),
                Part::Owned(b) => out.extend_from_slice(b),
                _ => out.resize(at + len, 0),
            }
            for &w in mine {
                let (_, p, v) = &self.writes[w];
                v.write(&mut out[at + p.offset..at + len], p.stride);
            }
        }
        out.resize(start + self.len.next_multiple_of(4), 0);
    }

    /// The file: the JSON with its one buffer, as GLB or as `.gltf` with a data URI.
    pub fn finish(mut self, format: MeshFormat) -> Result<Vec<u8>> {
        // The GLB container counts its length in a u32; keep well inside it.
        if self.len as u64 > u64::from(u32::MAX) - (1 << 20) {
            return Err(Error::InvalidMesh(format!(
                "{} bytes of buffer data exceed glTF's 4 GiB limit",
                self.len
            )));
        }
        let len = self.len.next_multiple_of(4);
        if len > 0 {
            let mut buffer = json!({ "byteLength": len });
            if format == MeshFormat::Gltf {
                let mut bin = Vec::with_capacity(len);
                self.assemble(&mut bin);
                buffer["uri"] = format!(
                    "data:application/octet-stream;base64,{}",
                    base64::encode(&bin)
                )
                .into();
            }
            self.json["buffers"] = json!([buffer]);
        } else if let Some(root) = self.json.as_object_mut() {
            root.remove("buffers");
        }
        let json = serde_json::to_vec(&self.json)
            .map_err(|e| Error::Internal(format!("glTF JSON: {e}")))?;
        if format == MeshFormat::Gltf {
            return Ok(json);
        }
        let mut out = glb_start(&json, (len > 0).then_some(len));
        if len > 0 {
            self.assemble(&mut out);
        }
        Ok(out)
    }
}

/// The top-level array `name`, created if the document has none.
pub(super) fn array_mut<'a>(json: &'a mut Value, name: &str) -> Result<&'a mut Vec<Value>> {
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
