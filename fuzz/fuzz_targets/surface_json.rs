//! `isovol::surface::json::from_json`: no panic; an accepted surface round-trips bit-exactly
//! and tessellates.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| isovol_fuzz::surface_json(data));
