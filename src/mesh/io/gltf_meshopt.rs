//! `EXT_meshopt_compression` and `KHR_meshopt_compression`: compressed buffer views (what
//! gltfpack writes) decoded into the buffers the document reads, with the pure-Rust decoder
//! `meshoptimizer-rs` (so the native CLI and the wasm package decode alike).
//!
//! A compressed view names its compressed bytes in its extension object (`buffer`,
//! `byteOffset`, `byteLength`) and the layout they decode to (`count`, `byteStride`, `mode`,
//! `filter`); the view's own `buffer`/`byteOffset`/`byteLength` say where the decoded bytes
//! go. That buffer is usually a *fallback* buffer (`extensions.<name>.fallback: true`, often
//! with no `uri`): [`fallback_buffers`] marks them, the reader creates them as zeros of their
//! `byteLength` (never reading a `uri`), and [`decode_views`] writes each decoded view into
//! place. Everything after that reads ordinary, uncompressed buffer views.
//!
//! Bounded memory: the fallback buffers together, and the decoded views together, may not
//! exceed [`MAX_FILE_BYTES`] nor [`MAX_EXPANSION`] times the size of the file read; a larger
//! claim is refused (naming the field) before anything is allocated for it. Every decoder
//! error is a typed parse error naming the view and the field.
//!
//! Written back ([`clean_written_json`]), the views are plain and uncompressed: the extension
//! objects and the extension's name in `extensionsUsed`/`extensionsRequired` are removed;
//! `KHR_mesh_quantization` is kept there while an attribute still needs it.
//!
//! `KHR_draco_mesh_compression` stays refused (there is no maintained pure-Rust Draco decoder).

use meshoptimizer_rs::Workspace;
use meshoptimizer_rs::codec::{self, BufferView, Filter, Mode};
use serde_json::Value;

use super::MAX_FILE_BYTES;
use super::gltf::FORMAT;
use crate::{Error, Result};

/// The compression extensions decoded here (the KHR one is the EXT one ratified, adding vertex
/// codec version 1 and the `COLOR` filter).
pub(super) const EXTENSIONS: [&str; 2] = ["EXT_meshopt_compression", "KHR_meshopt_compression"];

/// How many bytes the decoded (and fallback) data may have per byte of the file read. The
/// vertex codec reaches about 64:1 on constant attributes (version 0) and several hundred to
/// one with version 1; real gltfpack files are 2–10:1. 1024:1 leaves every real file room while
/// a 2 KB fuzz input cannot ask for more than 2 MB.
pub const MAX_EXPANSION: u64 = 1024;

/// The most decoded (or fallback) bytes a file of `input_len` bytes may have.
pub(super) fn decoded_limit(input_len: usize) -> u64 {
    (input_len as u64)
        .saturating_mul(MAX_EXPANSION)
        .min(MAX_FILE_BYTES)
}

/// The extension object of `item` (a buffer or buffer view) and its name, if it has one.
fn extension(item: &Value) -> Option<(&'static str, &Value)> {
    let exts = item.get("extensions")?;
    // Both on one view: the ratified one wins (same fields).
    EXTENSIONS
        .iter()
        .rev()
        .find_map(|&name| exts.get(name).map(|e| (name, e)))
}

/// For each buffer of the document, whether it is a meshopt fallback buffer (its bytes are
/// only the decoded views', never read from its `uri`). Their total `byteLength` is checked
/// against [`decoded_limit`] here, before the reader allocates them.
pub(super) fn fallback_buffers(json: &Value, input_len: usize) -> Result<Vec<bool>> {
    let Some(list) = json.get("buffers").and_then(Value::as_array) else {
        return Ok(Vec::new());
    };
    let limit = decoded_limit(input_len);
    let mut total = 0u64;
    let mut out = Vec::with_capacity(list.len());
    for (i, buffer) in list.iter().enumerate() {
        let fallback = extension(buffer)
            .and_then(|(_, e)| e.get("fallback"))
            .and_then(Value::as_bool)
            == Some(true);
        if fallback {
            let length = buffer
                .get("byteLength")
                .and_then(Value::as_u64)
                .unwrap_or(u64::MAX);
            total = total.saturating_add(length);
            if total > limit {
                return Err(Error::parse(
                    FORMAT,
                    format!(
                        "buffers[{i}].byteLength: the meshopt fallback buffers total {total} \
                         bytes, more than the limit of {limit} ({MAX_EXPANSION}× the \
                         {input_len}-byte file, at most {MAX_FILE_BYTES})"
                    ),
                ));
            }
        }
        out.push(fallback);
    }
    Ok(out)
}

