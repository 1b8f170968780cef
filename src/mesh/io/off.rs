//! Object File Format (`.off`), as written by Geomview, CGAL and many mesh repositories.
//!
//! Hand-written because no well-kept crate reads it, and the format is small: a header keyword
//! (`[ST][C][N][4][n]OFF`), a counts line `vertices faces edges`, one vertex per line and one
//! polygon per line as `n i0 i1 ... [color]`. Comments run from `#` to the end of the line.
//! Colors, normals and texture coordinates are ignored; polygons are fan-triangulated.
//! Vertices and faces are read one per line (as every writer emits them), which is what lets
//! optional per-element colors be skipped without knowing how many components they have.

use std::fmt::Write as _;

use glam::DVec3;

use super::{MAX_ELEMENTS, capacity, check_count, check_growth, text, triangulate_fan};
use crate::mesh::TriMesh;
use crate::{Error, Result};

const FORMAT: &str = "OFF";

/// Whether `keyword` is an OFF header keyword such as `OFF`, `COFF`, `NOFF` or `STCNOFF`.
pub(super) fn is_header_keyword(keyword: &str) -> bool {
    HeaderFlags::parse(keyword).is_some()
}

/// The prefixes of the header keyword that change how vertices are read.
#[derive(Debug, Clone, Copy)]
struct HeaderFlags {
    /// `4`: vertices are homogeneous `x y z w`.
    homogeneous: bool,
    /// `n`: the dimension follows the keyword.
    dimension_follows: bool,
}

impl HeaderFlags {
    fn parse(keyword: &str) -> Option<HeaderFlags> {
        let mut rest = keyword.strip_suffix("OFF")?;
        for prefix in ["ST", "C", "N"] {
            rest = rest.strip_prefix(prefix).unwrap_or(rest);
        }
        let homogeneous = rest.starts_with('4');
        rest = rest.strip_prefix('4').unwrap_or(rest);
        let dimension_follows = rest.starts_with('n');
        rest = rest.strip_prefix('n').unwrap_or(rest);
        rest.is_empty().then_some(HeaderFlags {
            homogeneous,
            dimension_follows,
        })
    }
}

/// Where the reader is in the file.
enum Stage {
    Header,
    Dimension,
    Counts,
    Vertices,
    Faces,
    Done,
}

