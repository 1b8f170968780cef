//! Mesh file formats: glTF 2.0 (`.gltf`, `.glb`), Wavefront OBJ, STL, PLY and OFF.
//!
//! Every reader returns a [`TriMesh`] that has passed [`TriMesh::check`]: polygons are
//! triangulated, all parts of a file are merged into one mesh, and a file without faces loads
//! as a point cloud. Malformed input gives [`Error::Parse`] (or [`Error::InvalidMesh`] for
//! non-finite coordinates and out-of-range indices) naming the problem, never a panic.
//!
//! Precision: OBJ, PLY and OFF store `f64` and round-trip positions bit-exactly; glTF and STL
//! store `f32`, so positions written to them are rounded to the nearest `f32`.
//!
//! Limits: files larger than [`MAX_FILE_BYTES`] and headers that declare more than
//! [`MAX_ELEMENTS`] vertices or faces are refused before anything is allocated for them.

mod asset;
mod gltf;
mod gltf_accessor;
mod gltf_bake;
mod gltf_buffers;
mod gltf_meshopt;
mod gltf_output;
mod gltf_owners;
mod gltf_scene;
mod obj;
mod off;
mod ply;
mod ply_rewrite;
mod stl;
mod text;

use std::path::Path;

use crate::{Error, Result};

use super::TriMesh;

pub use asset::{Asset, ReadOptions, read_asset, read_asset_bytes};

/// Largest file (in bytes) a reader accepts: 2 GiB.
pub const MAX_FILE_BYTES: u64 = 2 << 30;

/// Largest number of vertices, faces or indices a file may declare: 100 million.
pub const MAX_ELEMENTS: u64 = super::MAX_VERTICES as u64;

/// A supported mesh file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum MeshFormat {
    /// glTF 2.0 JSON (`.gltf`), with buffers embedded as data URIs or in adjacent files.
    Gltf,
    /// Binary glTF 2.0 (`.glb`).
    Glb,
    /// Wavefront OBJ (`.obj`).
    Obj,
    /// STL, binary or ASCII (`.stl`).
    Stl,
    /// Stanford PLY, ASCII or binary (`.ply`).
    Ply,
    /// Object File Format (`.off`).
    Off,
}

impl MeshFormat {
    /// All formats.
    pub const ALL: [MeshFormat; 6] = [
        MeshFormat::Glb,
        MeshFormat::Ply,
        MeshFormat::Off,
        MeshFormat::Stl,
        MeshFormat::Gltf,
        MeshFormat::Obj,
    ];

    /// The format for a file extension (without the dot, any case), e.g. `"glb"` or `"OFF"`.
    pub fn from_extension(ext: &str) -> Option<MeshFormat> {
        Some(match ext.to_ascii_lowercase().as_str() {
            "gltf" => MeshFormat::Gltf,
            "glb" => MeshFormat::Glb,
            "obj" => MeshFormat::Obj,
            "stl" => MeshFormat::Stl,
            "ply" => MeshFormat::Ply,
            "off" => MeshFormat::Off,
            _ => return None,
        })
    }

    /// The format for a path's extension.
    pub fn from_path(path: &Path) -> Option<MeshFormat> {
        path.extension()
            .and_then(|e| e.to_str())
            .and_then(MeshFormat::from_extension)
    }

