//! `isovol`: volume-preserving free-form deformation from the command line.

mod baseline;
mod bench;
mod bench_gpu;
mod bench_io;
mod common;
mod deform;
mod gpu_process;
mod info;
mod parse;
mod report;
mod surface;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Where the volume pipeline runs.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Backend {
    /// The f64 CPU corrector.
    Cpu,
    /// The wgpu compute pipeline (Vulkan/Metal/DX12 natively), f32.
    Gpu,
}

#[derive(Parser)]
#[command(
    name = "isovol",
    version,
    about = "Exact volume-preserving free-form deformation of triangle meshes"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print mesh statistics and validation (closed? manifold? oriented? volume).
    Info(info::InfoArgs),
    /// Deform a mesh with a lattice (from a file or presets) and keep its volume.
    Deform(Box<deform::DeformArgs>),
    /// Deform the embedded Stanford bunny (twist, squash) with and without volume correction.
    Demo(deform::DemoArgs),
    /// Benchmark the corrector against the paper's own scheme on icospheres and real meshes.
    Bench(bench::BenchArgs),
    /// Benchmark reading and writing a seam-split textured glTF as an asset against a bare mesh.
    BenchIo(bench_io::BenchIoArgs),
    /// Closed B-spline surfaces: examples, detail- and volume-preserving edits, bench.
    Surface(surface::SurfaceArgs),
}

fn main() -> ExitCode {
    quiet_vulkan_loader();
    let cli = Cli::parse();
    let (result, json) = match cli.command {
        Command::Info(a) => {
            let json = a.json;
            (info::run(a), json)
        }
        Command::Deform(a) => {
            let json = a.report_json();
            (deform::run(*a), json)
        }
        Command::Demo(a) => (deform::demo(a), false),
        Command::Bench(a) => (bench::run(a), false),
        Command::BenchIo(a) => (bench_io::run(a), false),
        Command::Surface(a) => {
            let json = a.report_json();
            (surface::run(a), json)
        }
    };
    let code = match result {
        Ok(()) => 0,
        Err(e) => {
            if json {
                let v = serde_json::json!({"error": {"code": e.code(), "message": e.to_string()}});
                println!("{v}");
            } else {
                // One line, so scripts can grep it; an open mesh gets the way out appended.
                let hint = match e {
                    isovol::Error::NotClosed { .. } => {
                        " (`--preserve none` deforms it without volume preservation)"
                    }
                    _ => "",
                };
                eprintln!("error [{}]: {e}{hint}", e.code());
            }
            2
        }
    };
    gpu_process::exit(code)
}

/// On a machine without a desktop session, Mesa's Vulkan device-selection layer tries to reach
/// a Wayland compositor and prints `XDG_RUNTIME_DIR is invalid` to stderr on every GPU run. wgpu
/// picks its adapter itself, so that layer is switched off unless the user set it.
fn quiet_vulkan_loader() {
    if std::env::var_os("NODEVICE_SELECT").is_none()
        && std::env::var_os("XDG_RUNTIME_DIR").is_none()
    {
        // SAFETY: called first thing in `main`, before any other thread exists.
        unsafe { std::env::set_var("NODEVICE_SELECT", "1") };
    }
}
