//! Checks shared by the fuzz targets (`fuzz_targets/*.rs`, one per reader plus `detect`,
//! `lattice_json`, `surface_json` and `deform`). Each target must never panic, hang or run out of memory; what
//! a reader returns must pass every check a caller relies on.

use arbitrary::{Arbitrary, Unstructured};
use isovol::corrector::{Correction, Deformer, NodeWeights, PointConstraint, SurfacePoint};
use isovol::ffd::{Frame, Lattice, LatticeOptions, json, presets};
use isovol::mesh::io::{MeshFormat, read_mesh_bytes, write_mesh_bytes};
use isovol::mesh::primitives::{cuboid, icosphere, torus};
use isovol::mesh::{TriMesh, shell_volumes, validate};
use isovol::spline::{BasisKind, KnotKind};
use isovol::{Axis, DVec3, Error};

/// `isovol::take::json::from_json`: no panic; an accepted take round-trips bit-exactly, and a
/// small one that checks against a fitted lattice bakes a GLB that reads back, every sample
/// keeping the volume.
pub fn take_json(data: &[u8]) {
    use isovol::mesh::io::{ReadOptions, read_asset_bytes};
    use isovol::take::{bake::bake, json as take_json};
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(take) = take_json::from_json(text) else {
        return;
    };
    let back = take_json::from_json(&take_json::to_json(&take)).expect("to_json output must parse");
    assert_eq!(back, take, "take JSON round trip is not bit-exact");
    let mesh = icosphere(1, 1.0, DVec3::new(0.1, 0.2, 0.3));
    let lattice = match &take.lattice {
        Some(l) => l.clone(),
        None => {
            let mut options = LatticeOptions::default();
            options.dims = [4, 4, 4];
            let (lo, hi) = mesh.bounds().unwrap();
            Lattice::fit(lo, hi, &options).unwrap()
        }
    };
    if take.check(&lattice).is_err() || take.sample_count() > 24 {
        return;
    }
    let samples = take.samples(&lattice).expect("a checked take has samples");
    assert_eq!(samples.len(), take.sample_count());
    assert!(samples.windows(2).all(|w| w[1].time > w[0].time));
    let bytes = write_mesh_bytes(&mesh, MeshFormat::Off).unwrap();
    let asset = read_asset_bytes(&bytes, MeshFormat::Off, &ReadOptions::default()).unwrap();
    let mut take = take;
    take.tolerance = 0.0;
    match bake(&asset, &take, &lattice, &Correction::default(), MeshFormat::Glb) {
        Ok(baked) => {
            assert!(baked.report.worst_sample_error <= 1e-9, "{:?}", baked.report);
            read_asset_bytes(&baked.bytes, MeshFormat::Glb, &ReadOptions::default())
                .expect("a baked GLB reads back");
        }
        Err(Error::Internal(m)) => panic!("bake: internal error: {m}"),
        Err(_) => {}
    }
}

/// Reads `data` as `format`; on success checks the mesh and round-trips it through the writer.
pub fn read_and_check(data: &[u8], format: MeshFormat) {
    match read_mesh_bytes(data, format) {
        Ok(mesh) => {
            check_mesh(&mesh);
            round_trip(&mesh, format);
        }
        Err(Error::Internal(m)) => panic!("{format} reader: internal error: {m}"),
        Err(_) => {}
    }
}

/// What every reader promises about a mesh it returns.
pub fn check_mesh(mesh: &TriMesh) {
    mesh.check()
        .expect("a reader returned a mesh that fails TriMesh::check");
    let v = validate(mesh);
    assert_eq!(
        (v.vertices, v.faces),
        (mesh.vertex_count(), mesh.face_count())
    );
    assert_eq!(v.non_finite_vertices, 0);
    let shells = shell_volumes(mesh);
    assert_eq!(
        shells.len(),
        v.shells,
        "shell_volumes and validate disagree"
    );
}

