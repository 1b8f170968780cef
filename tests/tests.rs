//! The library's integration tests, one binary with a module per file (linked once, run in
//! one process): `cargo test --test tests` runs them all, `cargo test --test tests volume::`
//! one file's. `tests/memory.rs` (a counting global allocator, for its binary only) and
//! `tests/gpu_browser.rs` (wasm32, in a browser) are binaries of their own.

mod common;

mod folds;
mod fuzz_regressions;
mod gpu;
mod lattice_json;
mod limits;
mod mesh_io;
mod nasty_meshes;
mod properties;
mod real_meshes;
mod real_volume;
mod session;
mod surface;
mod surface_pins;
mod surface_session;
mod threads;
mod volume;
