//! Which accessors a scene write-back may overwrite in place, rather than append a replacement
//! for: those whose bytes nothing else in the document can see.
//!
//! An accessor is overwritten only when every reference to it in the input JSON is an attribute
//! of the one semantic being rewritten, in drawn primitives of the one mesh being written (no
//! morph target, skin, animation, other mesh, line primitive, extension or extra names it), and
//! no other reader of its buffer view (another accessor, a sparse block, an image, any
//! extension's `bufferView`) reads a byte it would write. Interleaved attributes are fine: on the
//! same stride their in-element byte intervals are disjoint.

use ::gltf::Document;
use ::gltf::accessor::{DataType, Dimensions};
use serde_json::Value;

/// Where an overwritable accessor's values lie in its (copied) buffer view.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Place {
    /// The buffer view.
    pub view: usize,
    /// Byte offset of the first value inside the view.
    pub offset: usize,
    /// Bytes from one value to the next.
    pub stride: usize,
    /// Number of values.
    pub count: usize,
}

/// Who refers to an accessor.
#[derive(Debug, Clone, PartialEq)]
enum Ref {
    /// `meshes[mesh].primitives[primitive].attributes[semantic]`.
    Attribute {
        mesh: usize,
        primitive: usize,
        semantic: String,
    },
    /// Anything else (indices, morph targets, skins, animations, extensions, extras).
    Other,
}

/// Who reads the bytes of a buffer view.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Reader {
    /// An accessor whose values lie in the view.
    Accessor(usize),
    /// A sparse block: bytes `start..end` of the view.
    Bytes(usize, usize),
    /// Something that may read any byte of it (an image, an extension).
    Whole,
}

/// The references and view readers of a whole document, counted once per write.
pub(super) struct Owners {
    refs: Vec<Vec<Ref>>,
    readers: Vec<Vec<Reader>>,
}

/// Keys under which a number in an extension or extra names something other than an accessor
/// (glTF names a reference after what it refers to). Any other integer there is taken as a
/// possible accessor index: an unknown extension may read accessors.
const NOT_ACCESSOR: [&str; 24] = [
    "index",
    "texCoord",
    "source",
    "sampler",
    "node",
    "nodes",
    "mesh",
    "material",
    "camera",
    "light",
    "skin",
    "scene",
    "texture",
    "image",
    "bufferView",
    "buffer",
    "byteOffset",
    "byteLength",
    "byteStride",
    "count",
    "componentType",
    "mode",
    "target",
    "variant",
];

impl Owners {
    /// Counts every accessor reference and every buffer view reader in `json` (the input
    /// document; `doc` is the same, parsed and validated).
    pub fn new(json: &Value, doc: &Document) -> Owners {
        let mut o = Owners {
            refs: vec![Vec::new(); doc.accessors().len()],
            readers: vec![Vec::new(); doc.views().len()],
        };
        let Some(root) = json.as_object() else {
            return o;
        };
        for acc in doc.accessors() {
            if let Some(view) = acc.view() {
                o.read(view.index(), Reader::Accessor(acc.index()));
            }
            if let Some(sparse) = acc.sparse() {
                let (i, v) = (sparse.indices(), sparse.values());
                let block = |offset: usize, size: usize| {
                    Reader::Bytes(
                        offset,
                        offset.saturating_add(size.saturating_mul(sparse.count())),
                    )
                };
                o.read(i.view().index(), block(i.offset(), i.index_type().size()));
                o.read(v.view().index(), block(v.offset(), acc.size()));
            }
        }
        for (key, value) in root {
            match key.as_str() {
                "accessors" => {
                    // Their views were counted above; only what extends them is scanned.
                    for acc in value.as_array().into_iter().flatten() {
                        for k in ["extensions", "extras"] {
                            if let Some(x) = acc.get(k) {
                                o.scan(x, k, true);
                            }
                        }
                    }
                }
                "meshes" => {
                    for (m, mesh) in value.as_array().into_iter().flatten().enumerate() {
                        let prims = mesh.get("primitives").and_then(Value::as_array);
                        for (p, prim) in prims.into_iter().flatten().enumerate() {
                            let attributes = prim.get("attributes").and_then(Value::as_object);
                            for (semantic, a) in attributes.into_iter().flatten() {
                                o.refer(
                                    a,
                                    Ref::Attribute {
                                        mesh: m,
                                        primitive: p,
                                        semantic: semantic.clone(),
                                    },
                                );
                            }
                            if let Some(a) = prim.get("indices") {
                                o.refer(a, Ref::Other);
                            }
                            let targets = prim.get("targets").and_then(Value::as_array);
                            for t in targets.into_iter().flatten() {
                                for a in t.as_object().into_iter().flat_map(|t| t.values()) {
                                    o.refer(a, Ref::Other);
                                }
                            }
                        }
                        o.scan(mesh, key, false);
                    }
                }
                "skins" => {
                    for skin in value.as_array().into_iter().flatten() {
                        if let Some(a) = skin.get("inverseBindMatrices") {
                            o.refer(a, Ref::Other);
                        }
                    }
                    o.scan(value, key, false);
                }
                "animations" => {
                    for anim in value.as_array().into_iter().flatten() {
                        let samplers = anim.get("samplers").and_then(Value::as_array);
                        for s in samplers.into_iter().flatten() {
                            for k in ["input", "output"] {
                                if let Some(a) = s.get(k) {
                                    o.refer(a, Ref::Other);
                                }
                            }
                        }
                    }
                    o.scan(value, key, false);
                }
                _ => o.scan(value, key, key == "extensions" || key == "extras"),
            }
        }
        o
    }

