//! What the fuzzers (`fuzz/`, `scripts/fuzz-smoke.sh`) found, one test per finding, named
//! `fuzz_<target>_<what>` with the minimized input as a literal; and a check that the committed
//! seed corpus (`fuzz/corpus/<target>/`) still reads.

use std::path::Path;

use isovol::corrector::{Correction, Deformer, PointConstraint, SurfacePoint};
use isovol::ffd::{Lattice, LatticeOptions, json};
use isovol::mesh::io::{MeshFormat, read_mesh_bytes};
use isovol::mesh::primitives::{icosphere, torus};
use isovol::spline::BasisKind;
use isovol::{Axis, DVec3, DegenerateKind, Error};

fn parse_message(result: isovol::Result<isovol::TriMesh>) -> String {
    match result {
        Err(Error::Parse { message, .. }) => message,
        other => panic!("expected a parse error, got {other:?}"),
    }
}

/// glTF whose primitive names a POSITION accessor that does not exist: `gltf-json`'s validator
/// indexed `root.accessors[5]` unchecked (a panic inside `Gltf::from_slice`). Now refused by
/// name before the crate's validation runs.
#[test]
fn fuzz_gltf_position_accessor_out_of_range() {
    let input =
        br#"{"asset":{"version":"2.0"},"meshes":[{"primitives":[{"attributes":{"POSITION":5}}]}]}"#;
    let m = parse_message(read_mesh_bytes(input, MeshFormat::Gltf));
    assert!(
        m.contains(
            "mesh 0 primitive 0: POSITION refers to accessor 5 but the file has 0 accessor(s)"
        ),
        "{m}"
    );
}

/// A node matrix whose last row is not `0 0 0 1` (projective): read as one transform and
/// written back through another, the scene round trip moved the vertices. The specification
/// allows only affine matrices; now a parse error naming the node.
#[test]
fn fuzz_scene_node_matrix_not_affine() {
    let input = br#"{"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],
"nodes":[{"mesh":0,"matrix":[-1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,2]}],
"meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1}]}],
"accessors":[{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[0,0,0],"max":[1,1,1]},
{"bufferView":1,"componentType":5123,"count":6,"type":"SCALAR"}],
"bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":48},{"buffer":0,"byteOffset":48,"byteLength":12}],
"buffers":[{"byteLength":60,"uri":"data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAAAAAAAAAAAAAIA/AAACAAEAAAABAAMA"}]}"#;
    let m = parse_message(read_mesh_bytes(input, MeshFormat::Gltf));
    assert!(
        m.contains("node 0 matrix has last row [0.0, 0.0, 0.0, 2.0]"),
        "{m}"
    );
}

/// The same document in a GLB container (the GLB target found it independently).
#[test]
fn fuzz_glb_position_accessor_out_of_range() {
    let json =
        br#"{"asset":{"version":"2.0"},"meshes":[{"primitives":[{"attributes":{"POSITION":5}}]}]}"#;
    let mut glb = b"glTF\x02\0\0\0\x6c\0\0\0\x58\0\0\0JSON".to_vec();
    glb.extend_from_slice(json);
    glb.extend_from_slice(&[b' '; 3]);
    assert_eq!(glb.len(), 108);
    let m = parse_message(read_mesh_bytes(&glb, MeshFormat::Glb));
    assert!(m.contains("POSITION refers to accessor 5"), "{m}");
    // What detection picks reads the same way.
    assert_eq!(MeshFormat::detect(&glb, None).unwrap(), MeshFormat::Glb);
}

