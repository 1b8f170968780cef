//! Per-vertex set-up data: where each vertex sits in the lattice, stored compactly, and the two
//! hot kernels built on it: [`Embedding::scatter`] (`Bᵀ g`: vertex values summed into nodes) and
//! [`Embedding::gather`] (`B δ`: node values interpolated at vertices). The tensor products
//! `B_i B_j B_k` are formed on the fly, so nothing of size vertices × nodes is ever stored.
//!
//! Storage per inside vertex: the index of its first influencing node, plus either the `d+1`
//! weights per axis, or — for the uniform cubic B-spline — just the three local span
//! parameters, from which the weights are recomputed in a few flops: 32 bytes per vertex instead
//! of 100, three times less memory at the same speed (measured with `isovol bench`; see
//! ARCHITECTURE.md).

// Index loops mirror the tensor-product sums and unroll for constant orders.
#![allow(clippy::needless_range_loop)]

use std::ops::Range;

use glam::DVec3;

use super::Lattice;
use crate::par;
use crate::spline::uniform_cubic;

// One file per instruction set; the kernel is chosen in this file only (`scatter_range`,
// `gather_range`, `gather3_range`, `x86_level`).
mod portable;
#[cfg(all(target_arch = "wasm32", not(isovol_no_simd128)))]
mod simd128;
#[cfg(test)]
mod tests;
#[cfg(target_arch = "x86_64")]
mod x86_64;

/// Compact embedding of a point set in a lattice.
#[derive(Debug, Clone)]
pub struct Embedding {
    dims: [usize; 3],
    orders: [usize; 3],
    /// Indices (into the embedded point set) of the points inside the box, ascending.
    inside: Vec<u32>,
    /// Per inside point: index of its first influencing node `(i0, j0, k0)`.
    base: Vec<u32>,
    /// Per inside point and axis: `orders[a]` weights, point-major. Empty in local mode.
    weights: [Vec<f64>; 3],
    /// Local mode (uniform cubic on every axis): per inside point and axis, the parameter
    /// within its knot span.
    local: [Vec<f64>; 3],
    /// Per chunk of inside points ([`par::CHUNK`]): the smallest and largest first node, which
    /// bound the nodes the chunk's scatter touches.
    chunk_nodes: Vec<(u32, u32)>,
    point_count: usize,
}

impl Embedding {
    /// Embeds `points` (world space) in `lattice`'s rest box.
    pub fn new(lattice: &Lattice, points: &[DVec3]) -> Embedding {
        let dims = lattice.dims();
        let orders = std::array::from_fn(|a| lattice.basis(a).order());
        let local_mode = (0..3).all(|a| lattice.basis(a).is_uniform_cubic());
        let frame = lattice.frame();
        let mut e = Embedding {
            dims,
            orders,
            inside: Vec::new(),
            base: Vec::new(),
            weights: Default::default(),
            local: Default::default(),
            chunk_nodes: Vec::new(),
            point_count: points.len(),
        };
        // Reserved for every point and trimmed at the end: growth by doubling would leave up to
        // twice the set-up data allocated (it is the bulk of a Deformer's memory).
        e.inside.reserve_exact(points.len());
        e.base.reserve_exact(points.len());
        for a in 0..3 {
            if local_mode {
                e.local[a].reserve_exact(points.len());
            } else {
                e.weights[a].reserve_exact(points.len() * orders[a]);
            }
        }
        let mut scratch = [0.0; 64];
        for (v, &p) in points.iter().enumerate() {
            let u = frame.param(p);
            if !Lattice::contains_param(u) {
                continue;
            }
            let mut first = [0usize; 3];
            for a in 0..3 {
                let basis = lattice.basis(a);
                match basis.uniform_cubic_local(u[a]) {
                    Some((span, s)) if local_mode => {
                        first[a] = span;
                        e.local[a].push(s);
                    }
                    _ => {
                        let o = orders[a];
                        first[a] = basis.eval(u[a], &mut scratch[..o]);
                        e.weights[a].extend_from_slice(&scratch[..o]);
                    }
                }
            }
            e.inside.push(v as u32);
            e.base
                .push(lattice.index(first[0], first[1], first[2]) as u32);
        }
        if e.inside.len() < points.len() {
            e.inside.shrink_to_fit();
            e.base.shrink_to_fit();
            e.local.iter_mut().for_each(Vec::shrink_to_fit);
            e.weights.iter_mut().for_each(Vec::shrink_to_fit);
        }
        e.chunk_nodes = e
            .base
            .chunks(par::CHUNK)
            .map(|c| {
                c.iter()
                    .fold((u32::MAX, 0), |(lo, hi), &b| (lo.min(b), hi.max(b)))
            })
            .collect();
        e
    }

