//! Mesh validation: is the mesh a closed, consistently oriented surface with a volume?

use glam::DVec3;
use serde::Serialize;

use super::{NeumaierSum, TriMesh};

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

/// A face counts as zero-area when `|(b - a) × (c - a)| <= ZERO_AREA_RELATIVE · L²`, with `L`
/// its longest edge: its height is below `1e-14·L` (about 50 ulps of the edge length), which
/// is what rounding alone produces for a flat triangle. Scale-invariant, so it holds for
/// meshes in millimetres and in kilometres alike.
pub const ZERO_AREA_RELATIVE: f64 = 1e-14;

/// Counts what makes a mesh unfit for volume preservation, in `O(F log F)`.
///
/// Faces with a repeated index have no well-defined edges: they count as degenerate and take
/// no part in the edge, orientation and shell counts (they enclose no volume either). Faces
/// referring to a vertex that does not exist are treated the same way, and make
/// `signed_volume` `None`, as a non-finite coordinate does. A mesh is `closed` only if it has
/// at least one edge.
pub fn validate(mesh: &TriMesh) -> Validation {
    let n = mesh.positions.len();
    let non_finite_vertices = mesh.positions.iter().filter(|p| !p.is_finite()).count();
    let HalfEdges {
        list: half_edges,
        referenced,
        degenerate_faces,
        out_of_range,
    } = half_edges(mesh);

    let (mut edges, mut boundary_edges, mut non_manifold_edges, mut inconsistent_edges) =
        (0, 0, 0, 0);
    for run in half_edges.chunk_by(|a, b| a.0 == b.0) {
        edges += 1;
        match run.len() {
            1 => boundary_edges += 1,
            2 if run[0].1 & 1 == run[1].1 & 1 => inconsistent_edges += 1,
            2 => {}
            _ => non_manifold_edges += 1,
        }
    }
    let (_, shells) = shell_labels(mesh.triangles.len(), &half_edges);

    let faces = mesh.triangles.len();
    let signed_volume = (non_finite_vertices == 0 && !out_of_range).then(|| mesh.signed_volume());
    Validation {
        vertices: n,
        faces,
        edges,
        boundary_edges,
        non_manifold_edges,
        inconsistent_edges,
        degenerate_faces,
        non_finite_vertices,
        unreferenced_vertices: referenced.iter().filter(|&&r| !r).count(),
        shells,
        signed_volume,
        closed: faces > 0
            && edges > 0
            && boundary_edges == 0
            && non_manifold_edges == 0
            && inconsistent_edges == 0
            && non_finite_vertices == 0,
    }
}

/// The directed half-edges of a mesh's proper faces, sorted by undirected edge.
struct HalfEdges {
    /// One entry per directed half-edge: the undirected edge as `min << 32 | max`, and the face
    /// with the direction in its lowest bit. Sorting plain u64 pairs keeps 2M faces well under
    /// a second, where a map of edge lists would allocate per edge.
    list: Vec<(u64, u64)>,
    referenced: Vec<bool>,
    degenerate_faces: usize,
    out_of_range: bool,
}

fn half_edges(mesh: &TriMesh) -> HalfEdges {
    let n = mesh.positions.len();
    let mut referenced = vec![false; n];
    let mut degenerate_faces = 0;
    let mut out_of_range = false;
    let mut list: Vec<(u64, u64)> = Vec::with_capacity(3 * mesh.triangles.len());
    for (f, t) in mesh.triangles.iter().enumerate() {
        for &i in t {
            if let Some(r) = referenced.get_mut(i as usize) {
                *r = true;
            }
        }
        if t.iter().any(|&i| i as usize >= n) {
            out_of_range = true;
            degenerate_faces += 1;
            continue;
        }
        if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
            degenerate_faces += 1;
            continue;
        }
        if zero_area(mesh, t) {
            degenerate_faces += 1;
        }
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            let key = (u64::from(a.min(b)) << 32) | u64::from(a.max(b));
            list.push((key, ((f as u64) << 1) | u64::from(a < b)));
        }
    }
    list.sort_unstable_by_key(|&(key, _)| key);
    HalfEdges {
        list,
        referenced,
        degenerate_faces,
        out_of_range,
    }
}

