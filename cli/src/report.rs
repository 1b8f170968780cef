//! Human-readable report of a solve.

use isovol::corrector::Report;

pub fn print_text(r: &Report, vertices: usize, faces: usize) {
    println!(
        "mesh        {vertices} vertices, {faces} faces ({} inside the lattice)",
        r.inside_vertices
    );
    println!("volume      rest       {}", r.rest_volume);
    println!("            reference  {}", r.reference_volume);
    if r.reference_volume != 0.0 {
        println!(
            "            plain FFD  {}  ({:+.3}%)",
            r.plain_volume,
            100.0 * (r.plain_volume / r.reference_volume - 1.0)
        );
    } else {
        // A point cloud or an open mesh with preservation off: nothing to compare against.
        println!("            plain FFD  {}", r.plain_volume);
    }
    println!("            corrected  {}", r.corrected_volume);
    println!("            relative error {:.3e}", r.relative_error);
    if r.constraint_residual > 0.0
        || r.passes
            .iter()
            .any(|p| p.multipliers.len() > usize::from(p.volume))
    {
        println!("drags       max residual {:.3e}", r.constraint_residual);
    }
    println!("time        ffd {:.3} ms", r.times.ffd_ms);
    for (p, t) in r.passes.iter().zip(&r.times.passes) {
        println!(
            "            pass {} ({}): gradient {:.3} ms, alpha {:.3} ms, solve {:.3} ms, update {:.3} ms; |delta| {:.3e}",
            p.axis,
            if p.volume { "volume" } else { "drags" },
            t.gradient_ms,
            t.alpha_ms,
            t.solve_ms,
            t.update_ms,
            p.offset_norm
        );
    }
    println!(
        "            measure {:.3} ms, output {:.3} ms, total {:.3} ms",
        r.times.measure_ms, r.times.output_ms, r.times.total_ms
    );
}
