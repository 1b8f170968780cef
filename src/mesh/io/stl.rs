//! STL, binary and ASCII, via the `stl_io` crate.
//!
//! STL stores each triangle with its own three `f32` corners. `stl_io` welds corners with
//! bit-identical coordinates into shared vertices while reading, so a closed STL solid loads as
//! a closed indexed mesh (corners that differ only in the last bit stay separate, by design:
//! welding with a tolerance could merge distinct vertices of a fine mesh).

use std::borrow::Cow;
use std::io::Cursor;

use glam::DVec3;

use super::{MAX_ELEMENTS, check_count};
use crate::mesh::TriMesh;
use crate::{Error, Result};

const FORMAT: &str = "STL";
const HEADER_BYTES: usize = 84;
const TRIANGLE_BYTES: u64 = 50;

/// Whether `bytes` has exactly the size a binary STL with the triangle count at byte 80 has,
/// `84 + 50·n`. This is how a binary STL whose free-form header begins with `solid` is told
/// from an ASCII one.
pub(super) fn is_binary_size(bytes: &[u8]) -> bool {
    binary_triangle_count(bytes)
        .is_some_and(|n| HEADER_BYTES as u64 + TRIANGLE_BYTES * u64::from(n) == bytes.len() as u64)
}

fn binary_triangle_count(bytes: &[u8]) -> Option<u32> {
    let count = bytes.get(80..HEADER_BYTES)?;
    Some(u32::from_le_bytes(count.try_into().ok()?))
}

/// Parses a binary or ASCII STL file.
pub(super) fn read(bytes: &[u8]) -> Result<TriMesh> {
    if bytes.is_empty() {
        return Err(Error::parse(FORMAT, "empty input (0 bytes)"));
    }
    let ascii = looks_like_ascii(bytes);
    let data = if ascii {
        ascii_input(bytes)
    } else {
        binary_input(bytes)?
    };
    let indexed = stl_io::read_stl(&mut Cursor::new(data.as_ref())).map_err(|e| {
        let kind = if ascii { "ASCII" } else { "binary" };
        Error::parse(FORMAT, format!("{kind} STL: {e}"))
    })?;
    if indexed.faces.len() as u64 > MAX_ELEMENTS {
        // Only reachable for ASCII, whose triangle count is not declared up front.
        check_count(FORMAT, "triangles", indexed.faces.len() as u64)?;
    }
    let positions = indexed
        .vertices
        .iter()
        .map(|v| DVec3::from_array(v.0.map(f64::from)))
        .collect();
    // At most 3·MAX_ELEMENTS vertices, so the indices fit u32.
    let triangles = indexed
        .faces
        .iter()
        .map(|f| f.vertices.map(|i| i as u32))
        .collect();
    Ok(TriMesh {
        positions,
        triangles,
    })
}

/// ASCII STL starts with `solid`, but so do many binary headers: a file is taken for ASCII only
/// if it does not have the exact binary size and its first 512 bytes are text.
fn looks_like_ascii(bytes: &[u8]) -> bool {
    let head = &bytes[..bytes.len().min(512)];
    bytes.starts_with(b"solid")
        && !is_binary_size(bytes)
        && head
            .iter()
            .all(|b| b.is_ascii_graphic() || b.is_ascii_whitespace())
}

/// Checks a binary STL's declared size before `stl_io` reads it, and hides a `solid` header
/// from `stl_io`, which would otherwise take any file starting with `solid ` for ASCII.
fn binary_input(bytes: &[u8]) -> Result<Cow<'_, [u8]>> {
    let Some(n) = binary_triangle_count(bytes) else {
        return Err(Error::parse(
            FORMAT,
            format!(
                "binary STL is {} bytes, shorter than its {HEADER_BYTES}-byte header (and it does \
                 not start with \"solid\", so it is not ASCII STL)",
                bytes.len()
            ),
        ));
    };
    check_count(FORMAT, "triangles", u64::from(n))?;
    let needed = HEADER_BYTES as u64 + TRIANGLE_BYTES * u64::from(n);
    if (bytes.len() as u64) < needed {
        return Err(Error::parse(
            FORMAT,
            format!(
                "binary STL header says {n} triangles ({needed} bytes) but the file has {} bytes \
                 (truncated?)",
                bytes.len()
            ),
        ));
    }
    if bytes.starts_with(b"solid") {
        // The 80-byte header is free text in binary STL; blanking it costs one copy, only for
        // these files.
        let mut patched = bytes.to_vec();
        patched[..5].fill(b' ');
        return Ok(Cow::Owned(patched));
    }
    Ok(Cow::Borrowed(bytes))
}

