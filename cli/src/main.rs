//! `isovol`: volume-preserving free-form deformation from the command line.

mod bake;
mod common;
mod deform;
mod gpu_process;
mod info;
mod parse;
mod report;
mod surface;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

pub use isovol_bench::Backend;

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
    /// Bake a take (a .take.json, presets over time, or the bounce) into a glTF animation of
    /// morph targets, every sample volume-exact.
    Bake(Box<bake::BakeArgs>),
    /// Deform the embedded Stanford bunny (twist, squash) with and without volume correction.
    Demo(deform::DemoArgs),
    /// Benchmark the corrector against the paper's own scheme on icospheres and real meshes.
    Bench(isovol_bench::mesh::BenchArgs),
    /// Benchmark reading and writing a seam-split textured glTF as an asset against a bare mesh.
    BenchIo(isovol_bench::io::BenchIoArgs),
    /// Benchmark baking a take into a GLB animation against solving its samples alone.
    BenchBake(isovol_bench::bake::BenchBakeArgs),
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
        Command::Bake(a) => {
            let json = a.report_json();
            (bake::run(*a), json)
        }
        Command::Demo(a) => (deform::demo(a), false),
        Command::Bench(a) => (bench(a), false),
        Command::BenchIo(a) => (isovol_bench::io::run(a), false),
        Command::BenchBake(a) => (isovol_bench::bake::run(a), false),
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

/// `isovol bench`: the CPU tables, or with `--backend gpu` the GPU pipeline's on a device this
/// process opens (and so ends without its teardown, see [`gpu_process`]).
fn bench(args: isovol_bench::mesh::BenchArgs) -> isovol::Result<()> {
    if args.backend == Backend::Gpu {
        let cases = isovol_bench::mesh::cases(&args)?;
        let ctx = gpu_process::open()?;
        return isovol_bench::gpu::run(&ctx, cases, args.dims, args.frames, args.json.as_deref());
    }
    isovol_bench::mesh::run(args)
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
