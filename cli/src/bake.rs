//! `isovol bake`: a take (a file, presets over time, or the page's bounce) baked into a glTF
//! animation of morph targets, every sample volume-exact.

use std::path::PathBuf;

use clap::Args;
use isovol::corrector::{Correction, VolumeScope, parse_axes};
use isovol::ffd::json as lattice_json;
use isovol::ffd::presets::Preset;
use isovol::mesh::io::{ReadOptions, output_format, read_asset};
use isovol::take::{DEFAULT_RATE, Key, Pose, PresetStep, Take, bake, json};
use isovol::{Error, Result};

use crate::common::ReportArg;
use crate::deform::{FitArgs, axis_arg, read_file};

#[derive(Args)]
pub struct BakeArgs {
    /// Input mesh (.glb .gltf .obj .stl .ply .off).
    pub input: PathBuf,
    /// Output animation (.glb or .gltf): the input with one morph target per sample and an
    /// animation playing them.
    #[arg(short, long)]
    pub output: PathBuf,
    /// The take to bake (.take.json; docs/bake.md describes the format).
    #[arg(long)]
    pub take: Option<PathBuf>,
    /// Twist about --axis from FROM to TO degrees over --duration: FROM:TO, or TO (from 0).
    #[arg(long, allow_negative_numbers = true)]
    pub twist: Option<String>,
    /// Bend along --axis from FROM to TO degrees: FROM:TO, or TO (from 0).
    #[arg(long, allow_negative_numbers = true)]
    pub bend: Option<String>,
    /// Taper along --axis from factor FROM to TO: FROM:TO, or TO (from 1).
    #[arg(long)]
    pub taper: Option<String>,
    /// Squash along --axis from factor FROM to TO: FROM:TO, or TO (from 1).
    #[arg(long)]
    pub squash: Option<String>,
    /// The demo page's Bounce (a squash-and-stretch along y) for --duration seconds.
    #[arg(long)]
    pub bounce: bool,
    /// Seconds the presets (or the bounce) take [default: 1, or one bounce, 1/1.2 s].
    #[arg(long)]
    pub duration: Option<f64>,
    /// Samples per second between keys (each one solved exactly); 0 bakes the keys only
    /// [default: the take's own, else 30].
    #[arg(long)]
    pub rate: Option<f64>,
    /// Worst relative volume error allowed in a player's linear blend of two neighbouring
    /// samples: intervals that miss by more get samples in between (0: none)
    /// [default: the take's own, else 1e-4].
    #[arg(long)]
    pub tolerance: Option<f64>,
    /// Box axis the presets act along.
    #[arg(long, default_value = "z")]
    pub axis: String,
    /// The animation's name in the file [default: the take's, else "isovol take"].
    #[arg(long)]
    pub name: Option<String>,
    /// Start from this lattice (.lattice.json) instead of a fitted one (presets only; a take
    /// file names its own).
    #[arg(long)]
    pub lattice: Option<PathBuf>,
    #[command(flatten)]
    pub fit: FitArgs,
    /// Weld tolerance for topology, relative to the bounding-box diagonal (as `deform`).
    #[arg(long, default_value_t = 0.0)]
    pub weld: f64,
    /// Axes of the volume-correcting passes: xyz, xy, z, ... or none.
    #[arg(long, default_value = "xyz")]
    pub preserve: String,
    /// `total` or `each` (every object its own volume), as `deform`.
    #[arg(long, default_value = "total")]
    pub volume: String,
    /// Also write the take that was baked (presets or bounce as keys) as .take.json.
    #[arg(long)]
    pub save_take: Option<PathBuf>,
    /// Report format.
    #[arg(long, value_enum, default_value = "text")]
    pub report: ReportArg,
    /// Threads of the CPU corrector (default: every core).
    #[arg(long)]
    pub threads: Option<usize>,
}

impl BakeArgs {
    pub fn report_json(&self) -> bool {
        self.report == ReportArg::Json
    }
}

pub fn run(args: BakeArgs) -> Result<()> {
    let threads = args.threads.unwrap_or_else(crate::common::cores);
    crate::common::thread_pool(threads)?.install(|| run_baked(args))
}

/// `FROM:TO` or `TO` (from `identity`).
fn range(text: &str, flag: &str, identity: f64) -> Result<(f64, f64)> {
    let number = |t: &str| {
        t.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| Error::InvalidArgument {
                name: flag.into(),
                message: format!("`{text}` is not FROM:TO or TO (finite numbers)"),
            })
    };
    match text.split_once(':') {
        Some((a, b)) => Ok((number(a)?, number(b)?)),
        None => Ok((identity, number(text)?)),
    }
}