/// Decodes every compressed buffer view of `json` into `buffers` (indexed as the document's
/// buffers), at the view's own `buffer` and `byteOffset`.
pub(super) fn decode_views(json: &Value, buffers: &mut [Vec<u8>], input_len: usize) -> Result<()> {
    let Some(views) = json.get("bufferViews").and_then(Value::as_array) else {
        return Ok(());
    };
    let limit = decoded_limit(input_len);
    let mut total = 0u64;
    let mut workspace = Workspace::default();
    for (i, view) in views.iter().enumerate() {
        let Some((name, ext)) = extension(view) else {
            continue;
        };
        let field = |f: &str| {
            let object = format!("bufferViews[{i}].extensions.{name}");
            if f.is_empty() {
                object
            } else {
                format!("{object}.{f}")
            }
        };
        let err = |f: &str, what: String| Error::parse(FORMAT, format!("{}: {what}", field(f)));
        let c = Compressed::parse(ext, &|f, what| err(f, what))?;
        let decoded = c.count.saturating_mul(c.stride) as u64;
        total = total.saturating_add(decoded);
        if total > limit {
            return Err(err(
                "count",
                format!(
                    "the compressed views decode to {total} bytes in all, more than the limit \
                     of {limit} ({MAX_EXPANSION}× the {input_len}-byte file, at most \
                     {MAX_FILE_BYTES})"
                ),
            ));
        }
        let layout = c.layout(name).map_err(|(f, e)| err(f, e))?;

        // Where the decoded bytes go: the view's own buffer range, which must hold exactly them.
        let parent = |f: &str| format!("bufferViews[{i}].{f}");
        let target = uint(view.get("buffer")).unwrap_or(usize::MAX);
        let offset = uint(view.get("byteOffset")).unwrap_or(0);
        let length = uint(view.get("byteLength")).unwrap_or(usize::MAX);
        let stride = view
            .get("byteStride")
            .map(|s| uint(Some(s)).unwrap_or(usize::MAX));
        if layout.validate_parent(length, stride).is_err() {
            let (f, is) = if length != layout.byte_length() {
                ("byteLength", length)
            } else {
                ("byteStride", stride.unwrap_or(0))
            };
            return Err(Error::parse(
                FORMAT,
                format!(
                    "{} is {is} but {} is {} and {} {}: the decoded view is {} bytes of \
                     stride {}",
                    parent(f),
                    field("count"),
                    c.count,
                    field("byteStride"),
                    c.stride,
                    layout.byte_length(),
                    c.stride
                ),
            ));
        }
        let Some(target_len) = buffers.get(target).map(Vec::len) else {
            return Err(Error::parse(
                FORMAT,
                format!("{}: no buffer {target}", parent("buffer")),
            ));
        };
        let Some(end) = offset.checked_add(length).filter(|&e| e <= target_len) else {
            return Err(Error::parse(
                FORMAT,
                format!(
                    "{}: bytes {offset}..{} lie outside buffer {target} ({target_len} bytes)",
                    parent("byteOffset"),
                    offset.saturating_add(length)
                ),
            ));
        };
        let Some(source_len) = buffers.get(c.buffer).map(Vec::len) else {
            return Err(err("buffer", format!("no buffer {}", c.buffer)));
        };
        let Some(source_end) = c.offset.checked_add(c.length).filter(|&e| e <= source_len) else {
            return Err(err(
                "byteLength",
                format!(
                    "bytes {}..{} lie outside buffer {} ({source_len} bytes)",
                    c.offset,
                    c.offset.saturating_add(c.length),
                    c.buffer
                ),
            ));
        };

        // Source and destination may share a buffer: then the source is copied out first.
        let copied;
        let (source, destination): (&[u8], &mut [u8]) = if c.buffer == target {
            copied = buffers[c.buffer][c.offset..source_end].to_vec();
            (&copied, &mut buffers[target][offset..end])
        } else {
            let (a, b) = if c.buffer < target {
                let (lo, hi) = buffers.split_at_mut(target);
                (&lo[c.buffer], &mut hi[0])
            } else {
                let (lo, hi) = buffers.split_at_mut(c.buffer);
                (&hi[0], &mut lo[target])
            };
            (&a[c.offset..source_end], &mut b[offset..end])
        };
        c.decode(name, layout, destination, source, &mut workspace)
            .map_err(|e| {
                let (f, what) = describe(e, &c);
                err(f, what)
            })?;
    }
    Ok(())
}