    fn refer(&mut self, accessor: &Value, r: Ref) {
        if let Some(list) = accessor
            .as_u64()
            .and_then(|a| self.refs.get_mut(usize::try_from(a).ok()?))
        {
            list.push(r);
        }
    }

    fn read(&mut self, view: usize, r: Reader) {
        if let Some(list) = self.readers.get_mut(view) {
            list.push(r);
        }
    }

    /// Every `bufferView` key reads its whole view; inside extensions and extras every integer
    /// not named as another kind of reference (and every `/accessors/N` JSON pointer) may name
    /// an accessor.
    fn scan(&mut self, v: &Value, key: &str, in_extension: bool) {
        match v {
            Value::Object(map) => {
                for (k, x) in map {
                    if k == "bufferView"
                        && let Some(view) = x.as_u64().and_then(|i| usize::try_from(i).ok())
                    {
                        self.read(view, Reader::Whole);
                    }
                    self.scan(x, k, in_extension || k == "extensions" || k == "extras");
                }
            }
            Value::Array(list) => list.iter().for_each(|x| self.scan(x, key, in_extension)),
            Value::Number(_) if in_extension && !NOT_ACCESSOR.contains(&key) => {
                self.refer(v, Ref::Other);
            }
            Value::String(s) if in_extension => {
                if let Some(i) = s
                    .strip_prefix("/accessors/")
                    .and_then(|s| s.split('/').next()?.parse::<u64>().ok())
                {
                    self.refer(&i.into(), Ref::Other);
                }
            }
            _ => {}
        }
    }

    /// Where `accessor` may be overwritten with `components` `f32` per value, when the only
    /// references to it are `semantic` attributes of `primitives` (the drawn ones) of `mesh`
    /// and no other reader of its view reads the bytes it would write; `None` otherwise.
    pub fn place(
        &self,
        doc: &Document,
        accessor: usize,
        mesh: usize,
        primitives: &[usize],
        semantic: &str,
        components: usize,
    ) -> Option<Place> {
        let acc = doc.accessors().nth(accessor)?;
        let dims = match components {
            3 => Dimensions::Vec3,
            4 => Dimensions::Vec4,
            _ => return None,
        };
        if acc.data_type() != DataType::F32
            || acc.dimensions() != dims
            || acc.normalized()
            || acc.sparse().is_some()
            || acc.count() == 0
        {
            return None;
        }
        let view = acc.view()?;
        let exclusive = self.refs.get(accessor)?.iter().all(|r| {
            matches!(r, Ref::Attribute { mesh: m, primitive: p, semantic: s }
                if *m == mesh && s == semantic && primitives.contains(p))
        });
        if !exclusive {
            return None;
        }
        let size = 4 * components;
        let stride = view.stride().unwrap_or(size);
        let end = footprint(acc.offset(), stride, size, acc.count())?;
        if stride < size || end > view.length() {
            return None;
        }
        let me = (acc.offset(), stride, size, end);
        let clear = self.readers.get(view.index())?.iter().all(|r| match *r {
            Reader::Accessor(b) if b == accessor => true,
            Reader::Accessor(b) => doc.accessors().nth(b).is_some_and(|b| {
                let b_size = b.size();
                let b_stride = view.stride().unwrap_or(b_size);
                footprint(b.offset(), b_stride, b_size, b.count())
                    .is_some_and(|b_end| apart(me, (b.offset(), b_stride, b_size, b_end)))
            }),
            Reader::Bytes(start, stop) => stop <= acc.offset() || start >= end,
            Reader::Whole => false,
        });
        clear.then_some(Place {
            view: view.index(),
            offset: acc.offset(),
            stride,
            count: acc.count(),
        })
    }
}

/// The end of the bytes `count` values of `size` bytes read, `stride` apart from `offset`.
fn footprint(offset: usize, stride: usize, size: usize, count: usize) -> Option<usize> {
    stride
        .checked_mul(count.checked_sub(1)?)?
        .checked_add(offset)?
        .checked_add(size)
}

/// Whether two strided readers `(offset, stride, size, end)` of one view share no byte: their
/// extents are disjoint, or they step by the same stride with disjoint intervals inside it.
fn apart(a: (usize, usize, usize, usize), b: (usize, usize, usize, usize)) -> bool {
    let ((ao, astride, asize, aend), (bo, bstride, bsize, bend)) = (a, b);
    if aend <= bo || bend <= ao {
        return true;
    }
    if astride != bstride {
        return false;
    }
    let (x, y) = (ao % astride, bo % bstride);
    // Intervals that wrap past the stride would need a circular test; such layouts are
    // treated as overlapping.
    x + asize <= astride && y + bsize <= bstride && (x + asize <= y || y + bsize <= x)
}

#[cfg(test)]
mod tests {
    use super::apart;

    #[test]
    fn interleaved_attributes_on_one_stride_are_apart_and_overlapping_ones_are_not() {
        // POSITION at 0, NORMAL at 12, UV at 24 of a 32-byte stride, 10 vertices.
        let end = |o: usize, s: usize| o + 32 * 9 + s;
        let pos = (0, 32, 12, end(0, 12));
        let nor = (12, 32, 12, end(12, 12));
        let uv = (24, 32, 8, end(24, 8));
        assert!(apart(pos, nor) && apart(pos, uv) && apart(nor, uv));
        assert!(!apart(pos, (8, 32, 8, end(8, 8))), "bytes 8..12 shared");
        assert!(!apart(pos, (0, 16, 12, 16 * 19 + 12)), "another stride");
        // Tightly packed views one after the other.
        assert!(apart((0, 12, 12, 120), (120, 8, 8, 200)));
    }
}
