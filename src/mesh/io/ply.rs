//! Stanford PLY (ASCII, binary little- and big-endian) via the `ply-rs-bw` crate.
//!
//! Reads `vertex` elements' `x`, `y`, `z` (any numeric type) and `face` elements' `vertex_indices`
//! or `vertex_index` lists (any integer type; polygons are fan-triangulated), plus the
//! `tristrips` element some scanners write (strips separated by `-1`). Other elements and
//! properties are skipped. Elements are decoded one at a time straight into the mesh rather than
//! into `ply-rs-bw`'s per-element property maps, which would cost far more memory than the mesh.

use std::io::{BufRead, Cursor};

use glam::DVec3;
use ply_rs_bw::parser::{Parser, Reader};
pub(super) use ply_rs_bw::ply::Encoding;
use ply_rs_bw::ply::{
    Addable, ElementDef, Header, Property, PropertyAccess, PropertyAccessResult, PropertyDef,
    PropertyType, ScalarType,
};
use ply_rs_bw::writer::Writer;

use super::{capacity, check_count, check_growth, triangulate_fan, triangulate_strip};
use crate::mesh::TriMesh;
use crate::{Error, Result};

const FORMAT: &str = "PLY";
/// Face list property names in use: `vertex_indices` (the specification) and `vertex_index`.
const FACE_LISTS: [&str; 2] = ["vertex_indices", "vertex_index"];

/// Parses a PLY file.
pub(super) fn read(bytes: &[u8]) -> Result<TriMesh> {
    if bytes.is_empty() {
        return Err(Error::parse(FORMAT, "empty input (0 bytes)"));
    }
    let mut reader = Reader::new(Cursor::new(bytes));
    let header = Parser::<Skip>::new()
        .read_header(&mut reader)
        .map_err(|e| Error::parse(FORMAT, format!("header: {e}")))?;
    // The parser keys elements and properties by name: a name declared twice would be read
    // with another layout than the bytes have.
    if let Some(what) = super::ply_rewrite::duplicate_name(bytes) {
        return Err(Error::parse(
            FORMAT,
            format!("header: {what} declared twice"),
        ));
    }
    for (name, def) in &header.elements {
        check_count(FORMAT, &format!("`{name}` elements"), def.count as u64)?;
    }
    let vertex_def = header
        .elements
        .get("vertex")
        .ok_or_else(|| Error::parse(FORMAT, "the header declares no `vertex` element"))?;
    for axis in ["x", "y", "z"] {
        if !matches!(
            vertex_def.properties.get(axis),
            Some(PropertyDef {
                data_type: PropertyType::Scalar(_),
                ..
            })
        ) {
            return Err(Error::parse(
                FORMAT,
                format!(
                    "the `vertex` element has no scalar `{axis}` property (it has: {})",
                    property_names(vertex_def)
                ),
            ));
        }
    }
    for name in ["face", "tristrips"] {
        if let Some(def) = header.elements.get(name) {
            index_list_property(def)?;
        }
    }

    let vertex_count = vertex_def.count;
    let mut mesh = TriMesh::default();
    let mut polygon = Vec::new();
    for (name, def) in &header.elements {
        let mut elements = ElementReader {
            reader: &mut reader,
            def,
            encoding: header.encoding,
            line: String::new(),
        };
        match name.as_str() {
            "vertex" => {
                mesh.positions.reserve(capacity(
                    def.count,
                    min_element_bytes(def, header.encoding),
                    bytes.len(),
                ));
                for i in 0..def.count {
                    let v: Vertex = elements.next(i)?;
                    mesh.positions.push(DVec3::from_array(v.0));
                }
            }
            "face" | "tristrips" => {
                let strips = name == "tristrips";
                mesh.triangles.reserve(capacity(
                    def.count,
                    min_element_bytes(def, header.encoding),
                    bytes.len(),
                ));
                for f in 0..def.count {
                    let indices = elements.next::<IndexList>(f)?.0;
                    if strips {
                        // `-1` ends one strip and starts the next.
                        for strip in indices.split(|&i| i == -1) {
                            polygon.clear();
                            for &i in strip {
                                polygon.push(vertex_index(i, vertex_count, def, f)?);
                            }
                            triangulate_strip(&polygon, &mut mesh.triangles);
                            check_growth(FORMAT, &mesh, || format!("`{name}` {f}"))?;
                        }
                    } else {
                        if indices.len() < 3 {
                            return Err(element_error(
                                def,
                                f,
                                &format!(
                                    "has {} vertices; a polygon needs at least 3",
                                    indices.len()
                                ),
                            ));
                        }
                        polygon.clear();
                        for &i in &indices {
                            polygon.push(vertex_index(i, vertex_count, def, f)?);
                        }
                        triangulate_fan(&polygon, &mut mesh.triangles);
                        check_growth(FORMAT, &mesh, || format!("`{name}` {f}"))?;
                    }
                }
            }
            _ => {
                for i in 0..def.count {
                    elements.next::<Skip>(i)?;
                }
            }
        }
    }
    Ok(mesh)
}

