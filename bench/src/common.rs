//! What the benches share with the CLI's other subcommands: the embedded mesh, the bench lattice,
//! the machine's name, medians, thread pools.

use isovol::ffd::{Lattice, LatticeOptions, presets};
use isovol::mesh::TriMesh;
use isovol::{Axis, Error, Result};

/// The Stanford bunny (1,839 vertices, closed): the demo's mesh and the benches' fallback.
pub const BUNNY_OFF: &[u8] = include_bytes!("../../assets/bunny.off");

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

/// The machine a benchmark ran on, for its table's header: CPU model and logical cores.
pub fn machine() -> String {
    let model = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, m)| m.trim().to_string())
        })
        .unwrap_or_else(|| std::env::consts::ARCH.to_string());
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    format!("{model}, {cores} logical cores")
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

/// A thread pool of `n` threads for the CPU corrector (`--threads`); results are bit-identical
/// for every `n`.
pub fn thread_pool(n: usize) -> isovol::Result<rayon::ThreadPool> {
    if n == 0 {
        return Err(isovol::Error::InvalidArgument {
            name: "--threads".into(),
            message: "must be at least 1".into(),
        });
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .map_err(|e| isovol::Error::InvalidArgument {
            name: "--threads".into(),
            message: format!("cannot start {n} threads: {e}"),
        })
}

/// This machine's logical cores.
pub fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}
