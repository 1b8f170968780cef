//! Closed test meshes: geodesic icosphere, torus, box.

use std::collections::HashMap;

use glam::DVec3;

use super::TriMesh;

/// The 12 vertices and 20 counter-clockwise faces of a regular icosahedron on the unit sphere.
fn icosahedron() -> ([DVec3; 12], [[usize; 3]; 20]) {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let raw = [
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ];
    let v = raw.map(|p| DVec3::from_array(p).normalize());
    let f = [
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    (v, f)
}

/// A geodesic sphere of radius `radius` about `center`: each icosahedron face split into
/// `frequency²` triangles, vertices projected onto the sphere. It has `10·frequency² + 2`
/// vertices and `20·frequency²` faces (frequency 16 → 2,562 vertices, 209 → 436,812,
/// 316 → 998,562). `frequency` is clamped to at least 1.
pub fn icosphere(frequency: u32, radius: f64, center: DVec3) -> TriMesh {
    let n = frequency.max(1) as usize;
    let (corners, faces) = icosahedron();
    let mut index: HashMap<[(usize, usize); 3], u32> = HashMap::new();
    let mut positions = Vec::with_capacity(10 * n * n + 2);
    let mut triangles = Vec::with_capacity(20 * n * n);
    // Vertex (i, j) of a face with corners (a, b, c) is (a·(n-i-j) + b·i + c·j) / n; keying it by
    // the sorted (corner, weight) pairs makes points on shared edges and corners identical.
    let mut vertex = |face: [usize; 3], i: usize, j: usize| -> u32 {
        let mut key = [(face[0], n - i - j), (face[1], i), (face[2], j)];
        for k in &mut key {
            if k.1 == 0 {
                *k = (usize::MAX, 0);
            }
        }
        key.sort_unstable();
        *index.entry(key).or_insert_with(|| {
            let p = key
                .iter()
                .filter(|(c, _)| *c != usize::MAX)
                .map(|&(c, w)| corners[c] * w as f64)
                .sum::<DVec3>();
            positions.push(center + p.normalize() * radius);
            (positions.len() - 1) as u32
        })
    };
    for face in faces {
        for i in 0..n {
            for j in 0..n - i {
                let a = vertex(face, i, j);
                let b = vertex(face, i + 1, j);
                let c = vertex(face, i, j + 1);
                triangles.push([a, b, c]);
                if i + j + 1 < n {
                    let d = vertex(face, i + 1, j + 1);
                    triangles.push([b, d, c]);
                }
            }
        }
    }
    TriMesh {
        positions,
        triangles,
    }
}

/// The icosphere frequency whose vertex count `10·f² + 2` is closest to `vertices`.
pub fn icosphere_frequency_for(vertices: usize) -> u32 {
    (((vertices.saturating_sub(2)) as f64 / 10.0).sqrt().round() as u32).max(1)
}

/// A torus about the z axis: `major` ring radius, `minor` tube radius, `ring_segments` around z,
/// `tube_segments` around the tube (both clamped to at least 3).
pub fn torus(major: f64, minor: f64, ring_segments: u32, tube_segments: u32) -> TriMesh {
    let (nu, nv) = (ring_segments.max(3) as usize, tube_segments.max(3) as usize);
    let mut positions = Vec::with_capacity(nu * nv);
    for i in 0..nu {
        let phi = std::f64::consts::TAU * i as f64 / nu as f64;
        for j in 0..nv {
            let theta = std::f64::consts::TAU * j as f64 / nv as f64;
            let r = major + minor * theta.cos();
            positions.push(DVec3::new(
                r * phi.cos(),
                r * phi.sin(),
                minor * theta.sin(),
            ));
        }
    }
    let id = |i: usize, j: usize| ((i % nu) * nv + (j % nv)) as u32;
    let mut triangles = Vec::with_capacity(2 * nu * nv);
    for i in 0..nu {
        for j in 0..nv {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
    }
    TriMesh {
        positions,
        triangles,
    }
}

/// An axis-aligned box from `min` to `max` (8 vertices, 12 outward faces).
pub fn cuboid(min: DVec3, max: DVec3) -> TriMesh {
    let positions = (0..8)
        .map(|i| {
            DVec3::new(
                if i & 1 == 0 { min.x } else { max.x },
                if i & 2 == 0 { min.y } else { max.y },
                if i & 4 == 0 { min.z } else { max.z },
            )
        })
        .collect();
    let triangles = vec![
        [0, 2, 1],
        [1, 2, 3], // z = min
        [4, 5, 6],
        [5, 7, 6], // z = max
        [0, 1, 4],
        [1, 5, 4], // y = min
        [2, 6, 3],
        [3, 6, 7], // y = max
        [0, 4, 2],
        [2, 4, 6], // x = min
        [1, 3, 5],
        [3, 7, 5], // x = max
    ];
    TriMesh {
        positions,
        triangles,
    }
}

/// `mesh` with every face given its own three vertices, as a flat-shaded or UV-seamed export
/// stores it (the weld's input in tests and benchmarks): an open soup with the same surface.
pub fn split_faces(mesh: &TriMesh) -> TriMesh {
    TriMesh {
        positions: mesh
            .triangles
            .iter()
            .flat_map(|t| t.map(|i| mesh.positions[i as usize]))
            .collect(),
        triangles: (0..mesh.triangles.len() as u32)
            .map(|f| [3 * f, 3 * f + 1, 3 * f + 2])
            .collect(),
    }
}

/// The unit cube `[0,1]³`.
pub fn unit_cube() -> TriMesh {
    cuboid(DVec3::ZERO, DVec3::ONE)
}

/// Midpoint (1-to-4) subdivision: every edge gets one new vertex at its midpoint, every face
/// becomes four. The surface, and so the volume, is unchanged; vertex count grows about 4×.
/// Shared edges get one shared midpoint, so a closed mesh stays closed.
pub fn subdivide_midpoint(mesh: &TriMesh) -> TriMesh {
    let mut positions = mesh.positions.clone();
    let mut midpoints: HashMap<(u32, u32), u32> = HashMap::with_capacity(mesh.face_count() * 3 / 2);
    let mut mid = |a: u32, b: u32, positions: &mut Vec<DVec3>| -> u32 {
        let key = (a.min(b), a.max(b));
        *midpoints.entry(key).or_insert_with(|| {
            positions.push((positions[a as usize] + positions[b as usize]) * 0.5);
            (positions.len() - 1) as u32
        })
    };
    let mut triangles = Vec::with_capacity(mesh.face_count() * 4);
    for &[a, b, c] in &mesh.triangles {
        let ab = mid(a, b, &mut positions);
        let bc = mid(b, c, &mut positions);
        let ca = mid(c, a, &mut positions);
        triangles.extend([[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]);
    }
    TriMesh {
        positions,
        triangles,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_and_volumes() {
        for f in [1, 2, 5, 16] {
            let m = icosphere(f, 1.0, DVec3::ZERO);
            let n = f as usize;
            assert_eq!(m.vertex_count(), 10 * n * n + 2);
            assert_eq!(m.face_count(), 20 * n * n);
        }
        assert_eq!(icosphere_frequency_for(437_000), 209);
        // Regular icosahedron inscribed in the unit sphere: V = 5/12 (3 + √5) a³.
        let a = 4.0 / (10.0 + 2.0 * 5f64.sqrt()).sqrt();
        let exact = 5.0 / 12.0 * (3.0 + 5f64.sqrt()) * a * a * a;
        let v = icosphere(1, 1.0, DVec3::ZERO).signed_volume();
        assert!((v - exact).abs() < 1e-14, "{v} vs {exact}");
        assert!((unit_cube().signed_volume() - 1.0).abs() < 1e-15);
        let s = subdivide_midpoint(&torus(2.0, 0.5, 12, 8));
        assert_eq!(s.face_count(), 4 * 2 * 12 * 8);
        assert!((s.signed_volume() / torus(2.0, 0.5, 12, 8).signed_volume() - 1.0).abs() < 1e-14);
        assert!(crate::mesh::validate(&s).closed);
        let t = torus(2.0, 0.5, 128, 64).signed_volume();
        let exact_t = 2.0 * std::f64::consts::PI.powi(2) * 2.0 * 0.25;
        assert!((t - exact_t).abs() / exact_t < 5e-3, "{t} vs {exact_t}");
    }
}
