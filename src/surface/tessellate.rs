//! Tessellation of a surface into the crate's [`TriMesh`], so the mesh exporters and the mesh
//! volume apply.
//!
//! Each patch is sampled on a grid aligned with its knots (`samples_per_span` segments per knot
//! span, so knots — where the surface may be only C0 — are grid lines). Vertices on seams,
//! poles and shared corners are *welded through the control-point indices* (see
//! [`Topology::number_grid_nodes`](super::Topology::number_grid_nodes)), not by comparing
//! positions, so a closed surface gives a closed, consistently oriented mesh whatever the
//! rounding of the two patches' evaluations. Triangles follow `S_u × S_v`; triangles that
//! collapse at a pole are dropped.

use super::Surface;
use crate::mesh::TriMesh;
use crate::{Error, Result};

/// Largest `samples_per_span` accepted.
pub const MAX_SAMPLES_PER_SPAN: usize = 256;

/// Parameters of a knot-aligned grid: `k` equal steps per non-empty span, ending at 1.
pub(crate) fn grid_parameters(knots: &[f64], k: usize) -> Vec<f64> {
    let mut out = Vec::new();
    for w in knots.windows(2) {
        let (t0, t1) = (w[0], w[1]);
        if t1 > t0 {
            for i in 0..k {
                out.push(t0 + (t1 - t0) * (i as f64 / k as f64));
            }
        }
    }
    out.push(1.0);
    out
}

/// A tessellation that remembers where each triangle lies on the surface, for picking: a hit
/// at barycentric coordinates `b` in triangle `t` is the surface point
/// `(patch[t], Σ b_k uv[t][k])`.
#[derive(Debug, Clone, PartialEq)]
pub struct Tessellation {
    /// The welded, closed triangle mesh.
    pub mesh: TriMesh,
    /// The patch of each triangle.
    pub triangle_patch: Vec<u32>,
    /// The `(u, v)` of each triangle's corners in its own patch (a vertex on a seam has other
    /// parameters in the neighbouring patch).
    pub triangle_uv: Vec<[[f64; 2]; 3]>,
}

impl Surface {
    /// A closed (for a closed surface), consistently oriented triangle mesh with
    /// `samples_per_span` (1..=256) segments per knot span in each direction.
    pub fn tessellate(&self, samples_per_span: usize) -> Result<TriMesh> {
        Ok(self.tessellation(samples_per_span)?.mesh)
    }

    /// [`Surface::tessellate`] with each triangle's patch and corner parameters.
    pub fn tessellation(&self, samples_per_span: usize) -> Result<Tessellation> {
        if !(1..=MAX_SAMPLES_PER_SPAN).contains(&samples_per_span) {
            return Err(Error::arg(
                "samples_per_span",
                format!("{samples_per_span}; use 1..={MAX_SAMPLES_PER_SPAN}"),
            ));
        }
        let topology = self.topology()?;
        let params: Vec<[Vec<f64>; 2]> = self
            .patches()
            .iter()
            .map(|p| {
                [
                    grid_parameters(p.knots(0), samples_per_span),
                    grid_parameters(p.knots(1), samples_per_span),
                ]
            })
            .collect();
        let grids: Vec<[usize; 2]> = params.iter().map(|[a, b]| [a.len(), b.len()]).collect();
        let total: usize = grids.iter().map(|[a, b]| a * b).sum();
        if total > u32::MAX as usize / 2 {
            return Err(Error::arg(
                "samples_per_span",
                format!("{samples_per_span} gives {total} grid nodes, too many for one mesh"),
            ));
        }
        let (nodes, count) = topology.number_grid_nodes(self, &grids)?;
        let mut positions = vec![glam::DVec3::ZERO; count];
        let mut done = vec![false; count];
        let mut triangles = Vec::new();
        let mut triangle_patch = Vec::new();
        let mut triangle_uv = Vec::new();
        for (q, patch) in self.patches().iter().enumerate() {
            let [pu, pv] = &params[q];
            let nu = pu.len();
            let ids = &nodes[q];
            for (j, &v) in pv.iter().enumerate() {
                for (i, &u) in pu.iter().enumerate() {
                    let id = ids[i + nu * j] as usize;
                    if !done[id] {
                        done[id] = true;
                        positions[id] = patch.eval(self.points(), u, v);
                    }
                }
            }
            for j in 0..pv.len() - 1 {
                for i in 0..nu - 1 {
                    let a = ids[i + nu * j];
                    let b = ids[i + 1 + nu * j];
                    let c = ids[i + 1 + nu * (j + 1)];
                    let d = ids[i + nu * (j + 1)];
                    let (u0, u1, v0, v1) = (pu[i], pu[i + 1], pv[j], pv[j + 1]);
                    let corners = [[u0, v0], [u1, v0], [u1, v1], [u0, v1]];
                    for (t, k) in [([a, b, c], [0, 1, 2]), ([a, c, d], [0, 2, 3])] {
                        if t[0] != t[1] && t[1] != t[2] && t[0] != t[2] {
                            triangles.push(t);
                            triangle_patch.push(q as u32);
                            triangle_uv.push(k.map(|k| corners[k]));
                        }
                    }
                }
            }
        }
        Ok(Tessellation {
            mesh: TriMesh::new(positions, triangles)?,
            triangle_patch,
            triangle_uv,
        })
    }
}
