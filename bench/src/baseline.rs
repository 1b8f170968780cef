//! The paper's own CPU/GPU scheme, as a benchmark baseline for the fast [`Deformer`].
//!
//! [`PaperBaseline`] implements Hahmann et al., *Volume preserving FFD for programmable graphics
//! hardware* (sections 4, 5.1, 6 and 7) as the paper describes it, sequentially and in `f64`,
//! for the unweighted Problem 1 (the case the paper times). It is a faithful, reasonably
//! efficient rendering of that scheme — not a deliberately slow one — so that benchmarks
//! comparing it with [`Deformer`] are honest.
//!
//! ## Set-up (once per mesh and lattice structure)
//!
//! - Per vertex, the non-zero tensor products `B_ijk(u_s)` at its rest parameter, stored as a
//!   CSR-like list of `(node: u32, value: f64)` (the paper's "buffer object", sec. 6.4). A
//!   vertex outside the lattice box has an empty list (it is not deformed).
//! - The `N × F` sparse matrix **B** (rows = lattice nodes, columns = faces) with entries
//!   `(B_ijk(u_l) + B_ijk(u_m) + B_ijk(u_n)) / 6` (sec. 6.2), in CSR format (row pointers,
//!   `u32` column indices, `f64` values). Nodes shared by a face's vertices are merged into one
//!   entry, so a face inside one lattice cell has 64 entries (cubic B-splines) and the matrix
//!   holds about `64 · F` non-zeros (the paper's table 1: 5.7–6.5 % density on a 10³ grid).
//!
//! ## Per frame ([`PaperBaseline::solve`])
//!
//! 1. FFD of every vertex from its `B_ijk` list, in displacement form `x = p + Σ (P − P_rest) B`
//!    (the vertex shader of sec. 6.4).
//! 2. For each axis pass `a` (passes in the order given):
//!    1. the current volume by eq. (5) — one face loop writing an `F`-array of prism volumes,
//!       then a reduction (the paper's per-face kernel plus parallel scan, sec. 6.1); the prism
//!       is taken along the pass axis, i.e. eq. (5) with the axes permuted cyclically, which
//!       gives the same volume of a closed mesh;
//!    2. the face vector **V** of 2×2 determinants (sec. 6.2; the axis-`a` component of the
//!       unnormalised face normal);
//!    3. the SpMV `α = B · V`, row by row (the CSR kernel of Bell and Garland that the paper
//!       uses);
//!    4. `Σ α²` (a reduction) and the offsets `δ = a · α / Σ α²` with
//!       `a = (V_ref − V) / passes_left` (eq. 17);
//!    5. the lattice update (sec. 6.3) and the vertex update `x_a += Σ δ B` from the per-vertex
//!       lists, so the next pass sees this pass's output (sec. 5.1).
//!
//! ## How the fast path differs
//!
//! [`Deformer`] never forms **B**: it regroups eq. (10) by vertex. One face loop accumulates
//! `g_v = Σ_{f∋v} N_{f,a}` (three adds per face), the volume comes out of the same data as
//! `Σ_v x_{v,a} g_v / 6`, and `α = Bᵀ g / 6` is a scatter over the vertices with the compact
//! per-axis weights (64 multiply-adds per vertex, and `V ≈ F/2` on a closed mesh). The paper's
//! SpMV instead does about `64 · F` multiply-adds with an indexed load each, over a matrix of
//! about `12 · 64 · F` bytes (678 MB for an 874 K-face icosphere in a 10³ grid), plus a separate volume face loop and
//! per-vertex lists of `12 · 64` bytes per vertex.
//!
//! Stage times use [`std::time::Instant`].
//!
//! [`Deformer`]: isovol::corrector::Deformer

use std::time::Instant;

use glam::{DMat3, DVec3};
use serde::Serialize;

use isovol::ffd::{Frame, Lattice};
use isovol::mesh::{TriMesh, Validation, validate};
use isovol::spline::BasisKind;
use isovol::{Axis, DegenerateKind, Error, Result};

/// Milliseconds per stage of one axis pass, plus what the pass computed.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct BaselinePass {
    /// The axis the offsets moved along (`None` only in a default value).
    pub axis: Option<Axis>,
    /// Volume before the pass (eq. 5).
    pub volume_before: f64,
    /// Volume change this pass was asked for, `a = (V_ref − V) / passes_left`.
    pub target_change: f64,
    /// `Σ α²` over the lattice nodes.
    pub sum_alpha2: f64,
    /// Volume face loop and reduction (sec. 6.1).
    pub volume_ms: f64,
    /// Face vector **V** of 2×2 determinants (sec. 6.2).
    pub face_terms_ms: f64,
    /// Sparse matrix–vector product `α = B · V`.
    pub spmv_ms: f64,
    /// `Σ α²`.
    pub sum_sq_ms: f64,
    /// Offsets, lattice update and vertex update `x_a += Σ δ B`.
    pub update_ms: f64,
}