fn vertex_index(i: i64, vertex_count: usize, def: &ElementDef, f: usize) -> Result<u32> {
    if i < 0 || i as u64 >= vertex_count as u64 {
        return Err(Error::InvalidMesh(format!(
            "PLY `{}` {f} refers to vertex {i} but the file has {vertex_count} vertices",
            def.name
        )));
    }
    Ok(i as u32)
}

fn element_error(def: &ElementDef, index: usize, message: &str) -> Error {
    Error::parse(FORMAT, format!("`{}` {index} {message}", def.name))
}

fn property_names(def: &ElementDef) -> String {
    def.properties
        .keys()
        .map(String::as_str)
        .collect::<Vec<_>>()
        .join(", ")
}

/// The face index list property of `def`, which must be a list of integers.
fn index_list_property(def: &ElementDef) -> Result<&PropertyDef> {
    let property = FACE_LISTS
        .iter()
        .find_map(|n| def.properties.get(*n))
        .ok_or_else(|| {
            Error::parse(
                FORMAT,
                format!(
                    "the `{}` element has no `vertex_indices` or `vertex_index` list (it has: {})",
                    def.name,
                    property_names(def)
                ),
            )
        })?;
    match &property.data_type {
        PropertyType::List(_, ScalarType::Float | ScalarType::Double) | PropertyType::Scalar(_) => {
            Err(Error::parse(
                FORMAT,
                format!(
                    "`{}` property `{}` must be a list of integers, not {:?}",
                    def.name, property.name, property.data_type
                ),
            ))
        }
        PropertyType::List(..) => Ok(property),
    }
}

/// The fewest bytes one element of `def` can take, to bound what a header can make us reserve.
fn min_element_bytes(def: &ElementDef, encoding: Encoding) -> usize {
    let size = |t: &ScalarType| match t {
        ScalarType::Char | ScalarType::UChar => 1,
        ScalarType::Short | ScalarType::UShort => 2,
        ScalarType::Int | ScalarType::UInt | ScalarType::Float => 4,
        ScalarType::Double => 8,
    };
    def.properties
        .values()
        .map(|p| match (&p.data_type, encoding) {
            // A number and a separator.
            (_, Encoding::Ascii) => 2,
            (PropertyType::Scalar(t), _) => size(t),
            (PropertyType::List(count, _), _) => size(count),
        })
        .sum()
}

/// Reads the elements of one element definition, one at a time.
struct ElementReader<'a, 'b> {
    reader: &'a mut Reader<Cursor<&'b [u8]>>,
    def: &'a ElementDef,
    encoding: Encoding,
    line: String,
}

impl ElementReader<'_, '_> {
    /// Element `index` (for messages) of the definition.
    fn next<E: PropertyAccess>(&mut self, index: usize) -> Result<E> {
        let parser = Parser::<E>::new();
        let def = self.def;
        let truncated = || {
            Error::parse(
                FORMAT,
                format!(
                    "header says {} `{}` elements but file ends after {index}",
                    def.count, def.name
                ),
            )
        };
        let result = match self.encoding {
            Encoding::Ascii => {
                self.line.clear();
                match self.reader.get_mut().read_line(&mut self.line) {
                    Ok(0) => return Err(truncated()),
                    Ok(_) => parser.read_ascii_element(&self.line, def),
                    Err(e) => return Err(element_error(def, index, &format!("is not text: {e}"))),
                }
            }
            Encoding::BinaryLittleEndian => {
                parser.read_little_endian_element(self.reader.get_mut(), def)
            }
            Encoding::BinaryBigEndian => parser.read_big_endian_element(self.reader.get_mut(), def),
        };
        result.map_err(|e| {
            if e.kind() == std::io::ErrorKind::UnexpectedEof {
                truncated()
            } else {
                element_error(def, index, &format!("is malformed: {e}"))
            }
        })
    }
}

