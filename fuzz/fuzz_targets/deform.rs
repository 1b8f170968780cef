//! The whole deform path on a parsed mesh (or a built-in one) with random lattices, moves,
//! presets, axes, drags and weights: no panic; `Ok` means finite positions and, with volume
//! axes, a relative volume error of at most 1e-6 (anything else must be a typed `Err`).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    isovol_fuzz::deform(data);
});