/// The result of [`PaperBaseline::solve`].
#[derive(Debug, Clone)]
pub struct BaselineResult {
    /// Deformed, corrected vertex positions (world space), in the mesh's vertex order.
    pub positions: Vec<DVec3>,
    /// The corrected lattice: the input lattice plus the offsets.
    pub lattice: Lattice,
    /// Volume of the rest mesh (the reference volume).
    pub rest_volume: f64,
    /// Volume after the plain FFD.
    pub plain_volume: f64,
    /// Volume after the correction passes (measured again, face by face).
    pub corrected_volume: f64,
    /// Plain FFD of all vertices.
    pub ffd_ms: f64,
    /// The axis passes, in order.
    pub per_pass: Vec<BaselinePass>,
    /// Final volume measurement.
    pub measure_ms: f64,
    /// World-space output positions and lattice.
    pub output_ms: f64,
    /// Everything in [`PaperBaseline::solve`].
    pub total_ms: f64,
}

impl BaselineResult {
    /// Plain FFD plus all passes: the per-frame work the paper times.
    pub fn frame_ms(&self) -> f64 {
        self.ffd_ms
            + self
                .per_pass
                .iter()
                .map(|p| p.volume_ms + p.face_terms_ms + p.spmv_ms + p.sum_sq_ms + p.update_ms)
                .sum::<f64>()
    }
}

/// The paper's volume-preserving FFD (unweighted Problem 1), with the `N × F` coefficient
/// matrix **B** in CSR format. See the [module documentation](self).
#[derive(Debug, Clone)]
pub struct PaperBaseline {
    triangles: Vec<[u32; 3]>,
    world_rest: Vec<DVec3>,
    validation: Validation,
    frame: Frame,
    structure: ([usize; 3], BasisKind, [usize; 3]),
    rotation: DMat3,
    /// Rest positions in frame-local coordinates relative to the rest centroid, per axis.
    rest: [Vec<f64>; 3],
    rest_volume: f64,
    // Per-vertex B_ijk(u_s) lists (CSR over vertices).
    vertex_ptr: Vec<usize>,
    vertex_node: Vec<u32>,
    vertex_value: Vec<f64>,
    // The N×F matrix B (CSR over nodes).
    row_ptr: Vec<usize>,
    col: Vec<u32>,
    value: Vec<f64>,
    setup_ms: f64,
    // Scratch.
    x: [Vec<f64>; 3],
    face_volume: Vec<f64>,
    face_v: Vec<f64>,
    alpha: Vec<f64>,
    delta: Vec<f64>,
}

impl PaperBaseline {
    /// Precomputes the per-vertex `B_ijk(u_s)` lists and the matrix **B** for `mesh` embedded in
    /// `lattice`'s box (the lattice's current points do not matter here).
    pub fn new(mesh: &TriMesh, lattice: &Lattice) -> Result<Self> {
        let t0 = Instant::now();
        mesh.check()?;
        if mesh.face_count() > u32::MAX as usize {
            return Err(Error::InvalidMesh(format!(
                "{} faces exceed the limit of {} (u32 column indices)",
                mesh.face_count(),
                u32::MAX
            )));
        }
        let nodes = lattice.node_count();
        if nodes > u32::MAX as usize {
            return Err(arg("lattice", "too many nodes for u32 indices"));
        }
        let frame = *lattice.frame();
        let (_, rest) = frame.centred_local(&mesh.positions);

        // Per-vertex non-zero B_ijk(u_s), ascending by node.
        let v_count = mesh.vertex_count();
        let mut vertex_ptr = Vec::with_capacity(v_count + 1);
        vertex_ptr.push(0);
        let per_vertex = lattice.degree().iter().map(|d| d + 1).product::<usize>();
        let mut vertex_node = Vec::with_capacity(v_count * per_vertex);
        let mut vertex_value = Vec::with_capacity(v_count * per_vertex);
        for &p in &mesh.positions {
            let mut row = lattice.basis_row(frame.param(p));
            row.retain(|&(_, b)| b != 0.0);
            row.sort_unstable_by_key(|&(n, _)| n);
            for (n, b) in row {
                vertex_node.push(n as u32);
                vertex_value.push(b);
            }
            vertex_ptr.push(vertex_node.len());
        }

        // B in CSR: count the merged entries per row, then fill face by face (so each row's
        // columns come out ascending).
        let list = |v: u32| {
            let (s, e) = (vertex_ptr[v as usize], vertex_ptr[v as usize + 1]);
            (&vertex_node[s..e], &vertex_value[s..e])
        };
        let mut row_ptr = vec![0usize; nodes + 1];
        for t in &mesh.triangles {
            merge3(t.map(list), |n, _| row_ptr[n as usize + 1] += 1);
        }
        for n in 0..nodes {
            row_ptr[n + 1] += row_ptr[n];
        }
        let nnz = row_ptr[nodes];
        let mut col = vec![0u32; nnz];
        let mut value = vec![0.0f64; nnz];
        let mut cursor = row_ptr[..nodes].to_vec();
        for (f, t) in mesh.triangles.iter().enumerate() {
            merge3(t.map(list), |n, b| {
                let k = &mut cursor[n as usize];
                col[*k] = f as u32;
                value[*k] = b;
                *k += 1;
            });
        }

        let f_count = mesh.face_count();
        let mut baseline = PaperBaseline {
            triangles: mesh.triangles.clone(),
            world_rest: mesh.positions.clone(),
            validation: validate(mesh),
            frame,
            structure: (lattice.dims(), lattice.kind(), lattice.degree()),
            rotation: frame.rotation(),
            x: rest.clone(),
            rest,
            rest_volume: 0.0,
            vertex_ptr,
            vertex_node,
            vertex_value,
            row_ptr,
            col,
            value,
            setup_ms: 0.0,
            face_volume: vec![0.0; f_count],
            face_v: vec![0.0; f_count],
            alpha: vec![0.0; nodes],
            delta: vec![0.0; nodes],
        };
        baseline.rest_volume = triple_product_volume(
            &baseline.triangles,
            &baseline.rest,
            &mut baseline.face_volume,
        );
        baseline.setup_ms = t0.elapsed().as_secs_f64() * 1e3;
        Ok(baseline)
    }