    /// The usual file extension, without the dot.
    pub fn extension(self) -> &'static str {
        match self {
            MeshFormat::Gltf => "gltf",
            MeshFormat::Glb => "glb",
            MeshFormat::Obj => "obj",
            MeshFormat::Stl => "stl",
            MeshFormat::Ply => "ply",
            MeshFormat::Off => "off",
        }
    }

    /// The name used in error messages (`glTF`, `GLB`, `OBJ`, `STL`, `PLY`, `OFF`).
    pub fn name(self) -> &'static str {
        match self {
            MeshFormat::Gltf => "glTF",
            MeshFormat::Glb => "GLB",
            MeshFormat::Obj => "OBJ",
            MeshFormat::Stl => "STL",
            MeshFormat::Ply => "PLY",
            MeshFormat::Off => "OFF",
        }
    }

    /// Guesses the format from the content, falling back to the extension of `name_hint` (a file
    /// name or path) when the content is not recognised.
    ///
    /// Content wins over the extension: `glTF` magic → GLB; `ply` line → PLY; an `OFF` keyword
    /// (also `COFF`, `NOFF`, `STCNOFF`, `4OFF`...) → OFF; a size of exactly `84 + 50·n` bytes
    /// where `n` is the little-endian triangle count at byte 80 → binary STL (checked before the
    /// `solid` keyword, because binary STL headers often begin with `solid` too); `solid` → ASCII
    /// STL; a JSON object with an `"asset"` key → glTF; a first statement that is an OBJ keyword
    /// (`v`, `f`, `o`, `g`, `mtllib`...) → OBJ.
    pub fn detect(bytes: &[u8], name_hint: Option<&str>) -> Result<MeshFormat> {
        if let Some(format) = sniff(bytes) {
            return Ok(format);
        }
        if let Some(format) = name_hint.and_then(|n| MeshFormat::from_path(Path::new(n))) {
            return Ok(format);
        }
        let seen = if bytes.is_empty() {
            "empty input (0 bytes)".to_owned()
        } else {
            format!(
                "{} bytes starting with \"{}\"",
                bytes.len(),
                bytes[..bytes.len().min(24)].escape_ascii()
            )
        };
        let hint = match name_hint {
            Some(n) => format!(" (file name {n:?} has no known extension)"),
            None => String::new(),
        };
        Err(Error::UnsupportedFormat(format!(
            "{seen}{hint}: not glTF/GLB, OBJ, STL, PLY or OFF"
        )))
    }
}