/// A vertex's `x`, `y`, `z`, whatever their numeric type.
#[derive(Debug, Default)]
struct Vertex([f64; 3]);

impl PropertyAccess for Vertex {
    fn new() -> Self {
        Self::default()
    }

    fn set_property(&mut self, name: &str, property: Property) -> PropertyAccessResult {
        let axis = match name {
            "x" => 0,
            "y" => 1,
            "z" => 2,
            _ => return PropertyAccessResult::Ignored,
        };
        let value = match property {
            Property::Char(v) => f64::from(v),
            Property::UChar(v) => f64::from(v),
            Property::Short(v) => f64::from(v),
            Property::UShort(v) => f64::from(v),
            Property::Int(v) => f64::from(v),
            Property::UInt(v) => f64::from(v),
            Property::Float(v) => f64::from(v),
            Property::Double(v) => v,
            _ => return PropertyAccessResult::UnsupportedType,
        };
        self.0[axis] = value;
        PropertyAccessResult::Set
    }
}

/// A face's (or strip's) vertex index list.
#[derive(Debug, Default)]
struct IndexList(Vec<i64>);

impl PropertyAccess for IndexList {
    fn new() -> Self {
        Self::default()
    }

    fn set_property(&mut self, name: &str, property: Property) -> PropertyAccessResult {
        if !FACE_LISTS.contains(&name) {
            return PropertyAccessResult::Ignored;
        }
        fn widen<T: Copy + Into<i64>>(v: Vec<T>) -> Vec<i64> {
            v.into_iter().map(Into::into).collect()
        }
        self.0 = match property {
            Property::ListChar(v) => widen(v),
            Property::ListUChar(v) => widen(v),
            Property::ListShort(v) => widen(v),
            Property::ListUShort(v) => widen(v),
            Property::ListInt(v) => widen(v),
            Property::ListUInt(v) => widen(v),
            _ => return PropertyAccessResult::UnsupportedType,
        };
        PropertyAccessResult::Set
    }
}

/// An element that is read and discarded.
#[derive(Debug)]
struct Skip;

impl PropertyAccess for Skip {
    fn new() -> Self {
        Skip
    }
}

/// One element to write: a vertex or a triangle.
enum OutElement {
    Vertex([f64; 3]),
    Triangle([u32; 3]),
}

impl PropertyAccess for OutElement {
    fn new() -> Self {
        OutElement::Vertex([0.0; 3])
    }

    fn get_double(&self, name: &str) -> Option<f64> {
        match (self, name) {
            (OutElement::Vertex(p), "x") => Some(p[0]),
            (OutElement::Vertex(p), "y") => Some(p[1]),
            (OutElement::Vertex(p), "z") => Some(p[2]),
            _ => None,
        }
    }

    fn get_list_uint(&self, name: &str) -> Option<&[u32]> {
        match (self, name) {
            (OutElement::Triangle(t), "vertex_indices") => Some(t),
            _ => None,
        }
    }
}

