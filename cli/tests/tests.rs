//! The CLI's integration tests, one binary with a module per file: the `isovol` binary run as a
//! process. `cargo test -p isovol-cli --test tests lattice_json::` runs one file's.

// The library's test helpers that these tests use too; included by path, as they live in the
// library's crate.
#[path = "../../tests/common/shared.rs"]
mod common;
#[path = "../../tests/common/quadrature.rs"]
mod quadrature;

mod bake;
mod cli;
mod lattice_json;
mod nasty_meshes;
mod surface;
