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
            match simd::level() {
                2 => return unsafe { simd::avx512::scatter_444(self, points, value, out, offset) },
                1 => return unsafe { simd::avx2::scatter_444(self, points, value, out, offset) },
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
            match simd::level() {
                2 => return unsafe { simd::avx512::gather_444(self, points, node, apply) },
                1 => return unsafe { simd::avx2::gather_444(self, points, node, apply) },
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
            match simd::level() {
                2 => return unsafe { simd::avx512::gather3_444(self, points, node, apply) },
                1 => return unsafe { simd::avx2::gather3_444(self, points, node, apply) },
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

    // Portable kernels: generic over the orders so the common cases unroll.

    fn scatter_impl<const OU: usize, const OV: usize, const OW: usize>(
        &self,
        points: Range<usize>,
        value: impl Fn(usize) -> f64,
        out: &mut [f64],
        offset: usize,
    ) {
        let (nu, nuv) = (self.dims[0], self.dims[0] * self.dims[1]);
        for p in points {
            let b = self.base[p] as usize - offset;
            let g = value(p);
            let (wu, wv, ww) = (self.w::<OU>(0, p), self.w::<OV>(1, p), self.w::<OW>(2, p));
            for k in 0..OW {
                let gk = g * ww[k];
                for j in 0..OV {
                    let c = gk * wv[j];
                    let row = b + j * nu + k * nuv;
                    let dst: &mut [f64; OU] = (&mut out[row..row + OU]).try_into().unwrap();
                    for i in 0..OU {
                        dst[i] += c * wu[i];
                    }
                }
            }
        }
    }

    fn gather_impl<const OU: usize, const OV: usize, const OW: usize>(
        &self,
        points: Range<usize>,
        node: &[f64],
        mut apply: impl FnMut(usize, f64),
    ) {
        let (nu, nuv) = (self.dims[0], self.dims[0] * self.dims[1]);
        for p in points {
            let b = self.base[p];
            let (wu, wv, ww) = (self.w::<OU>(0, p), self.w::<OV>(1, p), self.w::<OW>(2, p));
            let mut sum = 0.0;
            for k in 0..OW {
                let mut sk = 0.0;
                for j in 0..OV {
                    let row = b as usize + j * nu + k * nuv;
                    let src: &[f64; OU] = node[row..row + OU].try_into().unwrap();
                    let mut sj = 0.0;
                    for i in 0..OU {
                        sj += src[i] * wu[i];
                    }
                    sk += sj * wv[j];
                }
                sum += sk * ww[k];
            }
            apply(p, sum);
        }
    }

    fn gather3_impl<const OU: usize, const OV: usize, const OW: usize>(
        &self,
        points: Range<usize>,
        node: [&[f64]; 3],
        mut apply: impl FnMut(usize, DVec3),
    ) {
        let (nu, nuv) = (self.dims[0], self.dims[0] * self.dims[1]);
        for p in points {
            let b = self.base[p];
            let (wu, wv, ww) = (self.w::<OU>(0, p), self.w::<OV>(1, p), self.w::<OW>(2, p));
            let mut sum = DVec3::ZERO;
            for k in 0..OW {
                let mut sk = DVec3::ZERO;
                for j in 0..OV {
                    let row = b as usize + j * nu + k * nuv;
                    let mut sj = DVec3::ZERO;
                    for i in 0..OU {
                        let n = DVec3::new(node[0][row + i], node[1][row + i], node[2][row + i]);
                        sj += n * wu[i];
                    }
                    sk += sj * wv[j];
                }
                sum += sk * ww[k];
            }
            apply(p, sum);
        }
    }

    // Any orders (mixed degrees, Bernstein): weights are always stored then.

    #[allow(clippy::too_many_arguments)]
    fn scatter_dyn(
        &self,
        ou: usize,
        ov: usize,
        ow: usize,
        points: Range<usize>,
        value: impl Fn(usize) -> f64,
        out: &mut [f64],
        offset: usize,
    ) {
        let (nu, nuv) = (self.dims[0], self.dims[0] * self.dims[1]);
        let [wu, wv, ww] = &self.weights;
        for p in points {
            let b = self.base[p] as usize - offset;
            let g = value(p);
            let wu = &wu[p * ou..p * ou + ou];
            for k in 0..ow {
                let gk = g * ww[p * ow + k];
                for j in 0..ov {
                    let c = gk * wv[p * ov + j];
                    let row = b + j * nu + k * nuv;
                    for (d, &wi) in out[row..row + ou].iter_mut().zip(wu) {
                        *d += c * wi;
                    }
                }
            }
        }
    }

    fn gather_dyn(
        &self,
        ou: usize,
        ov: usize,
        ow: usize,
        points: Range<usize>,
        node: &[f64],
        mut apply: impl FnMut(usize, f64),
    ) {
        let (nu, nuv) = (self.dims[0], self.dims[0] * self.dims[1]);
        let [wu, wv, ww] = &self.weights;
        for p in points {
            let b = self.base[p];
            let wu = &wu[p * ou..p * ou + ou];
            let mut sum = 0.0;
            for k in 0..ow {
                let mut sk = 0.0;
                for j in 0..ov {
                    let row = b as usize + j * nu + k * nuv;
                    let sj: f64 = node[row..row + ou].iter().zip(wu).map(|(x, w)| x * w).sum();
                    sk += sj * wv[p * ov + j];
                }
                sum += sk * ww[p * ow + k];
            }
            apply(p, sum);
        }
    }

    fn gather3_dyn(
        &self,
        ou: usize,
        ov: usize,
        ow: usize,
        points: Range<usize>,
        node: [&[f64]; 3],
        mut apply: impl FnMut(usize, DVec3),
    ) {
        let (nu, nuv) = (self.dims[0], self.dims[0] * self.dims[1]);
        let [wu, wv, ww] = &self.weights;
        for p in points {
            let b = self.base[p];
            let wu = &wu[p * ou..p * ou + ou];
            let mut sum = DVec3::ZERO;
            for k in 0..ow {
                let mut sk = DVec3::ZERO;
                for j in 0..ov {
                    let row = b as usize + j * nu + k * nuv;
                    let mut sj = DVec3::ZERO;
                    for (i, &w) in wu.iter().enumerate() {
                        sj += DVec3::new(node[0][row + i], node[1][row + i], node[2][row + i]) * w;
                    }
                    sk += sj * wv[p * ov + j];
                }
                sum += sk * ww[p * ow + k];
            }
            apply(p, sum);
        }
    }
}

/// Explicit SIMD kernels for the cubic case (4 weights per axis): one lattice row of four nodes is
/// one 256-bit vector, and uniform cubic weights are recomputed from the local span parameter by
/// Horner's rule on the paper's basis matrix. The same source is compiled twice: for AVX2 + FMA,
/// and with AVX-512VL on top, whose 32 vector registers hold the scatter's 16 accumulators
/// without spilling. The compiler does not vectorise the portable kernels this way by itself;
/// `ISOVOL_NO_SIMD=1` switches to them for comparison.
#[cfg(target_arch = "x86_64")]
mod simd {
    use std::sync::OnceLock;

    /// Best SIMD level of this CPU: 0 none, 1 AVX2 + FMA, 2 AVX-512VL (checked once).
    pub fn level() -> u8 {
        static LEVEL: OnceLock<u8> = OnceLock::new();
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

    macro_rules! kernels {
        ($features:literal) => {
            use std::arch::x86_64::*;
            use std::ops::Range;

            use glam::DVec3;

            use crate::ffd::Embedding;

            #[inline(always)]
            fn load4(s: &[f64]) -> __m256d {
                let s: &[f64; 4] = s[..4].try_into().unwrap();
                // SAFETY: `s` has four readable f64 (checked by the conversion above).
                unsafe { _mm256_loadu_pd(s.as_ptr()) }
            }

            #[inline(always)]
            fn store4(d: &mut [f64], v: __m256d) {
                let d: &mut [f64; 4] = (&mut d[..4]).try_into().unwrap();
                // SAFETY: `d` has four writable f64.
                unsafe { _mm256_storeu_pd(d.as_mut_ptr(), v) }
            }

            #[target_feature(enable = $features)]
            fn hsum(v: __m256d) -> f64 {
                let lo = _mm256_castpd256_pd128(v);
                let hi = _mm256_extractf128_pd::<1>(v);
                let s = _mm_add_pd(lo, hi);
                _mm_cvtsd_f64(_mm_add_sd(s, _mm_unpackhi_pd(s, s)))
            }

            /// The four uniform cubic weights at local parameter `s`: `M · [1, s, s², s³]`, by Horner.
            #[target_feature(enable = $features)]
            fn cubic(s: f64) -> __m256d {
                let c0 = _mm256_setr_pd(1.0 / 6.0, 4.0 / 6.0, 1.0 / 6.0, 0.0);
                let c1 = _mm256_setr_pd(-3.0 / 6.0, 0.0, 3.0 / 6.0, 0.0);
                let c2 = _mm256_setr_pd(3.0 / 6.0, -6.0 / 6.0, 3.0 / 6.0, 0.0);
                let c3 = _mm256_setr_pd(-1.0 / 6.0, 3.0 / 6.0, -3.0 / 6.0, 1.0 / 6.0);
                let s = _mm256_set1_pd(s);
                _mm256_fmadd_pd(_mm256_fmadd_pd(_mm256_fmadd_pd(c3, s, c2), s, c1), s, c0)
            }

            /// The weights of point `p` on axis `a` as a vector.
            #[target_feature(enable = $features)]
            fn weights(e: &Embedding, a: usize, p: usize) -> __m256d {
                if e.weights[a].is_empty() {
                    cubic(e.local[a][p])
                } else {
                    load4(&e.weights[a][p * 4..])
                }
            }

            /// The weights of point `p` on axis `a` as scalars.
            #[target_feature(enable = $features)]
            fn weights_array(e: &Embedding, a: usize, p: usize) -> [f64; 4] {
                let mut out = [0.0; 4];
                store4(&mut out, weights(e, a, p));
                out
            }

            /// # Safety
            /// Every point's 4×4×4 block of nodes, shifted down by `offset`, must lie in `out`
            /// (checked by the caller).
            #[target_feature(enable = $features)]
            pub unsafe fn scatter_444(
                e: &Embedding,
                points: Range<usize>,
                value: impl Fn(usize) -> f64,
                out: &mut [f64],
                offset: usize,
            ) {
                let (nu, nuv) = (e.dims[0], e.dims[0] * e.dims[1]);
                let out = out.as_mut_ptr();
                let n = points.end;
                let mut p = points.start;
                // Points come sorted by cell (the deformer orders its vertices so): a run of points in
                // one cell adds into the same 64 nodes, which stay in registers for the whole run.
                while p < n {
                    let b = e.base[p];
                    let mut acc = [_mm256_setzero_pd(); 16];
                    while p < n && e.base[p] == b {
                        // acc[k][j] += wv_j · (g·ww_k · wu): the i axis is the vector lane.
                        let g = _mm256_set1_pd(value(p));
                        let wu = weights(e, 0, p);
                        let wv = weights(e, 1, p);
                        let gw = _mm256_mul_pd(g, weights(e, 2, p));
                        let h = [
                            _mm256_mul_pd(_mm256_permute4x64_pd::<0x00>(gw), wu),
                            _mm256_mul_pd(_mm256_permute4x64_pd::<0x55>(gw), wu),
                            _mm256_mul_pd(_mm256_permute4x64_pd::<0xAA>(gw), wu),
                            _mm256_mul_pd(_mm256_permute4x64_pd::<0xFF>(gw), wu),
                        ];
                        let v = [
                            _mm256_permute4x64_pd::<0x00>(wv),
                            _mm256_permute4x64_pd::<0x55>(wv),
                            _mm256_permute4x64_pd::<0xAA>(wv),
                            _mm256_permute4x64_pd::<0xFF>(wv),
                        ];
                        for k in 0..4 {
                            for j in 0..4 {
                                acc[4 * k + j] = _mm256_fmadd_pd(v[j], h[k], acc[4 * k + j]);
                            }
                        }
                        p += 1;
                    }
                    for k in 0..4 {
                        for j in 0..4 {
                            // SAFETY: see the function's contract.
                            unsafe {
                                let dst = out.add(b as usize - offset + j * nu + k * nuv);
                                _mm256_storeu_pd(
                                    dst,
                                    _mm256_add_pd(_mm256_loadu_pd(dst), acc[4 * k + j]),
                                );
                            }
                        }
                    }
                }
            }

            /// # Safety
            /// `node` must hold the lattice's nodes (checked by the caller).
            #[target_feature(enable = $features)]
            pub unsafe fn gather_444(
                e: &Embedding,
                points: Range<usize>,
                node: &[f64],
                mut apply: impl FnMut(usize, f64),
            ) {
                let (nu, nuv) = (e.dims[0], e.dims[0] * e.dims[1]);
                let node = node.as_ptr();
                for p in points {
                    let b = e.base[p];
                    let wu = weights(e, 0, p);
                    let wv = weights_array(e, 1, p);
                    let ww = weights_array(e, 2, p);
                    let mut lanes = _mm256_setzero_pd();
                    for (k, &wk) in ww.iter().enumerate() {
                        // One accumulator per k keeps the FMA dependency chains short.
                        let mut acc = _mm256_setzero_pd();
                        for (j, &wj) in wv.iter().enumerate() {
                            // SAFETY: see the function's contract.
                            let r =
                                unsafe { _mm256_loadu_pd(node.add(b as usize + j * nu + k * nuv)) };
                            acc = _mm256_fmadd_pd(_mm256_set1_pd(wj), r, acc);
                        }
                        lanes = _mm256_fmadd_pd(_mm256_set1_pd(wk), acc, lanes);
                    }
                    apply(p, hsum(_mm256_mul_pd(lanes, wu)));
                }
            }

            /// # Safety
            /// Each of `node` must hold the lattice's nodes (checked by the caller).
            #[target_feature(enable = $features)]
            pub unsafe fn gather3_444(
                e: &Embedding,
                points: Range<usize>,
                node: [&[f64]; 3],
                mut apply: impl FnMut(usize, DVec3),
            ) {
                let (nu, nuv) = (e.dims[0], e.dims[0] * e.dims[1]);
                let [nx, ny, nz] = node.map(|n| n.as_ptr());
                for p in points {
                    let b = e.base[p];
                    let wu = weights(e, 0, p);
                    let wv = weights_array(e, 1, p);
                    let ww = weights_array(e, 2, p);
                    let (mut lx, mut ly, mut lz) = (
                        _mm256_setzero_pd(),
                        _mm256_setzero_pd(),
                        _mm256_setzero_pd(),
                    );
                    for (k, &wk) in ww.iter().enumerate() {
                        let (mut ax, mut ay, mut az) = (
                            _mm256_setzero_pd(),
                            _mm256_setzero_pd(),
                            _mm256_setzero_pd(),
                        );
                        for (j, &wj) in wv.iter().enumerate() {
                            let row = b as usize + j * nu + k * nuv;
                            let c = _mm256_set1_pd(wj);
                            // SAFETY: see the function's contract.
                            let (rx, ry, rz) = unsafe {
                                (
                                    _mm256_loadu_pd(nx.add(row)),
                                    _mm256_loadu_pd(ny.add(row)),
                                    _mm256_loadu_pd(nz.add(row)),
                                )
                            };
                            ax = _mm256_fmadd_pd(c, rx, ax);
                            ay = _mm256_fmadd_pd(c, ry, ay);
                            az = _mm256_fmadd_pd(c, rz, az);
                        }
                        let c = _mm256_set1_pd(wk);
                        lx = _mm256_fmadd_pd(c, ax, lx);
                        ly = _mm256_fmadd_pd(c, ay, ly);
                        lz = _mm256_fmadd_pd(c, az, lz);
                    }
                    let x = hsum(_mm256_mul_pd(lx, wu));
                    let y = hsum(_mm256_mul_pd(ly, wu));
                    let z = hsum(_mm256_mul_pd(lz, wu));
                    apply(p, DVec3::new(x, y, z));
                }
            }
        };
    }

    pub mod avx2 {
        kernels!("avx2,fma");
    }

    pub mod avx512 {
        kernels!("avx2,fma,avx512f,avx512vl");
    }
}

/// The SIMD128 kernels of wasm32: the x86 kernels' shape with two lanes, so one lattice row of
/// four nodes is two vectors. wasm has no fused multiply-add outside relaxed SIMD, so each step
/// is a multiply and an add, as in the portable kernels. Only these functions are compiled for
/// SIMD128 (`#[target_feature]`), not the whole crate: LLVM's auto-vectorised SIMD128 made the
/// scalar loops (the face loop, the output) up to twice as slow in V8. `--cfg isovol_no_simd128`
/// leaves them out, to measure what they gain.
#[cfg(all(target_arch = "wasm32", not(isovol_no_simd128)))]
mod simd128 {
    use core::arch::wasm32::*;
    use std::ops::Range;

    use glam::DVec3;

    use super::Embedding;

    /// Two f64 from `p` (no alignment needed).
    #[inline]
    #[target_feature(enable = "simd128")]
    unsafe fn load2(p: *const f64) -> v128 {
        // SAFETY: the caller guarantees two readable f64 at `p`.
        unsafe { v128_load(p as *const v128) }
    }

    #[inline]
    #[target_feature(enable = "simd128")]
    unsafe fn store2(p: *mut f64, v: v128) {
        // SAFETY: the caller guarantees two writable f64 at `p`.
        unsafe { v128_store(p as *mut v128, v) }
    }

    /// `a · b + c`.
    #[inline]
    #[target_feature(enable = "simd128")]
    fn madd(a: v128, b: v128, c: v128) -> v128 {
        f64x2_add(f64x2_mul(a, b), c)
    }

    #[inline]
    #[target_feature(enable = "simd128")]
    fn hsum(v: v128) -> f64 {
        f64x2_extract_lane::<0>(v) + f64x2_extract_lane::<1>(v)
    }

    /// The four uniform cubic weights at local parameter `s` (`M · [1, s, s², s³]` by Horner),
    /// as lanes (w0, w1) and (w2, w3).
    #[inline]
    #[target_feature(enable = "simd128")]
    fn cubic(s: f64) -> [v128; 2] {
        const SIXTH: f64 = 1.0 / 6.0;
        let s = f64x2_splat(s);
        let lo = madd(
            madd(
                madd(f64x2(-SIXTH, 3.0 * SIXTH), s, f64x2(3.0 * SIXTH, -1.0)),
                s,
                f64x2(-3.0 * SIXTH, 0.0),
            ),
            s,
            f64x2(SIXTH, 4.0 * SIXTH),
        );
        let hi = madd(
            madd(
                madd(f64x2(-3.0 * SIXTH, SIXTH), s, f64x2(3.0 * SIXTH, 0.0)),
                s,
                f64x2(3.0 * SIXTH, 0.0),
            ),
            s,
            f64x2(SIXTH, 0.0),
        );
        [lo, hi]
    }

    /// The weights of point `p` on axis `a` as two vectors.
    #[inline]
    #[target_feature(enable = "simd128")]
    fn weights(e: &Embedding, a: usize, p: usize) -> [v128; 2] {
        if e.weights[a].is_empty() {
            cubic(e.local[a][p])
        } else {
            let w: &[f64; 4] = e.weights[a][p * 4..p * 4 + 4].try_into().unwrap();
            [f64x2(w[0], w[1]), f64x2(w[2], w[3])]
        }
    }

    /// The weights of point `p` on axis `a` as scalars.
    #[inline]
    #[target_feature(enable = "simd128")]
    fn weights_array(e: &Embedding, a: usize, p: usize) -> [f64; 4] {
        let [lo, hi] = weights(e, a, p);
        [
            f64x2_extract_lane::<0>(lo),
            f64x2_extract_lane::<1>(lo),
            f64x2_extract_lane::<0>(hi),
            f64x2_extract_lane::<1>(hi),
        ]
    }

    /// # Safety
    /// Every point's 4×4×4 block of nodes, shifted down by `offset`, must lie in `out`
    /// (checked by the caller).
    #[target_feature(enable = "simd128")]
    pub unsafe fn scatter_444(
        e: &Embedding,
        points: Range<usize>,
        value: impl Fn(usize) -> f64,
        out: &mut [f64],
        offset: usize,
    ) {
        let (nu, nuv) = (e.dims[0], e.dims[0] * e.dims[1]);
        let out = out.as_mut_ptr();
        let n = points.end;
        let mut p = points.start;
        // As on x86: a run of points in one cell sums into 16 rows of accumulators.
        while p < n {
            let b = e.base[p];
            let mut acc = [[f64x2_splat(0.0); 2]; 16];
            while p < n && e.base[p] == b {
                let g = value(p);
                let wu = weights(e, 0, p);
                let wv = weights_array(e, 1, p);
                let ww = weights_array(e, 2, p);
                for k in 0..4 {
                    let gk = f64x2_splat(g * ww[k]);
                    let h = [f64x2_mul(gk, wu[0]), f64x2_mul(gk, wu[1])];
                    for j in 0..4 {
                        let c = f64x2_splat(wv[j]);
                        let a = &mut acc[4 * k + j];
                        a[0] = madd(c, h[0], a[0]);
                        a[1] = madd(c, h[1], a[1]);
                    }
                }
                p += 1;
            }
            for k in 0..4 {
                for j in 0..4 {
                    let a = acc[4 * k + j];
                    // SAFETY: see the function's contract.
                    unsafe {
                        let dst = out.add(b as usize - offset + j * nu + k * nuv);
                        store2(dst, f64x2_add(load2(dst), a[0]));
                        store2(dst.add(2), f64x2_add(load2(dst.add(2)), a[1]));
                    }
                }
            }
        }
    }

    /// # Safety
    /// `node` must hold the lattice's nodes (checked by the caller).
    #[target_feature(enable = "simd128")]
    pub unsafe fn gather_444(
        e: &Embedding,
        points: Range<usize>,
        node: &[f64],
        mut apply: impl FnMut(usize, f64),
    ) {
        let (nu, nuv) = (e.dims[0], e.dims[0] * e.dims[1]);
        let node = node.as_ptr();
        for p in points {
            let b = e.base[p] as usize;
            let wu = weights(e, 0, p);
            let wv = weights_array(e, 1, p);
            let ww = weights_array(e, 2, p);
            let mut lanes = [f64x2_splat(0.0); 2];
            for (k, &wk) in ww.iter().enumerate() {
                let mut acc = [f64x2_splat(0.0); 2];
                for (j, &wj) in wv.iter().enumerate() {
                    let c = f64x2_splat(wj);
                    // SAFETY: see the function's contract.
                    let row = unsafe { node.add(b + j * nu + k * nuv) };
                    let (r0, r1) = unsafe { (load2(row), load2(row.add(2))) };
                    acc = [madd(c, r0, acc[0]), madd(c, r1, acc[1])];
                }
                let c = f64x2_splat(wk);
                lanes = [madd(c, acc[0], lanes[0]), madd(c, acc[1], lanes[1])];
            }
            apply(
                p,
                hsum(f64x2_add(
                    f64x2_mul(lanes[0], wu[0]),
                    f64x2_mul(lanes[1], wu[1]),
                )),
            );
        }
    }

    /// # Safety
    /// Each of `node` must hold the lattice's nodes (checked by the caller).
    #[target_feature(enable = "simd128")]
    pub unsafe fn gather3_444(
        e: &Embedding,
        points: Range<usize>,
        node: [&[f64]; 3],
        mut apply: impl FnMut(usize, DVec3),
    ) {
        let (nu, nuv) = (e.dims[0], e.dims[0] * e.dims[1]);
        let ptr = node.map(|n| n.as_ptr());
        for p in points {
            let b = e.base[p] as usize;
            let wu = weights(e, 0, p);
            let wv = weights_array(e, 1, p);
            let ww = weights_array(e, 2, p);
            let mut lanes = [[f64x2_splat(0.0); 2]; 3];
            for (k, &wk) in ww.iter().enumerate() {
                let mut acc = [[f64x2_splat(0.0); 2]; 3];
                for (j, &wj) in wv.iter().enumerate() {
                    let c = f64x2_splat(wj);
                    let row = b + j * nu + k * nuv;
                    for (a, &n) in acc.iter_mut().zip(&ptr) {
                        // SAFETY: see the function's contract.
                        let (r0, r1) = unsafe { (load2(n.add(row)), load2(n.add(row + 2))) };
                        *a = [madd(c, r0, a[0]), madd(c, r1, a[1])];
                    }
                }
                let c = f64x2_splat(wk);
                for (l, a) in lanes.iter_mut().zip(&acc) {
                    *l = [madd(c, a[0], l[0]), madd(c, a[1], l[1])];
                }
            }
            let s = lanes.map(|l| hsum(f64x2_add(f64x2_mul(l[0], wu[0]), f64x2_mul(l[1], wu[1]))));
            apply(p, DVec3::new(s[0], s[1], s[2]));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ffd::LatticeOptions;
    use crate::mesh::primitives::icosphere;

    /// The SIMD kernels (AVX2, AVX-512 natively; SIMD128 on wasm) compute the same sums as the
    /// portable ones, on unsorted points spanning several chunks, for stored weights (clamped)
    /// and recomputed ones (uniform).
    #[cfg_attr(not(target_arch = "wasm32"), test)]
    #[cfg_attr(target_arch = "wasm32", wasm_bindgen_test::wasm_bindgen_test)]
    fn simd_kernels_match_portable_kernels() {
        let mesh = icosphere(30, 1.0, glam::DVec3::new(0.1, 0.2, -0.3));
        assert!(mesh.vertex_count() > crate::par::CHUNK, "several chunks");
        let (lo, hi) = mesh.bounds().unwrap();
        for kind in [
            crate::spline::BasisKind::BSpline(crate::spline::KnotKind::Uniform),
            crate::spline::BasisKind::BSpline(crate::spline::KnotKind::Clamped),
        ] {
            let o = LatticeOptions {
                dims: [6, 7, 8],
                basis: kind,
                ..Default::default()
            };
            let lattice = Lattice::fit(lo, hi, &o).unwrap();
            let e = Embedding::new(&lattice, &mesh.positions);
            let n = lattice.node_count();
            let values: Vec<f64> = (0..e.inside().len())
                .map(|p| ((p * 7919) % 101) as f64 - 50.0)
                .collect();
            let node: Vec<f64> = (0..n)
                .map(|i| ((i * 31) % 17) as f64 * 0.25 - 2.0)
                .collect();
            let node2: Vec<f64> = node.iter().map(|x| x * -0.5 + 1.0).collect();
            let node3: Vec<f64> = node.iter().map(|x| x * x).collect();

            let m = e.inside().len();
            let mut reference = vec![0.0; n];
            e.scatter_impl::<4, 4, 4>(0..m, |p| values[p], &mut reference, 0);
            let mut gathered = vec![0.0; m];
            e.gather_impl::<4, 4, 4>(0..m, &node, |p, v| gathered[p] = v);
            let mut gathered3 = vec![DVec3::ZERO; m];
            e.gather3_impl::<4, 4, 4>(0..m, [&node, &node2, &node3], |p, v| gathered3[p] = v);

            // The public kernels: chunked, on this build's best SIMD.
            let scale = reference.iter().map(|x| x.abs()).fold(1.0, f64::max);
            let mut out = vec![0.0; n];
            e.scatter(&values, &mut out);
            for (a, b) in out.iter().zip(&reference) {
                assert!(
                    (a - b).abs() <= 1e-12 * scale,
                    "{kind:?} scatter {a} vs {b}"
                );
            }
            let mut g = vec![0.0; m];
            e.gather_add(&node, &mut g);
            let zero = vec![0.0; m];
            let mut g3 = [vec![0.0; m], vec![0.0; m], vec![0.0; m]];
            let [gx, gy, gz] = &mut g3;
            e.gather3_onto([&node, &node2, &node3], [&zero, &zero, &zero], [gx, gy, gz]);
            for p in 0..m {
                assert!((g[p] - gathered[p]).abs() <= 1e-13, "{kind:?} gather");
                let v = DVec3::new(g3[0][p], g3[1][p], g3[2][p]);
                assert!(
                    (v - gathered3[p]).abs().max_element() <= 1e-13,
                    "{kind:?} gather3"
                );
            }
            #[cfg(target_arch = "x86_64")]
            {
                use std::arch::is_x86_feature_detected as has;
                if has!("avx2") && has!("fma") {
                    let mut o2 = vec![0.0; n];
                    // SAFETY: features checked; `o2` holds every node.
                    unsafe { simd::avx2::scatter_444(&e, 0..m, |p| values[p], &mut o2, 0) };
                    for (a, b) in o2.iter().zip(&reference) {
                        assert!((a - b).abs() <= 1e-12 * scale, "avx2 scatter");
                    }
                }
                if has!("avx512f") && has!("avx512vl") {
                    let mut o3 = vec![0.0; n];
                    // SAFETY: as above.
                    unsafe { simd::avx512::scatter_444(&e, 0..m, |p| values[p], &mut o3, 0) };
                    for (a, b) in o3.iter().zip(&reference) {
                        assert!((a - b).abs() <= 1e-12 * scale, "avx512 scatter");
                    }
                }
            }
        }
    }
}