/// A torus scaled by 2^86 in a 2³ Bernstein lattice with one node moved by -3.8e285 along x,
/// volume kept along x, one drag: the plain FFD is finite, but the volume `Σ x g / 6` is not
/// (1e285 × 1e51). The pass used to run on and report `Error::Internal` ("offset of node 0 is
/// not finite"); overflow is now a typed error at the pass that meets it.
#[test]
fn fuzz_deform_volume_overflow_is_typed() {
    let mut mesh = torus(2.0, 0.1 + 190.0 / 256.0, 20, 13);
    let scale = 2f64.powi(86);
    for p in &mut mesh.positions {
        *p *= scale;
    }
    let (lo, hi) = mesh.bounds().unwrap();
    let mut options = LatticeOptions::default();
    options.dims = [2; 3];
    options.basis = BasisKind::Bernstein;
    options.margin = 0.86;
    let mut lattice = Lattice::fit(lo, hi, &options).unwrap();
    lattice.points_mut()[7] += DVec3::new(-3.833149849005381e285, 3.1e-58, 1.3e-285);
    let mut correction = Correction::default().with_axes("x").unwrap();
    let source = SurfacePoint::Face {
        face: 36124 % mesh.face_count() as u32,
        bary: [1.0 / 3.0; 3],
    };
    let target = source.position(&mesh, &mesh.positions).unwrap();
    correction
        .constraints
        .push(PointConstraint { source, target });
    let mut deformer = Deformer::new(&mesh, &lattice).unwrap();
    match deformer.solve(&lattice, &correction) {
        Err(Error::Degenerate {
            axis: Axis::U,
            kind: DegenerateKind::NonFinite { what },
        }) => assert_eq!(what, "volume"),
        other => panic!(
            "expected a NonFinite degeneracy, got {:?}",
            other.map(|s| s.report)
        ),
    }
    // Without volume preservation the same lattice deforms: the positions are finite.
    let positions = deformer.deform(&lattice).unwrap();
    assert!(positions.iter().all(|p| p.is_finite()));
}

/// An icosphere in a 6×4×7 Bernstein lattice with one node moved by 1.2e266, a vertex dragged,
/// volume preservation off: the drag pass runs, but subtracting 1e266 back out leaves the
/// point ~1e250 from its target (rounding). The solve used to return `Ok` with that residual
/// (its `distance` even overflowed to inf); a drag missed by far more than rounding is now
/// refused by constraint.
#[test]
fn fuzz_deform_drag_lost_to_rounding_is_refused() {
    let mesh = icosphere(5, 1.0, DVec3::ZERO);
    let (lo, hi) = mesh.bounds().unwrap();
    let mut options = LatticeOptions::default();
    options.dims = [6, 4, 7];
    options.basis = BasisKind::Bernstein;
    options.margin = 0.97;
    let mut lattice = Lattice::fit(lo, hi, &options).unwrap();
    lattice.points_mut()[57907 % 168] += DVec3::new(-7e-243, 1.1741862501030027e266, 8e-167);
    let mut correction = Correction::default().with_axes("none").unwrap();
    let source = SurfacePoint::Vertex(21685 % mesh.vertex_count() as u32);
    let at = source.position(&mesh, &mesh.positions).unwrap();
    correction.constraints.push(PointConstraint {
        source,
        target: at + DVec3::new(86.0, 28.0, 19.0) / 256.0 * lo.distance(hi),
    });
    let mut deformer = Deformer::new(&mesh, &lattice).unwrap();
    match deformer.solve(&lattice, &correction) {
        Err(Error::Degenerate {
            kind:
                DegenerateKind::MissedConstraint {
                    constraint: 0,
                    residual,
                },
            ..
        }) => assert!(residual > 1e200, "{residual:e}"),
        other => panic!(
            "expected MissedConstraint, got {:?}",
            other.map(|s| s.report)
        ),
    }
    // A drag of the same point with a lattice moved by a sane amount is met.
    let mut moved = Lattice::fit(lo, hi, &options).unwrap();
    moved.points_mut()[57907 % 168] += DVec3::new(0.0, 0.3, 0.0);
    let s = deformer.solve(&moved, &correction).unwrap();
    assert!(
        s.report.constraint_residual < 1e-14,
        "{:e}",
        s.report.constraint_residual
    );
}

