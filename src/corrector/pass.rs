//! One correction pass of the [`Deformer`] along a lattice axis.
//!
//! Work happens in frame-local coordinates relative to the rest centroid, as three coordinate
//! arrays, so a pass along axis `a` touches one array and the face term is one 2×2 determinant.
//! Per pass on axis `a`:
//!
//! 1. `g_v = Σ_{f∋v} N_{f,a}` (area-weighted normal component, one face loop); then the current
//!    volume is `V = Σ_v x_{v,a} g_v / 6` (the paper's eq. 5 regrouped by vertex), and `g` does
//!    not depend on the `a` coordinates, so the volume is exactly linear in the offsets.
//! 2. `α = Bᵀ g / 6` (eq. 10 regrouped by vertex: no N×F matrix).
//! 3. Minimal weighted-norm offsets meeting `α·δ = (V_ref − V)/passes_left` and the drag rows:
//!    `δ = ω⁻¹ Cᵀ λ` with `(C ω⁻¹ Cᵀ) λ = rhs` (eq. 17 and eq. 21 for one drag).
//! 4. `x_a += B δ`.
//!
//! Taking the right-hand side from the *measured* volume lets the last pass absorb rounding, so
//! the result is exact to machine precision.
//!
//! Stages 1–3 are here; step 4 and the order of the passes are the solve's loop in
//! `deformer.rs`.

use super::deformer::SolveInputs;
use super::gram::solve_gram;
use super::objects::Objects;
use super::{Correction, Deformer, MAX_CONSTRAINTS, VolumeScope};
use crate::mesh::NeumaierSum;
use crate::par;
use crate::{Axis, DegenerateKind, Error, Result};

/// A pass's summed |gradient| below this fraction of its scale is treated as zero.
const GRADIENT_NOISE: f64 = 1e-10;

impl Deformer {
    /// Face loop for axis `a`: `g_v = Σ_{f∋v} N_{f,a}`; returns the volume `Σ x_{v,a} g_v / 6`
    /// and `Σ |g_v|` over the inside vertices (per-chunk partials, merged in chunk order).
    ///
    /// On one thread the face loop adds each face's term to its three vertices; on several,
    /// each face's term is written first and then each vertex sums its faces (no write
    /// conflicts). Both add a vertex's face terms in ascending face order starting from zero,
    /// so `g` — and everything after it — has the same bits on every thread count.
    fn gradient(&mut self, a: usize) -> (f64, f64) {
        let (b, c) = ((a + 1) % 3, (a + 2) % 3);
        let (xb, xc) = (&self.x[b], &self.x[c]);
        let normal = |t: &[u32; 3]| {
            let [l, m, n] = t.map(|i| i as usize);
            let (e1b, e1c) = (xb[m] - xb[l], xc[m] - xc[l]);
            let (e2b, e2c) = (xb[n] - xb[l], xc[n] - xc[l]);
            e1b * e2c - e1c * e2b
        };
        let triangles = &self.triangles;
        if par::threads() > 1 {
            let vertices = self.g.len();
            let around = self
                .faces_around
                .get_or_insert_with(|| FacesAround::new(triangles, vertices));
            par::for_each_chunk_mut(&mut around.normal, |start, chunk| {
                for (n, t) in chunk.iter_mut().zip(&triangles[start..]) {
                    *n = normal(t);
                }
            });
            let around = &*around;
            par::for_each_chunk_mut(&mut self.g, |start, chunk| {
                for (i, g) in chunk.iter_mut().enumerate() {
                    let v = start + i;
                    let faces =
                        &around.faces[around.start[v] as usize..around.start[v + 1] as usize];
                    let mut sum = 0.0;
                    for &f in faces {
                        sum += around.normal[f as usize];
                    }
                    *g = sum;
                }
            });
        } else {
            let g = &mut self.g;
            g.fill(0.0);
            for t in triangles {
                let n = normal(t);
                for &v in t {
                    g[v as usize] += n;
                }
            }
        }
        let (g, xa, inside) = (&self.g, &self.x[a], self.embedding.inside().len());
        let partials = par::map_chunks(g.len(), |r| {
            let mut volume = NeumaierSum::default();
            for (x, g) in xa[r.clone()].iter().zip(&g[r.clone()]) {
                volume.add(x * g);
            }
            let inside = r.start.min(inside)..r.end.min(inside);
            let magnitude: f64 = g[inside].iter().map(|g| g.abs()).sum();
            (volume, magnitude)
        });
        let mut volume = NeumaierSum::default();
        let mut magnitude = 0.0;
        for (v, m) in partials {
            volume.merge(v);
            magnitude += m;
        }
        (volume.value() / 6.0, magnitude)
    }

