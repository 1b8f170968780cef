//! `isovol bench --backend gpu`: the wgpu pipeline's wall time per frame and per-kernel GPU
//! times (timestamp queries, where the adapter has them), with the CPU corrector measured in
//! the same run as the baseline. Runs unchanged on any adapter wgpu finds (lavapipe here, a
//! real GPU when one is lent).

use std::time::Instant;

use isovol::corrector::{Correction, Deformer, StageTimes};
use isovol::gpu::{GpuContext, GpuDeformer};
use isovol::mesh::TriMesh;
use isovol::{Error, Result};
use serde::Serialize;

use crate::common::{bench_lattice, median};

#[derive(Serialize)]
struct GpuRow {
    name: String,
    vertices: usize,
    faces: usize,
    setup_ms: f64,
    /// Submit + wait for the frame (no position read-back), median.
    frame_ms: f64,
    /// GPU time per stage (timestamp queries), summed over the frame's kernels, from one frame.
    stages: Option<StageTimes>,
    /// The CPU corrector on the same input, same run.
    cpu_frame_ms: f64,
    /// GPU frame time / CPU frame time.
    ratio: f64,
    /// Of the read-back positions, measured in f64.
    relative_error: f64,
    max_position_difference_over_diagonal: f64,
}

/// Runs every case on `ctx`'s device; `json` also writes the rows there.
pub fn run(
    ctx: &GpuContext,
    cases: Vec<(String, TriMesh)>,
    dims: usize,
    frames: usize,
    json: Option<&std::path::Path>,
) -> Result<()> {
    let a = &ctx.adapter;
    println!(
        "isovol bench --backend gpu: {} ({:?}, {:?}) on {}; lattice {d}x{d}x{d} uniform cubic, squash 0.7 + twist 60 deg, full xyz correction, median of {f} frames",
        a.name,
        a.backend,
        a.device_type,
        crate::common::machine(),
        d = dims,
        f = frames,
    );
    let mut rows = Vec::new();
    let mut header_done = false;
    for (name, mesh) in cases {
        let lattice = bench_lattice(&mesh, dims)?;
        let correction = Correction::default();
        let t = Instant::now();
        let mut gpu = GpuDeformer::new(&ctx.device, &ctx.queue, &mesh, &lattice)?;
        let first = pollster::block_on(gpu.solve(&lattice, &correction))?;
        let setup_ms = t.elapsed().as_secs_f64() * 1e3;
        let mut times = Vec::new();
        for _ in 0..frames.max(1) {
            let t = Instant::now();
            gpu.submit(&lattice, &correction)?;
            pollster::block_on(gpu.read_volume())?;
            times.push(t.elapsed().as_secs_f64() * 1e3);
        }
        let mut cpu = Deformer::new(&mesh, &lattice)?;
        let mut cpu_times = Vec::new();
        let mut cpu_positions = Vec::new();
        for _ in 0..frames.clamp(1, 5) {
            let s = cpu.solve(&lattice, &correction)?;
            let t = &s.report.times;
            cpu_times.push(
                t.ffd_ms
                    + t.passes
                        .iter()
                        .map(|p| p.gradient_ms + p.alpha_ms + p.solve_ms + p.update_ms)
                        .sum::<f64>(),
            );
            cpu_positions = s.positions;
        }
        let (lo, hi) = mesh
            .bounds()
            .ok_or_else(|| Error::InvalidMesh("empty mesh".into()))?;
        let diag = lo.distance(hi);
        let diff = cpu_positions
            .iter()
            .zip(&first.positions)
            .map(|(p, q)| p.distance(*q))
            .fold(0.0, f64::max);
        let frame_ms = median(times);
        let cpu_frame_ms = median(cpu_times);
        let row = GpuRow {
            name,
            vertices: mesh.vertex_count(),
            faces: mesh.face_count(),
            setup_ms,
            frame_ms,
            stages: first.report.stages,
            cpu_frame_ms,
            ratio: frame_ms / cpu_frame_ms,
            relative_error: first.report.relative_error,
            max_position_difference_over_diagonal: diff / diag,
        };
        if !header_done {
            let stages: Vec<&str> = match row.stages {
                Some(_) => StageTimes::NAMES.to_vec(),
                None => Vec::new(),
            };
            println!(
                "\n| mesh | vertices | setup ms | **GPU frame ms** | {} | CPU frame ms | GPU / CPU | rel. error (f64) | max \\|gpu − cpu\\| / diag |",
                if stages.is_empty() {
                    "GPU stages (no timestamp queries)".to_string()
                } else {
                    stages
                        .iter()
                        .map(|s| format!("{s} ms"))
                        .collect::<Vec<_>>()
                        .join(" | ")
                }
            );
            let n = 8 + stages.len().max(1);
            println!("|---|{}", "---:|".repeat(n - 1));
            header_done = true;
        }
        let stages = match &row.stages {
            None => "–".to_string(),
            Some(stages) => stages
                .named()
                .iter()
                .map(|(_, ms)| format!("{ms:.3}"))
                .collect::<Vec<_>>()
                .join(" | "),
        };
        println!(
            "| {} | {} | {:.1} | **{:.2}** | {} | {:.2} | {:.2}× | {:.1e} | {:.1e} |",
            row.name,
            row.vertices,
            row.setup_ms,
            row.frame_ms,
            stages,
            row.cpu_frame_ms,
            row.ratio,
            row.relative_error,
            row.max_position_difference_over_diagonal
        );
        rows.push(row);
    }
    if let Some(path) = json {
        let v = serde_json::json!({
            "adapter": {"name": a.name, "backend": format!("{:?}", a.backend), "type": format!("{:?}", a.device_type)},
            "rows": rows,
        });
        std::fs::write(path, serde_json::to_string_pretty(&v).unwrap_or_default()).map_err(
            |source| Error::Io {
                path: path.display().to_string(),
                source,
            },
        )?;
        println!("\nwrote {}", path.display());
    }
    Ok(())
}