    /// Indices of the embedded points that lie inside the box (the only ones deformed).
    pub fn inside(&self) -> &[u32] {
        &self.inside
    }

    /// True when every point is inside the box (then `inside()[p] == p`).
    pub fn all_inside(&self) -> bool {
        self.inside.len() == self.point_count
    }

    /// Number of points embedded (inside or not).
    pub fn point_count(&self) -> usize {
        self.point_count
    }

    /// Bytes of set-up data per inside point (inside index, base node, weights or local
    /// parameters).
    pub fn bytes_per_point(&self) -> usize {
        if self.is_local() {
            4 + 4 + 3 * 8
        } else {
            4 + 4 + 8 * (self.orders[0] + self.orders[1] + self.orders[2])
        }
    }

    /// Per inside point: the index of its first influencing node (the cell's corner). Points
    /// with equal values share all their nodes.
    pub fn base(&self) -> &[u32] {
        &self.base
    }

    /// Number of lattice nodes.
    pub fn node_count(&self) -> usize {
        self.dims[0] * self.dims[1] * self.dims[2]
    }

    fn is_local(&self) -> bool {
        !self.local[0].is_empty() || (self.weights[0].is_empty() && !self.base.is_empty())
    }

    /// For the uniform cubic B-spline on every axis: inside point `p`'s parameters within its
    /// cell (`[0, 1]³`, the cell's first node being `base()[p]`); `None` for other bases.
    pub fn local_params(&self, p: usize) -> Option<DVec3> {
        self.is_local()
            .then(|| DVec3::new(self.local[0][p], self.local[1][p], self.local[2][p]))
    }

    /// Number of weights per axis (`degree + 1`).
    pub fn orders(&self) -> [usize; 3] {
        self.orders
    }

    /// The weights of inside point `p` on axis `a` into `out[..orders()[a]]`.
    pub fn point_weights(&self, a: usize, p: usize, out: &mut [f64]) {
        let o = self.orders[a];
        if self.weights[a].is_empty() {
            uniform_cubic(self.local[a][p], &mut out[..4]);
        } else {
            out[..o].copy_from_slice(&self.weights[a][p * o..p * o + o]);
        }
    }

    /// The `O` weights of inside point `p` on axis `a`.
    #[inline(always)]
    fn w<const O: usize>(&self, a: usize, p: usize) -> [f64; O] {
        let mut out = [0.0; O];
        if self.weights[a].is_empty() {
            uniform_cubic(self.local[a][p], &mut out);
        } else {
            out.copy_from_slice(&self.weights[a][p * O..p * O + O]);
        }
        out
    }

    /// `out[n] += Σ_p value[p] · B_n(u_p)` over the inside points (`value` indexed like
    /// `inside()`): the transpose `Bᵀ value`. Cut into fixed chunks of points (8,192 each,
    /// whatever the thread count): each chunk sums into its own block of nodes, and the blocks
    /// are added to `out` in chunk order, so the result is bit-identical for every thread count.
    ///
    /// # Panics
    /// When `value` has fewer entries than inside points or `out` fewer than `node_count()`.
    pub fn scatter(&self, value: &[f64], out: &mut [f64]) {
        let n = self.base.len();
        assert!(value.len() >= n && out.len() >= self.node_count());
        let span = self.block_span();
        let partials = par::map_chunks(n, |points| {
            let (lo, hi) = self.chunk_nodes[points.start / par::CHUNK];
            let lo = lo as usize;
            // Every point's block of nodes lies in lo..hi + span.
            let mut block = vec![0.0; hi as usize + span - lo];
            // SAFETY: every point's first node is in lo..=hi, so its block is in the block.
            unsafe { self.scatter_range(points, |p| value[p], &mut block, lo) };
            (lo, block)
        });
        for (lo, block) in partials {
            for (o, b) in out[lo..lo + block.len()].iter_mut().zip(&block) {
                *o += b;
            }
        }
    }

