//! `isovol bench-io`: reading and writing a seam-split textured glTF as an asset (weld + scene
//! read + scene write) against reading and writing the same positions as a bare mesh, each
//! case in a child process of its own so that its peak memory is its own.

use std::borrow::Cow;
use std::process::Command;
use std::time::Instant;

use clap::Args;
use isovol::mesh::TriMesh;
use isovol::mesh::io::{
    MeshFormat, ReadOptions, read_asset_bytes, read_mesh_bytes, write_mesh_bytes,
};
use isovol::mesh::primitives::{icosphere, split_faces};
use isovol::{DVec3, Error, Result};
use serde_json::json;

use crate::common::median;

/// `isovol bench-io`.
#[derive(Args)]
pub struct BenchIoArgs {
    /// Stored vertices of the seam-split sphere (every face its own three vertices).
    #[arg(long, default_value_t = 1_000_000)]
    pub vertices: usize,
    /// Timed repetitions per case (the median is reported).
    #[arg(long, default_value_t = 3)]
    pub runs: usize,
    /// Run one case in this process and print its numbers as JSON (used by the parent).
    #[arg(long, hide = true)]
    pub case: Option<String>,
}

/// The table: each case in a child process, this executable run as `bench-io --case`.
pub fn run(args: BenchIoArgs) -> Result<()> {
    if let Some(case) = &args.case {
        return run_case(case, &args);
    }
    let exe = std::env::current_exe().map_err(|e| Error::Internal(format!("current_exe: {e}")))?;
    let mut rows = Vec::new();
    for case in ["bare", "asset"] {
        let out = Command::new(&exe)
            .args(["bench-io", "--case", case])
            .args(["--vertices", &args.vertices.to_string()])
            .args(["--runs", &args.runs.to_string()])
            .output()
            .map_err(|e| Error::Internal(format!("bench-io child: {e}")))?;
        if !out.status.success() {
            return Err(Error::Internal(format!(
                "bench-io {case}: {}",
                String::from_utf8_lossy(&out.stderr)
            )));
        }
        let v: serde_json::Value = serde_json::from_slice(&out.stdout)
            .map_err(|e| Error::Internal(format!("bench-io {case} output: {e}")))?;
        rows.push((case, v));
    }
    let f = |v: &serde_json::Value, k: &str| v[k].as_f64().unwrap_or(f64::NAN);
    println!(
        "seam-split sphere: {} stored vertices, {} faces, GLB of {:.1} MB (POSITION, NORMAL, \
         TEXCOORD_0, one textured material); median of {} runs\n",
        rows[0].1["stored_vertices"],
        rows[0].1["faces"],
        f(&rows[1].1, "file_bytes") / 1e6,
        args.runs
    );
    println!("| case | read ms | weld ms | write ms | read + write ms | peak RSS MB | ratio |");
    println!("|---|---:|---:|---:|---:|---:|---:|");
    let base = f(&rows[0].1, "total_ms");
    for (case, v) in &rows {
        let label = match *case {
            "bare" => "bare mesh (read_mesh_bytes + write_mesh_bytes, positions + indices)",
            _ => "asset (read_asset_bytes: scene read + weld; Asset::write_bytes: whole document)",
        };
        println!(
            "| {label} | {:.1} | {} | {:.1} | {:.1} | {:.0} | {:.2}× |",
            f(v, "read_ms"),
            v["weld_ms"]
                .as_f64()
                .map_or("—".to_owned(), |w| format!("{w:.1}")),
            f(v, "write_ms"),
            f(v, "total_ms"),
            f(v, "peak_rss_mb"),
            f(v, "total_ms") / base
        );
    }
    Ok(())
}

/// Every face of a sphere with its own three vertices, about `vertices` of them.
fn split_sphere(vertices: usize) -> TriMesh {
    // An icosphere of frequency f has 20 f² faces: 60 f² split vertices.
    let f = ((vertices as f64 / 60.0).sqrt().round() as u32).max(1);
    split_faces(&icosphere(f, 1.0, DVec3::new(0.1, -0.2, 0.3)))
}

