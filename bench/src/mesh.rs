//! `isovol bench`: per-stage timings of the corrector on icospheres and real meshes, with the
//! paper's own scheme (N×F CSR matrix, SpMV per axis) measured in the same run as the baseline.

use std::path::PathBuf;

use clap::Args;
use isovol::corrector::{Correction, Deformer, Report};
use isovol::ffd::Lattice;
use isovol::mesh::TriMesh;
use isovol::mesh::io::{MeshFormat, read_mesh, read_mesh_bytes};
use isovol::mesh::primitives::{icosphere, icosphere_frequency_for, subdivide_midpoint};
use isovol::{Axis, DVec3, Error, Result};
use serde::Serialize;

use crate::common::{BUNNY_OFF, bench_lattice, median};

/// `isovol bench`.
#[derive(Args)]
pub struct BenchArgs {
    /// Icosphere sizes (approximate vertex counts), comma-separated.
    #[arg(long, default_value = "2562,10242,40962,163842,436812,998562")]
    pub vertices: String,
    /// Real meshes to add (default: data/meshes/armadillo.off if present, else the bunny).
    #[arg(long)]
    pub mesh: Vec<PathBuf>,
    /// Control points per axis.
    #[arg(long, default_value_t = 10)]
    pub dims: usize,
    /// Timed frames per case (the median is reported).
    #[arg(long, default_value_t = 7)]
    pub frames: usize,
    /// Also bench each real mesh after this many midpoint (1-to-4) subdivisions (same surface,
    /// ~4× the vertices each time; 2 turns the 26K armadillo into ~416K).
    #[arg(long, default_value_t = 2)]
    pub subdivide: u32,
    /// Skip the paper's scheme (baseline).
    #[arg(long)]
    pub no_baseline: bool,
    /// Write all results as JSON to this file.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Which corrector to time: the CPU one (with the paper's scheme as baseline) or the GPU
    /// pipeline (with the CPU one as baseline, in the same run).
    #[arg(long, value_enum, default_value = "cpu")]
    pub backend: crate::Backend,
    /// Thread counts of the CPU thread-scaling table, comma-separated (default: 1 and every
    /// core); 1 thread is always measured as the baseline. The main table runs on 1 thread.
    #[arg(long)]
    pub threads: Option<String>,
}

/// Medians of one case.
#[derive(Serialize)]
struct Row {
    name: String,
    vertices: usize,
    faces: usize,
    setup_ms: f64,
    bytes_per_vertex: usize,
    ffd_ms: f64,
    gradient_ms: f64,
    alpha_ms: f64,
    solve_ms: f64,
    update_ms: f64,
    measure_ms: f64,
    /// Plain FFD + xyz correction (no final measurement or output conversion).
    frame_ms: f64,
    total_ms: f64,
    relative_error: f64,
    plain_change: f64,
    baseline: Option<BaselineRow>,
    /// The last frame's output, the thread table's reference.
    #[serde(skip)]
    positions: Vec<DVec3>,
}

#[derive(Serialize)]
struct BaselineRow {
    setup_ms: f64,
    nnz: usize,
    frame_ms: f64,
    speedup: f64,
    max_position_difference: f64,
}

fn now() -> std::time::Instant {
    std::time::Instant::now()
}

/// A stage's time summed over the passes.
fn sum_stage(r: &Report, f: impl Fn(&isovol::corrector::PassTimes) -> f64) -> f64 {
    r.times.passes.iter().map(f).sum()
}

fn bench_case(name: String, mesh: &TriMesh, args: &BenchArgs) -> Result<Row> {
    let lattice = bench_lattice(mesh, args.dims)?;
    let t = now();
    let mut deformer = Deformer::new(mesh, &lattice)?;
    let setup_ms = t.elapsed().as_secs_f64() * 1e3;
    let correction = Correction::default();
    let mut reports = Vec::new();
    let mut last = None;
    for _ in 0..args.frames.max(1) + 1 {
        let s = deformer.solve(&lattice, &correction)?;
        reports.push(s.report.clone());
        last = Some(s);
    }
    reports.remove(0); // warm-up
    let last = last.ok_or_else(|| Error::Internal("no frame ran".into()))?;
    let m = |f: &dyn Fn(&Report) -> f64| median(reports.iter().map(f).collect());
    let ffd_ms = m(&|r| r.times.ffd_ms);
    let gradient_ms = m(&|r| sum_stage(r, |p| p.gradient_ms));
    let alpha_ms = m(&|r| sum_stage(r, |p| p.alpha_ms));
    let solve_ms = m(&|r| sum_stage(r, |p| p.solve_ms));
    let update_ms = m(&|r| sum_stage(r, |p| p.update_ms));
    let frame_ms = m(&|r| {
        r.times.ffd_ms
            + r.times
                .passes
                .iter()
                .map(|p| p.gradient_ms + p.alpha_ms + p.solve_ms + p.update_ms)
                .sum::<f64>()
    });
    let baseline = if args.no_baseline {
        None
    } else {
        Some(baseline_case(
            mesh,
            &lattice,
            &last.positions,
            frame_ms,
            args.frames,
        )?)
    };
    Ok(Row {
        name,
        vertices: mesh.vertex_count(),
        faces: mesh.face_count(),
        setup_ms,
        bytes_per_vertex: deformer.embedding().bytes_per_point(),
        ffd_ms,
        gradient_ms,
        alpha_ms,
        solve_ms,
        update_ms,
        measure_ms: m(&|r| r.times.measure_ms),
        frame_ms,
        total_ms: m(&|r| r.times.total_ms),
        relative_error: last.report.relative_error,
        plain_change: last.report.plain_volume / last.report.reference_volume - 1.0,
        baseline,
        positions: last.positions,
    })
}

