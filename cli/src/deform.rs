//! `isovol deform` and `isovol demo`.

use std::path::PathBuf;

use clap::{Args, ValueEnum};
use isovol::corrector::{
    Correction, Deformer, NodeWeights, PointConstraint, SurfacePoint, VolumeScope, parse_axes,
};
use isovol::ffd::{Lattice, LatticeOptions, json, presets};
use isovol::mesh::TriMesh;
use isovol::mesh::io::{Asset, MeshFormat, ReadOptions, read_asset, read_mesh_bytes, write_mesh};
use isovol::spline::{BasisFamily, BasisKind, KnotKind};
use isovol::{Axis, Error, Result};

use crate::common::{BUNNY_OFF, ReportArg};
use crate::parse;
use crate::report::print_text;

#[derive(Args)]
pub struct DeformArgs {
    /// Input mesh (.glb .gltf .obj .stl .ply .off).
    pub input: PathBuf,
    /// Output mesh; the format follows the extension. A glTF input written as .glb/.gltf keeps
    /// its whole document (nodes, materials, textures, UVs, skins, animations); other outputs
    /// keep the input's vertex layout.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Weld tolerance for topology, relative to the bounding-box diagonal: vertices stored
    /// apart only by their attributes (UV seams, hard normals) are one surface vertex. 0 welds
    /// bitwise-equal positions only.
    #[arg(long, default_value_t = 0.0)]
    pub weld: f64,
    /// Start from this lattice (.lattice.json) instead of a fitted rest lattice.
    #[arg(long)]
    pub lattice: Option<PathBuf>,
    /// Twist by this many degrees about the box axis given by --axis.
    #[arg(long, allow_negative_numbers = true)]
    pub twist: Option<f64>,
    /// Bend the box along --axis by this many degrees.
    #[arg(long, allow_negative_numbers = true)]
    pub bend: Option<f64>,
    /// Taper the cross-section along --axis to this factor at the far end.
    #[arg(long)]
    pub taper: Option<f64>,
    /// Squash (< 1) or stretch (> 1) along --axis by this factor.
    #[arg(long)]
    pub squash: Option<f64>,
    /// Box axis the presets act along.
    #[arg(long, default_value = "z")]
    pub axis: String,
    #[command(flatten)]
    pub fit: FitArgs,
    /// Axes of the volume-correcting passes, in order: xyz, xy, z, zx, ... or none.
    #[arg(long, default_value = "xyz")]
    pub preserve: String,
    /// Move the surface point nearest to the first point to the second: "x,y,z->x,y,z".
    /// Repeatable.
    #[arg(long, allow_hyphen_values = true)]
    pub drag: Vec<String>,
    /// Local correction: falloff:RADIUS[@x,y,z] (centre defaults to the first drag's source).
    #[arg(long)]
    pub weights: Option<String>,
    /// Fix lattice nodes so the correction leaves them where the lattice put them:
    /// `AXIS:LO..HI` fixes the node layers with index LO..=HI along AXIS (e.g. `z:0..1`, the two
    /// bottom layers). Repeatable.
    #[arg(long)]
    pub fix: Vec<String>,
    /// Whose volume is kept when the mesh has several objects (vertex-connected components):
    /// `total` (the sum: objects may trade volume; every backend) or `each` (every object its
    /// own; CPU only).
    #[arg(long, default_value = "total")]
    pub volume: String,
    /// Volume to keep (default: the input mesh's volume).
    #[arg(long)]
    pub reference_volume: Option<f64>,
    /// Write the corrected lattice (the one that produces the output) as .lattice.json.
    #[arg(long)]
    pub save_lattice: Option<PathBuf>,
    /// Report format.
    #[arg(long, value_enum, default_value = "text")]
    pub report: ReportArg,
    /// Where the pipeline runs: the f64 CPU corrector, or the wgpu compute pipeline (f32).
    #[arg(long, value_enum, default_value = "cpu")]
    pub backend: crate::Backend,
    /// Threads of the CPU corrector (default: every core); the output is bit-identical for
    /// every count.
    #[arg(long)]
    pub threads: Option<usize>,
}