    /// `out[p] += Σ_n node[n] · B_n(u_p)` for every inside point `p` (indexing `inside()`): `B node`.
    /// Points are independent, so any thread count gives the same bits.
    ///
    /// # Panics
    /// When `node` has fewer entries than `node_count()` or `out` fewer than inside points.
    pub fn gather_add(&self, node: &[f64], out: &mut [f64]) {
        let n = self.base.len();
        assert!(node.len() >= self.node_count() && out.len() >= n);
        par::for_each_chunk_mut(&mut out[..n], |start, chunk| {
            self.gather_range(start..start + chunk.len(), node, |p, v| {
                chunk[p - start] += v
            });
        });
    }

    /// `out[a][p] = base[a][p] + Σ_n node[a][n] · B_n(u_p)` for every inside point `p` and the
    /// three coordinates `a` (one pass, shared weight products): the plain FFD's displacement
    /// added to the rest coordinates.
    ///
    /// # Panics
    /// When a `node` array has fewer entries than `node_count()`, or a `base` or `out` array
    /// fewer than inside points.
    pub fn gather3_onto(&self, node: [&[f64]; 3], base: [&[f64]; 3], out: [&mut [f64]; 3]) {
        let n = self.base.len();
        assert!(node.iter().all(|a| a.len() >= self.node_count()));
        assert!(base.iter().all(|a| a.len() >= n) && out.iter().all(|a| a.len() >= n));
        let [o0, o1, o2] = out;
        par::for_each_chunk_mut3(
            [&mut o0[..n], &mut o1[..n], &mut o2[..n]],
            |start, [x, y, z]| {
                self.gather3_range(start..start + x.len(), node, |p, d| {
                    let i = p - start;
                    x[i] = base[0][p] + d.x;
                    y[i] = base[1][p] + d.y;
                    z[i] = base[2][p] + d.z;
                });
            },
        );
    }

    /// Number of node indices one point's block spans, from its first node to its last.
    fn block_span(&self) -> usize {
        let [ou, ov, ow] = self.orders;
        let (nu, nuv) = (self.dims[0], self.dims[0] * self.dims[1]);
        (ou - 1) + (ov - 1) * nu + (ow - 1) * nuv + 1
    }

    // The kernels over a range of points, one thread each. The choice of SIMD kernel is made
    // here, once per call: AVX-512VL or AVX2 + FMA at run time on x86-64, SIMD128 on wasm32
    // (unless built with `--cfg isovol_no_simd128`), else the portable kernels.

    /// `out[n − offset] += Σ_{p ∈ points} value(p) · B_n(u_p)`.
    ///
    /// # Safety
    /// Every point's block of nodes, shifted down by `offset`, lies in `out` (the SIMD kernels
    /// index without checks).
    unsafe fn scatter_range(
        &self,
        points: Range<usize>,
        value: impl Fn(usize) -> f64,
        out: &mut [f64],
        offset: usize,
    ) {
        if self.orders == [4, 4, 4] {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: the CPU has the kernel's features; every block lies in `out` (contract).
            match x86_level() {
                2 => {
                    return unsafe {
                        x86_64::avx512::scatter_444(self, points, value, out, offset)
                    };
                }
                1 => return unsafe { x86_64::avx2::scatter_444(self, points, value, out, offset) },
                _ => {}
            }
            #[cfg(all(target_arch = "wasm32", not(isovol_no_simd128)))]
            // SAFETY: every block lies in `out` (contract).
            return unsafe { simd128::scatter_444(self, points, value, out, offset) };
        }
        #[allow(unreachable_code)]
        match self.orders {
            [4, 4, 4] => self.scatter_impl::<4, 4, 4>(points, value, out, offset),
            [3, 3, 3] => self.scatter_impl::<3, 3, 3>(points, value, out, offset),
            [2, 2, 2] => self.scatter_impl::<2, 2, 2>(points, value, out, offset),
            [ou, ov, ow] => self.scatter_dyn(ou, ov, ow, points, value, out, offset),
        }
    }