/// Shell label of every face (`u32::MAX` for faces without edges: repeated or out-of-range
/// indices), numbered in order of each shell's first face, and the number of shells.
fn shell_labels(faces: usize, half_edges: &[(u64, u64)]) -> (Vec<u32>, usize) {
    let mut sets = UnionFind::new(faces);
    let mut has_edges = vec![false; faces];
    for run in half_edges.chunk_by(|a, b| a.0 == b.0) {
        let first = (run[0].1 >> 1) as usize;
        has_edges[first] = true;
        for h in &run[1..] {
            has_edges[(h.1 >> 1) as usize] = true;
            sets.union(first, (h.1 >> 1) as usize);
        }
    }
    let mut label_of_root = vec![u32::MAX; faces];
    let mut labels = vec![u32::MAX; faces];
    let mut count = 0u32;
    for f in 0..faces {
        if !has_edges[f] {
            continue;
        }
        let root = sets.find(f);
        if label_of_root[root] == u32::MAX {
            label_of_root[root] = count;
            count += 1;
        }
        labels[f] = label_of_root[root];
    }
    (labels, count as usize)
}

/// One edge-connected component of a mesh's faces (see [`shells`]).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Shell {
    /// Number of faces.
    pub faces: usize,
    /// Signed volume of the shell's faces, about the centroid of its vertices (for a closed
    /// shell any centre gives the same value; negative when its faces point inward).
    pub volume: f64,
    /// Axis-aligned bounds of the shell's vertices.
    pub min: DVec3,
    /// See `min`.
    pub max: DVec3,
}

/// The edge-connected components of the faces (the `shells` of [`validate`]), in order of
/// their first face, with their signed volumes and bounds. Faces with a repeated or
/// out-of-range index belong to no shell. For closed shells the volumes add up to the mesh's
/// volume (up to rounding).
pub fn shells(mesh: &TriMesh) -> Vec<Shell> {
    let edges = half_edges(mesh);
    let (labels, count) = shell_labels(mesh.triangles.len(), &edges.list);
    drop(edges);
    let mut out = vec![
        Shell {
            faces: 0,
            volume: 0.0,
            min: DVec3::INFINITY,
            max: DVec3::NEG_INFINITY,
        };
        count
    ];
    // Centroid of each shell's face corners (vertices counted once per incident face: any
    // nearby point is as good a centre).
    let mut centre = vec![(DVec3::ZERO, 0usize); count];
    for (t, &l) in mesh.triangles.iter().zip(&labels) {
        if l == u32::MAX {
            continue;
        }
        let s = &mut out[l as usize];
        s.faces += 1;
        for &i in t {
            let p = mesh.positions[i as usize];
            s.min = s.min.min(p);
            s.max = s.max.max(p);
            centre[l as usize].0 += p;
            centre[l as usize].1 += 1;
        }
    }
    let centre: Vec<DVec3> = centre.iter().map(|(sum, n)| *sum / *n as f64).collect();
    let mut sums = vec![NeumaierSum::default(); count];
    for (t, &l) in mesh.triangles.iter().zip(&labels) {
        if l == u32::MAX {
            continue;
        }
        let c = centre[l as usize];
        let [a, b, d] = t.map(|i| mesh.positions[i as usize] - c);
        sums[l as usize].add(a.dot(b.cross(d)));
    }
    for (s, sum) in out.iter_mut().zip(&sums) {
        s.volume = sum.value() / 6.0;
    }
    out
}

/// The signed volume of each shell (see [`shells`]).
pub fn shell_volumes(mesh: &TriMesh) -> Vec<f64> {
    shells(mesh).into_iter().map(|s| s.volume).collect()
}

/// Most shells [`overlapping_shells`] screens (the sweep is quadratic in the worst case).
pub const MAX_SCREENED_SHELLS: usize = 10_000;