/// How a lattice is fitted to the mesh when none is given.
#[derive(Args)]
pub struct FitArgs {
    /// Control points per axis: N or NU,NV,NW (for a fitted lattice).
    #[arg(long, default_value = "10")]
    pub dims: String,
    /// Basis of a fitted lattice.
    #[arg(long, value_enum, default_value = "bspline")]
    pub basis: BasisArg,
    /// B-spline degree: D or DU,DV,DW.
    #[arg(long, default_value = "3")]
    pub degree: String,
    /// B-spline knot layout.
    #[arg(long, value_enum, default_value = "uniform")]
    pub knots: KnotsArg,
    /// Margin of a fitted lattice box around the mesh, as a fraction of its largest extent.
    #[arg(long, default_value_t = 0.05)]
    pub margin: f64,
}

impl FitArgs {
    /// The lattice these options fit around `mesh`'s bounding box.
    pub fn options(&self) -> Result<LatticeOptions> {
        let mut options = LatticeOptions::default();
        options.dims = parse::triple(&self.dims, "--dims")?;
        options.degree = parse::triple(&self.degree, "--degree")?;
        options.margin = self.margin;
        options.basis = BasisKind::of(self.basis.into(), self.knots.into());
        Ok(options)
    }
}

impl DeformArgs {
    pub fn report_json(&self) -> bool {
        self.report == ReportArg::Json
    }
}

pub fn axis_arg(text: &str) -> Result<Axis> {
    let mut chars = text.trim().chars();
    match (chars.next().and_then(Axis::from_char), chars.next()) {
        (Some(a), None) => Ok(a),
        _ => Err(Error::InvalidArgument {
            name: "--axis".into(),
            message: format!("`{text}` is not x, y or z"),
        }),
    }
}

/// `--basis`: [`BasisFamily`] by its name.
#[derive(Clone, Copy, ValueEnum)]
pub enum BasisArg {
    /// B-spline (degree and knots given separately: --degree, --knots).
    Bspline,
    /// Bernstein / Bézier (degree = points − 1).
    Bernstein,
}

impl From<BasisArg> for BasisFamily {
    fn from(b: BasisArg) -> BasisFamily {
        match b {
            BasisArg::Bspline => BasisFamily::Bspline,
            BasisArg::Bernstein => BasisFamily::Bernstein,
        }
    }
}

/// `--knots`: [`KnotKind`] by its name.
#[derive(Clone, Copy, ValueEnum)]
pub enum KnotsArg {
    /// Uniform knots with spacing `1/(n-d)`, the domain `[t_d, t_n] = [0, 1]`: every basis
    /// function is a translate of one (the paper's uniform cubic B-spline). The outer control
    /// points lie outside the box.
    Uniform,
    /// `d+1`-fold end knots and uniform interior knots: the lattice's outer control points lie on
    /// the box faces.
    Clamped,
}

impl From<KnotsArg> for KnotKind {
    fn from(k: KnotsArg) -> KnotKind {
        match k {
            KnotsArg::Uniform => KnotKind::Uniform,
            KnotsArg::Clamped => KnotKind::Clamped,
        }
    }
}

fn fitted_lattice(mesh: &TriMesh, args: &DeformArgs) -> Result<Lattice> {
    let (lo, hi) = mesh
        .bounds()
        .ok_or_else(|| Error::InvalidMesh("the mesh has no vertices".into()))?;
    Lattice::fit(lo, hi, &args.fit.options()?)
}

pub fn read_file(path: &PathBuf) -> Result<String> {
    std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.display().to_string(),
        source,
    })
}

pub fn run(args: DeformArgs) -> Result<()> {
    let threads = args.threads.unwrap_or_else(crate::common::cores);
    crate::common::thread_pool(threads)?.install(|| deform(args))
}

