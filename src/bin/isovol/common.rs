//! What several subcommands share: the report format flag, the embedded mesh, the bench lattice,
//! medians.

use clap::ValueEnum;
use isovol::ffd::{Lattice, LatticeOptions, presets};
use isovol::mesh::TriMesh;
use isovol::{Axis, Error, Result};

/// `--report`: a human-readable report or one JSON document.
#[derive(Clone, Copy, ValueEnum, PartialEq)]
pub enum ReportArg {
    Text,
    Json,
}

/// The Stanford bunny (1,839 vertices, closed): the demo's mesh and the benches' fallback.
pub const BUNNY_OFF: &[u8] = include_bytes!("../../../assets/bunny.off");

/// The benches' user lattice: `dims`³ uniform cubic around the mesh, squash 0.7 + twist 60° about
/// z.
pub fn bench_lattice(mesh: &TriMesh, dims: usize) -> Result<Lattice> {
    let (lo, hi) = mesh
        .bounds()
        .ok_or_else(|| Error::InvalidMesh("empty mesh".into()))?;
    let mut options = LatticeOptions::default();
    options.dims = [dims; 3];
    let mut l = Lattice::fit(lo, hi, &options)?;
    presets::squash(&mut l, Axis::W, 0.7);
    presets::twist(&mut l, Axis::W, 60.0);
    Ok(l)
}

/// The median (mean of the middle two for an even count; NaN for none).
pub fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    match v.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => v[n / 2],
        n => 0.5 * (v[n / 2 - 1] + v[n / 2]),
    }
}
