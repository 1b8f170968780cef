//! `read_asset_bytes` → move → `Asset::write_bytes(Glb)` → `read_asset_bytes`: no panic, and
//! the written document reads back with the same vertices and triangles.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| isovol_fuzz::scene_round_trip(data));
