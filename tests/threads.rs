//! The CPU corrector on 1, 2 and 7 threads: every case of the parity matrix (the table the GPU
//! backends run, plus real meshes and a subdivided one of ~100K vertices, so every loop spans
//! many chunks) gives the same bytes — positions, corrected lattice, volumes, or the same error —
//! and the volume, measured here from the output positions, is the one asked for.
#![cfg(all(feature = "parallel", not(target_arch = "wasm32")))]

use crate::common::parity;

use isovol::corrector::{Correction, Deformer};
use isovol::ffd::Lattice;
use isovol::mesh::primitives::subdivide_midpoint;
use isovol::mesh::{TriMesh, signed_volume};
use isovol::{DVec3, Error};

/// What one thread count produced, as bits.
#[derive(Debug, PartialEq)]
enum Outcome {
    Solved {
        positions: Vec<u64>,
        lattice: Vec<u64>,
        corrected_volume: u64,
    },
    Refused(String),
}

fn bits(points: &[DVec3]) -> Vec<u64> {
    points
        .iter()
        .flat_map(|p| p.to_array().map(f64::to_bits))
        .collect()
}

fn run(threads: usize, mesh: &TriMesh, lattice: &Lattice, correction: &Correction) -> Outcome {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let solved: Result<_, Error> = pool.install(|| {
        assert_eq!(isovol::threads(), threads);
        let mut d = Deformer::new(mesh, lattice)?;
        d.solve(lattice, correction)
    });
    match solved {
        Ok(s) => {
            if !correction.axes.is_empty() {
                // Measured from the output, not taken from the report.
                let reference = correction.reference_volume.unwrap_or_else(|| {
                    signed_volume(&mesh.positions, &mesh.triangles, mesh.centroid())
                });
                let v = signed_volume(&s.positions, &mesh.triangles, mesh.centroid());
                assert!(
                    (v / reference - 1.0).abs() <= 1e-10,
                    "{threads} threads: volume {v} vs {reference}"
                );
            }
            Outcome::Solved {
                positions: bits(&s.positions),
                lattice: bits(s.lattice.points()),
                corrected_volume: s.report.corrected_volume.to_bits(),
            }
        }
        Err(e) => Outcome::Refused(e.code().to_string()),
    }
}

fn real_meshes() -> Vec<(String, TriMesh)> {
    let Some(dir) = crate::common::real_mesh_dir() else {
        return Vec::new();
    };
    let armadillo = isovol::mesh::io::read_mesh(&dir.join("armadillo.off")).unwrap();
    let fine = subdivide_midpoint(&armadillo);
    let bunny = isovol::mesh::io::read_mesh(&dir.join("bunny00.off")).unwrap();
    vec![
        ("armadillo.off".into(), armadillo),
        ("armadillo.off subdivided".into(), fine),
        ("bunny00.off".into(), bunny),
    ]
}

#[test]
fn every_thread_count_gives_the_same_bits_on_every_case_of_the_parity_matrix() {
    let cases = parity::cases(&real_meshes());
    let mut solved = 0;
    for case in &cases {
        let one = run(1, &case.mesh, &case.lattice, &case.correction);
        for threads in [2, 7] {
            let other = run(threads, &case.mesh, &case.lattice, &case.correction);
            assert!(
                other == one,
                "{}: {threads} threads differ from 1 thread",
                case.name
            );
        }
        solved += matches!(one, Outcome::Solved { .. }) as usize;
    }
    assert!(
        solved * 2 > cases.len(),
        "{solved} of {} cases solved",
        cases.len()
    );
    eprintln!(
        "{} cases ({solved} solved, the rest refused alike) bit-identical on 1, 2 and 7 threads",
        cases.len()
    );
}
