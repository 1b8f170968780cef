//! Explicit SIMD kernels for the cubic case (4 weights per axis): one lattice row of four nodes is
//! one 256-bit vector, and uniform cubic weights are recomputed from the local span parameter by
//! Horner's rule on the paper's basis matrix. The same source is compiled twice: for AVX2 + FMA,
//! and with AVX-512VL on top, whose 32 vector registers hold the scatter's 16 accumulators
//! without spilling. The compiler does not vectorise the portable kernels this way by itself;
//! `ISOVOL_NO_SIMD=1` switches to them for comparison.
//!
//! Which of them runs is chosen in `super` (`x86_level`).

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
                        let r = unsafe { _mm256_loadu_pd(node.add(b as usize + j * nu + k * nuv)) };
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
