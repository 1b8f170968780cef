//! A deformed PLY written in its own layout: the input file with only the vertex positions
//! (and normals, where it had them) rewritten, and everything else — extra vertex properties
//! (colours, UVs, confidences, ...), the faces as polygons with their own properties, other
//! elements, comments, the encoding — copied as it was.
//!
//! Positions become `double` (so they stay bit-exact, as every f64 output here); `nx ny nz`
//! keep their type and are recomputed from the deformed faces ([`crate::mesh::vertex_normals`]).
//! The body is walked by the header's own property list, token by token (ASCII) or byte by byte
//! (binary), so no value the file holds is ever parsed and printed again.

use glam::DVec3;

use crate::mesh::TriMesh;
use crate::{Error, Result};

#[derive(Debug, Clone, Copy, PartialEq)]
enum Encoding {
    Ascii,
    Little,
    Big,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(name: &str) -> Option<Scalar> {
        Some(match name {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    /// A list count read from `b` (`size()` bytes); `None` for a float count or a negative one.
    fn count(self, b: &[u8], enc: Encoding) -> Option<usize> {
        let le = enc == Encoding::Little;
        let n: i64 = match self {
            Scalar::I8 => i64::from(b[0] as i8),
            Scalar::U8 => i64::from(b[0]),
            Scalar::I16 => i64::from(if le {
                i16::from_le_bytes([b[0], b[1]])
            } else {
                i16::from_be_bytes([b[0], b[1]])
            }),
            Scalar::U16 => i64::from(if le {
                u16::from_le_bytes([b[0], b[1]])
            } else {
                u16::from_be_bytes([b[0], b[1]])
            }),
            Scalar::I32 => {
                let a = [b[0], b[1], b[2], b[3]];
                i64::from(if le {
                    i32::from_le_bytes(a)
                } else {
                    i32::from_be_bytes(a)
                })
            }
            Scalar::U32 => {
                let a = [b[0], b[1], b[2], b[3]];
                i64::from(if le {
                    u32::from_le_bytes(a)
                } else {
                    u32::from_be_bytes(a)
                })
            }
            Scalar::F32 | Scalar::F64 => return None,
        };
        usize::try_from(n).ok()
    }
}

#[derive(Debug, Clone)]
enum Property {
    Scalar(Scalar, String),
    List(Scalar, Scalar, String),
}

#[derive(Debug, Clone)]
struct Element {
    name: String,
    count: usize,
    properties: Vec<Property>,
}

/// What a vertex property is rewritten to.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Role {
    Copy,
    Position(usize),
    Normal(usize),
}

fn bad(message: String) -> Error {
    Error::parse("PLY", message)
}

/// The header's lines (without the `end_header` line) and where the body starts.
fn split_header(source: &[u8]) -> Result<(Vec<&str>, usize)> {
    let mut lines = Vec::new();
    let mut start = 0;
    while start < source.len() {
        let end = source[start..]
            .iter()
            .position(|&c| c == b'\n')
            .map_or(source.len(), |i| start + i);
        let line = std::str::from_utf8(&source[start..end])
            .map_err(|_| bad("the header is not text".to_owned()))?
            .trim_end_matches('\r');
        start = end + 1;
        if line.trim() == "end_header" {
            return Ok((lines, start.min(source.len())));
        }
        lines.push(line);
    }
    Err(bad("the header has no `end_header`".to_owned()))
}

fn parse_header(lines: &[&str]) -> Result<(Encoding, Vec<Element>)> {
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    for line in lines {
        let words: Vec<&str> = line.split_whitespace().collect();
        match words.as_slice() {
            ["format", "ascii", _] => encoding = Some(Encoding::Ascii),
            ["format", "binary_little_endian", _] => encoding = Some(Encoding::Little),
            ["format", "binary_big_endian", _] => encoding = Some(Encoding::Big),
            ["element", name, count] => elements.push(Element {
                name: (*name).to_owned(),
                count: count
                    .parse()
                    .map_err(|_| bad(format!("element `{name}` has count `{count}`")))?,
                properties: Vec::new(),
            }),
            ["property", "list", count, item, name] => {
                let (Some(c), Some(i)) = (Scalar::parse(count), Scalar::parse(item)) else {
                    return Err(bad(format!(
                        "property list `{name}` has types `{count}` `{item}`"
                    )));
                };
                let e = elements
                    .last_mut()
                    .ok_or_else(|| bad(format!("property `{name}` before any element")))?;
                e.properties.push(Property::List(c, i, (*name).to_owned()));
            }
            ["property", ty, name] => {
                let t = Scalar::parse(ty)
                    .ok_or_else(|| bad(format!("property `{name}` has type `{ty}`")))?;
                let e = elements
                    .last_mut()
                    .ok_or_else(|| bad(format!("property `{name}` before any element")))?;
                e.properties.push(Property::Scalar(t, (*name).to_owned()));
            }
            _ => {}
        }
    }
    Ok((
        encoding.ok_or_else(|| bad("the header has no `format` line".to_owned()))?,
        elements,
    ))
}

/// The header again, with the vertex element's `x y z` as `double`.
fn rewrite_header(lines: &[&str]) -> String {
    let mut out = String::new();
    let mut in_vertex = false;
    for line in lines {
        let words: Vec<&str> = line.split_whitespace().collect();
        match words.as_slice() {
            ["element", name, _] => in_vertex = *name == "vertex",
            ["property", ty, axis @ ("x" | "y" | "z")] if in_vertex && *ty != "list" => {
                out.push_str(&format!("property double {axis}\n"));
                continue;
            }
            _ => {}
        }
        out.push_str(line);
        out.push('\n');
    }
    out.push_str("end_header\n");
    out
}

fn roles(e: &Element) -> Vec<Role> {
    e.properties
        .iter()
        .map(|p| match p {
            Property::Scalar(_, n) => match n.as_str() {
                "x" => Role::Position(0),
                "y" => Role::Position(1),
                "z" => Role::Position(2),
                "nx" => Role::Normal(0),
                "ny" => Role::Normal(1),
                "nz" => Role::Normal(2),
                _ => Role::Copy,
            },
            Property::List(..) => Role::Copy,
        })
        .collect()
}

fn push_binary(out: &mut Vec<u8>, t: Scalar, v: f64, enc: Encoding) {
    let le = enc == Encoding::Little;
    match t {
        Scalar::F64 => out.extend_from_slice(&if le { v.to_le_bytes() } else { v.to_be_bytes() }),
        // Normals keep their type; a float normal is the f64 one rounded.
        _ => {
            let f = v as f32;
            out.extend_from_slice(&if le { f.to_le_bytes() } else { f.to_be_bytes() });
        }
    }
}

/// The first element or property name a header declares twice (`element` or `element.property`):
/// the PLY reader keys both by name and would silently read such a file with another layout
/// than the one its bytes have, so the reader refuses it.
pub(super) fn duplicate_name(source: &[u8]) -> Option<String> {
    let (lines, _) = split_header(source).ok()?;
    let (_, elements) = parse_header(&lines).ok()?;
    let mut seen = std::collections::HashSet::new();
    for e in &elements {
        if !seen.insert(e.name.as_str()) {
            return Some(format!("element `{}`", e.name));
        }
        let mut names = std::collections::HashSet::new();
        for p in &e.properties {
            let (Property::Scalar(_, n) | Property::List(_, _, n)) = p;
            if !names.insert(n.as_str()) {
                return Some(format!("property `{n}` of element `{}`", e.name));
            }
        }
    }
    None
}

/// `source` (a PLY) with its vertices moved to `mesh.positions` and its normals recomputed.
/// `mesh` is the file's stored mesh (its vertices in the file's order).
pub(super) fn rewrite(source: &[u8], mesh: &TriMesh) -> Result<Vec<u8>> {
    let (lines, body) = split_header(source)?;
    let (enc, elements) = parse_header(&lines)?;
    let vertex = elements
        .iter()
        .position(|e| e.name == "vertex")
        .ok_or_else(|| bad("the file has no `vertex` element".to_owned()))?;
    if elements[vertex].count != mesh.positions.len() {
        return Err(Error::Internal(format!(
            "PLY rewrite: the file has {} vertices, the mesh {}",
            elements[vertex].count,
            mesh.positions.len()
        )));
    }
    let roles = roles(&elements[vertex]);
    for (role, p) in roles.iter().zip(&elements[vertex].properties) {
        if let (Role::Normal(_), Property::Scalar(t, n)) = (role, p)
            && !matches!(t, Scalar::F32 | Scalar::F64)
        {
            return Err(bad(format!("normal property `{n}` is not float or double")));
        }
    }
    let normals = if roles.iter().any(|r| matches!(r, Role::Normal(_))) {
        crate::mesh::vertex_normals(&mesh.positions, &mesh.triangles)
    } else {
        Vec::new()
    };
    let value = |role: Role, v: usize| -> f64 {
        match role {
            Role::Position(a) => mesh.positions[v][a],
            Role::Normal(a) => normals.get(v).copied().unwrap_or(DVec3::Z)[a],
            Role::Copy => 0.0,
        }
    };
    let mut out = rewrite_header(&lines).into_bytes();
    out.reserve(source.len() - body + mesh.positions.len() * 24);
    let short = |what: &str| bad(format!("the body ends inside {what}"));
    match enc {
        Encoding::Ascii => {
            let text = std::str::from_utf8(&source[body..])
                .map_err(|_| bad("an ASCII body that is not text".to_owned()))?;
            // One element per line, as the reader takes them; tokens past the properties stay.
            let mut lines = text.split('\n');
            for (ei, e) in elements.iter().enumerate() {
                for r in 0..e.count {
                    let line = lines
                        .next()
                        .ok_or_else(|| short(&format!("`{}` {r}", e.name)))?;
                    let mut tokens = line.split_ascii_whitespace();
                    let mut record: Vec<String> = Vec::new();
                    for (pi, p) in e.properties.iter().enumerate() {
                        match p {
                            Property::Scalar(..) => {
                                let t = tokens
                                    .next()
                                    .ok_or_else(|| short(&format!("`{}` {r}", e.name)))?;
                                let role = if ei == vertex { roles[pi] } else { Role::Copy };
                                record.push(match role {
                                    Role::Copy => t.to_owned(),
                                    // Display of f64 (and f32) is the shortest round-trip form.
                                    Role::Position(_) => format!("{}", value(role, r)),
                                    Role::Normal(_) => match p {
                                        Property::Scalar(Scalar::F32, _) => {
                                            format!("{}", value(role, r) as f32)
                                        }
                                        _ => format!("{}", value(role, r)),
                                    },
                                });
                            }
                            Property::List(..) => {
                                let c = tokens
                                    .next()
                                    .ok_or_else(|| short(&format!("`{}` {r}", e.name)))?;
                                let n: usize = c.parse().map_err(|_| {
                                    bad(format!("`{}` {r}: list count `{c}`", e.name))
                                })?;
                                record.push(c.to_owned());
                                for _ in 0..n {
                                    record.push(
                                        tokens
                                            .next()
                                            .ok_or_else(|| short(&format!("`{}` {r}", e.name)))?
                                            .to_owned(),
                                    );
                                }
                            }
                        }
                    }
                    record.extend(tokens.map(str::to_owned));
                    out.extend_from_slice(record.join(" ").as_bytes());
                    out.push(b'\n');
                }
            }
        }
        Encoding::Little | Encoding::Big => {
            let b = &source[body..];
            let mut at = 0usize;
            let take = |at: &mut usize, n: usize, what: &str| -> Result<std::ops::Range<usize>> {
                let end = at
                    .checked_add(n)
                    .filter(|&e| e <= b.len())
                    .ok_or_else(|| short(what))?;
                let r = *at..end;
                *at = end;
                Ok(r)
            };
            for (ei, e) in elements.iter().enumerate() {
                for r in 0..e.count {
                    for (pi, p) in e.properties.iter().enumerate() {
                        match p {
                            Property::Scalar(t, _) => {
                                let range = take(&mut at, t.size(), &e.name)?;
                                let role = if ei == vertex { roles[pi] } else { Role::Copy };
                                match role {
                                    Role::Copy => out.extend_from_slice(&b[range]),
                                    Role::Position(_) => {
                                        push_binary(&mut out, Scalar::F64, value(role, r), enc)
                                    }
                                    Role::Normal(_) => {
                                        push_binary(&mut out, *t, value(role, r), enc)
                                    }
                                }
                            }
                            Property::List(c, item, name) => {
                                let head = take(&mut at, c.size(), &e.name)?;
                                let n = c.count(&b[head.clone()], enc).ok_or_else(|| {
                                    bad(format!(
                                        "`{}` {r}: the count of list `{name}` is not a count",
                                        e.name
                                    ))
                                })?;
                                let items = take(&mut at, n.saturating_mul(item.size()), &e.name)?;
                                out.extend_from_slice(&b[head]);
                                out.extend_from_slice(&b[items]);
                            }
                        }
                    }
                }
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::io::{MeshFormat, ReadOptions, read_asset_bytes};
    use ply_rs_bw::parser::Parser;
    use ply_rs_bw::ply::{DefaultElement, Property as P};

    /// A cube as 6 quads, with colours, UVs, float normals and a confidence per vertex, a flag
    /// per face, and an `edge` element: what scanners and modellers write.
    fn cube_ply(encoding: &str) -> Vec<u8> {
        let v: [[f32; 3]; 8] = [
            [0., 0., 0.],
            [1., 0., 0.],
            [1., 1., 0.],
            [0., 1., 0.],
            [0., 0., 1.],
            [1., 0., 1.],
            [1., 1., 1.],
            [0., 1., 1.],
        ];
        let quads: [[u32; 4]; 6] = [
            [0, 3, 2, 1],
            [4, 5, 6, 7],
            [0, 1, 5, 4],
            [2, 3, 7, 6],
            [1, 2, 6, 5],
            [0, 4, 7, 3],
        ];
        let mut s = format!(
            "ply\nformat {encoding} 1.0\ncomment made by hand\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z\n\
             property float nx\nproperty float ny\nproperty float nz\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n\
             property float u\nproperty float v\nproperty double confidence\nelement face 6\nproperty list uchar int vertex_indices\n\
             property int flags\nelement edge 1\nproperty int vertex1\nproperty int vertex2\nend_header\n"
        )
        .into_bytes();
        let ascii = encoding == "ascii";
        let le = encoding == "binary_little_endian";
        let f = |out: &mut Vec<u8>, x: f32| {
            out.extend_from_slice(&if le { x.to_le_bytes() } else { x.to_be_bytes() })
        };
        for (i, p) in v.iter().enumerate() {
            let (r, g, bl) = (10 * i as u8 + 1, 200 - i as u8, 7 * i as u8);
            let (u, w, c) = (0.125 * i as f32, 1.0 - 0.1 * i as f32, 0.3 + i as f64 / 3.0);
            if ascii {
                s.extend_from_slice(
                    format!(
                        "{} {} {} 0 0 1 {r} {g} {bl} {u} {w} {c}\n",
                        p[0], p[1], p[2]
                    )
                    .as_bytes(),
                );
            } else {
                for x in [p[0], p[1], p[2], 0., 0., 1.] {
                    f(&mut s, x);
                }
                s.extend_from_slice(&[r, g, bl]);
                f(&mut s, u);
                f(&mut s, w);
                s.extend_from_slice(&if le { c.to_le_bytes() } else { c.to_be_bytes() });
            }
        }
        for (k, q) in quads.iter().enumerate() {
            if ascii {
                s.extend_from_slice(
                    format!("4 {} {} {} {} {}\n", q[0], q[1], q[2], q[3], 100 + k).as_bytes(),
                );
            } else {
                s.push(4);
                for i in q.iter().map(|&i| i as i32).chain([100 + k as i32]) {
                    s.extend_from_slice(&if le { i.to_le_bytes() } else { i.to_be_bytes() });
                }
            }
        }
        if ascii {
            s.extend_from_slice(b"3 5\n");
        } else {
            for i in [3i32, 5] {
                s.extend_from_slice(&if le { i.to_le_bytes() } else { i.to_be_bytes() });
            }
        }
        s
    }

    /// Every element of a PLY as ply-rs-bw's generic reader sees it (independent of the walker above).
    fn elements(bytes: &[u8]) -> Vec<(String, Vec<DefaultElement>)> {
        let ply = Parser::<DefaultElement>::new()
            .read_ply(&mut std::io::Cursor::new(bytes))
            .unwrap();
        ply.header
            .elements
            .iter()
            .map(|(name, _)| (name.clone(), ply.payload[name].clone()))
            .collect()
    }

    fn float(p: &P) -> f64 {
        match p {
            P::Float(v) => f64::from(*v),
            P::Double(v) => *v,
            other => panic!("not a float: {other:?}"),
        }
    }

    #[test]
    fn a_deformed_ply_keeps_every_other_property_element_and_polygon_and_recomputes_normals() {
        for encoding in ["ascii", "binary_little_endian", "binary_big_endian"] {
            let input = cube_ply(encoding);
            let asset = read_asset_bytes(&input, MeshFormat::Ply, &ReadOptions::default()).unwrap();
            // A shear: x += 0.5 z, in f64 (not representable in f32: positions must be written as double).
            let moved: Vec<DVec3> = asset
                .surface()
                .positions
                .iter()
                .map(|p| DVec3::new(p.x + 0.5 * p.z + 1e-9, p.y, p.z))
                .collect();
            let out = asset.write_bytes(&moved, MeshFormat::Ply).unwrap();
            let (a, b) = (elements(&input), elements(&out));
            assert_eq!(
                a.iter().map(|e| &e.0).collect::<Vec<_>>(),
                b.iter().map(|e| &e.0).collect::<Vec<_>>(),
                "{encoding}: elements"
            );
            let stored = asset.stored_mesh(&moved).unwrap();
            for (i, (va, vb)) in a[0].1.iter().zip(&b[0].1).enumerate() {
                for (k, axis) in ["x", "y", "z"].iter().enumerate() {
                    assert_eq!(
                        vb[*axis],
                        P::Double(stored.positions[i][k]),
                        "{encoding}: vertex {i} {axis} is the f64 position"
                    );
                }
                for key in ["red", "green", "blue", "u", "v", "confidence"] {
                    assert_eq!(
                        va[key], vb[key],
                        "{encoding}: vertex {i} `{key}` kept bit-exactly"
                    );
                }
                let n = DVec3::new(float(&vb["nx"]), float(&vb["ny"]), float(&vb["nz"]));
                assert!(
                    (n.length() - 1.0).abs() < 1e-6,
                    "{encoding}: unit normal {n}"
                );
                assert!(
                    matches!(vb["nx"], P::Float(_)),
                    "{encoding}: normals keep their type"
                );
            }
            // The sheared cube's corner (0, 0, 0) leans: its normal is no longer the input's +z.
            assert!(
                float(&b[0].1[0]["nz"]) < 0.999,
                "{encoding}: normals recomputed"
            );
            assert_eq!(
                a[1].1, b[1].1,
                "{encoding}: faces (quads and flags) as they were"
            );
            assert_eq!(a[2].1, b[2].1, "{encoding}: the edge element as it was");
            // The volume of the output, measured from its own faces (the shear keeps it: 1).
            let reread = read_asset_bytes(&out, MeshFormat::Ply, &ReadOptions::default()).unwrap();
            let vol = reread.surface().signed_volume();
            assert!((vol - 1.0).abs() < 1e-12, "{encoding}: volume {vol}");
        }
    }

    #[test]
    fn a_header_that_declares_a_property_twice_is_refused_by_the_reader() {
        // A fuzz find: `x` twice made the reader's layout (names unique) differ from the bytes'.
        let src = b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
            property float x\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\n\
            end_header\n0 0 0 0\n1 0 1 0\n0 1 0 0\n3 0 1 2\n";
        let e = read_asset_bytes(src, MeshFormat::Ply, &ReadOptions::default()).unwrap_err();
        assert!(
            e.to_string()
                .contains("property `x` of element `vertex` declared twice"),
            "{e}"
        );
        let twice =
            b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n\
            property float z\nelement vertex 1\nproperty float x\nend_header\n0 0 0\n0\n";
        assert!(
            read_asset_bytes(twice, MeshFormat::Ply, &ReadOptions::default())
                .unwrap_err()
                .to_string()
                .contains("element `vertex` declared twice")
        );
    }

    #[test]
    fn an_ascii_body_is_walked_line_by_line_as_the_reader_reads_it() {
        // A fuzz find: a vertex line with a fourth token (the reader ignores it) shifted a
        // token-by-token walk into the faces.
        let src = b"ply\nformat ascii 1.0\nelement vertex 4\nproperty double x\nproperty double y\n\
            property double z\nelement face 2\nproperty list uchar uint vertex_indices\nend_header\n\
            0 0 0\n1 0 0 7\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n";
        let asset = read_asset_bytes(src, MeshFormat::Ply, &ReadOptions::default()).unwrap();
        let moved: Vec<DVec3> = asset.surface().positions.iter().map(|p| *p * 2.0).collect();
        let out = asset.write_bytes(&moved, MeshFormat::Ply).unwrap();
        let back = read_asset_bytes(&out, MeshFormat::Ply, &ReadOptions::default()).unwrap();
        assert_eq!(back.stored().triangles, asset.stored().triangles);
        assert_eq!(
            back.stored().positions,
            asset.stored_mesh(&moved).unwrap().positions
        );
        assert!(
            String::from_utf8_lossy(&out).contains("\n2 0 0 7\n"),
            "the extra token stays on its line"
        );
    }

    #[test]
    fn a_truncated_body_or_a_bad_count_is_an_error_naming_the_element() {
        let input = cube_ply("binary_little_endian");
        let asset = read_asset_bytes(&input, MeshFormat::Ply, &ReadOptions::default()).unwrap();
        let mesh = asset.stored().clone();
        let cut = &input[..input.len() - 6];
        assert!(
            rewrite(cut, &mesh)
                .unwrap_err()
                .to_string()
                .contains("edge")
        );
        let fewer = TriMesh {
            positions: mesh.positions[..7].to_vec(),
            triangles: vec![],
        };
        assert!(rewrite(&input, &fewer).is_err());
    }
}