/// The split sphere as an exporter writes it: flat normals, a UV island per face, a textured
/// material (a 1×1 PNG).
fn textured_glb(mesh: &TriMesh) -> Result<Vec<u8>> {
    let n = mesh.positions.len();
    let mut bin = Vec::with_capacity(36 * n);
    let (mut lo, mut hi) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
    for p in &mesh.positions {
        for (k, c) in p.as_vec3().to_array().into_iter().enumerate() {
            lo[k] = lo[k].min(c);
            hi[k] = hi[k].max(c);
            bin.extend_from_slice(&c.to_le_bytes());
        }
    }
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
        let normal = (b - a).cross(c - a).normalize_or_zero().as_vec3();
        for _ in 0..3 {
            for c in normal.to_array() {
                bin.extend_from_slice(&c.to_le_bytes());
            }
        }
    }
    for (f, _) in mesh.triangles.iter().enumerate() {
        for uv in [[0.0f32, 0.0], [0.01, 0.0], [0.0, 0.01]] {
            let base = [(f % 1000) as f32 / 1000.0, (f / 1000) as f32 / 1000.0];
            for k in 0..2 {
                bin.extend_from_slice(&(base[k] + uv[k]).to_le_bytes());
            }
        }
    }
    let index_offset = bin.len();
    for i in mesh.triangles.iter().flatten() {
        bin.extend_from_slice(&i.to_le_bytes());
    }
    let png_offset = bin.len();
    bin.extend_from_slice(&PNG);
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    let root = json!({
        "asset": {"version": "2.0"},
        "scene": 0, "scenes": [{"nodes": [0]}],
        "nodes": [{"name": "Sphere", "mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 3, "material": 0}]}],
        "materials": [{"name": "Painted", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}],
        "textures": [{"source": 0}], "images": [{"bufferView": 4, "mimeType": "image/png"}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": n, "type": "VEC3", "min": lo, "max": hi},
            {"bufferView": 1, "componentType": 5126, "count": n, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5126, "count": n, "type": "VEC2"},
            {"bufferView": 3, "componentType": 5125, "count": 3 * mesh.triangles.len(), "type": "SCALAR"},
        ],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 12 * n, "target": 34962},
            {"buffer": 0, "byteOffset": 12 * n, "byteLength": 12 * n, "target": 34962},
            {"buffer": 0, "byteOffset": 24 * n, "byteLength": 8 * n, "target": 34962},
            {"buffer": 0, "byteOffset": index_offset, "byteLength": png_offset - index_offset, "target": 34963},
            {"buffer": 0, "byteOffset": png_offset, "byteLength": PNG.len()},
        ],
        "buffers": [{"byteLength": bin.len()}],
    });
    let glb = gltf::binary::Glb {
        header: gltf::binary::Header {
            magic: *b"glTF",
            version: 2,
            length: 0,
        },
        json: Cow::Owned(serde_json::to_vec(&root).map_err(|e| Error::Internal(e.to_string()))?),
        bin: Some(Cow::Owned(bin)),
    };
    glb.to_vec()
        .map_err(|e| Error::Internal(format!("GLB: {e}")))
}

/// A 1×1 PNG.
const PNG: [u8; 69] = [
    137, 80, 78, 71, 13, 10, 26, 10, 0, 0, 0, 13, 73, 72, 68, 82, 0, 0, 0, 1, 0, 0, 0, 1, 8, 2, 0,
    0, 0, 144, 119, 83, 222, 0, 0, 0, 12, 73, 68, 65, 84, 120, 156, 99, 56, 161, 161, 1, 0, 2, 212,
    1, 25, 5, 80, 143, 164, 0, 0, 0, 0, 73, 69, 78, 68, 174, 66, 96, 130,
];

fn run_case(case: &str, args: &BenchIoArgs) -> Result<()> {
    let mesh = split_sphere(args.vertices);
    let ms = |t: Instant| t.elapsed().as_secs_f64() * 1e3;
    let (mut read, mut weld, mut write) = (vec![], vec![], vec![]);
    let file_bytes;
    match case {
        "bare" => {
            let bytes = write_mesh_bytes(&mesh, MeshFormat::Glb)?;
            file_bytes = bytes.len();
            for _ in 0..args.runs {
                let t = Instant::now();
                let read_back = read_mesh_bytes(&bytes, MeshFormat::Glb)?;
                read.push(ms(t));
                let t = Instant::now();
                std::hint::black_box(write_mesh_bytes(&read_back, MeshFormat::Glb)?);
                write.push(ms(t));
            }
        }
        "asset" => {
            let bytes = textured_glb(&mesh)?;
            file_bytes = bytes.len();
            for _ in 0..args.runs {
                let t = Instant::now();
                let asset = read_asset_bytes(&bytes, MeshFormat::Glb, &ReadOptions::default())?;
                read.push(ms(t));
                // The weld alone, timed apart from the read it is part of.
                let t = Instant::now();
                std::hint::black_box(isovol::mesh::weld::weld(asset.stored(), &[], 0.0)?);
                weld.push(ms(t));
                let t = Instant::now();
                std::hint::black_box(
                    asset.write_bytes(&asset.surface().positions, MeshFormat::Glb)?,
                );
                write.push(ms(t));
            }
        }
        other => {
            return Err(Error::InvalidArgument {
                name: "--case".into(),
                message: format!("`{other}` is not bare or asset"),
            });
        }
    }
    let total: Vec<f64> = read.iter().zip(&write).map(|(r, w)| r + w).collect();
    let v = json!({
        "stored_vertices": mesh.positions.len(),
        "faces": mesh.triangles.len(),
        "file_bytes": file_bytes,
        "read_ms": median(read),
        "weld_ms": (!weld.is_empty()).then(|| median(weld)),
        "write_ms": median(write),
        "total_ms": median(total),
        "peak_rss_mb": peak_rss_mb(),
    });
    println!("{v}");
    Ok(())
}

/// The process's peak resident set (`VmHWM`), in MB; NaN where `/proc` has no answer.
pub(crate) fn peak_rss_mb() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse::<f64>().ok())
        })
        .map_or(f64::NAN, |kb| kb / 1024.0)
}
