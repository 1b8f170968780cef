//! `isovol bench-bake`: baking a take into a GLB animation against solving its samples alone,
//! and the file's size with sparse targets against the same targets stored dense.

use std::time::Instant;

use clap::Args;
use isovol::corrector::{Correction, Deformer};
use isovol::ffd::presets::Preset;
use isovol::ffd::{Lattice, LatticeOptions};
use isovol::mesh::io::{Asset, MeshFormat};
use isovol::mesh::primitives::icosphere;
use isovol::take::bake::bake;
use isovol::take::{Key, Pose, PresetStep, Take};
use isovol::{Axis, DVec3, Error, Result};
use serde_json::Value;

use crate::common::median;

/// `isovol bench-bake`.
#[derive(Args)]
pub struct BenchBakeArgs {
    /// Vertices of the icosphere (rounded to the nearest `10·f² + 2`).
    #[arg(long, default_value_t = 100_000)]
    pub vertices: usize,
    /// Samples of the take (keys, baked at rate 0 with no refinement).
    #[arg(long, default_value_t = 60)]
    pub keys: usize,
    /// Timed repetitions (the median is reported).
    #[arg(long, default_value_t = 3)]
    pub runs: usize,
}

/// A take of `n` keys twisting from 0 to 90° (`global`), or moving one corner node out and
/// back (`local`: few vertices move).
fn take(n: usize, lattice: &Lattice, local: bool) -> Take {
    let keys = (0..n)
        .map(|k| {
            let s = k as f64 / (n - 1).max(1) as f64;
            let pose = if local {
                let mut points = lattice.points().to_vec();
                let [nu, nv, nw] = lattice.dims();
                points[lattice.index(nu - 2, nv - 2, nw - 2)] += DVec3::splat(0.3 * s);
                Pose::Points(points)
            } else {
                Pose::Presets(vec![PresetStep {
                    preset: Preset::Twist,
                    axis: Axis::V,
                    amount: 90.0 * s,
                }])
            };
            Key { time: s, pose }
        })
        .collect();
    let mut t = Take::new(keys);
    t.rate = 0.0;
    t.tolerance = 0.0;
    t
}

/// Bytes of the file's sparse accessors, and what they would take stored dense.
fn sparse_bytes(glb: &[u8]) -> (usize, usize) {
    let json_len = u32::from_le_bytes([glb[12], glb[13], glb[14], glb[15]]) as usize;
    let json: Value = serde_json::from_slice(&glb[20..20 + json_len]).unwrap_or_default();
    let (mut sparse, mut dense) = (0, 0);
    for a in json["accessors"].as_array().into_iter().flatten() {
        if let Some(s) = a.get("sparse") {
            let count = s["count"].as_u64().unwrap_or(0) as usize;
            let index = if s["indices"]["componentType"] == 5123 {
                2
            } else {
                4
            };
            sparse += count * (12 + index);
            dense += 12 * a["count"].as_u64().unwrap_or(0) as usize;
        }
    }
    (sparse, dense)
}

pub fn run(args: BenchBakeArgs) -> Result<()> {
    let f = (((args.vertices.max(12) - 2) as f64 / 10.0).sqrt().round() as u32).max(1);
    let mesh = icosphere(f, 1.0, DVec3::new(0.1, -0.2, 0.05));
    let asset = Asset::from_surface(mesh.clone())?;
    let (lo, hi) = mesh
        .bounds()
        .ok_or_else(|| Error::InvalidMesh("empty".into()))?;
    let mut options = LatticeOptions::default();
    options.dims = [8, 8, 8];
    let lattice = Lattice::fit(lo, hi, &options)?;
    println!(
        "icosphere of {} vertices, {} faces; {} samples each; 8³ cubic lattice; median of {} \
         runs",
        mesh.vertex_count(),
        mesh.face_count(),
        args.keys,
        args.runs,
    );
    println!();
    println!(
        "| take | solve the samples ms | bake ms (solve + measure + write) | bake / solve | GLB MB | sparse targets MB (dense) |"
    );
    println!("|---|---:|---:|---:|---:|---:|");
    for (name, local, correction) in [
        (
            "twist 0→90°, volume kept (xyz)",
            false,
            Correction::default(),
        ),
        ("one node out, no correction (local)", true, {
            let mut c = Correction::default();
            c.axes.clear();
            c
        }),
    ] {
        let t = take(args.keys, &lattice, local);
        let samples = t.samples(&lattice)?;
        let (mut solve, mut baked, mut size, mut sparse) = (vec![], vec![], 0, (0, 0));
        let mut parts = (0.0, 0.0, 0.0);
        for _ in 0..args.runs.max(1) {
            let start = Instant::now();
            let mut d = Deformer::new(&mesh, &lattice)?;
            for s in &samples {
                let solution = d.solve(&s.lattice, &correction)?;
                std::hint::black_box(&solution.positions);
                std::hint::black_box(d.fold_check(&solution.lattice)?);
            }
            solve.push(start.elapsed().as_secs_f64() * 1e3);
            let start = Instant::now();
            let b = bake(&asset, &t, &lattice, &correction, MeshFormat::Glb)?;
            baked.push(start.elapsed().as_secs_f64() * 1e3);
            parts = (b.report.solve_ms, b.report.measure_ms, b.report.write_ms);
            size = b.bytes.len();
            sparse = sparse_bytes(&b.bytes);
        }
        let (s, b) = (median(solve), median(baked));
        println!(
            "| {name} | {s:.0} | {b:.0} ({:.0} + {:.0} + {:.0}) | {:.2}× | {:.1} | {:.1} ({:.1}) |",
            parts.0,
            parts.1,
            parts.2,
            b / s,
            size as f64 / 1e6,
            sparse.0 as f64 / 1e6,
            sparse.1 as f64 / 1e6
        );
    }
    println!();
    println!("peak RSS {:.0} MB", crate::io::peak_rss_mb());
    Ok(())
}
