//! The camelCase JSON shapes that cross to JS and are not the session's own serde types.

use isovol::Error;
use isovol::mesh::Validation;
use serde::Serialize;
use wasm_bindgen::JsValue;

use crate::errors::to_js;

/// [`Validation`] in the JS package's spelling.
#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
pub struct ValidationJson {
    vertices: usize,
    faces: usize,
    edges: usize,
    boundary_edges: usize,
    non_manifold_edges: usize,
    inconsistent_edges: usize,
    degenerate_faces: usize,
    non_finite_vertices: usize,
    unreferenced_vertices: usize,
    shells: usize,
    signed_volume: Option<f64>,
    closed: bool,
}

impl From<&Validation> for ValidationJson {
    fn from(v: &Validation) -> Self {
        ValidationJson {
            vertices: v.vertices,
            faces: v.faces,
            edges: v.edges,
            boundary_edges: v.boundary_edges,
            non_manifold_edges: v.non_manifold_edges,
            inconsistent_edges: v.inconsistent_edges,
            degenerate_faces: v.degenerate_faces,
            non_finite_vertices: v.non_finite_vertices,
            unreferenced_vertices: v.unreferenced_vertices,
            shells: v.shells,
            signed_volume: v.signed_volume,
            closed: v.closed,
        }
    }
}

/// `value` as JSON text.
pub fn json(value: &impl Serialize) -> Result<String, JsValue> {
    serde_json::to_string(value).map_err(|e| to_js(Error::Internal(format!("JSON report: {e}"))))
}
