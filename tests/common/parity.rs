//! The GPU parity matrix: one table of cases, each run through the f64 CPU [`Deformer`] and the
//! `GpuDeformer` by every GPU backend under test — native Vulkan (lavapipe in CI, `tests/gpu.rs`)
//! and WebGPU in Chromium and Firefox (`tests/gpu_browser.rs`) — and compared with numbers
//! measured here, from the output positions, never taken from the backends' reports.
//!
//! A module of `tests/common`, so that both test binaries run this very table.

use std::rc::Rc;

use isovol::corrector::{Correction, NodeWeights, PointConstraint, Solution, SurfacePoint};
use isovol::ffd::{Frame, Lattice, LatticeOptions, presets};
use isovol::mesh::TriMesh;
use isovol::mesh::primitives::{icosphere, torus};
use isovol::spline::{BasisKind, KnotKind};
use isovol::{Axis, DMat3, DVec3, Error};

use crate::common::{all_lattice_options, diagonal, fit, max_distance};

/// GPU positions may differ from the CPU's by this much × the bounding-box diagonal.
pub const POSITION_TOLERANCE: f64 = 1e-6;
/// The GPU output's volume, measured in f64 from its positions, may miss the reference by this
/// much (relative).
pub const VOLUME_TOLERANCE: f64 = 1e-6;
/// The GPU's own (f32) measurement of the plain FFD's volume, relative to an f64 one.
pub const PLAIN_VOLUME_TOLERANCE: f64 = 1e-5;

/// The Stanford bunny (1,839 vertices, closed), embedded so the browser runs have it too.
pub const BUNNY_OFF: &[u8] = include_bytes!("../../assets/bunny.off");

/// One input: a mesh, the user's (deformed) lattice and the correction asked for.
pub struct Case {
    pub name: String,
    pub mesh: Rc<TriMesh>,
    pub lattice: Lattice,
    pub correction: Correction,
}

/// A compared case, for the printed table.
pub struct Row {
    pub name: String,
    pub vertices: usize,
    /// `ok`, or the error code both backends returned.
    pub outcome: String,
    /// Max |gpu − cpu| over the diagonal.
    pub position: f64,
    /// The GPU output's relative volume error (against the reference, or against the CPU's
    /// output volume without volume axes), f64 from its positions.
    pub gpu_volume: f64,
    /// The same for the CPU output.
    pub cpu_volume: f64,
}

fn bunny() -> TriMesh {
    let format = isovol::mesh::io::MeshFormat::detect(BUNNY_OFF, Some("bunny.off")).unwrap();
    isovol::mesh::io::read_mesh_bytes(BUNNY_OFF, format).unwrap()
}

/// Two disjoint spheres: one mesh, two shells.
fn two_shells() -> TriMesh {
    let a = icosphere(8, 0.8, DVec3::new(-1.2, 0.0, 0.1));
    let b = icosphere(6, 0.5, DVec3::new(1.0, 0.3, -0.2));
    let offset = a.positions.len() as u32;
    let mut positions = a.positions;
    positions.extend(b.positions);
    let mut triangles = a.triangles;
    triangles.extend(b.triangles.iter().map(|t| t.map(|i| i + offset)));
    TriMesh::new(positions, triangles).unwrap()
}

/// A torus with every face reversed: negative signed volume, normals pointing in.
fn inside_out() -> TriMesh {
    let t = torus(1.0, 0.4, 40, 20);
    let triangles = t.triangles.iter().map(|&[a, b, c]| [a, c, b]).collect();
    TriMesh::new(t.positions, triangles).unwrap()
}

/// A bipyramid over a 300-gon: its two apices have valence 300 (long incident-face loops).
fn high_valence() -> TriMesh {
    let n = 300u32;
    let mut positions: Vec<DVec3> = (0..n)
        .map(|i| {
            let t = std::f64::consts::TAU * f64::from(i) / f64::from(n);
            DVec3::new(t.cos(), 0.15 * (3.0 * t).sin(), t.sin())
        })
        .collect();
    positions.push(DVec3::new(0.05, 1.2, 0.0));
    positions.push(DVec3::new(-0.05, -0.9, 0.1));
    let (top, bottom) = (n, n + 1);
    let mut triangles = Vec::new();
    for i in 0..n {
        let j = (i + 1) % n;
        triangles.push([i, top, j]);
        triangles.push([j, bottom, i]);
    }
    TriMesh::new(positions, triangles).unwrap()
}