/// Write → read in the same format gives the same mesh: bit-exact for OBJ, PLY and OFF, to
/// `f32` for glTF and STL (STL as triangle corners: it welds vertices on reading).
pub fn round_trip(mesh: &TriMesh, format: MeshFormat) {
    let f32_format = matches!(format, MeshFormat::Gltf | MeshFormat::Glb | MeshFormat::Stl);
    let bytes = match write_mesh_bytes(mesh, format) {
        Ok(b) => b,
        // f32 formats refuse coordinates beyond the f32 range, by vertex.
        Err(Error::InvalidMesh(m)) if f32_format && m.contains("f32 range") => return,
        Err(e) => panic!("writing a mesh read from {format} as {format} failed: {e}"),
    };
    let back = read_mesh_bytes(&bytes, format)
        .unwrap_or_else(|e| panic!("{format} written by isovol does not read back: {e}"));
    let rounded = |p: DVec3| p.as_vec3().as_dvec3();
    match format {
        MeshFormat::Obj | MeshFormat::Ply | MeshFormat::Off => {
            assert_eq!(back, *mesh, "{format} round trip is not exact")
        }
        MeshFormat::Gltf | MeshFormat::Glb => {
            assert_eq!(back.triangles, mesh.triangles);
            let expected: Vec<DVec3> = mesh.positions.iter().map(|&p| rounded(p)).collect();
            assert_eq!(
                back.positions, expected,
                "{format} round trip differs beyond f32"
            );
        }
        MeshFormat::Stl => {
            assert_eq!(back.face_count(), mesh.face_count());
            for (t, u) in mesh.triangles.iter().zip(&back.triangles) {
                for k in 0..3 {
                    assert_eq!(
                        back.positions[u[k] as usize],
                        rounded(mesh.positions[t[k] as usize]),
                        "STL round trip differs beyond f32"
                    );
                }
            }
        }
    }
}

/// `MeshFormat::detect` never panics; what it detects is read and checked as that format.
pub fn detect_and_read(data: &[u8]) {
    let hint = match data.first().map(|b| b % 8) {
        Some(0) => Some("x.obj"),
        Some(1) => Some("x.OFF"),
        Some(2) => Some("a/b.stl"),
        Some(3) => Some("x.gltf"),
        Some(4) => Some("x.glb"),
        Some(5) => Some("x.ply"),
        Some(6) => Some("noext"),
        _ => None,
    };
    for name in [None, hint] {
        if let Ok(format) = MeshFormat::detect(data, name) {
            read_and_check(data, format);
        }
    }
}

/// `.lattice.json`: no panic; an accepted lattice round-trips bit-exactly and can be evaluated.
pub fn lattice_json(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(lattice) = json::from_json(text) else {
        return;
    };
    let [nu, nv, nw] = lattice.dims();
    assert_eq!(lattice.node_count(), nu * nv * nw);
    assert!(lattice.points().iter().all(|p| p.is_finite()));
    let back = json::from_json(&json::to_json(&lattice)).expect("to_json output must parse");
    assert_eq!(back, lattice, "lattice JSON round trip is not bit-exact");
    let frame = lattice.frame();
    for u in [
        DVec3::splat(0.5),
        DVec3::ZERO,
        DVec3::ONE,
        DVec3::new(0.1, 0.9, 0.3),
    ] {
        let p = frame.point_at(u);
        let _ = lattice.deform_point(p);
        let _ = lattice.jacobian(p);
    }
    let _ = lattice.fold_count(&[frame.point_at(DVec3::splat(0.25))]);
}

