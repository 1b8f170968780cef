//! The SIMD kernels against the portable ones.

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
                unsafe { x86_64::avx2::scatter_444(&e, 0..m, |p| values[p], &mut o2, 0) };
                for (a, b) in o2.iter().zip(&reference) {
                    assert!((a - b).abs() <= 1e-12 * scale, "avx2 scatter");
                }
            }
            if has!("avx512f") && has!("avx512vl") {
                let mut o3 = vec![0.0; n];
                // SAFETY: as above.
                unsafe { x86_64::avx512::scatter_444(&e, 0..m, |p| values[p], &mut o3, 0) };
                for (a, b) in o3.iter().zip(&reference) {
                    assert!((a - b).abs() <= 1e-12 * scale, "avx512 scatter");
                }
            }
        }
    }
}