/// The take the arguments ask for: a file, the bounce, or presets from their start to end.
fn take_of(args: &BakeArgs) -> Result<Take> {
    let presets = [
        (Preset::Squash, &args.squash, "--squash", 1.0),
        (Preset::Taper, &args.taper, "--taper", 1.0),
        (Preset::Twist, &args.twist, "--twist", 0.0),
        (Preset::Bend, &args.bend, "--bend", 0.0),
    ];
    let any_preset = presets.iter().any(|p| p.1.is_some());
    let sources = [args.take.is_some(), args.bounce, any_preset];
    if sources.iter().filter(|&&s| s).count() != 1 {
        return Err(Error::InvalidArgument {
            name: "--take".into(),
            message: "give one of --take FILE, --bounce, or presets (--twist, --bend, --taper, \
                      --squash)"
                .into(),
        });
    }
    let rate = args.rate.unwrap_or(DEFAULT_RATE);
    let mut take = if let Some(path) = &args.take {
        let mut take = json::from_json(&read_file(path)?)?;
        if let Some(r) = args.rate {
            take.rate = r;
        }
        take
    } else if args.bounce {
        Take::bounce(args.duration.unwrap_or(1.0 / 1.2), rate)?
    } else {
        let seconds = args.duration.unwrap_or(1.0);
        if !(seconds.is_finite() && seconds > 0.0) {
            return Err(Error::InvalidArgument {
                name: "--duration".into(),
                message: format!("{seconds} is not a positive time"),
            });
        }
        let axis = axis_arg(&args.axis)?;
        let (mut from, mut to) = (Vec::new(), Vec::new());
        for (preset, text, flag, identity) in presets {
            if let Some(text) = text {
                let (a, b) = range(text, flag, identity)?;
                from.push(PresetStep {
                    preset,
                    axis,
                    amount: a,
                });
                to.push(PresetStep {
                    preset,
                    axis,
                    amount: b,
                });
            }
        }
        let mut take = Take::new(vec![
            Key {
                time: 0.0,
                pose: Pose::Presets(from),
            },
            Key {
                time: seconds,
                pose: Pose::Presets(to),
            },
        ]);
        take.rate = rate;
        take
    };
    if take.lattice.is_none()
        && let Some(path) = &args.lattice
    {
        take.lattice = Some(lattice_json::from_json(&read_file(path)?)?);
    }
    if let Some(name) = &args.name {
        take.name = name.clone();
    }
    if let Some(t) = args.tolerance {
        take.tolerance = t;
    }
    Ok(take)
}

fn run_baked(args: BakeArgs) -> Result<()> {
    let format = output_format(&args.output)?;
    let take = take_of(&args)?;
    let asset = read_asset(&args.input, &ReadOptions { weld: args.weld })?;
    let lattice = take.lattice_for(&asset, &args.fit.options()?)?;
    let mut correction = Correction::default();
    correction.axes = parse_axes(&args.preserve)?;
    correction.volume = VolumeScope::parse(&args.volume, "--volume")?;
    let baked = bake::bake(&asset, &take, &lattice, &correction, format)?;
    let write = |path: &PathBuf, bytes: &[u8]| {
        std::fs::write(path, bytes).map_err(|source| Error::Io {
            path: path.display().to_string(),
            source,
        })
    };
    write(&args.output, &baked.bytes)?;
    if let Some(path) = &args.save_take {
        let mut saved = take.clone();
        saved.lattice = Some(lattice);
        write(path, json::to_json(&saved).as_bytes())?;
    }
    let r = &baked.report;
    if args.report_json() {
        let mut v = serde_json::to_value(r).unwrap_or_default();
        v["output"] = args.output.display().to_string().into();
        v["vertices"] = asset.surface().vertex_count().into();
        v["stored_vertices"] = asset.stored().vertex_count().into();
        println!("{}", serde_json::to_string_pretty(&v).unwrap_or_default());
    } else {
        let last = r.times.last().copied().unwrap_or(0.0);
        println!(
            "take        {} keys, {} samples over {last:.3} s ({} stored vertices each)",
            r.keys,
            r.samples,
            asset.stored().vertex_count()
        );
        println!("volume      reference {:.9e}", r.reference_volume);
        println!(
            "samples     worst relative volume error {:.3e} (each solved exactly)",
            r.worst_sample_error
        );
        println!(
            "blends      worst relative volume error {:.3e} at {:.3} s (a player's linear \
             blend of two neighbouring samples)",
            r.worst_blend_error, r.worst_blend_time
        );
        if r.folded_samples > 0 {
            println!(
                "warning     the lattice folds in {} samples (the mesh turns inside out there)",
                r.folded_samples
            );
        }
        println!(
            "time        solve {:.1} ms, measure {:.1} ms, write {:.1} ms",
            r.solve_ms, r.measure_ms, r.write_ms
        );
        println!("wrote       {} ({} bytes)", args.output.display(), r.bytes);
    }
    Ok(())
}