/// A JSON integer as a `usize` (none if it is not one or does not fit).
fn uint(v: Option<&Value>) -> Option<usize> {
    v?.as_u64().and_then(|n| usize::try_from(n).ok())
}

/// One view's extension object, its fields checked for type.
struct Compressed<'a> {
    buffer: usize,
    offset: usize,
    length: usize,
    stride: usize,
    count: usize,
    mode: &'a str,
    filter: &'a str,
}

impl<'a> Compressed<'a> {
    fn parse(ext: &'a Value, err: &dyn Fn(&str, String) -> Error) -> Result<Self> {
        let int = |f: &str, required: bool| -> Result<usize> {
            match ext.get(f) {
                None if !required => Ok(0),
                None => Err(err(f, "missing (required)".into())),
                Some(v) => uint(Some(v))
                    .filter(|&n| n as u64 <= MAX_FILE_BYTES)
                    .ok_or_else(|| {
                        err(
                            f,
                            format!("{v} is not an integer from 0 to {MAX_FILE_BYTES}"),
                        )
                    }),
            }
        };
        let text = |f: &str, default: Option<&'static str>| -> Result<&'a str> {
            match (ext.get(f), default) {
                (None, Some(d)) => Ok(d),
                (None, None) => Err(err(f, "missing (required)".into())),
                (Some(v), _) => v
                    .as_str()
                    .ok_or_else(|| err(f, format!("{v} is not a string"))),
            }
        };
        if !ext.is_object() {
            return Err(err("", format!("{ext} is not an object")));
        }
        Ok(Compressed {
            buffer: int("buffer", true)?,
            offset: int("byteOffset", false)?,
            length: int("byteLength", true)?,
            stride: int("byteStride", true)?,
            count: int("count", true)?,
            mode: text("mode", None)?,
            filter: text("filter", Some("NONE"))?,
        })
    }

    /// The decoded layout, checked; on error the field at fault and why.
    fn layout(&self, name: &str) -> std::result::Result<BufferView, (&'static str, String)> {
        let mode = Mode::parse(self.mode).map_err(|_| {
            (
                "mode",
                format!("{:?} is not ATTRIBUTES, TRIANGLES or INDICES", self.mode),
            )
        })?;
        let filter = match (self.filter, name) {
            // The COLOR filter (KHR only) is applied after a filterless decode.
            ("COLOR", "KHR_meshopt_compression") => Filter::None,
            (f, _) => Filter::parse(f).map_err(|_| {
                (
                    "filter",
                    format!(
                        "{f:?} is not NONE, OCTAHEDRAL, QUATERNION or EXPONENTIAL{}",
                        if name == "KHR_meshopt_compression" {
                            " or COLOR"
                        } else {
                            ""
                        }
                    ),
                )
            })?,
        };
        if self.count == 0 {
            return Err(("count", "0; must be at least 1".into()));
        }
        if self.filter != "NONE" && mode != Mode::Attributes {
            return Err((
                "filter",
                format!(
                    "{:?} with mode {:?}: filters apply to ATTRIBUTES only",
                    self.filter, self.mode
                ),
            ));
        }
        if self.filter == "COLOR" && self.stride != 4 && self.stride != 8 {
            return Err((
                "byteStride",
                format!("{} with filter COLOR; must be 4 or 8", self.stride),
            ));
        }
        BufferView::new(mode, filter, self.count, self.stride).map_err(|e| match e {
            meshoptimizer_rs::Error::InvalidTopology => (
                "count",
                format!("{} is not a multiple of 3 (mode TRIANGLES)", self.count),
            ),
            meshoptimizer_rs::Error::SizeOverflow => (
                "count",
                format!("{} × byteStride {} overflows", self.count, self.stride),
            ),
            _ => (
                "byteStride",
                format!(
                    "{} is not valid for mode {} filter {} (ATTRIBUTES: a multiple of 4 up to \
                     256; OCTAHEDRAL 4 or 8, QUATERNION 8; TRIANGLES and INDICES: 2 or 4)",
                    self.stride, self.mode, self.filter
                ),
            ),
        })
    }

