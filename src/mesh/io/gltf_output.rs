//! The document a scene write-back produces: the input JSON and the one buffer it will refer
//! to, kept as pieces (the input's buffer views, borrowed until one is overwritten, and what is
//! appended) so that the input bytes are copied once, into the file.

use glam::DVec3;
use serde_json::{Value, json};

use super::MeshFormat;
use super::gltf::{FORMAT, Scene, glb, push_f32_vec3, read_external};
use super::gltf_owners::{Owners, Place};
use crate::{Error, Result};

/// A piece of the output buffer; each starts at a 4-byte aligned offset.
enum Part<'a> {
    Input(&'a [u8]),
    Owned(Vec<u8>),
}

impl Part<'_> {
    fn bytes(&self) -> &[u8] {
        match self {
            Part::Input(b) => b,
            Part::Owned(b) => b,
        }
    }
}

/// The JSON being written and the one buffer it will refer to.
pub(super) struct Output<'a> {
    pub json: Value,
    parts: Vec<Part<'a>>,
    /// Bytes of the buffer so far (each part aligned).
    len: usize,
    owners: Owners,
    scene: &'a Scene,
}

/// Which `min`/`max` an accessor written in place gets.
#[derive(Clone, Copy, PartialEq)]
pub(super) enum Bounds {
    /// Always (POSITION: the specification requires them).
    Always,
    /// Only where the input accessor had them (they must match the new values).
    IfPresent,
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

    /// The bytes of input view `view`, made writable (copied out of the input once).
    fn view_mut(&mut self, view: usize) -> Option<&mut Vec<u8>> {
        let part = self.parts.get_mut(view)?;
        if let Part::Input(b) = part {
            *part = Part::Owned(b.to_vec());
        }
        match part {
            Part::Owned(b) => Some(b),
            Part::Input(_) => None,
        }
    }

    /// Writes `values` as `f32` into accessor `accessor` at `place` and sets its `min`/`max`
    /// per `bounds`. Values beyond the `f32` range are refused by vertex, as when appending.
    pub fn overwrite<const N: usize>(
        &mut self,
        accessor: usize,
        place: Place,
        values: impl ExactSizeIterator<Item = [f32; N]>,
        bounds: Bounds,
    ) -> Result<()> {
        if values.len() != place.count {
            return Err(Error::Internal(format!(
                "{} values for accessor {accessor} of {}",
                values.len(),
                place.count
            )));
        }
        let bytes = self
            .view_mut(place.view)
            .ok_or_else(|| Error::Internal(format!("no buffer view {}", place.view)))?;
        let (mut min, mut max) = ([f32::INFINITY; N], [f32::NEG_INFINITY; N]);
        let region = &mut bytes[place.offset..];
        for (i, v) in values.enumerate() {
            if !v.iter().all(|c| c.is_finite()) {
                return Err(Error::InvalidMesh(format!(
                    "vertex {i} ({v:?}) is outside the f32 range glTF stores"
                )));
            }
            let at = &mut region[i * place.stride..i * place.stride + 4 * N];
            for (k, (c, out)) in v.iter().zip(at.chunks_exact_mut(4)).enumerate() {
                out.copy_from_slice(&c.to_le_bytes());
                min[k] = min[k].min(*c);
                max[k] = max[k].max(*c);
            }
        }
        let acc = &mut self.json["accessors"][accessor];
        if bounds == Bounds::Always || acc.get("min").is_some() || acc.get("max").is_some() {
            acc["min"] = json!(min.as_slice());
            acc["max"] = json!(max.as_slice());
        }
        Ok(())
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
            let view = self.push_view(bytes, None)?;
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
    fn push_view(&mut self, bytes: Vec<u8>, target: Option<u32>) -> Result<usize> {
        self.len = self.len.next_multiple_of(4);
        let mut view = json!({ "buffer": 0, "byteOffset": self.len, "byteLength": bytes.len() });
        if let Some(t) = target {
            view["target"] = t.into();
        }
        self.len += bytes.len();
        self.parts.push(Part::Owned(bytes));
        let list = array_mut(&mut self.json, "bufferViews")?;
        list.push(view);
        Ok(list.len() - 1)
    }

    /// Appends an `f32` VEC3 vertex accessor (with `min`/`max` when `bounds`) and returns its index.
    pub fn push_vec3(&mut self, values: &[DVec3], bounds: bool) -> Result<usize> {
        let mut bytes = Vec::new();
        let (min, max) = push_f32_vec3(&mut bytes, values)?;
        let view = self.push_view(bytes, Some(34962))?;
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
    pub fn push_vec4(&mut self, values: &[[f32; 4]]) -> Result<usize> {
        let bytes: Vec<u8> = values
            .iter()
            .flatten()
            .flat_map(|c| c.to_le_bytes())
            .collect();
        let view = self.push_view(bytes, Some(34962))?;
        let list = array_mut(&mut self.json, "accessors")?;
        list.push(json!({
            "bufferView": view, "componentType": 5126, "count": values.len(), "type": "VEC4",
        }));
        Ok(list.len() - 1)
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
        let has_data = len > 0;
        let parts: Vec<&[u8]> = self.parts.iter().map(Part::bytes).collect();
        if has_data {
            let mut buffer = json!({ "byteLength": len });
            if format == MeshFormat::Gltf {
                let mut bin = Vec::with_capacity(len);
                for p in &parts {
                    bin.resize(bin.len().next_multiple_of(4), 0);
                    bin.extend_from_slice(p);
                }
                bin.resize(len, 0);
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
        Ok(match format {
            MeshFormat::Gltf => json,
            _ => glb(&json, has_data.then_some(&parts[..])),
        })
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