/// Parses an OFF file.
pub(super) fn read(bytes: &[u8]) -> Result<TriMesh> {
    if bytes.is_empty() {
        return Err(Error::parse(FORMAT, "empty input (0 bytes)"));
    }
    let mut stage = Stage::Header;
    let mut flags = HeaderFlags {
        homogeneous: false,
        dimension_follows: false,
    };
    let (mut vertex_count, mut face_count) = (0usize, 0usize);
    let mut faces_read = 0usize;
    let mut mesh = TriMesh::default();
    let mut polygon = Vec::new();
    for (line_no, line) in text::lines(bytes) {
        let content = line.split('#').next().unwrap_or("");
        let mut tokens = content.split_ascii_whitespace().peekable();
        if tokens.peek().is_none() {
            continue;
        }
        let err = |message: String| Error::parse(FORMAT, format!("line {line_no}: {message}"));
        // The header keyword, dimension and counts may share lines, so one line can feed
        // several stages.
        while tokens.peek().is_some() {
            match stage {
                Stage::Header => {
                    let keyword = tokens.next().unwrap_or_default();
                    flags = HeaderFlags::parse(keyword).ok_or_else(|| {
                        err(format!(
                            "expected the header keyword OFF (or COFF, NOFF, STOFF, 4OFF...), \
                             found {keyword:?}"
                        ))
                    })?;
                    if tokens.peek() == Some(&"BINARY") {
                        return Err(err(
                            "binary OFF is not supported; convert it to ASCII OFF".into()
                        ));
                    }
                    stage = if flags.dimension_follows {
                        Stage::Dimension
                    } else {
                        Stage::Counts
                    };
                }
                Stage::Dimension => {
                    let dim = tokens.next().unwrap_or_default();
                    if dim != "3" {
                        return Err(err(format!(
                            "only 3-dimensional nOFF files are supported, this one has dimension {dim:?}"
                        )));
                    }
                    stage = Stage::Counts;
                }
                Stage::Counts => {
                    let mut count = |what: &str| -> Result<usize> {
                        let token = tokens.next().ok_or_else(|| {
                            err(format!(
                                "the counts line needs vertex and face counts, {what} is missing"
                            ))
                        })?;
                        let n: u64 = token.parse().map_err(|_| {
                            err(format!(
                                "the {what} count {token:?} is not a non-negative integer"
                            ))
                        })?;
                        check_count(FORMAT, what, n)
                    };
                    vertex_count = count("vertices")?;
                    face_count = count("faces")?;
                    // The edge count is optional and unused.
                    tokens.by_ref().for_each(drop);
                    mesh.positions
                        .reserve(capacity(vertex_count, 6, bytes.len()));
                    mesh.triangles.reserve(capacity(face_count, 8, bytes.len()));
                    stage = next_stage(vertex_count, face_count, 0);
                }
                Stage::Vertices => {
                    let i = mesh.positions.len();
                    let dims = if flags.homogeneous { 4 } else { 3 };
                    let mut c = [0.0f64; 4];
                    for (k, slot) in c.iter_mut().take(dims).enumerate() {
                        let token = tokens.next().ok_or_else(|| {
                            err(format!("vertex {i} has {k} coordinates, expected {dims}"))
                        })?;
                        *slot = token.parse().map_err(|_| {
                            err(format!(
                                "vertex {i} coordinate {k} is {token:?}, not a number"
                            ))
                        })?;
                    }
                    let w = if flags.homogeneous { c[3] } else { 1.0 };
                    mesh.positions.push(DVec3::new(c[0], c[1], c[2]) / w);
                    // Colors, normals and texture coordinates.
                    tokens.by_ref().for_each(drop);
                    stage = next_stage(vertex_count, face_count, mesh.positions.len());
                }
                Stage::Faces => {
                    let f = faces_read;
                    let token = tokens.next().unwrap_or_default();
                    let n: usize = token.parse().map_err(|_| {
                        err(format!(
                            "face {f} starts with {token:?}, not a vertex count"
                        ))
                    })?;
                    if n < 3 {
                        return Err(err(format!(
                            "face {f} has {n} vertices; a polygon needs at least 3"
                        )));
                    }
                    if n as u64 > MAX_ELEMENTS {
                        return Err(err(format!(
                            "face {f} claims {n} vertices, more than the limit of {MAX_ELEMENTS}"
                        )));
                    }
                    polygon.clear();
                    for k in 0..n {
                        let token = tokens.next().ok_or_else(|| {
                            err(format!("face {f} declares {n} vertices but lists {k}"))
                        })?;
                        let v: u32 = token.parse().map_err(|_| {
                            err(format!(
                                "face {f} vertex {k} is {token:?}, not a vertex index"
                            ))
                        })?;
                        if v as usize >= vertex_count {
                            return Err(Error::InvalidMesh(format!(
                                "OFF line {line_no}: face {f} refers to vertex {v} but the file has \
                                 {vertex_count} vertices"
                            )));
                        }
                        polygon.push(v);
                    }
                    // Optional face color.
                    tokens.by_ref().for_each(drop);
                    triangulate_fan(&polygon, &mut mesh.triangles);
                    check_growth(FORMAT, &mesh, || format!("line {line_no}"))?;
                    faces_read += 1;
                    if faces_read == face_count {
                        stage = Stage::Done;
                    }
                }
                Stage::Done => {
                    // Anything after the last face is ignored (some writers append edges).
                    tokens.by_ref().for_each(drop);
                }
            }
        }
        if matches!(stage, Stage::Done) {
            break;
        }
    }
    match stage {
        Stage::Done => Ok(mesh),
        Stage::Header => Err(Error::parse(
            FORMAT,
            "no OFF header keyword: the input has only comments and blank lines",
        )),
        Stage::Dimension | Stage::Counts => Err(Error::parse(
            FORMAT,
            "file ends after the header, before the vertex and face counts",
        )),
        Stage::Vertices => Err(Error::parse(
            FORMAT,
            format!(
                "header says {vertex_count} vertices but file ends after {}",
                mesh.positions.len()
            ),
        )),
        Stage::Faces => Err(Error::parse(
            FORMAT,
            format!("header says {face_count} faces but file ends after {faces_read}"),
        )),
    }
}

