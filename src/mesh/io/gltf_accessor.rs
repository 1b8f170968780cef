//! Reading vertex attribute accessors (`POSITION`, `NORMAL`, `TANGENT`, `TEXCOORD_n`) as `f32`,
//! whatever `KHR_mesh_quantization` stored them as: `f32`, or `i8`/`u8`/`i16`/`u16`, normalized
//! or not, dense, strided, implicit (no buffer view: zeros) and sparse.
//!
//! Normalized integers map to `f32` as the glTF specification says: `i8` `max(c / 127, -1)`,
//! `u8` `c / 255`, `i16` `max(c / 32767, -1)`, `u16` `c / 65535`; unnormalized ones are their
//! integer value (a quantized position is dequantized by its node's transform, which the reader
//! applies anyway). A tightly packed `f32` view, the common case, is converted in one pass over
//! its bytes. The `gltf` crate's `read_positions()`/`read_normals()` assume `f32` and misread
//! anything else, so they are not used for these attributes.
//!
//! [`check_accessor`] checks what the `gltf` crate's other readers (indices) assume.
//! [`needs_quantization`] says whether a written document still needs `KHR_mesh_quantization`.

use ::gltf::accessor::{Accessor, DataType, Dimensions};
use serde_json::Value;

use super::{MAX_ELEMENTS, MAX_FILE_BYTES};

/// Checks what the `gltf` crate's readers assume (they panic or misread otherwise): the element
/// type, a non-zero sparse count, and strides of at least one element.
pub(super) fn check_accessor(
    acc: &Accessor<'_>,
    what: &str,
    types: &[DataType],
    dims: Dimensions,
    input_len: usize,
) -> std::result::Result<(), String> {
    if acc.dimensions() != dims || !types.contains(&acc.data_type()) {
        return Err(format!(
            "{what} accessor {} is {:?} {:?}{}; expected {dims:?} of {types:?}",
            acc.index(),
            acc.dimensions(),
            acc.data_type(),
            if acc.normalized() { " normalized" } else { "" },
        ));
    }
    if acc.count() == 0 {
        // The readers compute `count - 1`.
        return Err(format!(
            "{what} accessor {} has count 0; glTF requires at least 1",
            acc.index()
        ));
    }
    if acc.count() as u64 > MAX_ELEMENTS {
        return Err(format!(
            "{what} accessor {} has {} values, more than the limit of {MAX_ELEMENTS}",
            acc.index(),
            acc.count()
        ));
    }
    // Without a buffer view the values are implicit zeros (plus sparse substitutions): nothing
    // in the file pays for them, so a few hundred bytes could ask for gigabytes. Allow one
    // implicit value per byte of the document.
    if acc.view().is_none() && acc.count() > input_len {
        return Err(format!(
            "{what} accessor {} has {} implicit (zero) values, no bufferView: more than one per \
             byte of the {input_len}-byte file",
            acc.index(),
            acc.count()
        ));
    }
    // Views and offsets: strides of at least one element, and offsets and lengths no buffer
    // can exceed, so that the readers' unchecked `offset + stride * (count - 1)` cannot overflow.
    let mut views = vec![(acc.view(), acc.offset(), acc.size())];
    if let Some(sparse) = acc.sparse() {
        if sparse.count() == 0 || sparse.count() as u64 > MAX_ELEMENTS {
            return Err(format!(
                "{what} accessor {} has a sparse count of {}",
                acc.index(),
                sparse.count()
            ));
        }
        let (indices, values) = (sparse.indices(), sparse.values());
        views.push((
            Some(indices.view()),
            indices.offset(),
            indices.index_type().size(),
        ));
        views.push((Some(values.view()), values.offset(), acc.size()));
    }
    let limit = MAX_FILE_BYTES as usize;
    for (view, offset, size) in views {
        let bounds = view.as_ref().map_or(0, |v| v.offset().max(v.length()));
        if offset > limit || bounds > limit {
            return Err(format!(
                "{what} accessor {}: a byte offset or length exceeds {limit}",
                acc.index()
            ));
        }
        if view.and_then(|v| v.stride()).is_some_and(|s| s < size) {
            return Err(format!(
                "{what} accessor {}: a buffer view's byteStride is smaller than one element ({size} bytes)",
                acc.index()
            ));
        }
    }
    Ok(())
}

