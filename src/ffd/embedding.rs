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

use glam::DVec3;

use super::Lattice;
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

    /// `out[n] += Σ_p value(p) · B_n(u_p)` over the inside points, `p` indexing `inside()`.
    pub fn scatter(&self, value: impl Fn(usize) -> f64, out: &mut [f64]) {
        #[cfg(target_arch = "x86_64")]
        if self.orders == [4, 4, 4] && out.len() >= self.node_count() {
            // SAFETY: the CPU has the kernel's features, and `out` holds every node (checked).
            match simd::level() {
                2 => return unsafe { simd::avx512::scatter_444(self, value, out) },
                1 => return unsafe { simd::avx2::scatter_444(self, value, out) },
                _ => {}
            }
        }
        match self.orders {
            [4, 4, 4] => self.scatter_impl::<4, 4, 4>(value, out),
            [3, 3, 3] => self.scatter_impl::<3, 3, 3>(value, out),
            [2, 2, 2] => self.scatter_impl::<2, 2, 2>(value, out),
            [ou, ov, ow] => self.scatter_dyn(ou, ov, ow, value, out),
        }
    }

    /// `apply(p, Σ_n node[n] · B_n(u_p))` for every inside point `p` (indexing `inside()`).
    pub fn gather(&self, node: &[f64], apply: impl FnMut(usize, f64)) {
        #[cfg(target_arch = "x86_64")]
        if self.orders == [4, 4, 4] && node.len() >= self.node_count() {
            // SAFETY: as in `scatter`.
            match simd::level() {
                2 => return unsafe { simd::avx512::gather_444(self, node, apply) },
                1 => return unsafe { simd::avx2::gather_444(self, node, apply) },
                _ => {}
            }
        }
        match self.orders {
            [4, 4, 4] => self.gather_impl::<4, 4, 4>(node, apply),
            [3, 3, 3] => self.gather_impl::<3, 3, 3>(node, apply),
            [2, 2, 2] => self.gather_impl::<2, 2, 2>(node, apply),
            [ou, ov, ow] => self.gather_dyn(ou, ov, ow, node, apply),
        }
    }

    /// `apply(p, Σ_n node[n] · B_n(u_p))` for vectors given as three coordinate arrays (one
    /// pass, shared weight products).
    pub fn gather3(&self, node: [&[f64]; 3], apply: impl FnMut(usize, DVec3)) {
        #[cfg(target_arch = "x86_64")]
        if self.orders == [4, 4, 4] && node.iter().all(|n| n.len() >= self.node_count()) {
            // SAFETY: as in `scatter`.
            match simd::level() {
                2 => return unsafe { simd::avx512::gather3_444(self, node, apply) },
                1 => return unsafe { simd::avx2::gather3_444(self, node, apply) },
                _ => {}
            }
        }
        match self.orders {
            [4, 4, 4] => self.gather3_impl::<4, 4, 4>(node, apply),
            [3, 3, 3] => self.gather3_impl::<3, 3, 3>(node, apply),
            [2, 2, 2] => self.gather3_impl::<2, 2, 2>(node, apply),
            [ou, ov, ow] => self.gather3_dyn(ou, ov, ow, node, apply),
        }
    }

    // Portable kernels: generic over the orders so the common cases unroll.

    fn scatter_impl<const OU: usize, const OV: usize, const OW: usize>(
        &self,
        value: impl Fn(usize) -> f64,
        out: &mut [f64],
    ) {
        let (nu, nuv) = (self.dims[0], self.dims[0] * self.dims[1]);
        for (p, &b) in self.base.iter().enumerate() {
            let g = value(p);
            let (wu, wv, ww) = (self.w::<OU>(0, p), self.w::<OV>(1, p), self.w::<OW>(2, p));
            for k in 0..OW {
                let gk = g * ww[k];
                for j in 0..OV {
                    let c = gk * wv[j];
                    let row = b as usize + j * nu + k * nuv;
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
        node: &[f64],
        mut apply: impl FnMut(usize, f64),
    ) {
        let (nu, nuv) = (self.dims[0], self.dims[0] * self.dims[1]);
        for (p, &b) in self.base.iter().enumerate() {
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
        node: [&[f64]; 3],
        mut apply: impl FnMut(usize, DVec3),
    ) {
        let (nu, nuv) = (self.dims[0], self.dims[0] * self.dims[1]);
        for (p, &b) in self.base.iter().enumerate() {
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

    fn scatter_dyn(
        &self,
        ou: usize,
        ov: usize,
        ow: usize,
        value: impl Fn(usize) -> f64,
        out: &mut [f64],
    ) {
        let (nu, nuv) = (self.dims[0], self.dims[0] * self.dims[1]);
        let [wu, wv, ww] = &self.weights;
        for (p, &b) in self.base.iter().enumerate() {
            let g = value(p);
            let wu = &wu[p * ou..p * ou + ou];
            for k in 0..ow {
                let gk = g * ww[p * ow + k];
                for j in 0..ov {
                    let c = gk * wv[p * ov + j];
                    let row = b as usize + j * nu + k * nuv;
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
        node: &[f64],
        mut apply: impl FnMut(usize, f64),
    ) {
        let (nu, nuv) = (self.dims[0], self.dims[0] * self.dims[1]);
        let [wu, wv, ww] = &self.weights;
        for (p, &b) in self.base.iter().enumerate() {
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
        node: [&[f64]; 3],
        mut apply: impl FnMut(usize, DVec3),
    ) {
        let (nu, nuv) = (self.dims[0], self.dims[0] * self.dims[1]);
        let [wu, wv, ww] = &self.weights;
        for (p, &b) in self.base.iter().enumerate() {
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
            /// `out` must hold the lattice's nodes (checked by the caller): every point's 4×4×4 block
            /// of nodes then lies inside it by construction of `base`.
            #[target_feature(enable = $features)]
            pub unsafe fn scatter_444(
                e: &Embedding,
                value: impl Fn(usize) -> f64,
                out: &mut [f64],
            ) {
                let (nu, nuv) = (e.dims[0], e.dims[0] * e.dims[1]);
                let out = out.as_mut_ptr();
                let n = e.base.len();
                let mut p = 0;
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
                                let dst = out.add(b as usize + j * nu + k * nuv);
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
                node: &[f64],
                mut apply: impl FnMut(usize, f64),
            ) {
                let (nu, nuv) = (e.dims[0], e.dims[0] * e.dims[1]);
                let node = node.as_ptr();
                for (p, &b) in e.base.iter().enumerate() {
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
                node: [&[f64]; 3],
                mut apply: impl FnMut(usize, DVec3),
            ) {
                let (nu, nuv) = (e.dims[0], e.dims[0] * e.dims[1]);
                let [nx, ny, nz] = node.map(|n| n.as_ptr());
                for (p, &b) in e.base.iter().enumerate() {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ffd::LatticeOptions;
    use crate::mesh::primitives::icosphere;

    /// The SIMD kernels compute the same sums as the portable ones, on sorted and unsorted
    /// points, for stored weights (clamped) and recomputed ones (uniform).
    #[test]
    fn simd_kernels_match_portable_kernels() {
        let mesh = icosphere(9, 1.0, glam::DVec3::new(0.1, 0.2, -0.3));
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

            let mut reference = vec![0.0; n];
            e.scatter_impl::<4, 4, 4>(|p| values[p], &mut reference);
            let mut gathered = vec![0.0; e.inside().len()];
            e.gather_impl::<4, 4, 4>(&node, |p, v| gathered[p] = v);
            let mut gathered3 = vec![DVec3::ZERO; e.inside().len()];
            e.gather3_impl::<4, 4, 4>([&node, &node2, &node3], |p, v| gathered3[p] = v);

            let scale = reference.iter().map(|x| x.abs()).fold(1.0, f64::max);
            let mut out = vec![0.0; n];
            e.scatter(|p| values[p], &mut out);
            for (a, b) in out.iter().zip(&reference) {
                assert!(
                    (a - b).abs() <= 1e-12 * scale,
                    "{kind:?} scatter {a} vs {b}"
                );
            }
            let mut g = vec![0.0; e.inside().len()];
            e.gather(&node, |p, v| g[p] = v);
            let mut g3 = vec![DVec3::ZERO; e.inside().len()];
            e.gather3([&node, &node2, &node3], |p, v| g3[p] = v);
            for p in 0..g.len() {
                assert!((g[p] - gathered[p]).abs() <= 1e-13, "{kind:?} gather");
                assert!(
                    (g3[p] - gathered3[p]).abs().max_element() <= 1e-13,
                    "{kind:?} gather3"
                );
            }
            #[cfg(target_arch = "x86_64")]
            {
                use std::arch::is_x86_feature_detected as has;
                if has!("avx2") && has!("fma") {
                    let mut o2 = vec![0.0; n];
                    // SAFETY: features checked; `o2` holds every node.
                    unsafe { simd::avx2::scatter_444(&e, |p| values[p], &mut o2) };
                    for (a, b) in o2.iter().zip(&reference) {
                        assert!((a - b).abs() <= 1e-12 * scale, "avx2 scatter");
                    }
                }
                if has!("avx512f") && has!("avx512vl") {
                    let mut o3 = vec![0.0; n];
                    // SAFETY: as above.
                    unsafe { simd::avx512::scatter_444(&e, |p| values[p], &mut o3) };
                    for (a, b) in o3.iter().zip(&reference) {
                        assert!((a - b).abs() <= 1e-12 * scale, "avx512 scatter");
                    }
                }
            }
        }
    }
}