/// Pairs of shells (indices into `shells`, `i < j`) whose bounding boxes overlap: they may be
/// nested (a cavity, or a shell inside another) or intersect each other. A cheap screen, not a
/// test: intersections are not computed, and a single shell intersecting itself is not
/// detected. At most `limit` pairs are returned; `None` when there are more than
/// [`MAX_SCREENED_SHELLS`] shells (not screened).
pub fn overlapping_shells(shells: &[Shell], limit: usize) -> Option<Vec<(usize, usize)>> {
    if shells.len() > MAX_SCREENED_SHELLS {
        return None;
    }
    let mut order: Vec<usize> = (0..shells.len()).collect();
    order.sort_unstable_by(|&a, &b| shells[a].min.x.total_cmp(&shells[b].min.x));
    let mut out = Vec::new();
    // Sweep along x: only shells whose x-ranges overlap are compared.
    for (k, &a) in order.iter().enumerate() {
        for &b in &order[k + 1..] {
            if shells[b].min.x > shells[a].max.x {
                break;
            }
            let (sa, sb) = (&shells[a], &shells[b]);
            if sa.min.cmple(sb.max).all() && sb.min.cmple(sa.max).all() {
                out.push((a.min(b), a.max(b)));
                if out.len() >= limit {
                    out.sort_unstable();
                    return Some(out);
                }
            }
        }
    }
    out.sort_unstable();
    Some(out)
}

/// See [`ZERO_AREA_RELATIVE`]. Compared squared, to avoid square roots.
fn zero_area(mesh: &TriMesh, t: &[u32; 3]) -> bool {
    let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
    let longest_sq = (b - a)
        .length_squared()
        .max((c - b).length_squared())
        .max((a - c).length_squared());
    let cross_sq = (b - a).cross(c - a).length_squared();
    let limit = ZERO_AREA_RELATIVE * longest_sq;
    cross_sq <= limit * limit
}

/// Disjoint sets over `0..n` with path halving and union by size.
struct UnionFind {
    parent: Vec<u32>,
    size: Vec<u32>,
}

impl UnionFind {
    fn new(n: usize) -> Self {
        UnionFind {
            parent: (0..n as u32).collect(),
            size: vec![1; n],
        }
    }

    fn find(&mut self, mut x: usize) -> usize {
        while self.parent[x] as usize != x {
            let grandparent = self.parent[self.parent[x] as usize];
            self.parent[x] = grandparent;
            x = grandparent as usize;
        }
        x
    }

    fn union(&mut self, a: usize, b: usize) {
        let (mut a, mut b) = (self.find(a), self.find(b));
        if a == b {
            return;
        }
        if self.size[a] < self.size[b] {
            std::mem::swap(&mut a, &mut b);
        }
        self.parent[b] = a as u32;
        self.size[a] += self.size[b];
    }
}

#[cfg(test)]
mod tests {
    use glam::DVec3;

    use super::*;
    use crate::mesh::primitives::{icosphere, torus, unit_cube};

    fn counts(v: &Validation) -> [usize; 7] {
        [
            v.boundary_edges,
            v.non_manifold_edges,
            v.inconsistent_edges,
            v.degenerate_faces,
            v.non_finite_vertices,
            v.unreferenced_vertices,
            v.shells,
        ]
    }

    #[test]
    fn closed_icosphere() {
        let m = icosphere(4, 1.0, DVec3::ZERO);
        let v = validate(&m);
        assert_eq!((v.vertices, v.faces, v.edges), (162, 320, 480));
        assert_eq!(counts(&v), [0, 0, 0, 0, 0, 0, 1]);
        assert!(v.closed);
        assert_eq!(v.signed_volume, Some(m.signed_volume()));
        assert!(v.signed_volume.unwrap() > 4.0);
    }

