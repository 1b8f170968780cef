//! `MeshFormat::detect` (with and without a file-name hint): no panic; what it detects is read
//! and checked as that format.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| isovol_fuzz::detect_and_read(data));
