//! `isovol::ffd::json::from_json`: no panic; an accepted lattice round-trips bit-exactly.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| isovol_fuzz::lattice_json(data));
