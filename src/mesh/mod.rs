//! Indexed triangle meshes in `f64`: the type, its volume, validation, primitives and file I/O.

pub mod io;
pub mod primitives;
pub mod validate;
pub mod weld;

use glam::DVec3;

use crate::{Error, Result};

pub use validate::{Shell, Validation, overlapping_shells, shell_volumes, shells, validate};

/// Most vertices a [`TriMesh`] may have ([`TriMesh::check`], so every reader, writer and
/// deformer): 100 million, the same as the readers' header limit
/// ([`io::MAX_ELEMENTS`]). About 170 bytes per vertex of CPU working memory at this size is
/// ~17 GB (see the limits table in docs/limits.md).
pub const MAX_VERTICES: usize = 100_000_000;

/// Most triangles a [`TriMesh`] may have: 100 million.
pub const MAX_FACES: usize = 100_000_000;

/// An indexed triangle mesh. Faces are counter-clockwise seen from outside.
///
/// A mesh with no triangles is a point cloud: it can be deformed, but has no volume to preserve.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TriMesh {
    /// Vertex positions.
    pub positions: Vec<DVec3>,
    /// Triangles as indices into `positions`.
    pub triangles: Vec<[u32; 3]>,
}

impl TriMesh {
    /// A mesh from positions and triangles, checked with [`TriMesh::check`].
    pub fn new(positions: Vec<DVec3>, triangles: Vec<[u32; 3]>) -> Result<Self> {
        let mesh = TriMesh {
            positions,
            triangles,
        };
        mesh.check()?;
        Ok(mesh)
    }

    /// Checks the invariants every algorithm relies on: at most [`MAX_VERTICES`] vertices and
    /// [`MAX_FACES`] faces ([`Error::LimitExceeded`]), finite coordinates and indices in range
    /// ([`Error::InvalidMesh`]).
    pub fn check(&self) -> Result<()> {
        check_counts(self.positions.len(), self.triangles.len())?;
        if let Some(i) = self.positions.iter().position(|p| !p.is_finite()) {
            return Err(Error::InvalidMesh(format!(
                "vertex {i} has a non-finite coordinate ({:?})",
                self.positions[i].to_array()
            )));
        }
        let n = self.positions.len() as u32;
        if let Some((f, t)) = self
            .triangles
            .iter()
            .enumerate()
            .find(|(_, t)| t.iter().any(|&i| i >= n))
        {
            return Err(Error::InvalidMesh(format!(
                "face {f} refers to vertex {} but the mesh has {n} vertices",
                t.iter().find(|&&i| i >= n).unwrap_or(&0)
            )));
        }
        Ok(())
    }

    /// Number of vertices.
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// Number of triangles.
    pub fn face_count(&self) -> usize {
        self.triangles.len()
    }

    /// Mean of the vertex positions (zero for an empty mesh).
    pub fn centroid(&self) -> DVec3 {
        centroid(&self.positions)
    }

    /// Axis-aligned bounds `(min, max)`, or `None` for an empty mesh.
    pub fn bounds(&self) -> Option<(DVec3, DVec3)> {
        let first = *self.positions.first()?;
        Some(
            self.positions
                .iter()
                .fold((first, first), |(lo, hi), &p| (lo.min(p), hi.max(p))),
        )
    }

    /// Signed enclosed volume, `Σ (x_l · (x_m × x_n)) / 6`, computed relative to the vertex
    /// centroid so that a mesh far from the origin loses no precision. Positive for a closed
    /// mesh with outward (counter-clockwise) faces; meaningless for an open mesh.
    pub fn signed_volume(&self) -> f64 {
        signed_volume(&self.positions, &self.triangles, self.centroid())
    }
}

/// Refuses more than [`MAX_VERTICES`] vertices or [`MAX_FACES`] faces, naming the count.
fn check_counts(vertices: usize, faces: usize) -> Result<()> {
    for (what, value, limit) in [
        ("mesh vertices", vertices, MAX_VERTICES),
        ("mesh faces", faces, MAX_FACES),
    ] {
        if value > limit {
            return Err(Error::LimitExceeded {
                what: what.into(),
                value: value as u64,
                limit: limit as u64,
            });
        }
    }
    Ok(())
}