/// The values of `acc`, an `N`-component vertex attribute (`what`: `POSITION`, …), as `f32`.
/// `input_len` (the file's size) bounds implicit values. Errors say what is wrong with the
/// accessor, for the caller to prefix with the primitive.
pub(super) fn read_f32<const N: usize>(
    acc: &Accessor<'_>,
    what: &str,
    buffers: &[Vec<u8>],
    input_len: usize,
) -> std::result::Result<Vec<[f32; N]>, String> {
    let i = acc.index();
    let dims = match N {
        2 => Dimensions::Vec2,
        3 => Dimensions::Vec3,
        _ => Dimensions::Vec4,
    };
    let ty = acc.data_type();
    let normalized = acc.normalized();
    if acc.dimensions() != dims
        || matches!(ty, DataType::U32)
        || (ty == DataType::F32 && normalized)
    {
        return Err(format!(
            "{what} accessor {i} is {:?} {ty:?}{}; expected {dims:?} of F32, or (with \
             KHR_mesh_quantization) I8, U8, I16 or U16, normalized or not",
            acc.dimensions(),
            if normalized { " normalized" } else { "" },
        ));
    }
    let count = acc.count();
    if count == 0 {
        return Err(format!(
            "{what} accessor {i} has count 0; glTF requires at least 1"
        ));
    }
    if count as u64 > MAX_ELEMENTS {
        return Err(format!(
            "{what} accessor {i} has {count} values, more than the limit of {MAX_ELEMENTS}"
        ));
    }
    let size = ty.size();
    let element = size * N;
    let mut out = vec![[0f32; N]; 0];
    match acc.view() {
        // The specification: an accessor without a buffer view is all zeros (plus sparse
        // substitutions). Nothing in the file pays for them, so allow one per byte of it.
        None => {
            if count > input_len {
                return Err(format!(
                    "{what} accessor {i} has {count} implicit (zero) values, no bufferView: \
                     more than one per byte of the {input_len}-byte file"
                ));
            }
            out.resize(count, [0.0; N]);
        }
        Some(view) => {
            let bytes = view_bytes(&view, buffers)
                .ok_or_else(|| format!("{what} accessor {i} lies outside its buffer"))?;
            let stride = view.stride().unwrap_or(element);
            if stride < element {
                return Err(format!(
                    "{what} accessor {i}: its buffer view's byteStride is smaller than one \
                     element ({stride} < {element} bytes)"
                ));
            }
            let end = (count - 1)
                .checked_mul(stride)
                .and_then(|n| n.checked_add(acc.offset()))
                .and_then(|n| n.checked_add(element));
            let Some(data) = end.and_then(|end| bytes.get(acc.offset()..end)) else {
                return Err(format!(
                    "{what} accessor {i} lies outside its buffer view ({count} values of \
                     {element} bytes, stride {stride}, from byte {} of {})",
                    acc.offset(),
                    bytes.len()
                ));
            };
            out.resize(count, [0.0; N]);
            convert(&mut out, data, stride, ty, normalized);
        }
    }
    if let Some(sparse) = acc.sparse() {
        let n = sparse.count();
        if n == 0 || n > count {
            return Err(format!(
                "{what} accessor {i} has a sparse count of {n} (1 to its count {count})"
            ));
        }
        let (indices, values) = (sparse.indices(), sparse.values());
        let index_size = indices.index_type().size();
        let part = |view: &::gltf::buffer::View<'_>, offset: usize, size: usize| {
            view_bytes(view, buffers).and_then(|b| {
                let end = n.checked_mul(size)?.checked_add(offset)?;
                b.get(offset..end)
            })
        };
        let index_bytes = part(&indices.view(), indices.offset(), index_size)
            .ok_or_else(|| format!("{what} accessor {i}: sparse indices lie outside their view"))?;
        let value_bytes = part(&values.view(), values.offset(), element)
            .ok_or_else(|| format!("{what} accessor {i}: sparse values lie outside their view"))?;
        let mut replaced = vec![[0f32; N]; n];
        convert(&mut replaced, value_bytes, element, ty, normalized);
        for (k, (index, value)) in index_bytes
            .chunks_exact(index_size)
            .zip(replaced)
            .enumerate()
        {
            let mut word = [0u8; 4];
            word[..index_size].copy_from_slice(index);
            let at = u32::from_le_bytes(word) as usize;
            let Some(slot) = out.get_mut(at) else {
                return Err(format!(
                    "{what} accessor {i}: sparse index {k} is {at}, not below its count {count}"
                ));
            };
            *slot = value;
        }
    }
    Ok(out)
}

/// The bytes of a buffer view, if it lies inside its buffer.
fn view_bytes<'a>(view: &::gltf::buffer::View<'_>, buffers: &'a [Vec<u8>]) -> Option<&'a [u8]> {
    let data = buffers.get(view.buffer().index())?;
    let limit = MAX_FILE_BYTES as usize;
    if view.offset() > limit || view.length() > limit {
        return None;
    }
    // Checked: two 2 GiB values overflow a wasm32 usize.
    data.get(view.offset()..view.offset().checked_add(view.length())?)
}

