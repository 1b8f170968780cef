//! Mesh validation: is the mesh a closed, consistently oriented surface with a volume?

use serde::Serialize;

use super::TriMesh;

/// What [`validate`] found. Counts, so that an error can name how many edges are bad.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
#[non_exhaustive]
pub struct Validation {
    /// Number of vertices.
    pub vertices: usize,
    /// Number of triangles.
    pub faces: usize,
    /// Number of distinct undirected edges.
    pub edges: usize,
    /// Edges used by exactly one face.
    pub boundary_edges: usize,
    /// Edges used by three or more faces.
    pub non_manifold_edges: usize,
    /// Edges shared by two faces that traverse them in the same direction.
    pub inconsistent_edges: usize,
    /// Faces with a repeated index or (numerically) zero area.
    pub degenerate_faces: usize,
    /// Vertices with a NaN or infinite coordinate.
    pub non_finite_vertices: usize,
    /// Vertices referenced by no face.
    pub unreferenced_vertices: usize,
    /// Edge-connected components of the faces (shells).
    pub shells: usize,
    /// Signed volume relative to the centroid (see [`TriMesh::signed_volume`]); `None` when a
    /// coordinate is non-finite.
    pub signed_volume: Option<f64>,
    /// True when the mesh has faces, every edge is used by exactly two faces in opposite
    /// directions and all coordinates are finite: the enclosed volume is then well defined.
    pub closed: bool,
}

/// Validates a mesh in `O(F log F)`: edges are sorted as packed `u64` keys rather than hashed.
pub fn validate(mesh: &TriMesh) -> Validation {
    let n = mesh.vertex_count();
    let non_finite_vertices = mesh.positions.iter().filter(|p| !p.is_finite()).count();
    // Directed half-edges keyed by (min, max), with the direction in the low bit.
    let mut half: Vec<(u64, bool)> = Vec::with_capacity(mesh.face_count() * 3);
    let mut degenerate_faces = 0;
    let mut referenced = vec![false; n];
    for t in &mesh.triangles {
        let [a, b, c] = *t;
        if a == b || b == c || a == c || t.iter().any(|&i| i as usize >= n) {
            degenerate_faces += 1;
        } else {
            let [pa, pb, pc] = t.map(|i| mesh.positions[i as usize]);
            let longest = (pb - pa)
                .length_squared()
                .max((pc - pb).length_squared())
                .max((pa - pc).length_squared());
            // Zero area relative to the face's own size (scale-free).
            if (pb - pa).cross(pc - pa).length() <= 1e-14 * longest {
                degenerate_faces += 1;
            }
        }
        for (u, v) in [(a, b), (b, c), (c, a)] {
            if u == v {
                continue;
            }
            let (lo, hi) = if u < v { (u, v) } else { (v, u) };
            half.push((((lo as u64) << 32) | hi as u64, u < v));
        }
        for &i in t {
            if let Some(r) = referenced.get_mut(i as usize) {
                *r = true;
            }
        }
    }
    half.sort_unstable();
    let (mut edges, mut boundary_edges, mut non_manifold_edges, mut inconsistent_edges) =
        (0, 0, 0, 0);
    let mut i = 0;
    while i < half.len() {
        let mut j = i;
        while j < half.len() && half[j].0 == half[i].0 {
            j += 1;
        }
        edges += 1;
        match j - i {
            1 => boundary_edges += 1,
            2 => {
                if half[i].1 == half[i + 1].1 {
                    inconsistent_edges += 1;
                }
            }
            _ => non_manifold_edges += 1,
        }
        i = j;
    }
    let shells = count_shells(mesh);
    let closed = !mesh.triangles.is_empty()
        && boundary_edges == 0
        && non_manifold_edges == 0
        && inconsistent_edges == 0
        && non_finite_vertices == 0;
    Validation {
        vertices: n,
        faces: mesh.face_count(),
        edges,
        boundary_edges,
        non_manifold_edges,
        inconsistent_edges,
        degenerate_faces,
        non_finite_vertices,
        unreferenced_vertices: referenced.iter().filter(|r| !**r).count(),
        shells,
        signed_volume: (non_finite_vertices == 0).then(|| mesh.signed_volume()),
        closed,
    }
}

/// Connected components of faces sharing vertices (union–find over vertex indices).
fn count_shells(mesh: &TriMesh) -> usize {
    let n = mesh.vertex_count();
    let mut parent: Vec<u32> = (0..n as u32).collect();
    fn find(parent: &mut [u32], mut x: u32) -> u32 {
        while parent[x as usize] != x {
            parent[x as usize] = parent[parent[x as usize] as usize];
            x = parent[x as usize];
        }
        x
    }
    for t in &mesh.triangles {
        if t.iter().any(|&i| i as usize >= n) {
            continue;
        }
        let r0 = find(&mut parent, t[0]);
        for &v in &t[1..] {
            let r = find(&mut parent, v);
            if r != r0 {
                parent[r as usize] = r0;
            }
        }
    }
    let mut roots: Vec<u32> = mesh
        .triangles
        .iter()
        .filter(|t| (t[0] as usize) < n)
        .map(|t| find(&mut parent, t[0]))
        .collect();
    roots.sort_unstable();
    roots.dedup();
    roots.len()
}