fn baseline_case(
    mesh: &TriMesh,
    lattice: &Lattice,
    fast_positions: &[DVec3],
    fast_frame_ms: f64,
    frames: usize,
) -> Result<BaselineRow> {
    use crate::baseline::PaperBaseline;
    let t = now();
    let mut b = PaperBaseline::new(mesh, lattice)?;
    let setup_ms = t.elapsed().as_secs_f64() * 1e3;
    let mut times = Vec::new();
    let mut positions = Vec::new();
    for _ in 0..frames.clamp(1, 3) + 1 {
        let t = now();
        let r = b.solve(lattice, &Axis::ALL)?;
        times.push(t.elapsed().as_secs_f64() * 1e3);
        positions = r.positions;
    }
    times.remove(0);
    let frame_ms = median(times);
    let max_position_difference = positions
        .iter()
        .zip(fast_positions)
        .map(|(p, q)| p.distance(*q))
        .fold(0.0, f64::max);
    Ok(BaselineRow {
        setup_ms,
        nnz: b.nnz(),
        frame_ms,
        speedup: frame_ms / fast_frame_ms,
        max_position_difference,
    })
}

/// The meshes a bench run covers: icospheres of the requested sizes, then real meshes (and
/// their subdivisions).
pub fn cases(args: &BenchArgs) -> Result<Vec<(String, TriMesh)>> {
    let mut cases: Vec<(String, TriMesh)> = Vec::new();
    for part in args
        .vertices
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
    {
        let n: usize = part.parse().map_err(|_| Error::InvalidArgument {
            name: "--vertices".into(),
            message: format!("`{part}` is not a vertex count"),
        })?;
        let f = icosphere_frequency_for(n);
        cases.push((format!("icosphere f{f}"), icosphere(f, 1.0, DVec3::ZERO)));
    }
    let mut meshes = args.mesh.clone();
    let default_real = PathBuf::from("data/meshes/armadillo.off");
    if meshes.is_empty() && default_real.exists() {
        meshes.push(default_real);
    }
    if meshes.is_empty() {
        cases.push((
            "bunny (embedded)".into(),
            read_mesh_bytes(BUNNY_OFF, MeshFormat::Off)?,
        ));
    }
    for path in &meshes {
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let mesh = read_mesh(path)?;
        if args.subdivide > 0 {
            let mut fine = subdivide_midpoint(&mesh);
            for _ in 1..args.subdivide {
                fine = subdivide_midpoint(&fine);
            }
            cases.push((name.clone(), mesh));
            cases.push((format!("{name} subdivided ×{}", args.subdivide), fine));
        } else {
            cases.push((name, mesh));
        }
    }

    Ok(cases)
}

