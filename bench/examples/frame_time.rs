//! Times one full xyz frame on an icosphere of about `N` vertices (argument, default 436812):
//! a quick profiling harness (`cargo run --release -p isovol-bench --example frame_time -- N`);
//! `isovol bench` is the real benchmark.

use isovol::Axis;
use isovol::DVec3;
use isovol::corrector::{Correction, Deformer};
use isovol::ffd::{Lattice, LatticeOptions, presets};
use isovol::mesh::primitives::{icosphere, icosphere_frequency_for};

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(436_812);
    let mesh = icosphere(icosphere_frequency_for(n), 1.0, DVec3::ZERO);
    let (lo, hi) = mesh.bounds().unwrap();
    let mut lattice = Lattice::fit(lo, hi, &LatticeOptions::default()).unwrap();
    presets::squash(&mut lattice, Axis::W, 0.7);
    presets::twist(&mut lattice, Axis::W, 60.0);
    let mut d = Deformer::new(&mesh, &lattice).unwrap();
    for _ in 0..5 {
        let s = d.solve(&lattice, &Correction::default()).unwrap();
        let t = &s.report.times;
        let sum =
            |f: &dyn Fn(&isovol::corrector::PassTimes) -> f64| t.passes.iter().map(f).sum::<f64>();
        println!(
            "{} verts: ffd {:.2} grad {:.2} alpha {:.2} solve {:.2} update {:.2} measure {:.2} output {:.2} total {:.2} ms, err {:.1e}",
            mesh.vertex_count(),
            t.ffd_ms,
            sum(&|p| p.gradient_ms),
            sum(&|p| p.alpha_ms),
            sum(&|p| p.solve_ms),
            sum(&|p| p.update_ms),
            t.measure_ms,
            t.output_ms,
            t.total_ms,
            s.report.relative_error
        );
    }
}