/// The box of `mesh` in the orthonormal `axes` (any handedness), grown by 2 % per side.
fn oriented_frame(mesh: &TriMesh, axes: [DVec3; 3]) -> Frame {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for p in &mesh.positions {
        let q = DVec3::new(p.dot(axes[0]), p.dot(axes[1]), p.dot(axes[2]));
        lo = lo.min(q);
        hi = hi.max(q);
    }
    let pad = (hi - lo) * 0.02;
    let (lo, hi) = (lo - pad, hi + pad);
    Frame {
        origin: axes[0] * lo.x + axes[1] * lo.y + axes[2] * lo.z,
        axes,
        size: hi - lo,
    }
}

fn cubic(frame: Frame, dims: usize) -> Lattice {
    Lattice::new(
        frame,
        [dims; 3],
        BasisKind::BSpline(KnotKind::Uniform),
        [3; 3],
    )
    .unwrap()
}

/// Squash along v and twist about it: changes the volume by tens of percent.
fn mixed(lattice: &mut Lattice) {
    presets::squash(lattice, Axis::V, 0.7);
    presets::twist(lattice, Axis::V, 80.0);
}

/// A 5³ uniform cubic lattice in `frame`, squashed and twisted ([`mixed`]).
fn mixed_in(frame: Frame) -> Lattice {
    let mut l = cubic(frame, 5);
    mixed(&mut l);
    l
}

/// A 5³ uniform cubic lattice in `frame` with its top layer sheared ([`shear_top`]).
fn sheared_in(frame: Frame) -> Lattice {
    let mut l = cubic(frame, 5);
    shear_top(&mut l);
    l
}

/// Moves the top layer (largest j) along the frame's first axis by 15 % of the box.
fn shear_top(lattice: &mut Lattice) {
    let frame = *lattice.frame();
    let top = lattice.dims()[1] - 1;
    for n in 0..lattice.node_count() {
        if lattice.ijk(n)[1] == top {
            lattice.points_mut()[n] += frame.axes[0] * 0.15 * frame.size.x;
        }
    }
}

fn drag(mesh: &TriMesh, v: u32, scale: f64) -> PointConstraint {
    let p = mesh.positions[v as usize];
    PointConstraint {
        source: SurfacePoint::Vertex(v),
        target: p + (p - mesh.centroid()) * scale,
    }
}

fn pin(mesh: &TriMesh, v: u32) -> PointConstraint {
    PointConstraint {
        source: SurfacePoint::Vertex(v),
        target: mesh.positions[v as usize],
    }
}

fn case(name: impl Into<String>, mesh: &Rc<TriMesh>, lattice: Lattice, c: Correction) -> Case {
    Case {
        name: name.into(),
        mesh: mesh.clone(),
        lattice,
        correction: c,
    }
}

fn axes(list: &str) -> Correction {
    Correction::default().with_axes(list).unwrap()
}