    /// Number of non-zeros of **B**.
    pub fn nnz(&self) -> usize {
        self.col.len()
    }

    /// Rows of **B** (lattice nodes `N`).
    pub fn rows(&self) -> usize {
        self.row_ptr.len() - 1
    }

    /// Columns of **B** (mesh faces `F`).
    pub fn cols(&self) -> usize {
        self.triangles.len()
    }

    /// `nnz / (N · F)`.
    pub fn density(&self) -> f64 {
        let cells = self.rows() as f64 * self.cols() as f64;
        if cells > 0.0 {
            self.nnz() as f64 / cells
        } else {
            0.0
        }
    }

    /// The matrix **B** in CSR form: `(row pointers, column indices, values)`.
    pub fn matrix(&self) -> (&[usize], &[u32], &[f64]) {
        (&self.row_ptr, &self.col, &self.value)
    }

    /// Non-zero `B_ijk(u_v)` of vertex `v`: `(nodes, values)`, ascending by node (empty outside
    /// the lattice box).
    pub fn vertex_basis(&self, v: usize) -> (&[u32], &[f64]) {
        let (s, e) = (self.vertex_ptr[v], self.vertex_ptr[v + 1]);
        (&self.vertex_node[s..e], &self.vertex_value[s..e])
    }

    /// Bytes of the CSR matrix **B** (row pointers, column indices, values).
    pub fn matrix_bytes(&self) -> usize {
        self.row_ptr.len() * size_of::<usize>()
            + self.col.len() * size_of::<u32>()
            + self.value.len() * size_of::<f64>()
    }

    /// Bytes of the per-vertex `B_ijk(u_s)` lists (pointers, node indices, values).
    pub fn vertex_basis_bytes(&self) -> usize {
        self.vertex_ptr.len() * size_of::<usize>()
            + self.vertex_node.len() * size_of::<u32>()
            + self.vertex_value.len() * size_of::<f64>()
    }

    /// Bytes of all precomputed data ([`matrix_bytes`](Self::matrix_bytes) plus
    /// [`vertex_basis_bytes`](Self::vertex_basis_bytes)).
    pub fn memory_bytes(&self) -> usize {
        self.matrix_bytes() + self.vertex_basis_bytes()
    }

    /// Milliseconds [`PaperBaseline::new`] took.
    pub fn setup_ms(&self) -> f64 {
        self.setup_ms
    }

    fn check_lattice(&self, lattice: &Lattice) -> Result<()> {
        let s = (lattice.dims(), lattice.kind(), lattice.degree());
        if *lattice.frame() != self.frame || s != self.structure {
            return Err(arg(
                "lattice",
                "its frame, dims, basis or degree differ from the lattice this baseline was \
                 built with; build a new PaperBaseline for it",
            ));
        }
        Ok(())
    }