/// `isovol::surface::json::from_json`: no panic; an accepted surface round-trips bit-exactly
/// and tessellates (when small) without a panic.
pub fn surface_json(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let surface = match isovol::surface::json::from_json(text) {
        Ok(s) => s,
        Err(Error::Internal(m)) => panic!("surface reader: internal error: {m}"),
        Err(_) => return,
    };
    assert!(surface.points().iter().all(|p| p.is_finite()));
    let back = isovol::surface::json::from_json(&isovol::surface::json::to_json(&surface))
        .expect("to_json output must parse");
    assert_eq!(back, surface, "surface JSON round trip is not bit-exact");
    // One coarse tessellation, when its size stays small.
    let cells: usize = surface
        .patches()
        .iter()
        .map(|p| {
            let spans = |a: usize| {
                let mut k = p.knots(a).to_vec();
                k.dedup();
                k.len().saturating_sub(1)
            };
            spans(0).saturating_mul(spans(1))
        })
        .fold(0usize, usize::saturating_add);
    if cells <= 20_000 {
        match surface.tessellate(1) {
            Ok(mesh) => mesh.check().expect("a tessellation fails TriMesh::check"),
            Err(Error::Internal(m)) => panic!("tessellate: internal error: {m}"),
            Err(_) => {}
        }
    }
    let _ = surface.eval(0, 0.5, 0.5);
}

/// Where the deformed mesh comes from.
#[derive(Arbitrary, Debug)]
enum MeshSource {
    Icosphere {
        frequency: u8,
    },
    Torus {
        ring: u8,
        tube: u8,
        minor: u8,
    },
    Cube,
    /// A file of any format, read (and limited to a few thousand elements).
    File {
        format: u8,
        bytes: Vec<u8>,
    },
    /// Vertices on a small integer grid and arbitrary triangles (rarely closed).
    Raw {
        positions: Vec<[i8; 3]>,
        triangles: Vec<[u8; 3]>,
    },
}

#[derive(Arbitrary, Debug)]
struct Placement {
    /// Scale 2^k, k in -64..=63.
    scale_exp: i8,
    /// Translation in units of the mesh size, times 2^shift.
    translation: [i8; 3],
    shift: u8,
}

#[derive(Arbitrary, Debug)]
enum Basis {
    BSpline { clamped: bool, degree: [u8; 3] },
    Bernstein,
}

#[derive(Arbitrary, Debug)]
enum BoxChoice {
    /// `Lattice::fit` around the bounds with a margin of `margin / 100`.
    Fit { margin: u8 },
    /// A sub-box (vertices outside it) or a rotated / mirrored frame.
    Custom {
        lo: [u8; 3],
        hi: [u8; 3],
        angles: [i8; 3],
        mirror: bool,
    },
}

#[derive(Arbitrary, Debug)]
enum Preset {
    Twist(Axis3, i16),
    Bend(Axis3, i16),
    Taper(Axis3, i16),
    Squash(Axis3, i16),
}

#[derive(Arbitrary, Debug, Clone, Copy)]
struct Axis3(u8);

impl Axis3 {
    fn axis(self) -> Axis {
        Axis::ALL[usize::from(self.0 % 3)]
    }
}

#[derive(Arbitrary, Debug)]
enum Weights {
    None,
    Falloff { radius: u8, node: u16 },
    Raw(Vec<f64>),
    Fixed(Vec<u16>),
}

#[derive(Arbitrary, Debug)]
struct Drag {
    /// Vertex (if `face` is None) or face index, taken modulo the count unless `raw`.
    index: u16,
    face: Option<[u8; 3]>,
    raw: bool,
    /// Target offset from the source, in 1/256 of the bounding box diagonal.
    offset: [i8; 3],
}

#[derive(Arbitrary, Debug)]
struct Reference(Option<i16>);

/// One `deform` case: a mesh, a lattice, moves, and a correction.
#[derive(Arbitrary, Debug)]
pub struct DeformCase {
    mesh: MeshSource,
    placement: Option<Placement>,
    dims: [u8; 3],
    basis: Basis,
    frame: BoxChoice,
    /// (node, displacement in 1/64 of the node spacing).
    moves: Vec<(u16, [i8; 3])>,
    /// A raw move (huge, tiny, anything finite or not).
    raw_move: Option<(u16, [f64; 3])>,
    presets: Vec<Preset>,
    /// Volume axes, in order (values mod 3; repeats allowed, as the struct field allows).
    axes: Vec<u8>,
    drags: Vec<Drag>,
    weights: Weights,
    /// Reference volume as rest × (1 + r/1024).
    reference: Reference,
}

const MAX_FUZZ_VERTICES: usize = 3000;
const MAX_FUZZ_FACES: usize = 6000;

