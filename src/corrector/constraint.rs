//! Direct-manipulation constraints (paper, problem 2): a point on the rest surface and where it
//! must go.

use glam::DVec3;

use crate::mesh::TriMesh;
use crate::{Error, Result};

/// A point on the rest mesh.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SurfacePoint {
    /// A vertex.
    Vertex(u32),
    /// A point of a face, by barycentric coordinates of its three corners (summing to 1).
    Face {
        /// The face index.
        face: u32,
        /// Barycentric coordinates.
        bary: [f64; 3],
    },
}

impl SurfacePoint {
    /// The `(vertex, weight)` pairs that define the point as a combination of vertices.
    /// Because the deformed mesh is the linear interpolation of its deformed vertices, this point
    /// of the *displayed* deformed surface is `Σ weight · x_vertex`.
    pub fn vertex_weights(&self, mesh: &TriMesh) -> Result<Vec<(u32, f64)>> {
        match *self {
            SurfacePoint::Vertex(v) => {
                if v as usize >= mesh.vertex_count() {
                    return Err(Error::arg(
                        "source",
                        format!(
                            "vertex {v} is out of range (mesh has {})",
                            mesh.vertex_count()
                        ),
                    ));
                }
                Ok(vec![(v, 1.0)])
            }
            SurfacePoint::Face { face, bary } => {
                let t = mesh.triangles.get(face as usize).ok_or_else(|| {
                    Error::arg(
                        "source",
                        format!(
                            "face {face} is out of range (mesh has {})",
                            mesh.face_count()
                        ),
                    )
                })?;
                let sum: f64 = bary.iter().sum();
                if !bary.iter().all(|b| b.is_finite()) || (sum - 1.0).abs() > 1e-9 {
                    return Err(Error::arg(
                        "source",
                        format!("barycentric coordinates {bary:?} must be finite and sum to 1"),
                    ));
                }
                Ok((0..3)
                    .map(|c| (t[c], bary[c]))
                    .filter(|&(_, w)| w != 0.0)
                    .collect())
            }
        }
    }

    /// Position of the point on a mesh with these triangles and `positions`.
    pub fn position(&self, mesh: &TriMesh, positions: &[DVec3]) -> Result<DVec3> {
        Ok(self
            .vertex_weights(mesh)?
            .into_iter()
            .map(|(v, w)| positions[v as usize] * w)
            .sum())
    }

    /// The closest point of `mesh`'s surface to `p` (brute force over faces, `O(F)`); for a
    /// point cloud, the nearest vertex.
    pub fn closest(mesh: &TriMesh, p: DVec3) -> Result<SurfacePoint> {
        if mesh.triangles.is_empty() {
            let v = mesh
                .positions
                .iter()
                .enumerate()
                .min_by(|a, b| a.1.distance_squared(p).total_cmp(&b.1.distance_squared(p)))
                .ok_or_else(|| Error::arg("source", "the mesh has no vertices"))?;
            return Ok(SurfacePoint::Vertex(v.0 as u32));
        }
        let mut best = (f64::INFINITY, 0u32, [1.0, 0.0, 0.0]);
        for (f, t) in mesh.triangles.iter().enumerate() {
            let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
            let bary = closest_on_triangle(p, a, b, c);
            let q = a * bary[0] + b * bary[1] + c * bary[2];
            let d = q.distance_squared(p);
            if d < best.0 {
                best = (d, f as u32, bary);
            }
        }
        Ok(SurfacePoint::Face {
            face: best.1,
            bary: best.2,
        })
    }
}

/// A drag: the rest-surface point `source` must end at world position `target`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointConstraint {
    /// The point on the rest mesh.
    pub source: SurfacePoint,
    /// Where it must go (world space).
    pub target: DVec3,
}

/// Barycentric coordinates of the point of triangle `abc` closest to `p` (Ericson, *Real-Time
/// Collision Detection*, 5.1.5). Degenerate triangles fall back to the closest corner or edge.
pub fn closest_on_triangle(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> [f64; 3] {
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(ap);
    let d2 = ac.dot(ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return [1.0, 0.0, 0.0];
    }
    let bp = p - b;
    let d3 = ab.dot(bp);
    let d4 = ac.dot(bp);
    if d3 >= 0.0 && d4 <= d3 {
        return [0.0, 1.0, 0.0];
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return [1.0 - v, v, 0.0];
    }
    let cp = p - c;
    let d5 = ab.dot(cp);
    let d6 = ac.dot(cp);
    if d6 >= 0.0 && d5 <= d6 {
        return [0.0, 0.0, 1.0];
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return [1.0 - w, 0.0, w];
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return [0.0, 1.0 - w, w];
    }
    let denom = va + vb + vc;
    if denom == 0.0 || !denom.is_finite() {
        return [1.0, 0.0, 0.0];
    }
    let v = vb / denom;
    let w = vc / denom;
    [1.0 - v - w, v, w]
}