fn next_stage(vertex_count: usize, face_count: usize, vertices_read: usize) -> Stage {
    if vertices_read < vertex_count {
        Stage::Vertices
    } else if face_count > 0 {
        Stage::Faces
    } else {
        Stage::Done
    }
}

/// Writes `OFF`, the counts, `x y z` per vertex (shortest round-trip numbers) and `3 a b c`
/// per triangle.
pub(super) fn write(mesh: &TriMesh) -> Vec<u8> {
    let mut out = String::with_capacity(mesh.positions.len() * 60 + mesh.triangles.len() * 24 + 32);
    let _ = writeln!(
        out,
        "OFF\n{} {} 0",
        mesh.positions.len(),
        mesh.triangles.len()
    );
    for p in &mesh.positions {
        for (k, c) in p.to_array().into_iter().enumerate() {
            if k > 0 {
                out.push(' ');
            }
            text::push_f64(&mut out, c);
        }
        out.push('\n');
    }
    for [a, b, c] in &mesh.triangles {
        let _ = writeln!(out, "3 {a} {b} {c}");
    }
    out.into_bytes()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_keywords() {
        for k in [
            "OFF", "COFF", "NOFF", "CNOFF", "STCNOFF", "4OFF", "nOFF", "STOFF",
        ] {
            assert!(is_header_keyword(k), "{k}");
        }
        for k in ["off", "OF", "XOFF", "NCOFF", "OFFX"] {
            assert!(!is_header_keyword(k), "{k}");
        }
    }

    #[test]
    fn comments_colors_polygons_and_shared_lines() {
        let src = b"# a comment\nCOFF 5 2 0 # counts on the header line\n\
            0 0 0 255 0 0 255\n1 0 0\n1 1 0\n0 1 0\n\n0.5 0.5 1\n\
            4 0 1 2 3 0.1 0.2 0.3\n3 0 1 4\n";
        let m = read(src).unwrap();
        assert_eq!(m.positions.len(), 5);
        assert_eq!(m.triangles, [[0, 1, 2], [0, 2, 3], [0, 1, 4]]);
    }

    #[test]
    fn homogeneous_and_dimension() {
        let m = read(b"4OFF\n3 1 0\n2 0 0 2\n0 4 0 2\n0 0 2 2\n3 0 1 2\n").unwrap();
        assert_eq!(m.positions[1], DVec3::new(0.0, 2.0, 0.0));
        assert!(read(b"nOFF 3\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n").is_ok());
        assert!(read(b"nOFF 4\n").is_err());
    }

    #[test]
    fn errors_name_the_problem() {
        let msg = |b: &[u8]| read(b).unwrap_err().to_string();
        assert!(
            msg(b"OFF\n8 1 0\n0 0 0\n").contains("header says 8 vertices but file ends after 1")
        );
        assert!(
            msg(b"OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
                .contains("header says 2 faces but file ends after 1")
        );
        assert!(
            msg(b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n")
                .contains("refers to vertex 7 but the file has 3 vertices")
        );
        assert!(msg(b"OFF\n3 1 0\n0 0 0\n1 0\n").contains("line 4: vertex 1 has 2 coordinates"));
        assert!(
            msg(b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n4 0 1 2\n")
                .contains("declares 4 vertices but lists 3")
        );
        assert!(msg(b"OFF\n").contains("before the vertex and face counts"));
        assert!(msg(b"PLY\n").contains("found \"PLY\""));
        assert!(
            msg(b"OFF\n4000000000 0 0\n")
                .contains("4000000000 vertices, more than the limit of 100000000")
        );
        assert!(matches!(
            read(b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n"),
            Err(Error::InvalidMesh(_))
        ));
    }

    #[test]
    fn point_cloud() {
        let m = read(b"OFF\n2 0 0\n0 0 0\n1 2 3\n").unwrap();
        assert_eq!((m.positions.len(), m.triangles.len()), (2, 0));
    }
}