    /// Decodes `source` into `destination` (exactly the layout's bytes). EXT views go through
    /// the crate's checked EXT helper (vertex codec version 0 only, as EXT requires); KHR views
    /// decode raw (versions 0 and 1), then filter.
    fn decode(
        &self,
        name: &str,
        layout: BufferView,
        destination: &mut [u8],
        source: &[u8],
        ws: &mut Workspace,
    ) -> std::result::Result<(), meshoptimizer_rs::Error> {
        if name == "EXT_meshopt_compression" {
            return layout.decode_into(destination, source, ws);
        }
        let (count, stride) = (self.count, self.stride);
        match self.mode {
            "ATTRIBUTES" => {
                codec::decode_vertex_buffer_into(destination, count, stride, source, ws)?
            }
            "TRIANGLES" => codec::decode_index_buffer_into(destination, count, stride, source, ws)?,
            _ => codec::decode_index_sequence_into(destination, count, stride, source, ws)?,
        }
        match self.filter {
            "OCTAHEDRAL" => codec::decode_filter_oct(destination, count, stride, ws),
            "QUATERNION" => codec::decode_filter_quat(destination, count, stride, ws),
            "EXPONENTIAL" => codec::decode_filter_exp(destination, count, stride, ws),
            "COLOR" => codec::decode_filter_color(destination, count, stride, ws),
            _ => Ok(()),
        }
    }
}

/// A decoder error as (field, explanation).
fn describe(e: meshoptimizer_rs::Error, c: &Compressed<'_>) -> (&'static str, String) {
    use meshoptimizer_rs::Error as E;
    let bytes = format!(
        "its {} compressed bytes (buffer {}, from byte {})",
        c.length, c.buffer, c.offset
    );
    match e {
        E::InvalidStream | E::BufferTooSmall => (
            "byteLength",
            format!(
                "{bytes} are not a valid {} stream of {} elements of {} bytes (truncated or \
                 corrupt)",
                c.mode, c.count, c.stride
            ),
        ),
        E::UnsupportedVersion => (
            "",
            format!(
                "{bytes} use an unsupported codec version for {} (EXT_meshopt_compression \
                 allows vertex codec version 0 only; KHR_meshopt_compression 0 and 1)",
                c.mode
            ),
        ),
        E::NumericalFailure => (
            "filter",
            format!(
                "{} filter gives non-finite values for the decoded data",
                c.filter
            ),
        ),
        E::LimitExceeded | E::AllocationFailed => (
            "count",
            format!("decoding {bytes} exceeds the decoder's work or memory limit: {e}"),
        ),
        other => ("byteStride", format!("{bytes}: {other}")),
    }
}

/// The written document's extension bookkeeping once every view is plain: the meshopt
/// extension objects removed from buffer views and buffers, and its name from
/// `extensionsUsed`/`extensionsRequired`; `KHR_mesh_quantization` removed from them too
/// unless an attribute still has a quantized type ([`super::gltf_accessor::needs_quantization`]).
pub(super) fn clean_written_json(json: &mut Value) {
    for list in ["bufferViews", "buffers"] {
        if let Some(items) = json.get_mut(list).and_then(Value::as_array_mut) {
            for item in items {
                let Some(exts) = item.get_mut("extensions").and_then(Value::as_object_mut) else {
                    continue;
                };
                for name in EXTENSIONS {
                    exts.remove(name);
                }
                if exts.is_empty()
                    && let Some(obj) = item.as_object_mut()
                {
                    obj.remove("extensions");
                }
            }
        }
    }
    let quantized = super::gltf_accessor::needs_quantization(json);
    let Some(root) = json.as_object_mut() else {
        return;
    };
    for list in ["extensionsUsed", "extensionsRequired"] {
        let Some(names) = root.get_mut(list).and_then(Value::as_array_mut) else {
            continue;
        };
        names.retain(|n| {
            let n = n.as_str().unwrap_or("");
            !EXTENSIONS.contains(&n) && (quantized || n != "KHR_mesh_quantization")
        });
        if names.is_empty() {
            root.remove(list);
        }
    }
}
