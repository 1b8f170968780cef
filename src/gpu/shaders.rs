//! The WGSL sources: a prelude of constants generated from [`super::layout`] (so each is
//! defined once, in Rust), the shared declarations (`src/gpu/shaders/common.wgsl`, and
//! `src/gpu/shaders/state.wgsl` where the kernel reads the frame state), then the kernel's own file.

use super::kernels::{KERNELS, Kernel};
use super::layout::{CHUNK, MAX_DRAGS, MAX_ORDER};

const COMMON: &str = include_str!("shaders/common.wgsl");
const STATE: &str = include_str!("shaders/state.wgsl");

/// The constants every kernel shares with the Rust side.
pub fn prelude() -> String {
    format!(
        "// Generated from src/gpu/layout.rs.\n\
         const MAX_DRAGS: u32 = {MAX_DRAGS}u;\n\
         const MAX_ROWS: u32 = {rows}u;       // the volume row and the drag rows\n\
         const WG: u32 = {CHUNK}u;            // workgroup size; vertices per chunk\n\
         const MAX_STRIDE: u32 = {stride}u;   // weights per vertex: ou + ov + ow <= 3 * MAX_ORDER\n\n",
        rows = MAX_DRAGS + 1,
        stride = 3 * MAX_ORDER,
    )
}

/// The full source of `kernel`.
pub fn source(kernel: &Kernel) -> String {
    let mut s = prelude();
    s.push_str(COMMON);
    if kernel.state {
        s.push_str(STATE);
    }
    s.push_str(kernel.body);
    s
}

/// `(name, full source)` of every kernel, in pipeline order.
pub fn sources() -> Vec<(&'static str, String)> {
    KERNELS.iter().map(|k| (k.name, source(k))).collect()
}
