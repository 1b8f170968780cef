//! `isovol surface …`: closed B-spline surfaces and their detail- and volume-preserving
//! editing (Sauvage, Hahmann, Bonneau, Elber 2008).

use std::path::{Path, PathBuf};

use clap::{Args, Subcommand, ValueEnum};
use isovol::mesh::io::write_mesh;
use isovol::surface::examples::{VaseOptions, cube, vase};
use isovol::surface::json::{read_surface, write_surface};
use isovol::surface::{
    EditOptions, EditReport, EditTarget, Editor, Extent, MAX_PINS, Scale, Surface, SurfacePoint,
    measured_edit,
};
use isovol::{Error, Result};
use serde::Serialize;

use crate::common::ReportArg;
use crate::parse;

#[derive(Args)]
pub struct SurfaceArgs {
    #[command(subcommand)]
    pub command: SurfaceCommand,
}

impl SurfaceArgs {
    /// Whether errors should be printed as JSON.
    pub fn report_json(&self) -> bool {
        match &self.command {
            SurfaceCommand::Edit(a) => a.report == ReportArg::Json,
            SurfaceCommand::Info(a) => a.json,
            _ => false,
        }
    }
}

#[derive(Subcommand)]
pub enum SurfaceCommand {
    /// Write a built-in example: the paper's unit cube (6 bicubic 15×15 patches) or a vase of
    /// revolution (3 bi-quadratic patches with fine ripples).
    Example(ExampleArgs),
    /// Move a surface point (or a control point) at a chosen scale and keep the volume.
    Edit(Box<EditArgs>),
    /// Print a surface's patches, seams, multiresolution levels and exact volume.
    Info(InfoArgs),
    /// Time the interactive edit: the paper's cube, and edit time against control points.
    Bench(isovol_bench::surface::BenchArgs),
}

#[derive(Clone, Copy, ValueEnum)]
pub enum ExampleName {
    /// Unit cube, six uniform bicubic 15×15 patches (paper Fig. 4).
    Cube,
    /// Closed vase of revolution, three bi-quadratic patches with fine ripples.
    Vase,
}

#[derive(Args)]
pub struct ExampleArgs {
    /// Which example.
    pub name: ExampleName,
    /// Output .surface.json.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Also write a tessellation (format from the extension: .glb .gltf .obj .stl .ply .off).
    #[arg(long)]
    pub mesh: Option<PathBuf>,
    /// Tessellation segments per knot span.
    #[arg(long, default_value_t = 4)]
    pub samples: usize,
}

#[derive(Args)]
pub struct EditArgs {
    /// Input .surface.json.
    pub input: PathBuf,
    /// Patch of the displaced point (index or name, e.g. `top`).
    #[arg(long)]
    pub patch: Option<String>,
    /// Parameters of the displaced surface point: U,V in [0, 1].
    #[arg(long)]
    pub uv: Option<String>,
    /// Displacement X,Y,Z of the point.
    #[arg(long, allow_hyphen_values = true)]
    pub displace: String,
    /// Displace a control point instead: its index at the chosen scale (at the fine scale, the
    /// index into the file's points), or IU,IV in the coarse net of --patch.
    #[arg(long, conflicts_with = "uv")]
    pub control_point: Option<String>,
    /// Multiresolution level of the edit (uniform knots): 0 is the coarsest; details finer
    /// than the level are preserved.
    #[arg(long, conflicts_with = "coarse_knots")]
    pub level: Option<usize>,
    /// Two-scale edit on a coarse knot sub-sequence: `every:K` keeps every K-th distinct
    /// interior knot, `keep:a,b,…` keeps the listed interior knot values.
    #[arg(long)]
    pub coarse_knots: Option<String>,
    /// Free control points: `all`, or R rings of neighbours around the point (crossing seams).
    #[arg(long, default_value = "all")]
    pub extent: String,
    /// Hold a surface point where it is: PATCH,U,V with PATCH an index or a name (repeatable,
    /// at most 64).
    #[arg(long = "pin", value_name = "PATCH,U,V")]
    pub pins: Vec<String>,
    /// Keep the enclosed volume (default).
    #[arg(long, overrides_with = "no_preserve")]
    pub preserve: bool,
    /// Only move the point (minimal-norm edit, volume free).
    #[arg(long)]
    pub no_preserve: bool,
    /// Output .surface.json.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Also write a tessellation of the result.
    #[arg(long)]
    pub mesh: Option<PathBuf>,
    /// Tessellation segments per knot span.
    #[arg(long, default_value_t = 4)]
    pub samples: usize,
    /// Report format.
    #[arg(long, value_enum, default_value = "text")]
    pub report: ReportArg,
}