fn build_mesh(source: &MeshSource) -> Option<TriMesh> {
    let mesh = match source {
        MeshSource::Icosphere { frequency } => {
            icosphere(u32::from(frequency % 5) + 1, 1.0, DVec3::ZERO)
        }
        MeshSource::Torus { ring, tube, minor } => torus(
            2.0,
            0.1 + f64::from(*minor) / 256.0,
            u32::from(ring % 24) + 3,
            u32::from(tube % 12) + 3,
        ),
        MeshSource::Cube => cuboid(DVec3::ZERO, DVec3::ONE),
        MeshSource::File { format, bytes } => {
            let format = MeshFormat::ALL[usize::from(format % 6)];
            read_mesh_bytes(bytes, format).ok()?
        }
        MeshSource::Raw {
            positions,
            triangles,
        } => {
            if positions.is_empty() {
                return None;
            }
            let n = positions.len();
            TriMesh {
                positions: positions
                    .iter()
                    .map(|p| DVec3::from_array(p.map(f64::from)))
                    .collect(),
                triangles: triangles
                    .iter()
                    .map(|t| t.map(|i| (usize::from(i) % n) as u32))
                    .collect(),
            }
        }
    };
    (mesh.vertex_count() <= MAX_FUZZ_VERTICES && mesh.face_count() <= MAX_FUZZ_FACES)
        .then_some(mesh)
}

fn dim(b: u8) -> usize {
    if b >= 250 { 64 } else { 2 + usize::from(b % 8) }
}

fn build_lattice(case: &DeformCase, mesh: &TriMesh) -> Option<Lattice> {
    let (lo, hi) = mesh.bounds()?;
    let dims = case.dims.map(dim);
    if dims.iter().product::<usize>() > 4096 {
        return None;
    }
    let (kind, degree) = match &case.basis {
        Basis::BSpline { clamped, degree } => (
            BasisKind::BSpline(if *clamped {
                KnotKind::Clamped
            } else {
                KnotKind::Uniform
            }),
            degree.map(|d| usize::from(d % 6)),
        ),
        Basis::Bernstein => (BasisKind::Bernstein, dims.map(|n| n - 1)),
    };
    let lattice = match &case.frame {
        BoxChoice::Fit { margin } => {
            let mut options = LatticeOptions::default();
            options.dims = dims;
            options.basis = kind;
            options.degree = degree;
            options.margin = f64::from(*margin) / 100.0;
            Lattice::fit(lo, hi, &options)
        }
        BoxChoice::Custom {
            lo: a,
            hi: b,
            angles,
            mirror,
        } => {
            let fit = Frame::fit(lo, hi, 0.05);
            let ext = fit.size;
            let f0 = DVec3::from_array(a.map(|v| f64::from(v) / 512.0));
            let f1 = DVec3::from_array(b.map(|v| 0.5 + f64::from(v) / 512.0));
            let origin = fit.origin + ext * f0;
            let size = ext * (f1 - f0);
            let q = glam::DQuat::from_euler(
                glam::EulerRot::XYZ,
                f64::from(angles[0]) / 40.0,
                f64::from(angles[1]) / 40.0,
                f64::from(angles[2]) / 40.0,
            );
            let mut axes = [q * DVec3::X, q * DVec3::Y, q * DVec3::Z];
            if *mirror {
                axes[2] = -axes[2];
            }
            // Rotate about the box centre so the mesh stays (mostly) inside.
            let center = origin + size / 2.0;
            let origin = center - (axes[0] * size.x + axes[1] * size.y + axes[2] * size.z) / 2.0;
            Lattice::new(Frame { origin, axes, size }, dims, kind, degree)
        }
    };
    lattice.ok()
}