    #[test]
    fn closed_torus_and_cube() {
        let v = validate(&torus(2.0, 0.5, 24, 12));
        assert_eq!((v.vertices, v.faces, v.edges, v.shells), (288, 576, 864, 1));
        assert!(v.closed);
        let v = validate(&unit_cube());
        assert_eq!((v.edges, v.shells, v.closed), (18, 1, true));
        assert!((v.signed_volume.unwrap() - 1.0).abs() < 1e-15);
    }

    #[test]
    fn cube_with_a_face_removed() {
        let mut m = unit_cube();
        m.triangles.pop();
        let v = validate(&m);
        assert_eq!(counts(&v), [3, 0, 0, 0, 0, 0, 1]);
        assert_eq!(v.edges, 18);
        assert!(!v.closed);
    }

    #[test]
    fn flipped_face() {
        let mut m = icosphere(2, 1.0, DVec3::ZERO);
        m.triangles[7].swap(1, 2);
        let v = validate(&m);
        assert_eq!(counts(&v), [0, 0, 3, 0, 0, 0, 1]);
        assert!(!v.closed);
    }

    #[test]
    fn three_faces_on_one_edge() {
        let mut m = unit_cube();
        // A fin on the cube's edge 0-1, sharing vertices 0 and 1 with a new apex.
        m.positions.push(DVec3::new(0.5, -1.0, -1.0));
        m.triangles.push([0, 1, 8]);
        let v = validate(&m);
        assert_eq!(v.non_manifold_edges, 1);
        assert_eq!(v.boundary_edges, 2);
        assert_eq!(v.shells, 1);
        assert!(!v.closed);
    }

    #[test]
    fn two_disjoint_spheres() {
        let a = icosphere(3, 1.0, DVec3::ZERO);
        let b = icosphere(2, 0.5, DVec3::new(5.0, 0.0, 0.0));
        let n = a.positions.len() as u32;
        let mut m = a.clone();
        m.positions.extend(&b.positions);
        m.triangles
            .extend(b.triangles.iter().map(|t| t.map(|i| i + n)));
        let v = validate(&m);
        assert_eq!(v.shells, 2);
        assert!(v.closed);
        let sum = a.signed_volume() + b.signed_volume();
        assert!(
            (v.signed_volume.unwrap() - sum).abs() < 1e-13 * sum,
            "{:?} vs {sum}",
            v.signed_volume
        );
    }

    #[test]
    fn nan_vertex() {
        let mut m = icosphere(2, 1.0, DVec3::ZERO);
        m.positions[3].y = f64::NAN;
        let v = validate(&m);
        assert_eq!(v.non_finite_vertices, 1);
        assert_eq!(v.signed_volume, None);
        assert!(!v.closed);
    }

    #[test]
    fn degenerate_and_unreferenced() {
        let mut m = unit_cube();
        m.positions.push(DVec3::splat(9.0));
        m.positions.push(DVec3::new(0.5, 0.0, 0.0));
        // A repeated index, and a sliver whose apex lies on the edge 0-1.
        m.triangles.push([0, 0, 1]);
        m.triangles.push([0, 9, 1]);
        let v = validate(&m);
        assert_eq!(v.degenerate_faces, 2);
        assert_eq!(v.unreferenced_vertices, 1);
        // A tiny but well-shaped triangle is not degenerate.
        let tiny = TriMesh {
            positions: vec![
                DVec3::ZERO,
                DVec3::new(1e-9, 0.0, 0.0),
                DVec3::new(0.0, 1e-9, 0.0),
            ],
            triangles: vec![[0, 1, 2]],
        };
        assert_eq!(validate(&tiny).degenerate_faces, 0);
    }

    #[test]
    fn empty_and_out_of_range() {
        let v = validate(&TriMesh::default());
        assert!(!v.closed);
        assert_eq!(v.signed_volume, Some(0.0));
        let bad = TriMesh {
            positions: vec![DVec3::ZERO; 3],
            triangles: vec![[0, 1, 7]],
        };
        let v = validate(&bad);
        assert_eq!((v.degenerate_faces, v.signed_volume), (1, None));
    }
}
