//! wasm-bindgen bindings of `isovol` for the npm package, marshalling only. Flat typed arrays
//! cross the boundary, options and reports cross as camelCase JSON of the library's serde
//! types, errors become JS `Error`s with the error's stable `code`. The editing rules live in
//! the library ([`isovol::session::Session`], [`isovol::surface::SurfaceSession`]) and are
//! tested natively.
//!
//! One crate, two modules: feature `deformer` (default) builds the mesh deformer
//! ([`WasmDeformer`], WebGPU and the CPU corrector; `threads` adds the Web Worker pool),
//! feature `surface` the B-spline surface editor (`WasmSurface`), which the package loads only
//! when surfaces are used, so a deformer user never downloads it.

#[cfg(feature = "deformer")]
mod bake;
#[cfg(feature = "deformer")]
mod deformer;
mod errors;
#[cfg(feature = "surface")]
mod surface;
mod wire;

use wasm_bindgen::prelude::*;

#[cfg(feature = "deformer")]
pub use deformer::{WasmDeformer, webgpu_exposed, weld_positions};
#[cfg(feature = "threads")]
use errors::{arg, to_js};
pub use errors::{error_codes, install_panic_hook, last_panic};
/// Threaded build only: starts `workers` Web Workers sharing this module's memory
/// (wasm-bindgen-rayon's pool) and hands the CPU corrector's chunks to them and to the calling
/// thread. Call once, right after instantiation.
#[cfg(feature = "threads")]
#[wasm_bindgen(js_name = startThreads)]
pub async fn start_threads(workers: u32) -> Result<(), JsValue> {
    if workers == 0 {
        return Err(to_js(arg("threads", "needs at least one worker")));
    }
    wasm_bindgen_futures::JsFuture::from(wasm_bindgen_rayon::init_thread_pool(workers as usize))
        .await?;
    isovol::set_wasm_workers(workers as usize);
    Ok(())
}

/// Threads the CPU corrector runs on: the workers plus the calling thread in the threaded
/// build once [`start_threads`] has resolved, otherwise 1.
#[wasm_bindgen(js_name = cpuThreads)]
pub fn cpu_threads() -> u32 {
    isovol::threads() as u32
}