/// The whole `deform` path: no panic; `Ok` means finite positions, the volume kept to 1e-6
/// (relative) when volume axes are on, and the drags met.
pub fn deform(data: &[u8]) -> &'static str {
    let Ok(case) = DeformCase::arbitrary(&mut Unstructured::new(data)) else {
        return "no case";
    };
    let Some(mut mesh) = build_mesh(&case.mesh) else {
        return "no mesh";
    };
    if let Some(p) = &case.placement {
        let scale = 2f64.powi(i32::from(p.scale_exp));
        let shift = 2f64.powi(i32::from(p.shift % 40));
        let t = DVec3::from_array(p.translation.map(f64::from)) * shift;
        for v in &mut mesh.positions {
            *v = *v * scale + t * scale;
        }
        if mesh.check().is_err() {
            return "placement overflow";
        }
    }
    let Some(mut lattice) = build_lattice(&case, &mesh) else {
        return "no lattice";
    };
    let nodes = lattice.node_count();
    let spacing = lattice.frame().size / DVec3::from_array(lattice.dims().map(|n| n as f64));
    let axes = lattice.frame().axes;
    for &(n, d) in &case.moves {
        let d = DVec3::from_array(d.map(f64::from)) / 64.0 * spacing;
        lattice.points_mut()[usize::from(n) % nodes] +=
            axes[0] * d.x + axes[1] * d.y + axes[2] * d.z;
    }
    if let Some((n, d)) = case.raw_move {
        lattice.points_mut()[usize::from(n) % nodes] += DVec3::from_array(d);
    }
    for preset in &case.presets {
        match *preset {
            Preset::Twist(a, v) => presets::twist(&mut lattice, a.axis(), f64::from(v) / 10.0),
            Preset::Bend(a, v) => presets::bend(&mut lattice, a.axis(), f64::from(v) / 50.0),
            Preset::Taper(a, v) => presets::taper(&mut lattice, a.axis(), f64::from(v) / 1000.0),
            Preset::Squash(a, v) => presets::squash(&mut lattice, a.axis(), f64::from(v) / 1000.0),
        }
    }
    let _ = lattice.fold_count(&mesh.positions);

    let mut correction = Correction::default();
    correction.axes = case
        .axes
        .iter()
        .take(4)
        .map(|&a| Axis::ALL[usize::from(a % 3)])
        .collect();
    let (lo, hi) = mesh.bounds().unwrap_or_default();
    let diagonal = lo.distance(hi);
    for d in case.drags.iter().take(3) {
        let (v, f) = (mesh.vertex_count(), mesh.face_count());
        let source = match d.face {
            Some(b) if f > 0 || d.raw => {
                let b = b.map(|x| f64::from(x) + 1.0);
                let s = b[0] + b[1] + b[2];
                SurfacePoint::Face {
                    face: if d.raw {
                        u32::from(d.index)
                    } else {
                        (usize::from(d.index) % f.max(1)) as u32
                    },
                    bary: [b[0] / s, b[1] / s, 1.0 - b[0] / s - b[1] / s],
                }
            }
            _ => SurfacePoint::Vertex(if d.raw {
                u32::from(d.index)
            } else {
                (usize::from(d.index) % v) as u32
            }),
        };
        let Ok(at) = source.position(&mesh, &mesh.positions) else {
            // An out-of-range source: the solve must refuse it by name.
            correction.constraints.push(PointConstraint {
                source,
                target: DVec3::ZERO,
            });
            continue;
        };
        let offset = DVec3::from_array(d.offset.map(f64::from)) / 256.0 * diagonal;
        correction.constraints.push(PointConstraint {
            source,
            target: at + offset,
        });
    }
    correction.weights = match &case.weights {
        Weights::None => None,
        Weights::Falloff { radius, node } => NodeWeights::falloff(
            &lattice,
            lattice.points()[usize::from(*node) % nodes],
            (f64::from(*radius) + 1.0) / 64.0 * diagonal.max(1e-300),
        )
        .ok(),
        Weights::Raw(w) => {
            let mut w = w.clone();
            w.resize(nodes, 1.0);
            match NodeWeights::from_weights(&w) {
                Ok(w) => Some(w),
                Err(_) => return "bad weights",
            }
        }
        Weights::Fixed(list) => {
            let mut w = NodeWeights::uniform(nodes);
            let list: Vec<usize> = list.iter().map(|&n| usize::from(n) % nodes).collect();
            w.fix(&list).expect("in range");
            Some(w)
        }
    };
    if let Some(r) = case.reference.0 {
        correction.reference_volume = Some(mesh.signed_volume() * (1.0 + f64::from(r) / 1024.0));
    }

    let mut deformer = match Deformer::new(&mesh, &lattice) {
        Ok(d) => d,
        Err(Error::Internal(m)) => panic!("Deformer::new: internal error: {m}"),
        Err(_) => return "no deformer",
    };
    if let Ok(positions) = deformer.deform(&lattice) {
        assert!(
            positions.iter().all(|p| p.is_finite()),
            "plain FFD returned a non-finite position"
        );
    }
    let solution = match deformer.solve(&lattice, &correction) {
        Ok(s) => s,
        // `Internal` is reserved for broken invariants: a bug, like a panic.
        Err(Error::Internal(m)) => panic!("solve: internal error: {m}"),
        Err(e) => return e.code(),
    };
    assert_eq!(solution.positions.len(), mesh.vertex_count());
    assert!(
        solution.positions.iter().all(|p| p.is_finite()),
        "solve returned a non-finite position"
    );
    assert!(solution.lattice.points().iter().all(|p| p.is_finite()));
    if !correction.axes.is_empty() {
        // Measured here from the output positions (not the solver's own report), against a
        // tolerance that also allows for the rounding of the measurement itself — each face term
        // a·(b×c) is good to a few ε·|a||b||c| (a lattice node thrown 1e6 away stretches faces
        // into long slivers whose terms cancel) — and for the rounding of the output to world
        // f64 coordinates: a vertex moves by up to ε·|coordinate| per axis, which can change the
        // volume by up to that times the area (a mesh 2^40 of its sizes from the origin holds
        // its volume to ~1e-4 only; tests/fuzz_regressions.rs).
        let centre = mesh.centroid();
        let (mut sum, mut compensation, mut magnitude) = (0.0f64, 0.0f64, 0.0f64);
        let mut area = 0.0f64;
        let mut norms = 0.0f64;
        let largest = solution
            .positions
            .iter()
            .fold(0.0f64, |m, p| m.max(p.abs().max_element()));
        for t in &mesh.triangles {
            let [a, b, c] = t.map(|i| solution.positions[i as usize] - centre);
            area += 0.5 * (b - a).cross(c - a).length();
            let term = a.dot(b.cross(c));
            norms += a.length() * b.length() * c.length();
            // Two-sum compensation, written out here so the check shares no code with isovol.
            let next = sum + term;
            compensation += if sum.abs() >= term.abs() {
                (sum - next) + term
            } else {
                (term - next) + sum
            };
            sum = next;
            magnitude += term.abs();
        }
        let (volume, magnitude) = ((sum + compensation) / 6.0, magnitude / 6.0);
        let reference = correction
            .reference_volume
            .unwrap_or_else(|| mesh.signed_volume());
        let error = (volume - reference).abs();
        let tolerance = 1e-6 * reference.abs()
            + 1e-12 * magnitude
            + 16.0 * f64::EPSILON * norms / 6.0
            + 2.0 * f64::EPSILON * largest * area;
        assert!(
            error <= tolerance,
            "output volume {volume:e} misses the reference {reference:e} by {error:e} (tolerance {tolerance:e})"
        );
    }
    // Drags are met, to rounding of the world coordinates (or the solve is refused).
    for (k, c) in correction.constraints.iter().enumerate() {
        let from = c.source.position(&mesh, &mesh.positions).unwrap();
        let reached = c.source.position(&mesh, &solution.positions).unwrap();
        let tolerance =
            1e-6 * (diagonal + from.distance(c.target)) + 1e-12 * c.target.abs().max_element();
        assert!(
            reached.distance(c.target) <= tolerance,
            "drag {k} missed by {:e} (diagonal {diagonal:e}, tolerance {tolerance:e})",
            reached.distance(c.target)
        );
    }
    if correction.axes.is_empty() {
        "ok (no volume axes)"
    } else {
        "ok (volume kept)"
    }
}