    /// The largest face area of the current positions' bounding box: the size against which a
    /// pass's summed |gradient| (about the mesh's projected area, times 6) is judged to be
    /// rounding noise — e.g. a lattice squashed flat along the pass axis, where every
    /// coordinate difference along it is rounding.
    fn area_scale(&self) -> f64 {
        let extent = |x: &[f64]| {
            let bounds = |x: &[f64], init| {
                x.iter()
                    .fold(init, |(lo, hi): (f64, f64), &v| (lo.min(v), hi.max(v)))
            };
            let parts = par::map_chunks(x.len(), |r| {
                bounds(&x[r], (f64::INFINITY, f64::NEG_INFINITY))
            });
            let (lo, hi) = parts
                .into_iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (l, h)| {
                    (lo.min(l), hi.max(h))
                });
            if hi >= lo { hi - lo } else { 0.0 }
        };
        let [ex, ey, ez] = [extent(&self.x[0]), extent(&self.x[1]), extent(&self.x[2])];
        (ex * ey).max(ey * ez).max(ez * ex)
    }

    /// Stage 1 of a volume pass along `axis`: the vertex gradient `g` and the current (world)
    /// volume, refused when non-finite or when `g` is cancellation noise against the box's area.
    pub(super) fn pass_gradient(
        &mut self,
        axis: Axis,
        area_scale: &mut Option<f64>,
    ) -> Result<f64> {
        let (volume, gradient) = self.gradient(axis.index());
        if !volume.is_finite() {
            return Err(Error::Degenerate {
                axis,
                kind: DegenerateKind::NonFinite { what: "volume" },
            });
        }
        let scale = *area_scale.get_or_insert_with(|| self.area_scale());
        // A gradient this far below the box's area is cancellation noise, whose "solution"
        // would be garbage.
        if gradient <= GRADIENT_NOISE * scale {
            return Err(Error::Degenerate {
                axis,
                kind: DegenerateKind::ZeroVolumeGradient,
            });
        }
        Ok(self.orientation * volume)
    }

    /// Stage 2: `α = Bᵀ g / 6`.
    pub(super) fn pass_alpha(&mut self) {
        self.alpha.fill(0.0);
        self.embedding.scatter(&self.g, &mut self.alpha);
        for al in &mut self.alpha {
            *al /= 6.0;
        }
    }

    /// Stage 3: the minimal weighted-norm offsets `δ = ω⁻¹ Cᵀ λ` along `axis` meeting the volume
    /// rows (`(row, local volume change)`: α for the total, or one per object) and every drag
    /// row; returns `λ` and the first volume row's `Σ α²/ω` (0 without volume rows).
    pub(super) fn pass_offsets(
        &self,
        axis: Axis,
        inputs: &SolveInputs,
        volume_rows: &[(&[f64], f64)],
        delta: &mut [f64],
    ) -> Result<(Vec<f64>, f64)> {
        let a = axis.index();
        let inv_w = &inputs.inv_w;
        let mut constraint_rows: Vec<&[f64]> =
            Vec::with_capacity(inputs.rows.len() + volume_rows.len());
        let mut rhs = Vec::with_capacity(inputs.rows.len() + volume_rows.len());
        for &(row, change) in volume_rows {
            constraint_rows.push(row);
            rhs.push(change);
        }
        for (k, row) in inputs.rows.iter().enumerate() {
            let current: f64 = inputs.sources[k]
                .iter()
                .map(|&(v, w)| w * self.x[a][v as usize])
                .sum();
            constraint_rows.push(row);
            rhs.push(inputs.targets[k][a] - current);
        }
        let kdim = constraint_rows.len();
        let mut gram = vec![0.0; kdim * kdim];
        for i in 0..kdim {
            for j in 0..=i {
                let s: f64 = constraint_rows[i]
                    .iter()
                    .zip(constraint_rows[j])
                    .zip(inv_w)
                    .map(|((x, y), w)| x * y * w)
                    .sum();
                gram[i * kdim + j] = s;
                gram[j * kdim + i] = s;
            }
        }
        let lambda = solve_gram(&gram, &rhs, volume_rows.len())
            .map_err(|kind| Error::Degenerate { axis, kind })?;
        for (n, d) in delta.iter_mut().enumerate() {
            let s: f64 = constraint_rows
                .iter()
                .zip(&lambda)
                .map(|(r, l)| r[n] * l)
                .sum();
            *d = inv_w[n] * s;
        }
        if delta.iter().any(|d| !d.is_finite()) {
            return Err(Error::Degenerate {
                axis,
                kind: DegenerateKind::NonFinite { what: "offsets" },
            });
        }
        Ok((lambda, if volume_rows.is_empty() { 0.0 } else { gram[0] }))
    }

    /// For [`VolumeScope::Each`] on a mesh of several objects: each object's target volume
    /// (world), `None` for an object with no vertex inside the lattice (nothing can move it).
    /// `None` overall for `Total`, without volume passes, or with a single object.
    pub(super) fn each_targets(
        &mut self,
        correction: &Correction,
        inputs: &SolveInputs,
    ) -> Result<Option<Vec<Option<f64>>>> {
        if correction.volume != VolumeScope::Each || correction.axes.is_empty() {
            return Ok(None);
        }
        let objects = self
            .objects
            .get_or_insert_with(|| Objects::new(&self.triangles, self.rank.len()));
        if objects.count <= 1 {
            return Ok(None);
        }
        let mut reachable = vec![false; objects.count];
        for w in 0..self.embedding.inside().len() {
            if let Some(r) = reachable.get_mut(objects.vertex[w] as usize) {
                *r = true;
            }
        }
        let rows = reachable.iter().filter(|&&r| r).count();
        if rows + inputs.rows.len() > MAX_CONSTRAINTS {
            return Err(Error::LimitExceeded {
                what: "objects keeping their own volume (volume: each) plus drags".into(),
                value: (rows + inputs.rows.len()) as u64,
                limit: MAX_CONSTRAINTS as u64,
            });
        }
        let rest = objects.volumes(&self.triangles, &self.rest);
        // A reference volume other than the rest volume scales every object alike.
        let scale = match correction.reference_volume {
            Some(r) if self.rest_volume != 0.0 => r / self.rest_volume,
            _ => 1.0,
        };
        Ok(Some(
            rest.iter()
                .zip(&reachable)
                .map(|(&v, &r)| r.then_some(self.orientation * v * scale))
                .collect(),
        ))
    }

    /// One volume row per reachable object for a pass along axis `a` (after its gradient):
    /// `α_k = Bᵀ g⁽ᵏ⁾ / 6` and the local volume change asked of it.
    pub(super) fn object_rows(
        &self,
        a: usize,
        targets: &[Option<f64>],
        passes_left: usize,
    ) -> Vec<(Vec<f64>, f64)> {
        let Some(objects) = &self.objects else {
            return Vec::new();
        };
        let volumes = objects.pass_volumes(&self.x[a], &self.g);
        let mut rows = Vec::new();
        let mut masked = vec![0.0; self.g.len()];
        for (k, target) in targets.iter().enumerate() {
            let Some(target) = *target else { continue };
            for ((m, g), &o) in masked.iter_mut().zip(&self.g).zip(&objects.vertex) {
                *m = if o == k as u32 { *g } else { 0.0 };
            }
            let mut alpha = vec![0.0; self.alpha.len()];
            self.embedding.scatter(&masked, &mut alpha);
            for al in &mut alpha {
                *al /= 6.0;
            }
            let change = (target - self.orientation * volumes[k]) / passes_left as f64;
            rows.push((alpha, self.orientation * change));
        }
        rows
    }
}

/// The faces around each vertex, grouped by vertex in ascending face order, and a per-face
/// scratch value: what the gradient needs to run on several threads without write conflicts.
#[derive(Debug, Clone)]
pub(crate) struct FacesAround {
    /// Vertex `v`'s faces are `faces[start[v]..start[v + 1]]`.
    start: Vec<u32>,
    faces: Vec<u32>,
    /// Per face: the current pass's normal component `N_{f,a}`.
    normal: Vec<f64>,
}

impl FacesAround {
    fn new(triangles: &[[u32; 3]], vertex_count: usize) -> FacesAround {
        let (start, faces) = crate::mesh::faces_around(triangles, vertex_count);
        FacesAround {
            start,
            faces,
            normal: vec![0.0; triangles.len()],
        }
    }
}
