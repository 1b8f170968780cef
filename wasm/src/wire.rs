//! What crosses to JS and is not the session's own serde types: camelCase JSON shapes, and
//! points as flat typed arrays.

use glam::DVec3;
use isovol::Error;
use js_sys::{Float32Array, Float64Array};
use serde::Serialize;
use wasm_bindgen::JsValue;

use crate::errors::to_js;

/// `value` as JSON text.
pub fn json(value: &impl Serialize) -> Result<String, JsValue> {
    serde_json::to_string(value).map_err(|e| to_js(Error::Internal(format!("JSON report: {e}"))))
}

/// Points as a flat `x, y, z` `Float32Array` (positions and normals for drawing).
pub fn f32_triples(v: &[DVec3]) -> Float32Array {
    let flat: Vec<f32> = v
        .iter()
        .flat_map(|p| [p.x as f32, p.y as f32, p.z as f32])
        .collect();
    Float32Array::from(&flat[..])
}

/// Points as a flat `x, y, z` `Float64Array` (full precision).
pub fn f64_triples(v: &[DVec3]) -> Float64Array {
    let flat: Vec<f64> = v.iter().flat_map(|p| p.to_array()).collect();
    Float64Array::from(&flat[..])
}