/// The whole table. `real` adds meshes read from disk (natively: `data/meshes/`), each under a
/// fitted and a partial lattice.
pub fn cases(real: &[(String, TriMesh)]) -> Vec<Case> {
    let sphere = Rc::new(icosphere(12, 1.0, DVec3::new(0.2, -0.1, 0.3)));
    let ring = Rc::new(torus(1.0, 0.35, 48, 24));
    let bunny = Rc::new(bunny());
    let mut out = Vec::new();
    let fitted = |mesh: &TriMesh, o: &LatticeOptions| {
        let mut l = fit(mesh, o);
        mixed(&mut l);
        l
    };
    let default = LatticeOptions::default();

    // Every basis, fitted around the mesh.
    for (name, o) in all_lattice_options(5) {
        out.push(case(
            format!("fit {name}"),
            &sphere,
            fitted(&sphere, &o),
            Correction::default(),
        ));
    }
    let mut o = LatticeOptions::default();
    o.basis = BasisKind::Bernstein;
    o.dims = [8, 8, 8];
    out.push(case(
        "fit bernstein 8x8x8 (GPU limit)",
        &sphere,
        fitted(&sphere, &o),
        Correction::default(),
    ));
    out.push(case(
        "fit torus",
        &ring,
        fitted(&ring, &default),
        Correction::default(),
    ));
    out.push(case(
        "fit bunny",
        &bunny,
        fitted(&bunny, &default),
        Correction::default(),
    ));

    // User lattices that do not cover the mesh, or are oriented against it.
    let world = [DVec3::X, DVec3::Y, DVec3::Z];
    let partial = |mesh: &TriMesh| {
        let mut frame = oriented_frame(mesh, world);
        frame.size.y *= 0.6;
        sheared_in(frame)
    };
    out.push(case(
        "partial: box 60 % along y, top layer sheared (bunny)",
        &bunny,
        partial(&bunny),
        Correction::default(),
    ));
    out.push(case(
        "partial: box 60 % along y, top layer sheared (sphere)",
        &sphere,
        partial(&sphere),
        Correction::default(),
    ));
    out.push(case(
        "partial: box 60 % along y, axes z",
        &bunny,
        partial(&bunny),
        axes("z"),
    ));
    let offset = |mesh: &TriMesh| {
        let mut frame = oriented_frame(mesh, world);
        frame.origin += DVec3::new(0.45 * frame.size.x, -0.2 * frame.size.y, 0.0);
        let mut l = cubic(frame, 6);
        mixed(&mut l);
        l
    };
    out.push(case(
        "offset box, half the mesh outside",
        &sphere,
        offset(&sphere),
        Correction::default(),
    ));
    out.push(case(
        "offset box, torus",
        &ring,
        offset(&ring),
        Correction::default(),
    ));
    let r = DMat3::from_axis_angle(DVec3::new(1.0, 1.0, 0.3).normalize(), 0.6);
    let rotated = [r.x_axis, r.y_axis, r.z_axis];
    out.push(case(
        "rotated frame",
        &bunny,
        mixed_in(oriented_frame(&bunny, rotated)),
        Correction::default(),
    ));
    out.push(case(
        "rotated frame, partial",
        &sphere,
        {
            let mut frame = oriented_frame(&sphere, rotated);
            frame.size.z *= 0.55;
            sheared_in(frame)
        },
        Correction::default(),
    ));
    let mirrored = [r.x_axis, r.y_axis, -r.z_axis];
    out.push(case(
        "left-handed frame",
        &bunny,
        mixed_in(oriented_frame(&bunny, mirrored)),
        Correction::default(),
    ));
    out.push(case(
        "left-handed frame, partial, axes yx",
        &ring,
        {
            let mut frame = oriented_frame(&ring, mirrored);
            frame.size.y *= 0.7;
            sheared_in(frame)
        },
        axes("yx"),
    ));
    out.push(case(
        "box outside the mesh (no vertex inside)",
        &sphere,
        {
            let mut frame = oriented_frame(&sphere, world);
            frame.origin += DVec3::new(3.0 * frame.size.x, 0.0, 0.0);
            mixed_in(frame)
        },
        Correction::default(),
    ));

    // Every axis subset, in every order (and none).
    let base = fitted(&sphere, &default);
    for list in [
        "", "x", "y", "z", "xy", "yx", "xz", "zx", "yz", "zy", "xyz", "xzy", "yxz", "yzx", "zxy",
        "zyx",
    ] {
        out.push(case(
            format!("axes \"{list}\""),
            &sphere,
            base.clone(),
            axes(list),
        ));
    }

    // Drags: vertices, a face point, pins, on all axes or a subset, eight at once (GPU limit).
    let mut c = Correction::default();
    c.constraints = vec![drag(&sphere, 7, 0.1), drag(&sphere, 400, -0.05)];
    out.push(case("vertex drags", &sphere, base.clone(), c.clone()));
    c.axes = vec![Axis::W];
    out.push(case("vertex drags, axes z", &sphere, base.clone(), c));
    let face = SurfacePoint::Face {
        face: 123,
        bary: [0.2, 0.3, 0.5],
    };
    let mut c = Correction::default();
    c.constraints.push(PointConstraint {
        source: face,
        target: face.position(&sphere, &sphere.positions).unwrap() + DVec3::new(0.1, 0.05, -0.08),
    });
    out.push(case("face + barycentric drag", &sphere, base.clone(), c));
    let mut c = Correction::default();
    c.constraints = vec![pin(&bunny, 10), pin(&bunny, 900), drag(&bunny, 1500, 0.08)];
    out.push(case(
        "two pins and a drag (bunny)",
        &bunny,
        fitted(&bunny, &default),
        c,
    ));
    let mut c = Correction::default();
    c.constraints = (0..8).map(|k| drag(&sphere, k * 171 + 5, 0.05)).collect();
    out.push(case("eight drags", &sphere, base.clone(), c));
    let mut c = Correction::default();
    c.axes.clear();
    c.constraints = vec![drag(&sphere, 7, 0.1), pin(&sphere, 300)];
    out.push(case(
        "drag and pin, no volume axes",
        &sphere,
        base.clone(),
        c,
    ));
    let mut c = Correction::default();
    c.constraints = vec![drag(&sphere, 7, 0.1), drag(&sphere, 7, 0.1)];
    out.push(case(
        "the same vertex dragged twice (dependent)",
        &sphere,
        base.clone(),
        c,
    ));
    let mut c = Correction::default();
    c.constraints = vec![drag(&bunny, 1500, 0.05)];
    out.push(case(
        "drag on a partial lattice",
        &bunny,
        partial(&bunny),
        c,
    ));

    // Weights: falloff, a fixed mask, both; everything fixed.
    let nodes = base.node_count();
    let falloff = NodeWeights::falloff(&base, DVec3::new(0.2, 0.9, 0.3), 0.8).unwrap();
    let mask: Vec<bool> = (0..nodes).map(|n| base.ijk(n)[2] < 2).collect();
    for (name, w) in [
        ("falloff weights", falloff.clone()),
        (
            "fixed mask",
            NodeWeights::uniform(nodes).with_fixed(&mask).unwrap(),
        ),
        (
            "falloff + fixed mask + drag",
            falloff.with_fixed(&mask).unwrap(),
        ),
        (
            "every node fixed (degenerate)",
            NodeWeights::uniform(nodes)
                .with_fixed(&vec![true; nodes])
                .unwrap(),
        ),
    ] {
        let mut c = Correction::default();
        if name.contains("drag") {
            c.constraints.push(drag(&sphere, 600, 0.05));
        }
        c.weights = Some(w);
        out.push(case(name, &sphere, base.clone(), c));
    }

    // A reference volume other than the rest volume.
    let mut c = Correction::default();
    c.reference_volume = Some(1.1 * sphere.signed_volume());
    out.push(case(
        "reference volume 1.1 × rest",
        &sphere,
        base.clone(),
        c,
    ));

    // Meshes that stress the set-up: several shells, inside out, high valence.
    for (name, mesh) in [
        ("two shells", two_shells()),
        ("inside-out torus", inside_out()),
        ("valence-300 apices", high_valence()),
    ] {
        let mesh = Rc::new(mesh);
        out.push(case(
            name,
            &mesh,
            fitted(&mesh, &default),
            Correction::default(),
        ));
        out.push(case(
            format!("{name}, partial"),
            &mesh,
            partial(&mesh),
            Correction::default(),
        ));
    }

    for (name, mesh) in real {
        let mesh = Rc::new(mesh.clone());
        out.push(case(
            format!("{name}, fitted"),
            &mesh,
            fitted(&mesh, &default),
            Correction::default(),
        ));
        out.push(case(
            format!("{name}, partial"),
            &mesh,
            partial(&mesh),
            Correction::default(),
        ));
    }
    out
}

