//! The SIMD128 kernels of wasm32: the x86 kernels' shape with two lanes, so one lattice row of
//! four nodes is two vectors. wasm has no fused multiply-add outside relaxed SIMD, so each step
//! is a multiply and an add, as in the portable kernels. Only these functions are compiled for
//! SIMD128 (`#[target_feature]`), not the whole crate: LLVM's auto-vectorised SIMD128 made the
//! scalar loops (the face loop, the output) up to twice as slow in V8. `--cfg isovol_no_simd128`
//! leaves them out, to measure what they gain.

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