impl std::fmt::Display for MeshFormat {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The content-based part of [`MeshFormat::detect`].
fn sniff(bytes: &[u8]) -> Option<MeshFormat> {
    if bytes.starts_with(b"glTF") {
        return Some(MeshFormat::Glb);
    }
    if bytes.starts_with(b"ply\n") || bytes.starts_with(b"ply\r\n") {
        return Some(MeshFormat::Ply);
    }
    if stl::is_binary_size(bytes) {
        return Some(MeshFormat::Stl);
    }
    let text = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    let first = text
        .iter()
        .position(|b| !b.is_ascii_whitespace())
        .map_or(&[][..], |i| &text[i..]);
    if first.starts_with(b"{") {
        // Only look for the key near the top; glTF exporters write `asset` first.
        let head = &first[..first.len().min(1 << 16)];
        return head
            .windows(7)
            .any(|w| w == b"\"asset\"")
            .then_some(MeshFormat::Gltf);
    }
    if first.starts_with(b"solid") && first.get(5).is_none_or(|b| b.is_ascii_whitespace()) {
        return Some(MeshFormat::Stl);
    }
    // The first statement that is not a comment decides between OFF and OBJ.
    let statement = text
        .split(|&b| b == b'\n')
        .map(|line| line.trim_ascii())
        .find(|line| !line.is_empty() && !line.starts_with(b"#"))?;
    let keyword = statement.split(|b| b.is_ascii_whitespace()).next()?;
    let keyword = std::str::from_utf8(keyword).ok()?;
    if off::is_header_keyword(keyword) {
        Some(MeshFormat::Off)
    } else if obj::is_statement(keyword) {
        Some(MeshFormat::Obj)
    } else {
        None
    }
}

/// Reads a mesh file, choosing the format by content (then by extension). A glTF file's
/// external buffers are read relative to the file's directory; images are never read.
pub fn read_mesh(path: &Path) -> Result<TriMesh> {
    let (bytes, format) = read_bytes_of(path)?;
    read_with_base(&bytes, format, Some(path.parent().unwrap_or(Path::new(""))))
}

/// A file's bytes (size checked first) and its format.
fn read_bytes_of(path: &Path) -> Result<(Vec<u8>, MeshFormat)> {
    let io_err = |source| Error::Io {
        path: path.display().to_string(),
        source,
    };
    let size = std::fs::metadata(path).map_err(io_err)?.len();
    let format_name = MeshFormat::from_path(path).map_or("mesh file", MeshFormat::name);
    check_file_size(format_name, size)?;
    let bytes = std::fs::read(path).map_err(io_err)?;
    let name = path.file_name().and_then(|n| n.to_str());
    let format = MeshFormat::detect(&bytes, name)?;
    Ok((bytes, format))
}

/// Reads a mesh from bytes in a known format (see [`MeshFormat::detect`]). A glTF document read
/// this way may only use embedded data (`data:` URIs or the GLB binary chunk).
pub fn read_mesh_bytes(bytes: &[u8], format: MeshFormat) -> Result<TriMesh> {
    read_with_base(bytes, format, None)
}

/// Reads any format; `base` is the directory glTF external buffers are resolved against.
fn read_with_base(bytes: &[u8], format: MeshFormat, base: Option<&Path>) -> Result<TriMesh> {
    check_file_size(format.name(), bytes.len() as u64)?;
    let mesh = match format {
        MeshFormat::Gltf | MeshFormat::Glb => gltf::read(bytes, format, base)?,
        MeshFormat::Obj => obj::read(bytes)?,
        MeshFormat::Stl => stl::read(bytes)?,
        MeshFormat::Ply => ply::read(bytes)?,
        MeshFormat::Off => off::read(bytes)?,
    };
    mesh.check()?;
    Ok(mesh)
}

/// Writes a mesh, choosing the format by the path's extension. A `.gltf` file is written
/// self-contained, with its buffer embedded as a base64 data URI.
pub fn write_mesh(mesh: &TriMesh, path: &Path) -> Result<()> {
    let format = output_format(path)?;
    let bytes = write_mesh_bytes(mesh, format)?;
    std::fs::write(path, bytes).map_err(|source| Error::Io {
        path: path.display().to_string(),
        source,
    })
}

/// The format an output path's extension asks for.
pub fn output_format(path: &Path) -> Result<MeshFormat> {
    MeshFormat::from_path(path).ok_or_else(|| {
        Error::UnsupportedFormat(format!(
            "cannot choose an output format for {}: use .gltf, .glb, .obj, .stl, .ply or .off",
            path.display()
        ))
    })
}

/// Encodes a mesh in `format`: glTF/GLB with `f32` positions and `u32` indices, OBJ and OFF as
/// text with shortest round-trip `f64` numbers, binary STL (`f32`) with face normals, and binary
/// little-endian PLY with `double` coordinates (see [`write_ply_ascii`] for ASCII PLY).
pub fn write_mesh_bytes(mesh: &TriMesh, format: MeshFormat) -> Result<Vec<u8>> {
    mesh.check()?;
    match format {
        MeshFormat::Gltf | MeshFormat::Glb => gltf::write(mesh, format),
        MeshFormat::Obj => Ok(obj::write(mesh)),
        MeshFormat::Stl => stl::write(mesh),
        MeshFormat::Ply => ply::write(mesh, ply::Encoding::BinaryLittleEndian),
        MeshFormat::Off => Ok(off::write(mesh)),
    }
}

/// Encodes a mesh as ASCII PLY (`double` coordinates in shortest round-trip form, so positions
/// still round-trip bit-exactly).
pub fn write_ply_ascii(mesh: &TriMesh) -> Result<Vec<u8>> {
    mesh.check()?;
    ply::write(mesh, ply::Encoding::Ascii)
}

fn check_file_size(format: &'static str, size: u64) -> Result<()> {
    if size > MAX_FILE_BYTES {
        return Err(Error::parse(
            format,
            format!(
                "file is {size} bytes, larger than the limit of {MAX_FILE_BYTES} bytes (2 GiB)"
            ),
        ));
    }
    Ok(())
}

/// Refuses a declared element count above [`MAX_ELEMENTS`], before anything is allocated.
fn check_count(format: &'static str, what: &str, count: u64) -> Result<usize> {
    if count > MAX_ELEMENTS {
        return Err(Error::parse(
            format,
            format!("header declares {count} {what}, more than the limit of {MAX_ELEMENTS}"),
        ));
    }
    Ok(count as usize)
}

/// Refuses a mesh that grew past [`MAX_ELEMENTS`] vertices or triangles while being read: formats
/// without counts (OBJ, ASCII STL) and polygons that triangulate into more triangles than the
/// header's face count (OFF, PLY) are stopped here instead of at [`TriMesh::check`], before
/// more memory is spent on them. `at` says where (e.g. `line 12`).
fn check_growth(format: &'static str, mesh: &TriMesh, at: impl FnOnce() -> String) -> Result<()> {
    for (what, n) in [
        ("vertices", mesh.positions.len()),
        ("triangles", mesh.triangles.len()),
    ] {
        if n as u64 > MAX_ELEMENTS {
            return Err(Error::parse(
                format,
                format!(
                    "{}: the file holds {n} {what} so far, more than the limit of {MAX_ELEMENTS}",
                    at()
                ),
            ));
        }
    }
    Ok(())
}

/// Capacity to reserve for `declared` items of at least `min_bytes` each in an input of
/// `input_len` bytes: a header cannot make us allocate more than the input could hold.
fn capacity(declared: usize, min_bytes: usize, input_len: usize) -> usize {
    declared.min(input_len / min_bytes.max(1))
}

/// Appends the fan triangulation `(p0, p_i, p_i+1)` of a polygon (nothing if it has fewer than
/// three corners).
fn triangulate_fan(polygon: &[u32], out: &mut Vec<[u32; 3]>) {
    if let Some((&first, rest)) = polygon.split_first() {
        out.extend(rest.windows(2).map(|w| [first, w[0], w[1]]));
    }
}

/// Appends the triangles of a triangle strip with alternating winding, so all keep the first
/// triangle's orientation. Triangles with a repeated index are dropped: they are the standard
/// way to stitch strips together, not geometry.
fn triangulate_strip(strip: &[u32], out: &mut Vec<[u32; 3]>) {
    for (i, w) in strip.windows(3).enumerate() {
        let t = if i % 2 == 0 {
            [w[0], w[1], w[2]]
        } else {
            [w[0], w[2], w[1]]
        };
        if t[0] != t[1] && t[1] != t[2] && t[0] != t[2] {
            out.push(t);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn detect_by_content_and_extension() {
        let d = |b: &[u8], n: Option<&str>| MeshFormat::detect(b, n).ok();
        assert_eq!(d(b"glTF\x02\0\0\0", None), Some(MeshFormat::Glb));
        assert_eq!(d(b"ply\r\nformat ascii 1.0\n", None), Some(MeshFormat::Ply));
        assert_eq!(d(b"# c\nCOFF\n3 1 0\n", None), Some(MeshFormat::Off));
        assert_eq!(d(b"OFF 3 1 0\n", None), Some(MeshFormat::Off));
        assert_eq!(d(b"solid x\nfacet normal", None), Some(MeshFormat::Stl));
        assert_eq!(
            d(b" {\"asset\":{\"version\":\"2.0\"}}", None),
            Some(MeshFormat::Gltf)
        );
        assert_eq!(d(b"# obj\nv 0 0 0\n", None), Some(MeshFormat::Obj));
        assert_eq!(d(b"mtllib a.mtl\n", None), Some(MeshFormat::Obj));
        assert_eq!(d(b"\x00\x01garbage", Some("x.off")), Some(MeshFormat::Off));
        assert_eq!(d(b"{\"a\":1}", None), None);
        let mut bin = vec![b's'; 84 + 50];
        bin[..6].copy_from_slice(b"solid ");
        bin[80..84].copy_from_slice(&1u32.to_le_bytes());
        assert_eq!(d(&bin, None), Some(MeshFormat::Stl));
        match MeshFormat::detect(b"\x89PNG\r\n", Some("a.png")) {
            Err(Error::UnsupportedFormat(m)) => {
                assert!(
                    m.contains("6 bytes starting with \"\\x89PNG\\r\\n\""),
                    "{m}"
                );
                assert!(m.contains("a.png"), "{m}");
            }
            other => panic!("{other:?}"),
        }
        assert!(
            matches!(MeshFormat::detect(b"", None), Err(Error::UnsupportedFormat(m)) if m.contains("empty"))
        );
    }

    #[test]
    fn fan_and_strip() {
        let mut t = Vec::new();
        triangulate_fan(&[0, 1, 2, 3, 4], &mut t);
        assert_eq!(t, [[0, 1, 2], [0, 2, 3], [0, 3, 4]]);
        t.clear();
        triangulate_strip(&[0, 1, 2, 3, 3, 4], &mut t);
        assert_eq!(t, [[0, 1, 2], [1, 3, 2]]);
    }
}