/// `value > bound`, and NaN exceeds every bound.
fn exceeds(value: f64, bound: f64) -> bool {
    value.is_nan() || value > bound
}

fn relative(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
}

fn same_error(a: &Error, b: &Error) -> bool {
    match (a, b) {
        (Error::Degenerate { kind: ka, .. }, Error::Degenerate { kind: kb, .. }) => {
            std::mem::discriminant(ka) == std::mem::discriminant(kb)
        }
        _ => a.code() == b.code(),
    }
}

/// Compares one case's CPU and GPU results; `Err` says what disagrees.
pub fn compare(
    case: &Case,
    cpu: isovol::Result<Solution>,
    gpu: isovol::Result<isovol::gpu::GpuSolution>,
) -> Result<Row, String> {
    let mesh = &*case.mesh;
    let mut row = Row {
        name: case.name.clone(),
        vertices: mesh.vertex_count(),
        outcome: String::new(),
        position: f64::NAN,
        gpu_volume: f64::NAN,
        cpu_volume: f64::NAN,
    };
    let (c, g) = match (cpu, gpu) {
        (Err(a), Err(b)) if same_error(&a, &b) => {
            row.outcome = format!("error {}", a.code());
            return Ok(row);
        }
        (Err(a), Err(b)) => return Err(format!("CPU: {a}; GPU, another error: {b}")),
        (Err(a), Ok(_)) => return Err(format!("CPU refused it ({a}), the GPU accepted it")),
        (Ok(_), Err(b)) => return Err(format!("the GPU refused what the CPU accepts: {b}")),
        (Ok(c), Ok(g)) => (c, g),
    };
    row.outcome = "ok".into();
    let diag = diagonal(mesh);
    let centre = mesh.centroid();
    let volume = |p: &[DVec3]| isovol::mesh::signed_volume(p, &mesh.triangles, centre);
    row.position = max_distance(&c.positions, &g.positions) / diag;
    let (vc, vg) = (volume(&c.positions), volume(&g.positions));
    let reference = if case.correction.axes.is_empty() {
        vc
    } else {
        case.correction
            .reference_volume
            .unwrap_or_else(|| volume(&mesh.positions))
    };
    row.cpu_volume = relative(vc, reference);
    row.gpu_volume = relative(vg, reference);
    let mut problems = Vec::new();
    if exceeds(row.position, POSITION_TOLERANCE) {
        problems.push(format!(
            "positions differ by {:.2e} × diagonal",
            row.position
        ));
    }
    if exceeds(row.gpu_volume, VOLUME_TOLERANCE) {
        problems.push(format!("GPU volume error {:.2e}", row.gpu_volume));
    }
    // The plain FFD's volume, recomputed from the plain positions.
    let plain = isovol::corrector::Deformer::new(mesh, &case.lattice)
        .and_then(|mut d| d.deform(&case.lattice))
        .map(|p| volume(&p))
        .map_err(|e| e.to_string())?;
    if exceeds(relative(c.report.plain_volume, plain), 1e-12) {
        problems.push(format!(
            "CPU plain volume {} is not the plain FFD's {plain}",
            c.report.plain_volume
        ));
    }
    if exceeds(
        relative(g.report.plain_volume, plain),
        PLAIN_VOLUME_TOLERANCE,
    ) {
        problems.push(format!(
            "GPU plain volume {} is not the plain FFD's {plain}",
            g.report.plain_volume
        ));
    }
    for (k, d) in case.correction.constraints.iter().enumerate() {
        let reached = d.source.position(mesh, &g.positions).unwrap();
        let miss = reached.distance(d.target) / diag;
        if exceeds(miss, POSITION_TOLERANCE) {
            problems.push(format!("GPU drag {k} missed by {miss:.2e} × diagonal"));
        }
    }
    let lattice = max_distance(c.lattice.points(), g.lattice.points()) / diag;
    if exceeds(lattice, 10.0 * POSITION_TOLERANCE) {
        problems.push(format!(
            "corrected lattices differ by {lattice:.2e} × diagonal"
        ));
    }
    if problems.is_empty() {
        Ok(row)
    } else {
        Err(problems.join("; "))
    }
}

/// Prints the table (Markdown) and fails with every disagreement at once.
pub fn finish(backend: &str, results: Vec<(String, Result<Row, String>)>, log: impl Fn(&str)) {
    log(&format!(
        "\nparity matrix on {backend}: {} cases\n\n| case | vertices | outcome | max |gpu − cpu| / diag | GPU volume error | CPU volume error |\n|---|---:|---|---:|---:|---:|",
        results.len()
    ));
    let mut failures = Vec::new();
    for (name, r) in &results {
        match r {
            Ok(row) => log(&format!(
                "| {} | {} | {} | {:.1e} | {:.1e} | {:.1e} |",
                row.name, row.vertices, row.outcome, row.position, row.gpu_volume, row.cpu_volume
            )),
            Err(e) => {
                log(&format!("| {name} | | **FAILED**: {e} | | | |"));
                failures.push(format!("{name}: {e}"));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} parity cases failed on {backend}:\n{}",
        failures.len(),
        results.len(),
        failures.join("\n")
    );
}
