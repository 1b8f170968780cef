//! Free-form deformation: the lattice, its box, per-vertex embedding, presets and the
//! `.lattice.json` file format.

mod embedding;
mod folds;
mod frame;
pub mod json;
pub(crate) mod lattice;
pub mod presets;

pub use embedding::Embedding;
pub use folds::{CellFolds, classify_cubic_cell};
pub use frame::Frame;
pub use lattice::{Lattice, LatticeOptions};