#[derive(Args)]
pub struct InfoArgs {
    /// Input .surface.json.
    pub input: PathBuf,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: SurfaceArgs) -> Result<()> {
    match args.command {
        SurfaceCommand::Example(a) => example(a),
        SurfaceCommand::Edit(a) => edit_command(*a),
        SurfaceCommand::Info(a) => info(a),
        SurfaceCommand::Bench(a) => isovol_bench::surface::run(a),
    }
}

fn write_tessellation(surface: &Surface, path: &Path, samples: usize) -> Result<usize> {
    let mesh = surface.tessellate(samples)?;
    write_mesh(&mesh, path)?;
    Ok(mesh.face_count())
}

fn example(args: ExampleArgs) -> Result<()> {
    let surface = match args.name {
        ExampleName::Cube => cube(15, 3)?,
        ExampleName::Vase => vase(&VaseOptions::default())?,
    };
    write_surface(&surface, &args.output)?;
    println!(
        "wrote {} ({} patches, {} control points, volume {})",
        args.output.display(),
        surface.patches().len(),
        surface.referenced_points(),
        surface.volume()?
    );
    if let Some(path) = &args.mesh {
        let faces = write_tessellation(&surface, path, args.samples)?;
        println!("wrote {} ({faces} triangles)", path.display());
    }
    Ok(())
}

/// `U,V`.
fn pair(text: &str, flag: &str) -> Result<[f64; 2]> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let bad = || Error::InvalidArgument {
        name: flag.into(),
        message: format!("`{text}` should be two comma-separated numbers"),
    };
    if parts.len() != 2 {
        return Err(bad());
    }
    let a = parts[0].parse::<f64>().map_err(|_| bad())?;
    let b = parts[1].parse::<f64>().map_err(|_| bad())?;
    if !a.is_finite() || !b.is_finite() {
        return Err(bad());
    }
    Ok([a, b])
}

fn scale_arg(args: &EditArgs, surface: &Surface) -> Result<Scale> {
    if let Some(e) = args.level {
        return Ok(Scale::Level(e));
    }
    let Some(text) = &args.coarse_knots else {
        return Ok(Scale::Fine);
    };
    let bad = |m: String| Error::InvalidArgument {
        name: "--coarse-knots".into(),
        message: m,
    };
    if let Some(k) = text.strip_prefix("every:") {
        let k = k
            .trim()
            .parse::<usize>()
            .ok()
            .filter(|&k| k >= 1)
            .ok_or_else(|| bad(format!("`{k}` is not a positive integer")))?;
        return Ok(Scale::EveryNthKnot(k));
    }
    if let Some(list) = text.strip_prefix("keep:") {
        let values = list
            .split(',')
            .filter(|s| !s.trim().is_empty())
            .map(|s| {
                s.trim()
                    .parse::<f64>()
                    .ok()
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| bad(format!("`{s}` is not a number")))
            })
            .collect::<Result<Vec<f64>>>()?;
        return Scale::keeping(surface, &values);
    }
    Err(bad(format!(
        "`{text}`: use every:K or keep:a,b,… (interior knot values to keep)"
    )))
}

fn extent_arg(text: &str) -> Result<Extent> {
    if text.trim() == "all" {
        return Ok(Extent::All);
    }
    text.trim()
        .parse::<usize>()
        .map(Extent::Rings)
        .map_err(|_| Error::InvalidArgument {
            name: "--extent".into(),
            message: format!("`{text}` is not `all` or a number of rings"),
        })
}