/// Mean of a set of points (zero if empty).
pub fn centroid(points: &[DVec3]) -> DVec3 {
    if points.is_empty() {
        return DVec3::ZERO;
    }
    points.iter().copied().sum::<DVec3>() / points.len() as f64
}

/// Signed volume of `triangles` over `positions`, with `center` subtracted from every vertex
/// first (any center gives the same value for a closed mesh; one near the mesh keeps precision).
/// Summed with Neumaier compensation so a million faces lose nothing to rounding.
pub fn signed_volume(positions: &[DVec3], triangles: &[[u32; 3]], center: DVec3) -> f64 {
    let mut sum = NeumaierSum::default();
    for t in triangles {
        let a = positions[t[0] as usize] - center;
        let b = positions[t[1] as usize] - center;
        let c = positions[t[2] as usize] - center;
        sum.add(a.dot(b.cross(c)));
    }
    sum.value() / 6.0
}

/// Unit vertex normals: the normalised sum of the incident faces' area-weighted normals (`+z`
/// for a vertex with no faces or a zero sum).
pub fn vertex_normals(positions: &[DVec3], triangles: &[[u32; 3]]) -> Vec<DVec3> {
    let mut n = vec![DVec3::ZERO; positions.len()];
    for t in triangles {
        let [a, b, c] = t.map(|i| positions[i as usize]);
        let f = (b - a).cross(c - a);
        for &i in t {
            n[i as usize] += f;
        }
    }
    n.into_iter()
        .map(|v| v.try_normalize().unwrap_or(DVec3::Z))
        .collect()
}

/// The faces around each vertex (CSR): offsets (`vertices + 1` entries) and face indices,
/// ascending within each vertex. Vertex `v`'s faces are `faces[offset[v]..offset[v + 1]]`.
pub(crate) fn faces_around(triangles: &[[u32; 3]], vertices: usize) -> (Vec<u32>, Vec<u32>) {
    let mut offset = vec![0u32; vertices + 1];
    for t in triangles {
        for &v in t {
            offset[v as usize + 1] += 1;
        }
    }
    for v in 0..vertices {
        offset[v + 1] += offset[v];
    }
    let mut fill = offset.clone();
    let mut faces = vec![0u32; triangles.len() * 3];
    for (f, t) in triangles.iter().enumerate() {
        for &v in t {
            faces[fill[v as usize] as usize] = f as u32;
            fill[v as usize] += 1;
        }
    }
    (offset, faces)
}

#[cfg(test)]
#[test]
fn faces_around_lists_each_faces_corners_in_face_order() {
    let (offset, faces) = faces_around(&[[0, 1, 2], [2, 1, 3]], 4);
    assert_eq!(offset, vec![0, 1, 3, 5, 6]);
    assert_eq!(faces, vec![0, 0, 1, 0, 1, 1]);
}

/// Compensated (Kahan–Babuška–Neumaier) summation.
#[derive(Debug, Clone, Copy, Default)]
pub struct NeumaierSum {
    sum: f64,
    compensation: f64,
}

impl NeumaierSum {
    /// Adds one term.
    #[inline]
    pub fn add(&mut self, x: f64) {
        let t = self.sum + x;
        if self.sum.abs() >= x.abs() {
            self.compensation += (self.sum - t) + x;
        } else {
            self.compensation += (x - t) + self.sum;
        }
        self.sum = t;
    }

    /// Adds another partial sum (its total and its compensation): combining per-chunk partials
    /// in a fixed order gives the same bits however the chunks were scheduled.
    #[inline]
    pub fn merge(&mut self, other: NeumaierSum) {
        self.add(other.sum);
        self.compensation += other.compensation;
    }

    /// The compensated total.
    #[inline]
    pub fn value(&self) -> f64 {
        self.sum + self.compensation
    }
}