/// `stl_io` recognises ASCII only by a first line starting with `solid ` (with a space), but
/// many writers put a bare `solid` on the first line.
fn ascii_input(bytes: &[u8]) -> Cow<'_, [u8]> {
    if bytes.starts_with(b"solid ") {
        return Cow::Borrowed(bytes);
    }
    let mut fixed = Vec::with_capacity(bytes.len() + 1);
    fixed.extend_from_slice(b"solid ");
    fixed.extend_from_slice(&bytes[5..]);
    Cow::Owned(fixed)
}

/// Writes binary STL: `f32` corners and unit face normals (zero for a degenerate triangle).
pub(super) fn write(mesh: &TriMesh) -> Result<Vec<u8>> {
    let count = u32::try_from(mesh.triangles.len()).map_err(|_| {
        Error::InvalidMesh(format!(
            "{} triangles exceed binary STL's limit of {} (u32 count)",
            mesh.triangles.len(),
            u32::MAX
        ))
    })?;
    let to_f32 = |i: u32| -> Result<stl_io::Vertex> {
        let p = mesh.positions[i as usize];
        let v = p.as_vec3();
        if !v.is_finite() {
            return Err(Error::InvalidMesh(format!(
                "vertex {i} ({:?}) is outside the f32 range STL stores",
                p.to_array()
            )));
        }
        Ok(stl_io::Vertex::new(v.to_array()))
    };
    let triangles = mesh
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
            let normal = (b - a).cross(c - a).normalize_or_zero().as_vec3();
            Ok(stl_io::Triangle {
                normal: stl_io::Normal::new(normal.to_array()),
                vertices: [to_f32(t[0])?, to_f32(t[1])?, to_f32(t[2])?],
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let mut out = Vec::with_capacity(HEADER_BYTES + TRIANGLE_BYTES as usize * count as usize);
    stl_io::write_stl(&mut out, triangles.iter())
        .map_err(|e| Error::Internal(format!("writing STL to memory failed: {e}")))?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    const ASCII: &[u8] = b"solid\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n\
        vertex 0 1 0\nendloop\nendfacet\nfacet normal 0 0 1\nouter loop\nvertex 1 0 0\n\
        vertex 1 1 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid\n";

    #[test]
    fn ascii_with_bare_solid_is_welded() {
        let m = read(ASCII).unwrap();
        assert_eq!((m.positions.len(), m.triangles.len()), (4, 2));
        assert_eq!(m.triangles, [[0, 1, 2], [1, 3, 2]]);
    }

    #[test]
    fn binary_with_solid_header() {
        let m = read(ASCII).unwrap();
        let mut bin = write(&m).unwrap();
        bin[..13].copy_from_slice(b"solid binary ");
        assert!(is_binary_size(&bin));
        assert_eq!(read(&bin).unwrap(), m);
    }

    #[test]
    fn truncated_and_short() {
        let bin = write(&read(ASCII).unwrap()).unwrap();
        let e = read(&bin[..bin.len() - 7]).unwrap_err().to_string();
        assert!(
            e.contains("header says 2 triangles (184 bytes) but the file has 177 bytes"),
            "{e}"
        );
        let e = read(b"garbage").unwrap_err().to_string();
        assert!(e.contains("shorter than its 84-byte header"), "{e}");
        let e = read(b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("ASCII STL"), "{e}");
        let mut huge = vec![0u8; 84];
        huge[80..84].copy_from_slice(&u32::MAX.to_le_bytes());
        let e = read(&huge).unwrap_err().to_string();
        assert!(
            e.contains("4294967295 triangles, more than the limit"),
            "{e}"
        );
        let mut solid = bin.clone();
        solid[..6].copy_from_slice(b"solid ");
        let e = read(&solid[..150]).unwrap_err().to_string();
        assert!(e.contains("header says 2 triangles"), "{e}");
    }
}