/// Fills `out` from `data`: element `k` at byte `k * stride`, components of type `ty`.
/// `data` holds at least `(out.len() - 1) * stride` bytes plus one element.
fn convert<const N: usize>(
    out: &mut [[f32; N]],
    data: &[u8],
    stride: usize,
    ty: DataType,
    normalized: bool,
) {
    match (ty, normalized) {
        (DataType::F32, _) => fill::<N, 4>(out, data, stride, f32::from_le_bytes),
        (DataType::I8, false) => fill::<N, 1>(out, data, stride, |b| f32::from(b[0] as i8)),
        (DataType::I8, true) => fill::<N, 1>(out, data, stride, |b| {
            (f32::from(b[0] as i8) / 127.0).max(-1.0)
        }),
        (DataType::U8, false) => fill::<N, 1>(out, data, stride, |b| f32::from(b[0])),
        (DataType::U8, true) => fill::<N, 1>(out, data, stride, |b| f32::from(b[0]) / 255.0),
        (DataType::I16, false) => {
            fill::<N, 2>(out, data, stride, |b| f32::from(i16::from_le_bytes(b)))
        }
        (DataType::I16, true) => fill::<N, 2>(out, data, stride, |b| {
            (f32::from(i16::from_le_bytes(b)) / 32767.0).max(-1.0)
        }),
        (DataType::U16, false) => {
            fill::<N, 2>(out, data, stride, |b| f32::from(u16::from_le_bytes(b)))
        }
        (DataType::U16, true) => fill::<N, 2>(out, data, stride, |b| {
            f32::from(u16::from_le_bytes(b)) / 65535.0
        }),
        // Refused by the caller.
        (DataType::U32, _) => {}
    }
}

/// [`convert`] for components of `S` bytes decoded by `f`. Tightly packed data (the usual
/// `f32` view) is one flat pass over every component.
fn fill<const N: usize, const S: usize>(
    out: &mut [[f32; N]],
    data: &[u8],
    stride: usize,
    f: impl Fn([u8; S]) -> f32,
) {
    let component = |c: &[u8]| {
        let mut b = [0u8; S];
        b.copy_from_slice(c);
        f(b)
    };
    if stride == N * S {
        for (o, c) in out.as_flattened_mut().iter_mut().zip(data.chunks_exact(S)) {
            *o = component(c);
        }
        return;
    }
    for (o, e) in out.iter_mut().zip(data.chunks(stride)) {
        for (v, c) in o.iter_mut().zip(e.chunks_exact(S)) {
            *v = component(c);
        }
    }
}

/// Whether the document `json` still needs `KHR_mesh_quantization`: some mesh attribute (or
/// morph target, or `EXT_mesh_gpu_instancing` attribute) refers to an accessor of a type the
/// core specification does not allow for it. Core allows `f32` everywhere, normalized
/// `u8`/`u16` for `TEXCOORD_n`, `COLOR_n` and `WEIGHTS_n`, and `u8`/`u16` for `JOINTS_n`;
/// application-specific attributes (`_NAME`) take any type. Morph targets and instancing
/// attributes count as quantized unless `f32` (conservative: the extension is kept).
pub(super) fn needs_quantization(json: &Value) -> bool {
    let accessors = json.get("accessors").and_then(Value::as_array);
    let quantized = |semantic: &str, index: &Value, core_ints: bool| {
        let Some(acc) = index
            .as_u64()
            .and_then(|i| accessors?.get(usize::try_from(i).ok()?))
        else {
            return false;
        };
        let ty = acc.get("componentType").and_then(Value::as_u64);
        let normalized = acc.get("normalized").and_then(Value::as_bool) == Some(true);
        if ty == Some(5126) || semantic.starts_with('_') {
            return false;
        }
        let prefix = |p: &str| semantic.starts_with(p);
        let core = if normalized {
            prefix("TEXCOORD_") || prefix("COLOR_") || prefix("WEIGHTS_")
        } else {
            prefix("JOINTS_")
        };
        let small = matches!(ty, Some(5121 | 5123));
        !(core_ints && small && core)
    };
    let any = |attributes: Option<&Value>, core_ints: bool| {
        attributes
            .and_then(Value::as_object)
            .is_some_and(|a| a.iter().any(|(s, i)| quantized(s, i, core_ints)))
    };
    let meshes = json.get("meshes").and_then(Value::as_array);
    let primitives = meshes
        .into_iter()
        .flatten()
        .filter_map(|m| m.get("primitives")?.as_array())
        .flatten();
    for p in primitives {
        if any(p.get("attributes"), true) {
            return true;
        }
        let targets = p.get("targets").and_then(Value::as_array);
        if targets.into_iter().flatten().any(|t| any(Some(t), false)) {
            return true;
        }
    }
    let nodes = json.get("nodes").and_then(Value::as_array);
    nodes.into_iter().flatten().any(|n| {
        any(
            n.pointer("/extensions/EXT_mesh_gpu_instancing/attributes"),
            false,
        )
    })
}