/// The `deform` case `data` decodes to (for `examples/deform_case.rs`).
pub fn deform_case(data: &[u8]) -> Option<DeformCase> {
    DeformCase::arbitrary(&mut Unstructured::new(data)).ok()
}

/// A glTF document as an asset: read (with its weld), moved by an affine map, written back as
/// GLB with its document, and read again. The second read must succeed and agree: the same
/// stored and welded vertex counts and triangles, positions within `f32` rounding of the
/// moved ones.
pub fn scene_round_trip(data: &[u8]) {
    use isovol::mesh::io::{ReadOptions, read_asset_bytes};
    let format = if data.starts_with(b"glTF") {
        MeshFormat::Glb
    } else {
        MeshFormat::Gltf
    };
    let asset = match read_asset_bytes(data, format, &ReadOptions::default()) {
        Ok(a) => a,
        Err(Error::Internal(m)) => panic!("scene reader: internal error: {m}"),
        Err(_) => return,
    };
    check_mesh(asset.surface());
    // Coordinates beyond f32, singular node matrices, external images: typed refusals.
    let Some((moved, bytes)) = move_and_write(&asset, MeshFormat::Glb, "scene writer") else {
        return;
    };
    let back = read_asset_bytes(&bytes, MeshFormat::Glb, &ReadOptions::default())
        .unwrap_or_else(|e| panic!("a scene written by isovol does not read back: {e}"));
    assert_eq!(back.stored().vertex_count(), asset.stored().vertex_count());
    assert_eq!(back.stored().triangles, asset.stored().triangles);
    let expected = asset.stored_mesh(&moved).unwrap().positions;
    let scale = expected
        .iter()
        .fold(1.0f64, |m, p| m.max(p.abs().max_element()));
    for (i, (a, b)) in back.stored().positions.iter().zip(&expected).enumerate() {
        // f32 storage, and the node matrices applied in both directions.
        assert!(
            (*a - *b).abs().max_element() <= 1e-5 * scale,
            "vertex {i}: {a} read back, {b} written"
        );
    }
}