fn deform(args: DeformArgs) -> Result<()> {
    let asset = read_asset(&args.input, &ReadOptions { weld: args.weld })?;
    let mesh = asset.surface();
    let mut lattice = match &args.lattice {
        Some(path) => json::from_json(&read_file(path)?)?,
        None => fitted_lattice(mesh, &args)?,
    };
    let axis = axis_arg(&args.axis)?;
    for (flag, v) in [
        ("--twist", args.twist),
        ("--bend", args.bend),
        ("--taper", args.taper),
        ("--squash", args.squash),
    ] {
        if let Some(v) = v
            && !v.is_finite()
        {
            return Err(Error::InvalidArgument {
                name: flag.into(),
                message: format!("{v} is not finite"),
            });
        }
    }
    if let Some(f) = args.squash {
        presets::squash(&mut lattice, axis, f);
    }
    if let Some(f) = args.taper {
        presets::taper(&mut lattice, axis, f);
    }
    if let Some(d) = args.twist {
        presets::twist(&mut lattice, axis, d);
    }
    if let Some(d) = args.bend {
        presets::bend(&mut lattice, axis, d);
    }

    let mut correction = Correction::default();
    correction.axes = parse_axes(&args.preserve)?;
    correction.reference_volume = args.reference_volume;
    correction.volume = VolumeScope::parse(&args.volume, "--volume")?;
    let mut drag_sources = Vec::new();
    for text in &args.drag {
        let (from, to) = parse::drag(text)?;
        let source = SurfacePoint::closest(mesh, from)?;
        drag_sources.push(source.position(mesh, &mesh.positions)?);
        correction
            .constraints
            .push(PointConstraint { source, target: to });
    }
    if let Some(w) = &args.weights {
        let (radius, center) = parse::falloff(w)?;
        let center =
            center
                .or(drag_sources.first().copied())
                .ok_or_else(|| Error::InvalidArgument {
                    name: "--weights".into(),
                    message: "falloff needs a centre: give falloff:RADIUS@x,y,z or a --drag".into(),
                })?;
        correction.weights = Some(NodeWeights::falloff(&lattice, center, radius)?);
    }
    if !args.fix.is_empty() {
        let mut mask = vec![false; lattice.node_count()];
        for text in &args.fix {
            let (axis, lo, hi) = parse::fix_range(text)?;
            for (n, m) in mask.iter_mut().enumerate() {
                let index = lattice.ijk(n)[axis.index()];
                *m |= (lo..=hi).contains(&index);
            }
        }
        let base = correction
            .weights
            .take()
            .unwrap_or_else(|| NodeWeights::uniform(lattice.node_count()));
        correction.weights = Some(base.with_fixed(&mask)?);
    }

    if args.backend == crate::Backend::Gpu {
        return run_gpu(&args, &asset, &lattice, &correction);
    }
    let mut deformer = Deformer::new(mesh, &lattice)?;
    let solution = deformer.solve(&lattice, &correction)?;
    write_outputs(&args, &asset, &solution.positions, &solution.lattice)?;
    let r = &solution.report;
    // Vertices where the corrected lattice folds (Jacobian determinant ≤ 0), per lattice cell.
    let folded = deformer.fold_check(&solution.lattice)?.folded.len();
    if args.report_json() {
        let mut v = serde_json::to_value(r).unwrap_or_default();
        v["folded_vertices"] = folded.into();
        v["vertices"] = mesh.vertex_count().into();
        v["stored_vertices"] = asset.stored().vertex_count().into();
        v["faces"] = mesh.face_count().into();
        v["output"] = args.output.display().to_string().into();
        v["drag_sources"] = drag_sources
            .iter()
            .map(|p| p.to_array().to_vec())
            .collect::<Vec<_>>()
            .into();
        println!("{}", serde_json::to_string_pretty(&v).unwrap_or_default());
    } else {
        print_text(r, mesh.vertex_count(), mesh.face_count());
        if folded > 0 {
            println!(
                "warning     the lattice folds at {folded} vertices (Jacobian determinant <= 0): \
                 the mesh turns inside out there"
            );
        }
        for (k, (text, source)) in args.drag.iter().zip(&drag_sources).enumerate() {
            let (from, _) = parse::drag(text)?;
            println!(
                "drag {k}      source on the surface {:?} ({:.3e} from the given point)",
                source.to_array(),
                source.distance(from)
            );
        }
        println!("wrote       {}", args.output.display());
    }
    Ok(())
}

/// Writes the deformed asset to `-o`, and the corrected lattice to `--save-lattice` if given.
fn write_outputs(
    args: &DeformArgs,
    asset: &Asset,
    positions: &[isovol::DVec3],
    lattice: &Lattice,
) -> Result<()> {
    asset.write(positions, &args.output)?;
    if let Some(path) = &args.save_lattice {
        std::fs::write(path, json::to_json(lattice)).map_err(|source| Error::Io {
            path: path.display().to_string(),
            source,
        })?;
    }
    Ok(())
}

