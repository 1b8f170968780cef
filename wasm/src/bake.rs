//! `WasmBake`: a bake in progress ([`isovol::take::bake::Baking`]), one sample per `step()`, so
//! that the package can yield to the browser between samples and report progress.

use std::rc::Rc;

use isovol::Error;
use isovol::mesh::io::{Asset, MeshFormat};
use isovol::take::bake::Baking;
use js_sys::{Array, Float32Array, Float64Array, Uint8Array};
use wasm_bindgen::prelude::*;

use crate::errors::{arg, to_js};
use crate::wire;

/// A bake begun by `WasmDeformer.beginBake`; it holds its own copy of the take, lattice and
/// correction, and shares the deformer's asset.
#[wasm_bindgen]
pub struct WasmBake {
    baking: Option<Baking<Rc<Asset>>>,
}

impl WasmBake {
    pub(crate) fn new(baking: Baking<Rc<Asset>>) -> WasmBake {
        WasmBake {
            baking: Some(baking),
        }
    }

    fn take(&mut self) -> Result<Baking<Rc<Asset>>, JsValue> {
        self.baking.take().ok_or_else(finished)
    }
}

fn finished() -> JsValue {
    to_js(arg(
        "bake",
        "already finished (finish() and frames() end a bake)",
    ))
}

#[wasm_bindgen]
impl WasmBake {
    /// Solves the next sample; `false` once every sample is solved. Errors name the key.
    pub fn step(&mut self) -> Result<bool, JsValue> {
        let baking = self.baking.as_mut().ok_or_else(finished)?;
        baking.step().map_err(|e| {
            self.baking = None;
            to_js(e)
        })
    }

    /// `[solved, planned]` samples (the plan grows while intervals are refined).
    pub fn progress(&self) -> Result<Vec<u32>, JsValue> {
        let (solved, planned) = self.baking.as_ref().ok_or_else(finished)?.progress();
        Ok(vec![solved as u32, planned as u32])
    }

    /// Ends the bake and writes the file (`glb` or `gltf`): `[bytes, report as camelCase JSON]`.
    pub fn finish(&mut self, format: &str) -> Result<Array, JsValue> {
        let f = MeshFormat::from_extension(format)
            .filter(|f| matches!(f, MeshFormat::Glb | MeshFormat::Gltf))
            .ok_or_else(|| {
                to_js(Error::UnsupportedFormat(format!(
                    "`{format}`: a take is baked to glb or gltf"
                )))
            })?;
        let baked = self.take()?.finish(f).map_err(to_js)?;
        let out = Array::new();
        out.push(&Uint8Array::from(&baked.bytes[..]));
        out.push(&JsValue::from_str(&wire::json(&baked.report)?));
        Ok(out)
    }

    /// Ends the bake without a file: `[positions, times, names, report JSON]`, `positions` every
    /// sample's `x, y, z` per deformer vertex (`f32`, sample after sample).
    pub fn frames(&mut self) -> Result<Array, JsValue> {
        let baked = self.take()?.into_frames().map_err(to_js)?;
        let n: usize = baked.frames.iter().map(Vec::len).sum();
        let mut flat = Vec::with_capacity(n * 3);
        for f in &baked.frames {
            flat.extend(f.iter().flat_map(|p| p.as_vec3().to_array()));
        }
        let out = Array::new();
        out.push(&Float32Array::from(&flat[..]));
        out.push(&Float64Array::from(&baked.times[..]));
        out.push(&baked.names.iter().map(JsValue::from).collect::<Array>());
        out.push(&JsValue::from_str(&wire::json(&baked.report)?));
        Ok(out)
    }
}