/// The asset's surface stretched and moved, and the asset written with it in `format`; `None`
/// for a typed refusal, a panic (naming `writer`) for an internal error.
fn move_and_write(
    asset: &isovol::mesh::io::Asset,
    format: MeshFormat,
    writer: &str,
) -> Option<(Vec<DVec3>, Vec<u8>)> {
    let moved: Vec<DVec3> = asset
        .surface()
        .positions
        .iter()
        .map(|p| *p * DVec3::new(1.25, 0.8, 1.0) + DVec3::new(0.5, 0.0, -0.25))
        .collect();
    match asset.write_bytes(&moved, format) {
        Ok(bytes) => Some((moved, bytes)),
        Err(Error::Internal(m)) => panic!("{writer}: internal error: {m}"),
        Err(_) => None,
    }
}

/// A PLY read as an asset, moved, and written back in its own layout
/// (`Asset::write_bytes(Ply)`): no panic, no internal error, and the file reads back with the
/// same vertices (bit-exact: written as `double`) and triangles.
pub fn ply_asset_round_trip(data: &[u8]) {
    use isovol::mesh::io::{ReadOptions, read_asset_bytes};
    let Ok(asset) = read_asset_bytes(data, MeshFormat::Ply, &ReadOptions::default()) else {
        return;
    };
    // Non-finite moved coordinates and the like: typed refusals.
    let Some((moved, bytes)) = move_and_write(&asset, MeshFormat::Ply, "PLY rewrite") else {
        return;
    };
    let back = read_asset_bytes(&bytes, MeshFormat::Ply, &ReadOptions::default())
        .unwrap_or_else(|e| panic!("a PLY written by isovol does not read back: {e}"));
    assert_eq!(back.stored().triangles, asset.stored().triangles);
    assert_eq!(
        back.stored().positions,
        asset.stored_mesh(&moved).unwrap().positions
    );
}