    /// `apply(p, Σ_n node[n] · B_n(u_p))` for `p` in `points`; `node` holds every node.
    fn gather_range(&self, points: Range<usize>, node: &[f64], apply: impl FnMut(usize, f64)) {
        assert!(points.end <= self.base.len() && node.len() >= self.node_count());
        if self.orders == [4, 4, 4] {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: the CPU has the kernel's features; `node` holds every node (checked).
            match x86_level() {
                2 => return unsafe { x86_64::avx512::gather_444(self, points, node, apply) },
                1 => return unsafe { x86_64::avx2::gather_444(self, points, node, apply) },
                _ => {}
            }
            #[cfg(all(target_arch = "wasm32", not(isovol_no_simd128)))]
            // SAFETY: `node` holds every node (checked).
            return unsafe { simd128::gather_444(self, points, node, apply) };
        }
        #[allow(unreachable_code)]
        match self.orders {
            [4, 4, 4] => self.gather_impl::<4, 4, 4>(points, node, apply),
            [3, 3, 3] => self.gather_impl::<3, 3, 3>(points, node, apply),
            [2, 2, 2] => self.gather_impl::<2, 2, 2>(points, node, apply),
            [ou, ov, ow] => self.gather_dyn(ou, ov, ow, points, node, apply),
        }
    }

    /// `apply(p, Σ_n node[n] · B_n(u_p))` for vectors given as three coordinate arrays.
    fn gather3_range(
        &self,
        points: Range<usize>,
        node: [&[f64]; 3],
        apply: impl FnMut(usize, DVec3),
    ) {
        assert!(points.end <= self.base.len());
        assert!(node.iter().all(|n| n.len() >= self.node_count()));
        if self.orders == [4, 4, 4] {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: as in `gather_range`.
            match x86_level() {
                2 => return unsafe { x86_64::avx512::gather3_444(self, points, node, apply) },
                1 => return unsafe { x86_64::avx2::gather3_444(self, points, node, apply) },
                _ => {}
            }
            #[cfg(all(target_arch = "wasm32", not(isovol_no_simd128)))]
            // SAFETY: as in `gather_range`.
            return unsafe { simd128::gather3_444(self, points, node, apply) };
        }
        #[allow(unreachable_code)]
        match self.orders {
            [4, 4, 4] => self.gather3_impl::<4, 4, 4>(points, node, apply),
            [3, 3, 3] => self.gather3_impl::<3, 3, 3>(points, node, apply),
            [2, 2, 2] => self.gather3_impl::<2, 2, 2>(points, node, apply),
            [ou, ov, ow] => self.gather3_dyn(ou, ov, ow, points, node, apply),
        }
    }
}

/// Best SIMD level of this CPU: 0 none, 1 AVX2 + FMA, 2 AVX-512VL (checked once).
/// `ISOVOL_NO_SIMD` forces the portable kernels and `ISOVOL_NO_AVX512` the AVX2 ones, so that
/// the tests can run every kernel on one machine.
#[cfg(target_arch = "x86_64")]
fn x86_level() -> u8 {
    static LEVEL: std::sync::OnceLock<u8> = std::sync::OnceLock::new();
    *LEVEL.get_or_init(|| {
        use std::arch::is_x86_feature_detected as has;
        if std::env::var_os("ISOVOL_NO_SIMD").is_some() || !(has!("avx2") && has!("fma")) {
            0
        } else if std::env::var_os("ISOVOL_NO_AVX512").is_none()
            && has!("avx512f")
            && has!("avx512vl")
        {
            2
        } else {
            1
        }
    })
}