fn seeds(target: &str) -> Vec<(String, Vec<u8>)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fuzz/corpus")
        .join(target);
    let mut out: Vec<(String, Vec<u8>)> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| {
            let path = e.unwrap().path();
            let name = path.file_name().unwrap().to_string_lossy().into_owned();
            (name, std::fs::read(&path).unwrap())
        })
        .collect();
    out.sort();
    out
}

/// Every committed mesh seed reads in its target's format (and is detected as it), and every
/// lattice seed parses: the fuzzers start from valid files of each kind.
#[test]
fn fuzz_seed_corpus_is_valid() {
    let mut meshes = 0;
    for (target, format) in [
        ("gltf", MeshFormat::Gltf),
        ("glb", MeshFormat::Glb),
        ("obj", MeshFormat::Obj),
        ("stl", MeshFormat::Stl),
        ("ply", MeshFormat::Ply),
        ("off", MeshFormat::Off),
    ] {
        let files = seeds(target);
        assert!(files.len() >= 3, "{target}: {} seeds", files.len());
        for (name, bytes) in files {
            assert!(
                bytes.len() <= 4096,
                "{target}/{name} is {} bytes",
                bytes.len()
            );
            let mesh =
                read_mesh_bytes(&bytes, format).unwrap_or_else(|e| panic!("{target}/{name}: {e}"));
            assert!(mesh.vertex_count() >= 2, "{target}/{name}");
            assert_eq!(
                MeshFormat::detect(&bytes, None).unwrap(),
                format,
                "{target}/{name}"
            );
            meshes += 1;
        }
    }
    assert!(meshes >= 24, "{meshes}");
    for (name, bytes) in seeds("detect") {
        let format = MeshFormat::detect(&bytes, None).unwrap();
        read_mesh_bytes(&bytes, format).unwrap_or_else(|e| panic!("detect/{name}: {e}"));
    }
    let lattices = seeds("lattice_json");
    assert!(lattices.len() >= 5);
    for (name, bytes) in lattices {
        let lattice = json::from_json(std::str::from_utf8(&bytes).unwrap())
            .unwrap_or_else(|e| panic!("lattice_json/{name}: {e}"));
        assert!(lattice.node_count() >= 8, "{name}");
    }
    assert!(seeds("deform").len() >= 4);
}

/// Found by the `deform` target once it measured the output itself: a mesh 2^40 of its sizes
/// from the origin. The correction is exact in the lattice's centred coordinates (the report),
/// but the output is world f64 coordinates, rounded to ε·|coordinate| — here ~1e-4 of the mesh —
/// so the volume measured from them is only that good. The documented bound (docs/limits.md):
/// |ΔV| ≤ 2ε · max |coordinate| · area.
#[test]
fn a_mesh_far_from_the_origin_keeps_its_volume_up_to_the_rounding_of_world_coordinates() {
    use isovol::ffd::presets;
    let far = DVec3::new(-125.0, -39.0, 33.0) * 2f64.powi(33);
    let mesh = icosphere(24, 1.0, far);
    let (lo, hi) = mesh.bounds().unwrap();
    let mut lattice = Lattice::fit(lo, hi, &LatticeOptions::default()).unwrap();
    presets::squash(&mut lattice, Axis::W, 0.6);
    let s = Deformer::new(&mesh, &lattice)
        .unwrap()
        .solve(&lattice, &Correction::default())
        .unwrap();
    assert!(s.report.relative_error <= 1e-12);
    let rest = mesh.signed_volume();
    let out = isovol::mesh::signed_volume(&s.positions, &mesh.triangles, mesh.centroid());
    let largest = s
        .positions
        .iter()
        .fold(0.0f64, |m, p| m.max(p.abs().max_element()));
    let area: f64 = mesh
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| s.positions[i as usize]);
            0.5 * (b - a).cross(c - a).length()
        })
        .sum();
    let bound = 2.0 * f64::EPSILON * largest * area;
    println!(
        "world output volume off by {:.2e} relative (bound {:.2e})",
        (out - rest).abs() / rest.abs(),
        bound / rest.abs()
    );
    assert!((out - rest).abs() <= bound + 1e-12 * rest.abs());
}