/// `deform --backend gpu`: the same job on the wgpu pipeline; the report's corrected volume is
/// measured on the CPU in f64 from the read-back positions.
fn run_gpu(
    args: &DeformArgs,
    asset: &Asset,
    lattice: &Lattice,
    correction: &Correction,
) -> Result<()> {
    let mesh = asset.surface();
    let ctx = crate::gpu_process::open()?;
    // Never dropped, as the device (see gpu_process).
    let mut gpu = std::mem::ManuallyDrop::new(isovol::gpu::GpuDeformer::new(
        &ctx.device,
        &ctx.queue,
        mesh,
        lattice,
    )?);
    // Testing hook (tests/cli.rs): `ISOVOL_TEST_GPU_FAULT=<vertex>:<offset>` perturbs the GPU's
    // update kernel, so that the refusal of an inaccurate frame can be checked end to end.
    if let Some((v, o)) = std::env::var("ISOVOL_TEST_GPU_FAULT")
        .ok()
        .as_deref()
        .and_then(|s| s.split_once(':'))
        && let (Ok(vertex), Ok(offset)) = (v.parse(), o.parse())
    {
        gpu.set_fault_for_testing(Some(isovol::gpu::GpuFault { vertex, offset }));
    }
    // An inaccurate frame is an error (exit 2): nothing is written.
    let solution = pollster::block_on(gpu.solve(lattice, correction))?;
    write_outputs(args, asset, &solution.positions, &solution.lattice)?;
    let r = &solution.report;
    let folded = solution.lattice.fold_count(&mesh.positions);
    let adapter = format!(
        "{} ({:?}, {:?})",
        ctx.adapter.name, ctx.adapter.backend, ctx.adapter.device_type
    );
    if args.report_json() {
        let mut v = serde_json::to_value(r).unwrap_or_default();
        v["backend"] = "gpu".into();
        v["folded_vertices"] = folded.into();
        v["adapter"] = adapter.into();
        v["vertices"] = mesh.vertex_count().into();
        v["stored_vertices"] = asset.stored().vertex_count().into();
        v["faces"] = mesh.face_count().into();
        v["output"] = args.output.display().to_string().into();
        println!("{}", serde_json::to_string_pretty(&v).unwrap_or_default());
    } else {
        println!("backend     gpu: {adapter}");
        println!(
            "mesh        {} vertices, {} faces",
            mesh.vertex_count(),
            mesh.face_count()
        );
        println!("volume      rest       {}", r.rest_volume);
        println!("            reference  {}", r.reference_volume);
        println!("            plain FFD  {}  (GPU, f32)", r.plain_volume);
        println!(
            "            corrected  {}  (read back, measured in f64)",
            r.corrected_volume
        );
        println!("            relative error {:.3e}", r.relative_error);
        if folded > 0 {
            println!(
                "warning     the lattice folds at {folded} vertices (Jacobian determinant <= 0)"
            );
        }
        if !correction.constraints.is_empty() {
            println!("drags       max residual {:.3e}", r.constraint_residual);
        }
        if let Some(stages) = &r.stages {
            let stages: Vec<String> = stages
                .named()
                .iter()
                .filter(|(_, ms)| *ms > 0.0)
                .map(|(n, ms)| format!("{n} {ms:.3}"))
                .collect();
            println!("GPU time    {} ms", stages.join(", "));
        }
        println!("wrote       {}", args.output.display());
    }
    Ok(())
}

/// The embedded default mesh: the Stanford bunny (public domain, npm `bunny@1.0.1`).

#[derive(Args)]
pub struct DemoArgs {
    /// Also write the corrected mesh here (format from the extension).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
}

pub fn demo(args: DemoArgs) -> Result<()> {
    let mesh = read_mesh_bytes(BUNNY_OFF, MeshFormat::Off)?;
    let (lo, hi) = mesh
        .bounds()
        .ok_or_else(|| Error::Internal("empty bunny".into()))?;
    let mut lattice = Lattice::fit(lo, hi, &LatticeOptions::default())?;
    presets::squash(&mut lattice, Axis::V, 0.6);
    presets::twist(&mut lattice, Axis::V, 90.0);
    let mut deformer = Deformer::new(&mesh, &lattice)?;
    println!(
        "isovol demo: Stanford bunny, 10x10x10 uniform cubic B-spline lattice, squash 0.6 + twist 90 deg about y\n"
    );
    for axes in ["xyz", "xz", "none"] {
        let correction = Correction::default().with_axes(axes)?;
        let s = deformer.solve(&lattice, &correction)?;
        println!("--preserve {axes}");
        print_text(&s.report, mesh.vertex_count(), mesh.face_count());
        println!();
        if axes == "xyz"
            && let Some(path) = &args.output
        {
            write_mesh(
                &TriMesh {
                    positions: s.positions,
                    triangles: mesh.triangles.clone(),
                },
                path,
            )?;
            println!("wrote {}\n", path.display());
        }
    }
    Ok(())
}