/// Writes `double` `x y z` vertices and `list uchar uint vertex_indices` faces (no face element
/// for a point cloud). ASCII numbers are printed by `ply-rs-bw` with `Display`, which is the
/// shortest round-trip form, so both encodings preserve positions bit-exactly.
pub(super) fn write(mesh: &TriMesh, encoding: Encoding) -> Result<Vec<u8>> {
    let mut header = Header::new();
    header.encoding = encoding;
    header.comments.push("written by isovol".to_owned());
    let mut vertex = ElementDef::new("vertex".to_owned());
    vertex.count = mesh.positions.len();
    for axis in ["x", "y", "z"] {
        vertex.properties.add(PropertyDef::new(
            axis.to_owned(),
            PropertyType::Scalar(ScalarType::Double),
        ));
    }
    let mut face = ElementDef::new("face".to_owned());
    face.count = mesh.triangles.len();
    face.properties.add(PropertyDef::new(
        "vertex_indices".to_owned(),
        PropertyType::List(ScalarType::UChar, ScalarType::UInt),
    ));
    header.elements.add(vertex.clone());
    if !mesh.triangles.is_empty() {
        header.elements.add(face.clone());
    }

    let per_element = if encoding == Encoding::Ascii { 60 } else { 24 };
    let mut out =
        Vec::with_capacity(256 + per_element * (mesh.positions.len() + mesh.triangles.len()));
    let writer = Writer::<OutElement>::new();
    let write_element = |out: &mut Vec<u8>, e: &OutElement, def: &ElementDef| match encoding {
        Encoding::Ascii => writer.write_ascii_element(out, e, def),
        Encoding::BinaryLittleEndian => writer.write_little_endian_element(out, e, def),
        Encoding::BinaryBigEndian => writer.write_big_endian_element(out, e, def),
    };
    let internal =
        |e: std::io::Error| Error::Internal(format!("writing PLY to memory failed: {e}"));
    writer.write_header(&mut out, &header).map_err(internal)?;
    for p in &mesh.positions {
        write_element(&mut out, &OutElement::Vertex(p.to_array()), &vertex).map_err(internal)?;
    }
    for t in &mesh.triangles {
        write_element(&mut out, &OutElement::Triangle(*t), &face).map_err(internal)?;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polygons_other_elements_and_int_types() {
        let src = b"ply\nformat ascii 1.0\ncomment c\nelement vertex 5\nproperty float x\n\
            property float y\nproperty float z\nproperty uchar red\nelement face 2\n\
            property list uchar int vertex_index\nproperty int flags\nelement edge 1\n\
            property int a\nproperty int b\nend_header\n0 0 0 255\n1 0 0 0\n1 1 0 0\n0 1 0 0\n\
            0 0 1 0\n4 0 1 2 3 7\n3 0 1 4 0\n0 1\n";
        let m = read(src).unwrap();
        assert_eq!(m.positions.len(), 5);
        assert_eq!(m.triangles, [[0, 1, 2], [0, 2, 3], [0, 1, 4]]);
    }

    #[test]
    fn tristrips() {
        let src = b"ply\nformat ascii 1.0\nelement vertex 5\nproperty double x\nproperty double y\n\
            property double z\nelement tristrips 1\nproperty list int int vertex_indices\nend_header\n\
            0 0 0\n1 0 0\n0 1 0\n1 1 0\n2 2 2\n8 0 1 2 3 -1 2 3 4\n";
        assert_eq!(
            read(src).unwrap().triangles,
            [[0, 1, 2], [1, 3, 2], [2, 3, 4]]
        );
    }

    #[test]
    fn errors_name_the_problem() {
        let msg = |b: &[u8]| read(b).unwrap_err().to_string();
        let head = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
            property float z\nelement face 1\nproperty list uchar uint vertex_indices\nend_header\n";
        assert!(
            msg(format!("{head}0 0 0\n1 0 0\n").as_bytes())
                .contains("header says 3 `vertex` elements but file ends after 2")
        );
        assert!(
            msg(format!("{head}0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n").as_bytes())
                .contains("`face` 0 refers to vertex 3 but the file has 3 vertices")
        );
        assert!(
            msg(b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n0\n")
                .contains("no scalar `y` property (it has: x)")
        );
        assert!(
            msg(
                b"ply\nformat ascii 1.0\nelement vertex 4000000000\nproperty float x\nend_header\n"
            )
            .contains("4000000000 `vertex` elements, more than the limit")
        );
        assert!(msg(b"ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n\0\0").contains("file ends after 0"));
        assert!(msg(b"ply\nbogus\n").contains("header"));
    }

    #[test]
    fn big_endian_round_trip() {
        let m = crate::mesh::primitives::unit_cube();
        assert_eq!(
            read(&write(&m, Encoding::BinaryBigEndian).unwrap()).unwrap(),
            m
        );
        assert_eq!(read(&write(&m, Encoding::Ascii).unwrap()).unwrap(), m);
    }
}
