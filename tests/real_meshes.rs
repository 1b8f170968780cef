//! Real-world meshes from `data/meshes/` (put there by `scripts/fetch-meshes.sh`): each loads,
//! validates as expected, and round-trips through binary PLY bit-exactly.
//!
//! Set `ISOVOL_SKIP_REAL_MESHES=1` to skip when the meshes cannot be fetched.

use std::path::{Path, PathBuf};

use isovol::mesh::io::{MeshFormat, read_mesh, read_mesh_bytes, write_mesh_bytes};
use isovol::mesh::validate;

/// What [`validate`] reports for one mesh that `scripts/fetch-meshes.sh` provides.
struct Expected {
    file: &'static str,
    vertices: usize,
    /// Triangles, after triangulation.
    faces: usize,
    boundary_edges: usize,
    inconsistent_edges: usize,
    shells: usize,
    closed: bool,
}

/// Every mesh the fetch script provides, with the counts `validate` reports (the edge counts of
/// the open OFF meshes were cross-checked with an independent script; `pig.stl` stays open even
/// when welded with a 1e-3 tolerance). No mesh has non-manifold edges.
const EXPECTED: &[Expected] = &[
    // A few small holes.
    Expected {
        file: "ChineseDragon-10kv.off",
        vertices: 10000,
        faces: 19994,
        boundary_edges: 6,
        inconsistent_edges: 0,
        shells: 1,
        closed: false,
    },
    Expected {
        file: "armadillo.off",
        vertices: 26002,
        faces: 52000,
        boundary_edges: 0,
        inconsistent_edges: 0,
        shells: 1,
        closed: true,
    },
    // A point cloud.
    Expected {
        file: "b9.ply",
        vertices: 22300,
        faces: 0,
        boundary_edges: 0,
        inconsistent_edges: 0,
        shells: 0,
        closed: false,
    },
    Expected {
        file: "bear.off",
        vertices: 13826,
        faces: 27648,
        boundary_edges: 0,
        inconsistent_edges: 0,
        shells: 1,
        closed: true,
    },
    // Faces flipped at random.
    Expected {
        file: "blobby-shuffled.off",
        vertices: 2027,
        faces: 4050,
        boundary_edges: 0,
        inconsistent_edges: 3069,
        shells: 1,
        closed: false,
    },
    // Three open components.
    Expected {
        file: "blobby_3cc.off",
        vertices: 1820,
        faces: 3417,
        boundary_edges: 219,
        inconsistent_edges: 0,
        shells: 3,
        closed: false,
    },
    // 26 closed shells.
    Expected {
        file: "bones.off",
        vertices: 2154,
        faces: 4204,
        boundary_edges: 0,
        inconsistent_edges: 0,
        shells: 26,
        closed: true,
    },
    Expected {
        file: "bunny00.off",
        vertices: 37706,
        faces: 75408,
        boundary_edges: 0,
        inconsistent_edges: 0,
        shells: 1,
        closed: true,
    },
    // Holes cut in.
    Expected {
        file: "elephant-with-holes.off",
        vertices: 2798,
        faces: 4463,
        boundary_edges: 1353,
        inconsistent_edges: 0,
        shells: 1,
        closed: false,
    },
    Expected {
        file: "elephant.off",
        vertices: 2775,
        faces: 5558,
        boundary_edges: 0,
        inconsistent_edges: 0,
        shells: 1,
        closed: true,
    },
    Expected {
        file: "fandisk.off",
        vertices: 6475,
        faces: 12946,
        boundary_edges: 0,
        inconsistent_edges: 0,
        shells: 1,
        closed: true,
    },
    Expected {
        file: "knot1.off",
        vertices: 3200,
        faces: 6400,
        boundary_edges: 0,
        inconsistent_edges: 0,
        shells: 1,
        closed: true,
    },
    // Two linked closed knots.
    Expected {
        file: "knot2.off",
        vertices: 5760,
        faces: 11520,
        boundary_edges: 0,
        inconsistent_edges: 0,
        shells: 2,
        closed: true,
    },
    Expected {
        file: "man.off",
        vertices: 17495,
        faces: 34986,
        boundary_edges: 0,
        inconsistent_edges: 0,
        shells: 1,
        closed: true,
    },
    // Closed, with 2 zero-area faces.
    Expected {
        file: "mpi.off",
        vertices: 90,
        faces: 180,
        boundary_edges: 0,
        inconsistent_edges: 0,
        shells: 1,
        closed: true,
    },
    // 17 open parts (also open with a 1e-3 weld tolerance).
    Expected {
        file: "pig.stl",
        vertices: 8642,
        faces: 16848,
        boundary_edges: 1296,
        inconsistent_edges: 0,
        shells: 17,
        closed: false,
    },
    Expected {
        file: "refined_elephant.off",
        vertices: 44460,
        faces: 88928,
        boundary_edges: 0,
        inconsistent_edges: 0,
        shells: 1,
        closed: true,
    },
    Expected {
        file: "rotor.off",
        vertices: 600,
        faces: 1200,
        boundary_edges: 0,
        inconsistent_edges: 0,
        shells: 1,
        closed: true,
    },
    Expected {
        file: "sphere.ply",
        vertices: 162,
        faces: 320,
        boundary_edges: 0,
        inconsistent_edges: 0,
        shells: 1,
        closed: true,
    },
    // STL welded by bit pattern.
    Expected {
        file: "sphere.stl",
        vertices: 162,
        faces: 320,
        boundary_edges: 0,
        inconsistent_edges: 0,
        shells: 1,
        closed: true,
    },
    // Npm bunny@1.0.1.
    Expected {
        file: "stanford-bunny.off",
        vertices: 1839,
        faces: 3674,
        boundary_edges: 0,
        inconsistent_edges: 0,
        shells: 1,
        closed: true,
    },
];

