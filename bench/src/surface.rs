//! `isovol surface bench`: one interactive edit of closed B-spline surfaces (the second paper,
//! step vi), timed per stage on the paper's cube and on a sweep of sphere-shaped cubes.

use std::path::PathBuf;

use clap::Args;
use isovol::surface::examples::{cube, sphere_cube};
use isovol::surface::{EditTarget, Editor, Extent, Scale, Surface};
use isovol::{DVec3, Error, Result};
use serde::Serialize;

use crate::common::median;

/// `isovol surface bench`.
#[derive(Args)]
pub struct BenchArgs {
    /// Timed edits per case (the median is reported).
    #[arg(long, default_value_t = 7)]
    pub runs: usize,
    /// Control points per patch side of the sweep (6 bicubic patches each; 130 gives ~100K
    /// control points).
    #[arg(long, default_value = "15,30,42,66,93,130")]
    pub sides: String,
    /// Write the results as JSON.
    #[arg(long)]
    pub json: Option<PathBuf>,
}

#[derive(Serialize, Clone)]
struct BenchRow {
    surface: String,
    scale: String,
    extent: String,
    control_points: usize,
    coarse_points: usize,
    free_points: usize,
    setup_ms: f64,
    edit_ms: f64,
    gradient_ms: f64,
    solve_ms: f64,
    apply_ms: f64,
    ns_per_control_point: f64,
    relative_error: f64,
}

/// Median timings of `runs` edits of `surface` (each from the same starting surface).
fn bench_case(
    name: &str,
    surface: &Surface,
    scale: Scale,
    extent: Extent,
    target: EditTarget,
    displacement: DVec3,
    runs: usize,
) -> Result<BenchRow> {
    let t = std::time::Instant::now();
    let mut editor = Editor::new(surface, &scale)?;
    let setup_ms = t.elapsed().as_secs_f64() * 1e3;
    let prepared = editor.prepare(surface, target, &extent)?;
    let mut times = Vec::new();
    let mut error = 0.0f64;
    let v0 = surface.volume()?;
    for run in 0..runs.max(1) + 1 {
        let mut s = surface.clone();
        let out = editor.edit(&mut s, &prepared, displacement, true)?;
        if run > 0 {
            times.push(out.times);
        } else {
            error = ((s.volume()? - v0) / v0).abs();
        }
    }
    let m = |f: &dyn Fn(&isovol::surface::EditTimes) -> f64| median(times.iter().map(f).collect());
    let edit_ms = m(&|t| t.total_ms);
    let control_points = surface.referenced_points();
    Ok(BenchRow {
        surface: name.to_string(),
        scale: format!("{scale:?}"),
        extent: format!("{extent:?}"),
        control_points,
        coarse_points: editor.coarse_count(),
        free_points: prepared.free().len(),
        setup_ms,
        edit_ms,
        gradient_ms: m(&|t| t.gradient_ms),
        solve_ms: m(&|t| t.solve_ms),
        apply_ms: m(&|t| t.apply_ms),
        ns_per_control_point: edit_ms * 1e6 / control_points as f64,
        relative_error: error,
    })
}

/// Prints the tables (and writes `--json`).
pub fn run(args: BenchArgs) -> Result<()> {
    let sides: Vec<usize> = args
        .sides
        .split(',')
        .map(|s| {
            s.trim()
                .parse::<usize>()
                .ok()
                .filter(|&n| (4..=400).contains(&n))
                .ok_or_else(|| Error::InvalidArgument {
                    name: "--sides".into(),
                    message: format!("`{s}` is not a side length in 4..=400"),
                })
        })
        .collect::<Result<_>>()?;
    let paper_target = EditTarget::SurfacePoint {
        patch: 0,
        u: 0.7,
        v: 0.8,
    };
    let paper_t = DVec3::new(0.2, 0.2, 0.9);
    let cube = cube(15, 3)?;
    let mut rows = Vec::new();
    println!(
        "isovol surface bench: one interactive edit (paper step vi: x, y, z passes), median of {} runs, one thread\n",
        args.runs
    );
    println!(
        "The paper's cube (6 bicubic 15×15 patches, point (0.7, 0.8) of the top patch moved by (0.2, 0.2, 0.9)):\n"
    );
    println!(
        "| scale | extent | coarse points | free | edit ms | gradient | solve | apply | rel. volume error |"
    );
    println!("|---|---|---:|---:|---:|---:|---:|---:|---:|");
    for (scale, extent) in [
        (Scale::Fine, Extent::All),
        (Scale::Fine, Extent::Rings(4)),
        (Scale::Level(1), Extent::All),
        (Scale::Level(1), Extent::Rings(2)),
        (Scale::Level(0), Extent::All),
        (Scale::EveryNthKnot(3), Extent::All),
    ] {
        let r = bench_case(
            "cube 6×15×15",
            &cube,
            scale,
            extent,
            paper_target,
            paper_t,
            args.runs,
        )?;
        println!(
            "| {} | {} | {} | {} | **{:.3}** | {:.3} | {:.3} | {:.3} | {:.1e} |",
            r.scale,
            r.extent,
            r.coarse_points,
            r.free_points,
            r.edit_ms,
            r.gradient_ms,
            r.solve_ms,
            r.apply_ms,
            r.relative_error
        );
        rows.push(r);
    }
    println!(
        "\nEdit time against control points (sphere-shaped cube of 6 bicubic n×n patches, every point free):\n"
    );
    println!(
        "| n | control points | scale | coarse points | edit ms | gradient | solve | apply | ns / control point | rel. volume error |"
    );
    println!("|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|");
    for &n in &sides {
        let s = sphere_cube(n, 3)?;
        for scale in [Scale::Fine, Scale::EveryNthKnot(2)] {
            let r = bench_case(
                &format!("sphere cube 6×{n}×{n}"),
                &s,
                scale,
                Extent::All,
                paper_target,
                DVec3::new(0.02, 0.02, 0.09),
                args.runs,
            )?;
            println!(
                "| {n} | {} | {} | {} | **{:.3}** | {:.3} | {:.3} | {:.3} | {:.0} | {:.1e} |",
                r.control_points,
                r.scale,
                r.coarse_points,
                r.edit_ms,
                r.gradient_ms,
                r.solve_ms,
                r.apply_ms,
                r.ns_per_control_point,
                r.relative_error
            );
            rows.push(r);
        }
    }
    if let Some(path) = &args.json {
        std::fs::write(
            path,
            serde_json::to_string_pretty(&rows).unwrap_or_default(),
        )
        .map_err(|source| Error::Io {
            path: path.display().to_string(),
            source,
        })?;
    }
    Ok(())
}