    /// Deforms by `lattice`, then corrects the volume back to the rest volume with one pass per
    /// entry of `axes` (in order; `[]` gives the plain FFD).
    pub fn solve(&mut self, lattice: &Lattice, axes: &[Axis]) -> Result<BaselineResult> {
        let t_start = Instant::now();
        self.check_lattice(lattice)?;
        if !axes.is_empty() && !self.validation.closed {
            return Err(Error::not_closed(&self.validation));
        }
        let reference = self.rest_volume;
        let nodes = self.rows();

        // (1) Plain FFD from the per-vertex lists.
        let t = Instant::now();
        let displacement = lattice.local_displacements();
        for a in 0..3 {
            self.x[a].copy_from_slice(&self.rest[a]);
        }
        {
            let [x0, x1, x2] = &mut self.x;
            for v in 0..self.world_rest.len() {
                let (s, e) = (self.vertex_ptr[v], self.vertex_ptr[v + 1]);
                if s == e {
                    continue;
                }
                let mut d = DVec3::ZERO;
                for (&n, &b) in self.vertex_node[s..e].iter().zip(&self.vertex_value[s..e]) {
                    d += displacement[n as usize] * b;
                }
                x0[v] += d.x;
                x1[v] += d.y;
                x2[v] += d.z;
            }
        }
        let ffd_ms = ms(t);

        let mut offsets = vec![DVec3::ZERO; nodes];
        let mut per_pass = Vec::with_capacity(axes.len());
        let mut plain_volume = None;
        for (i, &axis) in axes.iter().enumerate() {
            let a = axis.index();
            let (b, c) = ((a + 1) % 3, (a + 2) % 3);
            let mut pass = BaselinePass {
                axis: Some(axis),
                ..Default::default()
            };

            // (2) Volume, eq. (5) along axis a: per-face prism volumes, then a reduction.
            let t = Instant::now();
            {
                let (xa, xb, xc) = (&self.x[a], &self.x[b], &self.x[c]);
                for (out, tri) in self.face_volume.iter_mut().zip(&self.triangles) {
                    let [l, m, n] = tri.map(|i| i as usize);
                    let det = (xb[m] - xb[l]) * (xc[n] - xc[l]) - (xc[m] - xc[l]) * (xb[n] - xb[l]);
                    *out = (xa[l] + xa[m] + xa[n]) / 6.0 * det;
                }
            }
            let volume = pairwise_sum(&self.face_volume);
            plain_volume.get_or_insert(volume);
            pass.volume_before = volume;
            pass.volume_ms = ms(t);

            // (3) Face vector V: the 2×2 determinants of eq. (10)–(12).
            let t = Instant::now();
            {
                let (xb, xc) = (&self.x[b], &self.x[c]);
                for (out, tri) in self.face_v.iter_mut().zip(&self.triangles) {
                    let [l, m, n] = tri.map(|i| i as usize);
                    *out = (xb[m] - xb[l]) * (xc[n] - xc[l]) - (xb[n] - xb[l]) * (xc[m] - xc[l]);
                }
            }
            pass.face_terms_ms = ms(t);

            // (4) SpMV α = B · V, one row (lattice node) at a time.
            let t = Instant::now();
            spmv(
                &self.row_ptr,
                &self.col,
                &self.value,
                &self.face_v,
                &mut self.alpha,
            );
            pass.spmv_ms = ms(t);

            // (5) Σ α².
            let t = Instant::now();
            let sum_alpha2 = sum_of_squares(&self.alpha);
            pass.sum_alpha2 = sum_alpha2;
            pass.sum_sq_ms = ms(t);
            if !(sum_alpha2 > 0.0 && sum_alpha2.is_finite()) {
                return Err(Error::Degenerate {
                    axis,
                    kind: DegenerateKind::ZeroVolumeGradient,
                });
            }

            // (6) Offsets δ = a α / Σ α² (eq. 17), lattice update, vertex update x_a += Σ δ B.
            let t = Instant::now();
            let change = (reference - volume) / (axes.len() - i) as f64;
            pass.target_change = change;
            let scale = change / sum_alpha2;
            for ((d, al), o) in self.delta.iter_mut().zip(&self.alpha).zip(&mut offsets) {
                *d = scale * al;
                o[a] += *d;
            }
            {
                let xa = &mut self.x[a];
                for (v, x) in xa.iter_mut().enumerate() {
                    let (s, e) = (self.vertex_ptr[v], self.vertex_ptr[v + 1]);
                    let mut d = 0.0;
                    for (&n, &w) in self.vertex_node[s..e].iter().zip(&self.vertex_value[s..e]) {
                        d += self.delta[n as usize] * w;
                    }
                    *x += d;
                }
            }
            pass.update_ms = ms(t);
            per_pass.push(pass);
        }

        let t = Instant::now();
        let corrected_volume =
            triple_product_volume(&self.triangles, &self.x, &mut self.face_volume);
        let measure_ms = ms(t);

        let t = Instant::now();
        let mut positions = self.world_rest.clone();
        for (v, p) in positions.iter_mut().enumerate() {
            if self.vertex_ptr[v] == self.vertex_ptr[v + 1] {
                continue;
            }
            let d = DVec3::new(
                self.x[0][v] - self.rest[0][v],
                self.x[1][v] - self.rest[1][v],
                self.x[2][v] - self.rest[2][v],
            );
            *p += self.rotation * d;
        }
        let mut corrected = lattice.clone();
        for (p, o) in corrected.points_mut().iter_mut().zip(&offsets) {
            *p += self.rotation * *o;
        }
        let output_ms = ms(t);

        Ok(BaselineResult {
            positions,
            lattice: corrected,
            rest_volume: self.rest_volume,
            plain_volume: plain_volume.unwrap_or(corrected_volume),
            corrected_volume,
            ffd_ms,
            per_pass,
            measure_ms,
            output_ms,
            total_ms: ms(t_start),
        })
    }
}

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

