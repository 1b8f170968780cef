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

/// The source file with its geometry deformed: every `v` statement's coordinates replaced by
/// `mesh`'s (the file's vertices in order; a `w` or `r g b` after them kept), every `vn`
/// recomputed as the normalised sum of the deformed face normals of the corners that use it
/// (so hard edges, which use separate normals, stay hard; a normal no face uses is kept), and
/// every other line — `vt`, `mtllib`, `usemtl`, `o`, `g`, `s`, comments — kept byte for byte.
pub(super) fn rewrite(source: &[u8], mesh: &TriMesh) -> Result<Vec<u8>> {
    let lines: Vec<&[u8]> = source.split(|&b| b == b'\n').collect();
    let statement = |line: &[u8]| -> (String, String) {
        let text = String::from_utf8_lossy(line.strip_suffix(b"\r").unwrap_or(line)).into_owned();
        let t = text.trim_start();
        let keyword = t.split_ascii_whitespace().next().unwrap_or("").to_owned();
        (keyword, text)
    };
    // Pass 1: each `vn`'s deformed normal, from the faces that refer to it.
    let mut sums: Vec<DVec3> = Vec::new();
    let mut vertices = 0usize;
    for line in &lines {
        let (keyword, text) = statement(line);
        match keyword.as_str() {
            "v" => vertices += 1,
            "vn" => sums.push(DVec3::ZERO),
            "f" | "fo" => {
                let corners: Vec<(Option<usize>, Option<usize>)> = text
                    .split_ascii_whitespace()
                    .skip(1)
                    .map(|token| {
                        let mut parts = token.split('/');
                        let v = parts.next().and_then(|s| resolve(s, vertices));
                        let vn = parts.nth(1).and_then(|s| resolve(s, sums.len()));
                        (v, vn)
                    })
                    .collect();
                for k in 1..corners.len().saturating_sub(1) {
                    let tri = [corners[0], corners[k], corners[k + 1]];
                    let Some(p) = tri
                        .iter()
                        .map(|c| c.0.and_then(|v| mesh.positions.get(v).copied()))
                        .collect::<Option<Vec<_>>>()
                    else {
                        continue;
                    };
                    let normal = (p[1] - p[0]).cross(p[2] - p[0]);
                    for (_, vn) in tri {
                        if let Some(n) = vn.and_then(|vn| sums.get_mut(vn)) {
                            *n += normal;
                        }
                    }
                }
            }
            _ => {}
        }
    }
    if vertices != mesh.positions.len() {
        return Err(Error::Internal(format!(
            "OBJ rewrite: {} positions for a file of {vertices} vertices",
            mesh.positions.len()
        )));
    }
    // Pass 2: the file again, with `v` and `vn` rewritten.
    let mut out = Vec::with_capacity(source.len() + source.len() / 4);
    let (mut v, mut vn) = (0usize, 0usize);
    for (i, line) in lines.iter().enumerate() {
        let (keyword, text) = statement(line);
        let cr = if line.ends_with(b"\r") { "\r" } else { "" };
        let replaced = match keyword.as_str() {
            "v" => {
                let extra: Vec<&str> = text.split_ascii_whitespace().skip(4).collect();
                v += 1;
                Some(statement_line("v", mesh.positions[v - 1], &extra))
            }
            "vn" => {
                vn += 1;
                sums[vn - 1]
                    .try_normalize()
                    .map(|n| statement_line("vn", n, &[]))
            }
            _ => None,
        };
        match replaced {
            Some(s) => {
                out.extend_from_slice(s.as_bytes());
                out.extend_from_slice(cr.as_bytes());
            }
            None => out.extend_from_slice(line),
        }
        if i + 1 < lines.len() {
            out.push(b'\n');
        }
    }
    Ok(out)
}

/// `keyword x y z [extra...]` with shortest round-trip numbers.
fn statement_line(keyword: &str, p: DVec3, extra: &[&str]) -> String {
    let mut s = String::with_capacity(64);
    s.push_str(keyword);
    for c in p.to_array() {
        s.push(' ');
        text::push_f64(&mut s, c);
    }
    for e in extra {
        s.push(' ');
        s.push_str(e);
    }
    s
}

/// A 1-based or negative OBJ reference among `n` defined so far, 0-based; `None` if empty or bad.
fn resolve(token: &str, n: usize) -> Option<usize> {
    let i: i64 = token.parse().ok()?;
    let index = if i > 0 { i - 1 } else { n as i64 + i };
    (0..n as i64).contains(&index).then_some(index as usize)
}

#[cfg(test)]
mod rewrite_tests {
    use super::*;

    #[test]
    fn rewriting_keeps_everything_but_positions_and_normals() {
        let src = b"# cube corner\r\nmtllib a.mtl\r\no thing\r\nv 0 0 0\r\nv 1 0 0 0.5 0.5 0.5\r\nv 0 1 0\r\n\
            vt 0 0\r\nvn 0 0 1\r\nvn 1 0 0\r\nusemtl red\r\ns off\r\nf 1/1/1 2/1/1 3/1/1\r\n";
        let mut m = read(src).unwrap();
        for p in &mut m.positions {
            *p = DVec3::new(p.x * 2.0, p.y, 0.0 - p.y);
        }
        let out = String::from_utf8(rewrite(src, &m).unwrap()).unwrap();
        let lines: Vec<&str> = out.split("\r\n").collect();
        assert_eq!(lines[0..3], ["# cube corner", "mtllib a.mtl", "o thing"]);
        assert_eq!(lines[3..6], ["v 0 0 0", "v 2 0 0 0.5 0.5 0.5", "v 0 1 -1"]);
        assert_eq!(lines[6], "vt 0 0");
        // The face's new normal: (2,0,0) × (0,1,-1) normalised; the unused normal is kept.
        let n: Vec<f64> = lines[7]
            .split(' ')
            .skip(1)
            .map(|t| t.parse().unwrap())
            .collect();
        let expected = DVec3::new(0.0, 2.0, 2.0).normalize();
        assert!(
            (DVec3::from_slice(&n) - expected).length() < 1e-15,
            "{}",
            lines[7]
        );
        assert_eq!(lines[8], "vn 1 0 0");
        assert_eq!(lines[9..12], ["usemtl red", "s off", "f 1/1/1 2/1/1 3/1/1"]);
        assert_eq!(read(out.as_bytes()).unwrap(), m);
    }
}
