//! Wavefront OBJ: the polygonal geometry (`v` and `f` statements) of every object and group,
//! merged into one mesh in file order.
//!
//! Parsed here rather than with `tobj` because `tobj` re-indexes each model's vertices in order
//! of first use by a face and drops vertices no face uses: a point cloud would load empty, and
//! a deformed mesh written back would no longer line up vertex-for-vertex with its input. The
//! geometry subset of OBJ is small. Polygons are fan-triangulated `(p0, p_i, p_i+1)`, exactly as
//! `tobj`'s `triangulate` option does; `vt`/`vn` indices, lines (`l`), points (`p`), materials
//! and free-form geometry are ignored.

use std::fmt::Write as _;

use glam::DVec3;

use super::{check_growth, text, triangulate_fan};
use crate::mesh::TriMesh;
use crate::{Error, Result};

const FORMAT: &str = "OBJ";

/// Every statement of the OBJ specification (plus the common `vp` and `mg`); a line starting
/// with anything else is not OBJ.
const STATEMENTS: &[&str] = &[
    "v",
    "vt",
    "vn",
    "vp",
    "f",
    "fo",
    "l",
    "p",
    "o",
    "g",
    "s",
    "mg",
    "usemtl",
    "mtllib",
    "usemap",
    "maplib",
    "lod",
    "bevel",
    "c_interp",
    "d_interp",
    "trace_obj",
    "shadow_obj",
    "ctech",
    "stech",
    "cstype",
    "deg",
    "bmat",
    "step",
    "curv",
    "curv2",
    "surf",
    "parm",
    "trim",
    "hole",
    "scrv",
    "sp",
    "end",
    "con",
    "call",
    "csh",
];

/// Whether `keyword` starts an OBJ statement.
pub(super) fn is_statement(keyword: &str) -> bool {
    STATEMENTS.contains(&keyword)
}

/// Parses an OBJ file.
pub(super) fn read(bytes: &[u8]) -> Result<TriMesh> {
    if bytes.is_empty() {
        return Err(Error::parse(FORMAT, "empty input (0 bytes)"));
    }
    let mut mesh = TriMesh::default();
    let mut polygon = Vec::new();
    let mut face_no = 0usize;
    for (line_no, line) in text::lines(bytes) {
        let mut tokens = line.split_ascii_whitespace();
        let Some(keyword) = tokens.next() else {
            continue;
        };
        let err = |message: String| Error::parse(FORMAT, format!("line {line_no}: {message}"));
        match keyword {
            _ if keyword.starts_with('#') => {}
            "v" => {
                let i = mesh.positions.len();
                let mut c = [0.0f64; 3];
                for (k, slot) in c.iter_mut().enumerate() {
                    let token = tokens.next().ok_or_else(|| {
                        err(format!("vertex {} has {k} coordinates, expected 3", i + 1))
                    })?;
                    *slot = token.parse().map_err(|_| {
                        err(format!(
                            "vertex {} coordinate {k} is {token:?}, not a number",
                            i + 1
                        ))
                    })?;
                }
                // An optional `w` or `r g b` follows; neither changes the position.
                mesh.positions.push(DVec3::from_array(c));
                check_growth(FORMAT, &mesh, || format!("line {line_no}"))?;
            }
            "f" | "fo" => {
                polygon.clear();
                let n = mesh.positions.len();
                for token in tokens {
                    polygon.push(
                        vertex_index(token, n)
                            .map_err(|m| err(format!("face {}: {m}", face_no + 1)))?,
                    );
                }
                if polygon.len() < 3 {
                    return Err(err(format!(
                        "face {} has {} vertices; a polygon needs at least 3",
                        face_no + 1,
                        polygon.len()
                    )));
                }
                triangulate_fan(&polygon, &mut mesh.triangles);
                check_growth(FORMAT, &mesh, || format!("line {line_no}"))?;
                face_no += 1;
            }
            _ if is_statement(keyword) => {}
            _ => {
                return Err(err(format!(
                    "{:?} is not an OBJ statement",
                    keyword.chars().take(24).collect::<String>()
                )));
            }
        }
    }
    Ok(mesh)
}

/// The 0-based position index of a face corner `v`, `v/vt`, `v//vn` or `v/vt/vn`, where `v` is
/// 1-based or negative (relative to the `n` vertices defined so far).
fn vertex_index(token: &str, n: usize) -> std::result::Result<u32, String> {
    let v = token.split('/').next().unwrap_or_default();
    let i: i64 = v
        .parse()
        .map_err(|_| format!("{token:?} is not a vertex reference"))?;
    let index = match i {
        1.. => i - 1,
        ..0 => n as i64 + i,
        0 => return Err("vertex index 0 is invalid (OBJ indices start at 1)".into()),
    };
    if index < 0 || index >= n as i64 {
        // OBJ may only refer to vertices defined earlier in the file.
        return Err(format!(
            "{token:?} refers to a vertex that is not defined before it ({n} are)"
        ));
    }
    u32::try_from(index).map_err(|_| format!("{token:?} exceeds the u32 index range"))
}

/// Writes `v x y z` per vertex (shortest round-trip numbers) and `f a b c` (1-based) per
/// triangle.
pub(super) fn write(mesh: &TriMesh) -> Vec<u8> {
    let mut out = String::with_capacity(mesh.positions.len() * 60 + mesh.triangles.len() * 24 + 32);
    out.push_str("# written by isovol\n");
    for p in &mesh.positions {
        out.push('v');
        for c in p.to_array() {
            out.push(' ');
            text::push_f64(&mut out, c);
        }
        out.push('\n');
    }
    for [a, b, c] in &mesh.triangles {
        let _ = writeln!(out, "f {} {} {}", a + 1, b + 1, c + 1);
    }
    out.into_bytes()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn references_and_polygons() {
        let src = b"o a\nv 0 0 0\nv 1 0 0\nv 1 1 0 1\nv 0 1 0 0.5 0.5 0.5\nvt 0 0\n\
            f 1/1 2/1 3/1 4/1\ng b\nf -4//1 -3//1 -1//1\nl 1 2\n";
        let m = read(src).unwrap();
        assert_eq!(m.positions.len(), 4);
        assert_eq!(m.triangles, [[0, 1, 2], [0, 2, 3], [0, 1, 3]]);
    }

    #[test]
    fn errors_name_the_line() {
        let msg = |b: &[u8]| read(b).unwrap_err().to_string();
        assert!(msg(b"v 0 0 0\nf 1 2 3\n").contains("line 2: face 1: \"2\" refers to a vertex"));
        assert!(msg(b"v 0 0\n").contains("line 1: vertex 1 has 2 coordinates"));
        assert!(msg(b"v 0 0 x\n").contains("\"x\", not a number"));
        assert!(msg(b"v 0 0 0\nf 0 1 1\n").contains("index 0 is invalid"));
        assert!(msg(b"v 0 0 0\nf 1 1\n").contains("face 1 has 2 vertices"));
        assert!(msg(b"\x89PNG\r\n").contains("is not an OBJ statement"));
        assert!(msg(b"").contains("empty"));
    }

    #[test]
    fn point_cloud() {
        let m = read(b"v 1 2 3\nv 4 5 6\np 1 2\n").unwrap();
        assert_eq!((m.positions.len(), m.triangles.len()), (2, 0));
    }
}