fn meshes_dir() -> Option<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/meshes");
    if std::env::var("ISOVOL_SKIP_REAL_MESHES").is_ok_and(|v| v == "1") {
        eprintln!("ISOVOL_SKIP_REAL_MESHES=1: skipping the real-mesh tests");
        return None;
    }
    assert!(
        dir.is_dir(),
        "{} is missing: run scripts/fetch-meshes.sh first (or set ISOVOL_SKIP_REAL_MESHES=1)",
        dir.display()
    );
    Some(dir)
}

#[test]
fn real_meshes_load_validate_and_round_trip() {
    let Some(dir) = meshes_dir() else { return };
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| MeshFormat::from_path(p).is_some())
        .collect();
    files.sort();
    for name in EXPECTED.iter().map(|e| e.file) {
        assert!(
            files
                .iter()
                .any(|f| f.file_name().is_some_and(|n| n == name)),
            "{name} is missing from {}: run scripts/fetch-meshes.sh",
            dir.display()
        );
    }
    println!(
        "{:<28} {:>8} {:>8} {:>8} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>14} closed",
        "file",
        "verts",
        "faces",
        "edges",
        "bound",
        "nonman",
        "incons",
        "degen",
        "unref",
        "shells",
        "volume"
    );
    for path in &files {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let mesh = read_mesh(path).unwrap_or_else(|e| panic!("{name}: {e}"));
        let v = validate(&mesh);
        println!(
            "{name:<28} {:>8} {:>8} {:>8} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>14.6e} {}",
            v.vertices,
            v.faces,
            v.edges,
            v.boundary_edges,
            v.non_manifold_edges,
            v.inconsistent_edges,
            v.degenerate_faces,
            v.unreferenced_vertices,
            v.shells,
            v.signed_volume.unwrap_or(f64::NAN),
            v.closed
        );
        if let Some(e) = EXPECTED.iter().find(|e| e.file == name) {
            assert_eq!(
                (
                    v.vertices,
                    v.faces,
                    v.boundary_edges,
                    v.inconsistent_edges,
                    v.shells,
                    v.closed
                ),
                (
                    e.vertices,
                    e.faces,
                    e.boundary_edges,
                    e.inconsistent_edges,
                    e.shells,
                    e.closed
                ),
                "{name}: {v:?}"
            );
            assert_eq!(v.non_manifold_edges, 0, "{name}");
            assert_eq!(v.non_finite_vertices, 0, "{name}");
            if e.closed {
                assert!(
                    v.signed_volume.unwrap() > 0.0,
                    "{name}: a closed mesh faces outward"
                );
            }
        }
        let ply = write_mesh_bytes(&mesh, MeshFormat::Ply).unwrap();
        let back = read_mesh_bytes(&ply, MeshFormat::Ply).unwrap();
        assert_eq!(back.triangles, mesh.triangles, "{name}");
        let bits = |m: &isovol::mesh::TriMesh| {
            m.positions
                .iter()
                .map(|p| p.to_array().map(f64::to_bits))
                .collect::<Vec<_>>()
        };
        assert!(
            bits(&back) == bits(&mesh),
            "{name}: PLY round trip changed positions"
        );
    }
}