/// The CPU corrector's tables (`--backend cpu`); the GPU pipeline's are [`crate::gpu::run`].
pub fn run(args: BenchArgs) -> Result<()> {
    let cases = cases(&args)?;
    println!(
        "isovol bench on {2}: lattice {0}x{0}x{0} uniform cubic B-spline, squash 0.7 + twist 60 deg, full xyz correction, median of {1} frames, 1 thread\n",
        args.dims,
        args.frames,
        crate::common::machine()
    );
    println!(
        "| mesh | vertices | faces | setup ms | ffd | gradient ×3 | alpha ×3 | solve ×3 | update ×3 | **frame ms** | rel. error | paper CSR frame ms | nnz(B) | speedup |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    let threads = thread_counts(args.threads.as_deref())?;
    let single = crate::common::thread_pool(1)?;
    let mut rows = Vec::new();
    let mut scaling = Vec::new();
    for (name, mesh) in &cases {
        let row = single.install(|| bench_case(name.clone(), mesh, &args))?;
        if threads.len() > 1 {
            let one = ThreadRow {
                threads: 1,
                frame_ms: row.total_ms,
                same_bits: true,
            };
            let more = thread_rows(mesh, &args, &threads[1..], &row.positions)?;
            scaling.push((name.clone(), std::iter::once(one).chain(more).collect()));
        }
        let (b_ms, nnz, speedup) = match &row.baseline {
            Some(b) => (
                format!("{:.1}", b.frame_ms),
                b.nnz.to_string(),
                format!("{:.1}×", b.speedup),
            ),
            None => ("–".into(), "–".into(), "–".into()),
        };
        println!(
            "| {} | {} | {} | {:.1} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | **{:.2}** | {:.1e} | {} | {} | {} |",
            row.name,
            row.vertices,
            row.faces,
            row.setup_ms,
            row.ffd_ms,
            row.gradient_ms,
            row.alpha_ms,
            row.solve_ms,
            row.update_ms,
            row.frame_ms,
            row.relative_error,
            b_ms,
            nnz,
            speedup
        );
        rows.push(row);
    }
    if !scaling.is_empty() {
        print_thread_table(&scaling, args.frames);
        if scaling.iter().flat_map(|(_, r)| r).any(|r| !r.same_bits) {
            return Err(Error::Internal(
                "thread counts gave different output positions".into(),
            ));
        }
    }
    if let Some(path) = &args.json {
        let text = serde_json::to_string_pretty(&rows).unwrap_or_default();
        std::fs::write(path, text).map_err(|source| Error::Io {
            path: path.display().to_string(),
            source,
        })?;
        println!("\nwrote {}", path.display());
    }
    Ok(())
}

/// The thread counts to measure: `--threads` (comma-separated), or 1 and every core; always
/// starting with 1, the baseline.
fn thread_counts(arg: Option<&str>) -> Result<Vec<usize>> {
    let mut counts = vec![1];
    match arg {
        Some(text) => {
            for part in text.split(',').map(str::trim).filter(|s| !s.is_empty()) {
                let n: usize = part.parse().map_err(|_| Error::InvalidArgument {
                    name: "--threads".into(),
                    message: format!("`{part}` is not a thread count"),
                })?;
                if n == 0 {
                    return Err(Error::InvalidArgument {
                        name: "--threads".into(),
                        message: "must be at least 1".into(),
                    });
                }
                counts.push(n);
            }
        }
        None => counts.push(crate::common::cores()),
    }
    counts.sort_unstable();
    counts.dedup();
    Ok(counts)
}

/// One row of the thread-scaling table.
struct ThreadRow {
    threads: usize,
    frame_ms: f64,
    same_bits: bool,
}

/// The whole exact frame (`solve`: plain FFD, xyz correction, measurement, output; its own
/// clock, as the main table's total) on each thread count, medians; the positions are compared
/// byte for byte with `reference`, 1 thread's.
fn thread_rows(
    mesh: &TriMesh,
    args: &BenchArgs,
    threads: &[usize],
    reference: &[DVec3],
) -> Result<Vec<ThreadRow>> {
    let lattice = bench_lattice(mesh, args.dims)?;
    let mut deformer = Deformer::new(mesh, &lattice)?;
    let correction = Correction::default();
    let bits = |p: &[DVec3]| -> Vec<u64> {
        p.iter()
            .flat_map(|v| v.to_array().map(f64::to_bits))
            .collect()
    };
    let reference = bits(reference);
    let mut rows = Vec::new();
    for &n in threads {
        let pool = crate::common::thread_pool(n)?;
        let (times, positions) = pool.install(|| -> Result<_> {
            let mut times = Vec::new();
            let mut positions = Vec::new();
            for _ in 0..args.frames.max(1) + 1 {
                let s = deformer.solve(&lattice, &correction)?;
                times.push(s.report.times.total_ms);
                positions = s.positions;
            }
            times.remove(0); // warm-up
            Ok((times, positions))
        })?;
        let same_bits = bits(&positions) == reference;
        rows.push(ThreadRow {
            threads: n,
            frame_ms: median(times),
            same_bits,
        });
    }
    Ok(rows)
}

fn print_thread_table(scaling: &[(String, Vec<ThreadRow>)], frames: usize) {
    println!(
        "\nthreads: the whole exact frame (solve: plain FFD + xyz correction + measurement + output), median of {frames}; \
         1 thread is the table above; output positions compared bit for bit with 1 thread's\n"
    );
    println!("| mesh | threads | frame ms | speedup | per thread | same bits |");
    println!("|---|---:|---:|---:|---:|:---:|");
    for (name, rows) in scaling {
        let base = rows[0].frame_ms;
        for r in rows {
            let speedup = base / r.frame_ms;
            println!(
                "| {name} | {} | {:.2} | {:.2}× | {:.2} | {} |",
                r.threads,
                r.frame_ms,
                speedup,
                speedup / r.threads as f64,
                if r.same_bits { "yes" } else { "**NO**" }
            );
        }
    }
}