/// Merges three node-ascending `(nodes, values)` lists, calling `emit(node, Σ values / 6)` once
/// per distinct node, ascending.
#[inline]
fn merge3(lists: [(&[u32], &[f64]); 3], mut emit: impl FnMut(u32, f64)) {
    let mut pos = [0usize; 3];
    loop {
        let mut node = u32::MAX;
        let mut any = false;
        for (l, &p) in lists.iter().zip(&pos) {
            if let Some(&n) = l.0.get(p) {
                node = node.min(n);
                any = true;
            }
        }
        if !any {
            return;
        }
        let mut sum = 0.0;
        for (l, p) in lists.iter().zip(&mut pos) {
            if l.0.get(*p) == Some(&node) {
                sum += l.1[*p];
                *p += 1;
            }
        }
        emit(node, sum / 6.0);
    }
}

/// CSR sparse matrix–vector product `y = A x`, one dot product per row (four partial sums).
fn spmv(row_ptr: &[usize], col: &[u32], value: &[f64], x: &[f64], y: &mut [f64]) {
    for (r, out) in y.iter_mut().enumerate() {
        let (s, e) = (row_ptr[r], row_ptr[r + 1]);
        let (cols, vals) = (&col[s..e], &value[s..e]);
        let mut acc = [0.0f64; 4];
        let mut cc = cols.chunks_exact(4);
        let mut vc = vals.chunks_exact(4);
        for (c4, v4) in (&mut cc).zip(&mut vc) {
            for k in 0..4 {
                acc[k] += v4[k] * x[c4[k] as usize];
            }
        }
        let mut tail = 0.0;
        for (&c, &v) in cc.remainder().iter().zip(vc.remainder()) {
            tail += v * x[c as usize];
        }
        *out = (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail;
    }
}

fn sum_of_squares(x: &[f64]) -> f64 {
    let mut acc = [0.0f64; 4];
    let mut chunks = x.chunks_exact(4);
    for c in &mut chunks {
        for k in 0..4 {
            acc[k] += c[k] * c[k];
        }
    }
    let tail: f64 = chunks.remainder().iter().map(|v| v * v).sum();
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// Pairwise (tree) summation, the sequential analogue of the paper's parallel scan: error
/// `O(log n)` ulps instead of `O(n)`.
fn pairwise_sum(x: &[f64]) -> f64 {
    if x.len() <= 256 {
        let mut acc = [0.0f64; 4];
        let mut chunks = x.chunks_exact(4);
        for c in &mut chunks {
            for k in 0..4 {
                acc[k] += c[k];
            }
        }
        let tail: f64 = chunks.remainder().iter().sum();
        return (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail;
    }
    let (lo, hi) = x.split_at(x.len() / 2);
    pairwise_sum(lo) + pairwise_sum(hi)
}

/// `Σ x_l · (x_m × x_n) / 6` over coordinate arrays, through the per-face scratch `terms`.
fn triple_product_volume(triangles: &[[u32; 3]], x: &[Vec<f64>; 3], terms: &mut [f64]) -> f64 {
    let p = |i: u32| DVec3::new(x[0][i as usize], x[1][i as usize], x[2][i as usize]);
    for (out, t) in terms.iter_mut().zip(triangles) {
        *out = p(t[0]).dot(p(t[1]).cross(p(t[2])));
    }
    pairwise_sum(terms) / 6.0
}

fn arg(name: &str, message: &str) -> Error {
    Error::InvalidArgument {
        name: name.into(),
        message: message.into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn merge3_merges_duplicates() {
        let a = ([1u32, 3, 5].as_slice(), [1.0, 1.0, 1.0].as_slice());
        let b = ([3u32, 4].as_slice(), [2.0, 2.0].as_slice());
        let c = ([].as_slice(), [].as_slice());
        let mut out = Vec::new();
        merge3([a, b, c], |n, v| out.push((n, v * 6.0)));
        assert_eq!(out, vec![(1, 1.0), (3, 3.0), (4, 2.0), (5, 1.0)]);
    }

    #[test]
    fn pairwise_sum_matches() {
        let x: Vec<f64> = (0..1001).map(|i| i as f64).collect();
        assert_eq!(pairwise_sum(&x), 500_500.0);
        assert_eq!(sum_of_squares(&[1.0, 2.0, 3.0, 4.0, 5.0]), 55.0);
    }

    #[test]
    fn spmv_small() {
        // [[1 0 2], [0 3 0]] · [1 2 3] = [7 6]
        let mut y = [0.0; 2];
        spmv(
            &[0, 2, 3],
            &[0, 2, 1],
            &[1.0, 2.0, 3.0],
            &[1.0, 2.0, 3.0],
            &mut y,
        );
        assert_eq!(y, [7.0, 6.0]);
    }
}

/// The paper's scheme against the rest volume, the fast [`Deformer`], and the paper's sparsity
/// figures (`cargo test --release -p isovol-bench`).
#[cfg(test)]
mod against_the_deformer {
    use super::PaperBaseline;
    use isovol::corrector::{Correction, Deformer};
    use isovol::ffd::{Lattice, LatticeOptions, presets};
    use isovol::mesh::primitives::{icosphere, torus};
    use isovol::mesh::{TriMesh, signed_volume};
    use isovol::{Axis, DVec3, DegenerateKind, Error};

    fn fit(mesh: &TriMesh) -> Lattice {
        let (lo, hi) = mesh.bounds().unwrap();
        Lattice::fit(lo, hi, &LatticeOptions::default()).unwrap()
    }

    fn diagonal(mesh: &TriMesh) -> f64 {
        let (lo, hi) = mesh.bounds().unwrap();
        lo.distance(hi)
    }

    fn cases() -> Vec<(&'static str, TriMesh, Lattice)> {
        let mut out = Vec::new();
        for (name, mesh) in [
            ("icosphere", icosphere(12, 1.0, DVec3::ZERO)),
            ("torus", torus(1.0, 0.35, 48, 24)),
        ] {
            let mut twisted = fit(&mesh);
            presets::twist(&mut twisted, Axis::W, 120.0);
            let mut squashed = fit(&mesh);
            presets::squash(&mut squashed, Axis::W, 0.55);
            let mut both = fit(&mesh);
            presets::squash(&mut both, Axis::U, 0.7);
            presets::twist(&mut both, Axis::V, 90.0);
            out.push((name, mesh.clone(), twisted));
            out.push((name, mesh.clone(), squashed));
            out.push((name, mesh, both));
        }
        out
    }

    fn relative_error(mesh: &TriMesh, positions: &[DVec3]) -> f64 {
        let rest = mesh.signed_volume();
        let now = signed_volume(positions, &mesh.triangles, mesh.centroid());
        (now - rest).abs() / rest.abs()
    }

    #[test]
    fn corrected_volume_is_exact() {
        for (name, mesh, lattice) in cases() {
            let mut b = PaperBaseline::new(&mesh, &lattice).unwrap();
            let r = b.solve(&lattice, &Axis::ALL).unwrap();
            let plain_error = (r.plain_volume - r.rest_volume).abs() / r.rest_volume;
            assert!(
                plain_error > 1e-3,
                "{name}: the preset must change the volume"
            );
            let e = relative_error(&mesh, &r.positions);
            assert!(e <= 1e-12, "{name}: relative volume error {e:e}");
            let e = (r.corrected_volume - r.rest_volume).abs() / r.rest_volume;
            assert!(e <= 1e-12, "{name}: reported relative volume error {e:e}");
            assert_eq!(r.per_pass.len(), 3);
        }
    }

    #[test]
    fn matches_the_fast_deformer() {
        for (name, mesh, lattice) in cases() {
            let tolerance = 1e-10 * diagonal(&mesh);
            let mut b = PaperBaseline::new(&mesh, &lattice).unwrap();
            let mut d = Deformer::new(&mesh, &lattice).unwrap();
            for axes in ["xyz", "xy", "z", "zx"] {
                let correction = Correction::default().with_axes(axes).unwrap();
                let fast = d.solve(&lattice, &correction).unwrap();
                let slow = b.solve(&lattice, &correction.axes).unwrap();
                let worst = fast
                    .positions
                    .iter()
                    .zip(&slow.positions)
                    .map(|(p, q)| p.distance(*q))
                    .fold(0.0, f64::max);
                assert!(
                    worst <= tolerance,
                    "{name} {axes}: positions differ by {worst:e}"
                );
                let worst = fast
                    .lattice
                    .points()
                    .iter()
                    .zip(slow.lattice.points())
                    .map(|(p, q)| p.distance(*q))
                    .fold(0.0, f64::max);
                assert!(
                    worst <= tolerance,
                    "{name} {axes}: lattices differ by {worst:e}"
                );
                let rel = |x: f64, y: f64| (x - y).abs() / y.abs();
                assert!(rel(slow.plain_volume, fast.report.plain_volume) < 1e-12);
                assert!(rel(slow.rest_volume, fast.report.rest_volume) < 1e-13);
                for (s, f) in slow.per_pass.iter().zip(&fast.report.passes) {
                    assert_eq!(s.axis, Some(f.axis));
                    assert!(rel(s.sum_alpha2, f.sum_alpha2) < 1e-10, "{name} {axes}");
                }
            }
        }
    }

    #[test]
    fn sparsity_matches_the_paper() {
        let sphere = icosphere(12, 1.0, DVec3::ZERO);
        let donut = torus(1.0, 0.35, 48, 24);
        // The paper's own sphere: an icosahedron subdivided 4 times (5,120 faces, table 1: 322,598
        // non-zeros, 6.3 %).
        let paper_sphere = icosphere(16, 1.0, DVec3::ZERO);
        for (name, mesh) in [
            ("icosphere", sphere),
            ("torus", donut),
            ("paper sphere", paper_sphere),
        ] {
            let lattice = fit(&mesh);
            let b = PaperBaseline::new(&mesh, &lattice).unwrap();
            let f = mesh.face_count();
            let nnz = b.nnz();
            println!(
                "{name}: F = {f}, nnz = {nnz} ({:.2} per face, density {:.2} %), {:.1} MB matrix, \
             {:.1} MB vertex lists",
                nnz as f64 / f as f64,
                100.0 * b.density(),
                b.matrix_bytes() as f64 / 1e6,
                b.vertex_basis_bytes() as f64 / 1e6,
            );
            assert_eq!((b.rows(), b.cols()), (1000, f));
            assert!(nnz >= 27 * f && nnz <= 64 * 3 * f, "{name}: nnz {nnz}");
            assert!(nnz >= 20 * f);
            assert_eq!(
                b.memory_bytes(),
                b.matrix_bytes() + b.vertex_basis_bytes(),
                "{name}"
            );

            // Every column of B sums to 3/6 (partition of unity at each of the face's vertices);
            // every row's columns ascend; every vertex has at most 64 products summing to 1.
            let (row_ptr, col, value) = b.matrix();
            let mut column_sum = vec![0.0; f];
            for r in 0..b.rows() {
                let (s, e) = (row_ptr[r], row_ptr[r + 1]);
                assert!(col[s..e].windows(2).all(|w| w[0] < w[1]), "{name} row {r}");
                for k in s..e {
                    column_sum[col[k] as usize] += value[k];
                }
            }
            for (j, s) in column_sum.iter().enumerate() {
                assert!((s - 0.5).abs() < 1e-13, "{name}: column {j} sums to {s}");
            }
            for v in 0..mesh.vertex_count() {
                let (nodes, values) = b.vertex_basis(v);
                assert!(nodes.len() <= 64 && nodes.windows(2).all(|w| w[0] < w[1]));
                assert!((values.iter().sum::<f64>() - 1.0).abs() < 1e-13);
            }
            if name == "paper sphere" {
                // Table 1 reports ≈ 63 non-zeros per face on the 10³ grid.
                let per_face = nnz as f64 / f as f64;
                assert!((55.0..=80.0).contains(&per_face), "{per_face}");
            }
        }
    }

    #[test]
    fn passes_follow_the_axes() {
        for (name, mesh, lattice) in cases() {
            let mut b = PaperBaseline::new(&mesh, &lattice).unwrap();
            let plain = b.solve(&lattice, &[]).unwrap();
            assert!(plain.per_pass.is_empty());
            assert_eq!(plain.plain_volume, plain.corrected_volume);
            assert_eq!(plain.lattice, lattice);

            let r = b.solve(&lattice, &[Axis::U, Axis::V]).unwrap();
            assert_eq!(r.per_pass.len(), 2, "{name}");
            assert_eq!(r.per_pass[0].axis, Some(Axis::U));
            assert_eq!(r.per_pass[1].axis, Some(Axis::V));
            for p in &r.per_pass {
                assert!(p.sum_alpha2 > 0.0, "{name}");
                assert!(p.volume_ms >= 0.0 && p.spmv_ms >= 0.0 && p.update_ms >= 0.0);
            }
            assert!(relative_error(&mesh, &r.positions) <= 1e-12, "{name}");
            // z is untouched exactly: vertices and lattice.
            for (p, q) in r.positions.iter().zip(&plain.positions) {
                assert_eq!(p.z, q.z, "{name}");
            }
            for (p, q) in r.lattice.points().iter().zip(lattice.points()) {
                assert_eq!(p.z, q.z, "{name}");
            }
            assert!(
                r.positions
                    .iter()
                    .zip(&plain.positions)
                    .any(|(p, q)| p.x != q.x)
            );

            let r = b.solve(&lattice, &[Axis::W]).unwrap();
            assert_eq!(r.per_pass.len(), 1);
            assert!(relative_error(&mesh, &r.positions) <= 1e-12, "{name}");
            for (p, q) in r.positions.iter().zip(&plain.positions) {
                assert_eq!((p.x, p.y), (q.x, q.y), "{name}");
            }
        }
    }

    #[test]
    fn degenerate_and_mismatched_inputs() {
        let mesh = icosphere(6, 1.0, DVec3::ZERO);
        // A lattice far away from the mesh: no vertex inside, Σα² = 0.
        let far = Lattice::fit(
            DVec3::splat(10.0),
            DVec3::splat(11.0),
            &LatticeOptions::default(),
        )
        .unwrap();
        let mut b = PaperBaseline::new(&mesh, &far).unwrap();
        assert_eq!(b.nnz(), 0);
        match b.solve(&far, &[Axis::V]) {
            Err(Error::Degenerate {
                axis: Axis::V,
                kind: DegenerateKind::ZeroVolumeGradient,
            }) => {}
            other => panic!("expected a degenerate error, got {other:?}"),
        }
        let r = b.solve(&far, &[]).unwrap();
        assert_eq!(r.positions, mesh.positions);

        let lattice = fit(&mesh);
        assert!(matches!(
            b.solve(&lattice, &Axis::ALL),
            Err(Error::InvalidArgument { .. })
        ));

        // At rest the output is the input, bit for bit, and the volume already the reference.
        let mut b = PaperBaseline::new(&mesh, &lattice).unwrap();
        let r = b.solve(&lattice, &[]).unwrap();
        assert_eq!(r.positions, mesh.positions);
        let r = b.solve(&lattice, &Axis::ALL).unwrap();
        assert!(relative_error(&mesh, &r.positions) <= 1e-13);

        // An open mesh cannot be volume-corrected.
        let mut open = mesh.clone();
        open.triangles.pop();
        let mut b = PaperBaseline::new(&open, &lattice).unwrap();
        assert!(matches!(
            b.solve(&lattice, &Axis::ALL),
            Err(Error::NotClosed { .. })
        ));
        assert!(b.solve(&lattice, &[]).is_ok());
    }

    /// Timing on a dragon-sized icosphere (437 K vertices, 874 K faces) with a 10³ lattice:
    /// `cargo test --release -p isovol-bench timing_437k -- --ignored --nocapture`.
    #[test]
    #[ignore]
    fn timing_437k() {
        let mesh = icosphere(209, 1.0, DVec3::ZERO);
        let mut lattice = fit(&mesh);
        presets::twist(&mut lattice, Axis::W, 90.0);
        presets::squash(&mut lattice, Axis::W, 0.7);
        let t = std::time::Instant::now();
        let mut b = PaperBaseline::new(&mesh, &lattice).unwrap();
        let setup = t.elapsed().as_secs_f64() * 1e3;
        println!(
            "V = {}, F = {}, N = {}: nnz = {} ({:.2}/face, density {:.2} %), matrix {:.1} MB, \
         vertex lists {:.1} MB, total {:.1} MB; set-up {setup:.0} ms (internal {:.0} ms)",
            mesh.vertex_count(),
            mesh.face_count(),
            b.rows(),
            b.nnz(),
            b.nnz() as f64 / mesh.face_count() as f64,
            100.0 * b.density(),
            b.matrix_bytes() as f64 / 1e6,
            b.vertex_basis_bytes() as f64 / 1e6,
            b.memory_bytes() as f64 / 1e6,
            b.setup_ms(),
        );
        let mut d = Deformer::new(&mesh, &lattice).unwrap();
        let correction = Correction::default();
        for round in 0..3 {
            let t = std::time::Instant::now();
            let r = b.solve(&lattice, &Axis::ALL).unwrap();
            let slow = t.elapsed().as_secs_f64() * 1e3;
            let t = std::time::Instant::now();
            let s = d.solve(&lattice, &correction).unwrap();
            let fast = t.elapsed().as_secs_f64() * 1e3;
            println!(
                "round {round}: baseline xyz {slow:.1} ms wall (ffd {:.1} + passes, frame {:.1}, \
             total {:.1}); fast Deformer {fast:.1} ms wall (total {:.1}); ratio {:.1}×; \
             baseline rel. error {:.1e}",
                r.ffd_ms,
                r.frame_ms(),
                r.total_ms,
                s.report.times.total_ms,
                slow / fast,
                (r.corrected_volume - r.rest_volume).abs() / r.rest_volume,
            );
            let ft = &s.report.times;
            println!(
                "  fast: ffd {:.1} ms, measure {:.1} ms, output {:.1} ms",
                ft.ffd_ms, ft.measure_ms, ft.output_ms
            );
            for p in &ft.passes {
                println!(
                    "  fast pass: gradient {:.1} ms, alpha {:.1} ms, solve {:.1} ms, update {:.1} ms",
                    p.gradient_ms, p.alpha_ms, p.solve_ms, p.update_ms
                );
            }
            for p in &r.per_pass {
                println!(
                    "  pass {:?}: volume {:.1} ms, face terms {:.1} ms, spmv {:.1} ms, \
                 sum sq {:.3} ms, update {:.1} ms",
                    p.axis, p.volume_ms, p.face_terms_ms, p.spmv_ms, p.sum_sq_ms, p.update_ms
                );
            }
        }
    }
}