fn target_arg(args: &EditArgs, surface: &Surface, scale: &Scale) -> Result<EditTarget> {
    let patch = match &args.patch {
        Some(p) => Some(surface.find_patch(p)?),
        None => None,
    };
    if let Some(cp) = &args.control_point {
        if let Some((a, b)) = cp.split_once(',') {
            let q = patch.ok_or_else(|| Error::InvalidArgument {
                name: "--control-point".into(),
                message: "IU,IV needs --patch".into(),
            })?;
            let parse = |s: &str| {
                s.trim()
                    .parse::<usize>()
                    .map_err(|_| Error::InvalidArgument {
                        name: "--control-point".into(),
                        message: format!("`{s}` is not an index"),
                    })
            };
            let (i, j) = (parse(a)?, parse(b)?);
            let editor = Editor::new(surface, scale)?;
            let [nu, nv] = editor.coarse_size(q);
            if i >= nu || j >= nv {
                return Err(Error::InvalidArgument {
                    name: "--control-point".into(),
                    message: format!("({i}, {j}) is outside the {nu}×{nv} coarse net of patch {q}"),
                });
            }
            return Ok(EditTarget::ControlPoint {
                index: editor.coarse_index(q, i, j),
            });
        }
        let index = cp
            .trim()
            .parse::<u32>()
            .map_err(|_| Error::InvalidArgument {
                name: "--control-point".into(),
                message: format!("`{cp}` is not an index (or IU,IV with --patch)"),
            })?;
        return Ok(EditTarget::ControlPoint { index });
    }
    let uv = args.uv.as_ref().ok_or_else(|| Error::InvalidArgument {
        name: "--uv".into(),
        message: "give the displaced point as --patch P --uv U,V (or --control-point I)".into(),
    })?;
    let [u, v] = pair(uv, "--uv")?;
    let patch = patch.ok_or_else(|| Error::InvalidArgument {
        name: "--patch".into(),
        message: "--uv needs --patch (an index or a name)".into(),
    })?;
    Ok(EditTarget::SurfacePoint { patch, u, v })
}

/// `--pin PATCH,U,V`, the patch by index or name.
fn pin_args(args: &EditArgs, surface: &Surface) -> Result<Vec<SurfacePoint>> {
    if args.pins.len() > MAX_PINS {
        return Err(Error::InvalidArgument {
            name: "--pin".into(),
            message: format!("{} pins; at most {MAX_PINS} are allowed", args.pins.len()),
        });
    }
    args.pins
        .iter()
        .map(|text| {
            let bad = |m: String| Error::InvalidArgument {
                name: "--pin".into(),
                message: m,
            };
            let (patch, uv) = text
                .split_once(',')
                .ok_or_else(|| bad(format!("`{text}` is not PATCH,U,V")))?;
            let patch = surface.find_patch(patch.trim()).map_err(|e| match e {
                Error::InvalidArgument { message, .. } => bad(format!("`{text}`: {message}")),
                e => e,
            })?;
            let [u, v] = pair(uv, "--pin")?;
            Ok(SurfacePoint { patch, u, v })
        })
        .collect()
}

fn edit_command(args: EditArgs) -> Result<()> {
    let mut surface = read_surface(&args.input)?;
    let scale = scale_arg(&args, &surface)?;
    let target = target_arg(&args, &surface, &scale)?;
    let displacement = parse::vec3(&args.displace, "--displace")?;
    let mut options = EditOptions::default();
    options.scale = scale.clone();
    options.extent = extent_arg(&args.extent)?;
    options.preserve_volume = !args.no_preserve;
    options.pins = pin_args(&args, &surface)?;
    let report = measured_edit(&mut surface, target, displacement, &options)?;
    write_surface(&surface, &args.output)?;
    let faces = match &args.mesh {
        Some(path) => Some(write_tessellation(&surface, path, args.samples)?),
        None => None,
    };
    if args.report == ReportArg::Json {
        let mut v = serde_json::to_value(&report).unwrap_or_default();
        v["input"] = args.input.display().to_string().into();
        v["output"] = args.output.display().to_string().into();
        v["scale"] = format!("{scale:?}").into();
        v["extent"] = args.extent.clone().into();
        if let (Some(path), Some(f)) = (&args.mesh, faces) {
            v["mesh"] = serde_json::json!({"path": path.display().to_string(), "triangles": f});
        }
        println!("{}", serde_json::to_string_pretty(&v).unwrap_or_default());
    } else {
        print_report(&report, &scale, &args.extent);
        println!("wrote       {}", args.output.display());
        if let (Some(path), Some(f)) = (&args.mesh, faces) {
            println!("wrote       {} ({f} triangles)", path.display());
        }
    }
    Ok(())
}

