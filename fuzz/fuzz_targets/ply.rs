//! `read_mesh_bytes(bytes, MeshFormat::Ply)`: no panic, a returned mesh passes every check,
//! and it survives a write → read round trip in the same format; read as an asset, moved and
//! written back in its own layout, it reads back with the same vertices and faces.
#![no_main]

use isovol::mesh::io::MeshFormat;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    isovol_fuzz::read_and_check(data, MeshFormat::Ply);
    isovol_fuzz::ply_asset_round_trip(data);
});
