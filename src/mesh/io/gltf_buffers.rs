//! The bytes of a glTF document's buffers: the GLB binary chunk, base64 `data:` URIs, external
//! files (only from below the glTF's directory, never from the network), and meshopt fallback
//! buffers, which are created as zeros for the decoded views ([`super::gltf_meshopt`]).

use std::path::Path;

use ::gltf::Document;
use ::gltf::buffer::Source;

use super::MAX_FILE_BYTES;
use super::gltf::FORMAT;
use crate::{Error, Result};

/// The bytes of every buffer: the GLB binary chunk, base64 `data:` URIs, or files relative to
/// `base`. Done here rather than with `gltf::import_buffers`, which panics on a relative URI
/// that percent-decodes to invalid UTF-8, and whose errors do not name the buffer. A meshopt
/// fallback buffer (`fallback[i]`, its size already bounded) is zeros, for the decoded views;
/// its `uri`, if any, is never read (without one the `gltf` crate takes it for the GLB chunk).
pub(super) fn load_buffers(
    doc: &Document,
    mut blob: Option<Vec<u8>>,
    base: Option<&Path>,
    fallback: &[bool],
) -> Result<Vec<Vec<u8>>> {
    let mut buffers = Vec::new();
    for buffer in doc.buffers() {
        let i = buffer.index();
        if fallback.get(i) == Some(&true) {
            buffers.push(vec![0; buffer.length()]);
            continue;
        }
        let data = match buffer.source() {
            // Moved, not copied: only one buffer may be the binary chunk.
            Source::Bin => blob.take().ok_or_else(|| {
                Error::parse(
                    FORMAT,
                    format!("buffer {i} refers to the GLB binary chunk, but there is none (or a second buffer claims it)"),
                )
            })?,
            Source::Uri(uri) if uri.starts_with("data:") => {
                ::gltf::buffer::Data::from_source(buffer.source(), None)
                    .map_err(|e| Error::parse(FORMAT, format!("buffer {i}: data URI: {e}")))?
                    .0
            }
            Source::Uri(uri) => {
                let Some(base) = base else {
                    return Err(Error::parse(
                        FORMAT,
                        format!(
                            "buffer {i} refers to the external file {uri:?}, which cannot be \
                             resolved when reading from bytes; read the file from a path or embed \
                             the buffer"
                        ),
                    ));
                };
                read_external(base, uri, &format!("buffer {i}"))?
            }
        };
        if data.len() < buffer.length() {
            return Err(Error::parse(
                FORMAT,
                format!(
                    "buffer {i} declares {} bytes but has {} (truncated?)",
                    buffer.length(),
                    data.len()
                ),
            ));
        }
        buffers.push(data);
    }
    Ok(buffers)
}

/// An external file of the document (`what`: `buffer 2`, `image 0`), only from below `base`.
pub(super) fn read_external(base: &Path, uri: &str, what: &str) -> Result<Vec<u8>> {
    let relative = uri
        .strip_prefix("file://")
        .or_else(|| uri.strip_prefix("file:"))
        .unwrap_or(uri);
    if relative.contains(':') && !relative.starts_with('/') {
        return Err(Error::parse(
            FORMAT,
            format!(
                "{what}: unsupported URI scheme in {uri:?} (files are read from the glTF's directory only, never from the network)"
            ),
        ));
    }
    let decoded = urlencoding::decode(relative).map_err(|e| {
        Error::parse(
            FORMAT,
            format!("{what}: URI {uri:?} is not valid percent-encoded UTF-8: {e}"),
        )
    })?;
    // Untrusted documents must not read arbitrary files: only paths below the glTF file's
    // directory (symbolic links inside it are followed).
    let relative_path = Path::new(&*decoded);
    if relative_path.components().any(|c| {
        !matches!(
            c,
            std::path::Component::Normal(_) | std::path::Component::CurDir
        )
    }) {
        return Err(Error::parse(
            FORMAT,
            format!(
                "{what}: external file {uri:?} is not inside the glTF file's directory \
                 (absolute paths and `..` are refused)"
            ),
        ));
    }
    let path = base.join(relative_path);
    let io_err = |source| Error::Io {
        path: format!("{} ({what} of the glTF)", path.display()),
        source,
    };
    let size = std::fs::metadata(&path).map_err(io_err)?.len();
    if size > MAX_FILE_BYTES {
        return Err(Error::parse(
            FORMAT,
            format!(
                "{what} file {} is {size} bytes, larger than the limit of {} bytes",
                path.display(),
                MAX_FILE_BYTES
            ),
        ));
    }
    std::fs::read(&path).map_err(io_err)
}
