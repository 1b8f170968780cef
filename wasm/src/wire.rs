//! The camelCase JSON shapes that cross to JS and are not the session's own serde types.

use isovol::Error;
use serde::Serialize;
use wasm_bindgen::JsValue;

use crate::errors::to_js;

/// `value` as JSON text.
pub fn json(value: &impl Serialize) -> Result<String, JsValue> {
    serde_json::to_string(value).map_err(|e| to_js(Error::Internal(format!("JSON report: {e}"))))
}