fn print_report(r: &EditReport, scale: &Scale, extent: &str) {
    let target = match r.target {
        EditTarget::SurfacePoint { patch, u, v } => format!("point ({u}, {v}) of patch {patch}"),
        EditTarget::ControlPoint { index } => format!("control point {index}"),
    };
    println!(
        "edit        {target} by {:?}; scale {scale:?}, extent {extent}, {} free, {} control points moved",
        r.displacement.to_array(),
        r.free_points,
        r.moved_points
    );
    println!("volume      before {}", r.volume_before);
    println!("            after  {}", r.volume_after);
    println!(
        "            relative error {:.3e}{}",
        r.relative_error,
        if r.preserve_volume {
            ""
        } else {
            " (volume not preserved)"
        }
    );
    if let (Some(a), Some(b)) = (r.position_after, r.target_position) {
        println!(
            "point       reached {:?} (target {:?}, error {:.3e})",
            a.to_array(),
            b.to_array(),
            r.reach_error
        );
    } else {
        println!(
            "point       coarse displacement error {:.3e}",
            r.reach_error
        );
    }
    if !r.pins.is_empty() {
        println!(
            "pins        {} held, largest move {:.3e}",
            r.pins.len(),
            r.pin_error
        );
    }
    if let Some(d) = r.max_detail_change {
        println!("details     largest change {d:.3e}");
    }
    println!(
        "time        edit {:.3} ms (gradient {:.3}, solve {:.3}, apply {:.3}); set-up {:.3} ms, prepare {:.3} ms, measure {:.3} ms",
        r.edit.total_ms,
        r.edit.gradient_ms,
        r.edit.solve_ms,
        r.edit.apply_ms,
        r.setup_ms,
        r.prepare_ms,
        r.measure_ms
    );
}

#[derive(Serialize)]
struct Info {
    patches: Vec<serde_json::Value>,
    points: usize,
    referenced_points: usize,
    seams: usize,
    closed: bool,
    volume: Option<f64>,
    levels: Option<usize>,
}

fn info(args: InfoArgs) -> Result<()> {
    let surface = read_surface(&args.input)?;
    let topology = surface.topology()?;
    let patches = surface
        .patches()
        .iter()
        .map(|p| {
            let spans = [0, 1].map(|a| isovol::spline::knot_vector::span_count(p.knots(a)));
            serde_json::json!({
                "name": p.name(),
                "degree": p.degree(),
                "size": p.size(),
                "spans": spans,
            })
        })
        .collect();
    let closed = topology.is_closed();
    let v = Info {
        patches,
        points: surface.points().len(),
        referenced_points: surface.referenced_points(),
        seams: topology.seams.len(),
        closed,
        volume: if closed {
            Some(surface.volume()?)
        } else {
            None
        },
        levels: Scale::levels(&surface).ok(),
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&v).unwrap_or_default());
        return Ok(());
    }
    println!(
        "surface     {} patches, {} control points ({} in the file), {} seams, {}",
        v.patches.len(),
        v.referenced_points,
        v.points,
        v.seams,
        if closed { "closed" } else { "open" }
    );
    for (q, p) in surface.patches().iter().enumerate() {
        println!(
            "patch {q:<5} {:<8} degree {:?}, {}×{} control points",
            p.name().unwrap_or("-"),
            p.degree(),
            p.size()[0],
            p.size()[1]
        );
    }
    match v.levels {
        Some(n) => println!("levels      multiresolution levels 0..={n} (uniform knots)"),
        None => println!("levels      none (non-uniform knots: use --coarse-knots)"),
    }
    if let Some(vol) = v.volume {
        println!("volume      {vol}");
    } else {
        topology.check_closed(&surface)?;
    }
    Ok(())
}
