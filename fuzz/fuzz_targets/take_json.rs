//! `isovol::take::json::from_json`: no panic; an accepted take round-trips bit-exactly; a small
//! one bakes a GLB that reads back.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| isovol_fuzz::take_json(data));
