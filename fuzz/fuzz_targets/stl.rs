//! `read_mesh_bytes(bytes, MeshFormat::Stl)`: no panic, a returned mesh passes every check,
//! and it survives a write → read round trip in the same format.
#![no_main]

use isovol::mesh::io::MeshFormat;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| isovol_fuzz::read_and_check(data, MeshFormat::Stl));
