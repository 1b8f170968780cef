//! The enclosed volume as a trilinear form in the control points (paper section 4.1) and its
//! gradient (eq. 13), the kernel of every editing pass.
//!
//! For one patch, eq. (6)–(8) give `Θ(S) = Σ_{i,j,k} x_i y_j z_k C(i,j,k)` with
//! `C(i,j,k) = θ^u_{j k i} θ^v_{i k j} − θ^u_{i k j} θ^v_{j k i}` (u and v parts of the indices
//! written `i = (i_u, i_v)`). The form is linear in `x`, and
//! `G(y, z)(i) = Σ_{j,k} y_j z_k C(i,j,k) = ∂Θ/∂x_i` is the paper's `Θ_YZ(i)`; the volume is
//! `x · G(y, z)`.
//!
//! The y and z passes use the cyclic forms `Θ = T(y, z, x) = T(z, x, y)`, which equal the
//! enclosed volume of a closed surface just as `T(x, y, z)` does; so every pass runs the same
//! kernel with its coordinates rotated: `G(z, x)` for y, `G(x, y)` for z. (Per patch the three
//! forms differ by boundary terms that cancel across seams.)
//!
//! Cost: for each pair of `v` rows `(j_v, k_v)` within the band, one sweep over `u` of the
//! `(2d+1)² − d(d+1)` non-zero `(j_u, k_u)` offsets, with the output index contiguous so the
//! inner loops vectorise: `O(m_u m_v d³)` multiply-adds per patch, linear in the control points.

use std::collections::HashMap;
use std::ops::Range;
use std::sync::Arc;

use glam::DVec3;

use super::Surface;
use crate::Result;
use crate::mesh::NeumaierSum;
use crate::spline::Theta;

/// θ tensors of every patch direction, shared between equal knot vectors.
#[derive(Debug, Clone, Default)]
pub(crate) struct ThetaCache {
    map: HashMap<(usize, Vec<u64>), Arc<Theta>>,
}

impl ThetaCache {
    /// θ for `knots` of `degree`, computed once.
    pub(crate) fn get(&mut self, knots: &[f64], degree: usize) -> Arc<Theta> {
        let key = (degree, knots.iter().map(|k| k.to_bits()).collect());
        self.map
            .entry(key)
            .or_insert_with(|| Arc::new(Theta::new(knots, degree)))
            .clone()
    }

    /// `[θ^u, θ^v]` for every patch of `surface`.
    pub(crate) fn for_surface(&mut self, surface: &Surface) -> Vec<[Arc<Theta>; 2]> {
        surface
            .patches()
            .iter()
            .map(|p| {
                let d = p.degree();
                [self.get(p.knots(0), d[0]), self.get(p.knots(1), d[1])]
            })
            .collect()
    }
}

/// Reusable buffers of [`volume_gradient`].
#[derive(Debug, Clone, Default)]
pub(crate) struct KernelScratch {
    ypad: Vec<f64>,
    zpad: Vec<f64>,
    pd: Vec<f64>,
    pe: Vec<f64>,
}

/// `out[i] = G(y, z)(i)` (eq. 13) for the fine indices `i = (i_u, i_v)` in
/// `region = [u range, v range]`; `out` (`m_u·m_v`, `u` fastest) is zero elsewhere. `y` and `z`
/// are the patch's control-point coordinates in the same layout.
pub(crate) fn volume_gradient(
    tu: &Theta,
    tv: &Theta,
    y: &[f64],
    z: &[f64],
    region: [Range<usize>; 2],
    scratch: &mut KernelScratch,
    out: &mut [f64],
) {
    #[cfg(target_arch = "x86_64")]
    if simd::available() {
        // SAFETY: the CPU has AVX2 and FMA (checked by `available`).
        unsafe { simd::volume_gradient_avx2(tu, tv, y, z, region, scratch, out) };
        return;
    }
    kernel::<false>(tu, tv, y, z, region, scratch, out);
}

/// The kernel compiled for AVX2 + FMA (selected at run time; `ISOVOL_NO_SIMD=1` keeps the
/// portable build), with its two inner loops written with explicit 4-wide vectors. Results
/// differ from the portable build by rounding only (fused multiply-adds).
#[cfg(target_arch = "x86_64")]
mod simd {
    use super::*;

    /// AVX2 and FMA present and not disabled (checked once).
    pub(super) fn available() -> bool {
        use std::sync::OnceLock;
        static OK: OnceLock<bool> = OnceLock::new();
        *OK.get_or_init(|| {
            use std::arch::is_x86_feature_detected as has;
            std::env::var_os("ISOVOL_NO_SIMD").is_none() && has!("avx2") && has!("fma")
        })
    }

    use std::arch::x86_64::*;

    /// [`super::pair_sums`] with explicit 4-wide vectors: each group of four outputs keeps its
    /// two sums in registers over all `(a, b)` offsets (rows of the paper's cube are 15 long,
    /// too short for the compiler's own 16-wide unrolled loop); a scalar tail does the rest.
    #[allow(clippy::too_many_arguments)]
    #[target_feature(enable = "avx2,fma")]
    pub(super) fn pair_sums(
        yrow: &[f64],
        zrow: &[f64],
        d_u: &[f64],
        e_u: &[f64],
        mu: usize,
        du: usize,
        start: usize,
        pd: &mut [f64],
        pe: &mut [f64],
    ) {
        let n = pd.len();
        let wu = 2 * du + 1;
        // Every read below is at most start + 2d + n − 1 into the rows and at most
        // (wu² − 1)·mu + start + n − 1 into the band arrays.
        assert!(pe.len() == n && start + n <= mu);
        assert!(yrow.len() >= start + 2 * du + n && zrow.len() >= start + 2 * du + n);
        assert!(d_u.len() >= wu * wu * mu && e_u.len() >= wu * wu * mu);
        let mut t = 0;
        while t + 4 <= n {
            let (mut sd, mut se) = (_mm256_setzero_pd(), _mm256_setzero_pd());
            for a in 0..wu {
                // SAFETY: indices bounded as asserted above (t + 4 <= n).
                unsafe {
                    let y = _mm256_loadu_pd(yrow.as_ptr().add(start + t + a));
                    for b in a.saturating_sub(du)..(a + du + 1).min(wu) {
                        let off = (a * wu + b) * mu + start + t;
                        let p = _mm256_mul_pd(y, _mm256_loadu_pd(zrow.as_ptr().add(start + t + b)));
                        sd = _mm256_fmadd_pd(_mm256_loadu_pd(d_u.as_ptr().add(off)), p, sd);
                        se = _mm256_fmadd_pd(_mm256_loadu_pd(e_u.as_ptr().add(off)), p, se);
                    }
                }
            }
            // SAFETY: t + 4 <= n = pd.len() = pe.len().
            unsafe {
                _mm256_storeu_pd(pd.as_mut_ptr().add(t), sd);
                _mm256_storeu_pd(pe.as_mut_ptr().add(t), se);
            }
            t += 4;
        }
        for k in t..n {
            let (mut sd, mut se) = (0.0f64, 0.0f64);
            for a in 0..wu {
                let y = yrow[start + k + a];
                for b in a.saturating_sub(du)..(a + du + 1).min(wu) {
                    let off = (a * wu + b) * mu + start + k;
                    let p = y * zrow[start + k + b];
                    sd = d_u[off].mul_add(p, sd);
                    se = e_u[off].mul_add(p, se);
                }
            }
            pd[k] = sd;
            pe[k] = se;
        }
    }

    /// [`super::combine`] with explicit 4-wide vectors and a scalar tail.
    #[target_feature(enable = "avx2,fma")]
    pub(super) fn combine(o: &mut [f64], a: f64, x: &[f64], b: f64, y: &[f64]) {
        let n = o.len();
        assert!(x.len() >= n && y.len() >= n);
        let (va, vb) = (_mm256_set1_pd(a), _mm256_set1_pd(b));
        let mut t = 0;
        while t + 4 <= n {
            // SAFETY: t + 4 <= n and every slice holds at least n numbers (asserted above).
            unsafe {
                let acc = _mm256_fmadd_pd(
                    vb,
                    _mm256_loadu_pd(y.as_ptr().add(t)),
                    _mm256_loadu_pd(o.as_ptr().add(t)),
                );
                let acc = _mm256_fmadd_pd(va, _mm256_loadu_pd(x.as_ptr().add(t)), acc);
                _mm256_storeu_pd(o.as_mut_ptr().add(t), acc);
            }
            t += 4;
        }
        for k in t..n {
            o[k] = a.mul_add(x[k], b.mul_add(y[k], o[k]));
        }
    }

    #[target_feature(enable = "avx2,fma")]
    pub(super) fn volume_gradient_avx2(
        tu: &Theta,
        tv: &Theta,
        y: &[f64],
        z: &[f64],
        region: [Range<usize>; 2],
        scratch: &mut KernelScratch,
        out: &mut [f64],
    ) {
        kernel::<true>(tu, tv, y, z, region, scratch, out);
    }
}

/// For one pair of rows `(j_v, k_v)` and the outputs `i_u = start + t`, `t < pd.len()`:
/// `pd[t] = Σ_{a,b} D_u(a,b; i_u) y[i_u + a] z[i_u + b]` and the same with `E_u` into `pe`,
/// over the `(a, b)` offsets of the band (`|a − b| ≤ d`). `yrow`, `zrow` are padded rows.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn pair_sums<const AVX2: bool>(
    yrow: &[f64],
    zrow: &[f64],
    d_u: &[f64],
    e_u: &[f64],
    mu: usize,
    du: usize,
    start: usize,
    pd: &mut [f64],
    pe: &mut [f64],
) {
    #[cfg(target_arch = "x86_64")]
    if AVX2 {
        // SAFETY: `AVX2` is only set inside `simd::volume_gradient_avx2`, which runs only when
        // the CPU has AVX2 and FMA.
        unsafe { simd::pair_sums(yrow, zrow, d_u, e_u, mu, du, start, pd, pe) };
        return;
    }
    let n = pd.len();
    let wu = 2 * du + 1;
    pd.iter_mut().for_each(|x| *x = 0.0);
    pe.iter_mut().for_each(|x| *x = 0.0);
    let pe = &mut pe[..n];
    for a in 0..wu {
        let ys = &yrow[start + a..start + a + n];
        for b in a.saturating_sub(du)..(a + du + 1).min(wu) {
            let off = (a * wu + b) * mu + start;
            let (dd, ee) = (&d_u[off..off + n], &e_u[off..off + n]);
            let zs = &zrow[start + b..start + b + n];
            for t in 0..n {
                let p = ys[t] * zs[t];
                pd[t] += dd[t] * p;
                pe[t] += ee[t] * p;
            }
        }
    }
}

/// `o += a·x + b·y` element-wise (all slices of one length).
#[inline(always)]
fn combine<const AVX2: bool>(o: &mut [f64], a: f64, x: &[f64], b: f64, y: &[f64]) {
    #[cfg(target_arch = "x86_64")]
    if AVX2 {
        // SAFETY: as in `accumulate`.
        unsafe { simd::combine(o, a, x, b, y) };
        return;
    }
    let n = o.len();
    let (x, y) = (&x[..n], &y[..n]);
    for t in 0..n {
        o[t] += a * x[t] + b * y[t];
    }
}

#[inline(always)]
fn kernel<const AVX2: bool>(
    tu: &Theta,
    tv: &Theta,
    y: &[f64],
    z: &[f64],
    region: [Range<usize>; 2],
    scratch: &mut KernelScratch,
    out: &mut [f64],
) {
    let (mu, mv) = (tu.count(), tv.count());
    let (du, dv) = (tu.degree(), tv.degree());
    let wv = 2 * dv + 1;
    let pad = mu + 2 * du;
    out[..mu * mv].iter_mut().for_each(|x| *x = 0.0);
    let [ru, rv] = region;
    if ru.is_empty() || rv.is_empty() {
        return;
    }
    let jv_range = rv.start.saturating_sub(dv)..(rv.end + dv).min(mv);
    // Padded copies: row j holds d zeros, the row, d zeros.
    for (src, dst) in [(y, &mut scratch.ypad), (z, &mut scratch.zpad)] {
        dst.clear();
        dst.resize(pad * mv, 0.0);
        for j in jv_range.start.saturating_sub(dv)..(jv_range.end + dv).min(mv) {
            dst[j * pad + du..j * pad + du + mu].copy_from_slice(&src[j * mu..(j + 1) * mu]);
        }
    }
    let n = ru.len();
    scratch.pd.resize(n, 0.0);
    scratch.pe.resize(n, 0.0);
    let (d_u, e_u) = (tu.derivative_on_output(), tu.derivative_on_first());
    let (d_v, e_v) = (tv.derivative_on_output(), tv.derivative_on_first());
    for jv in jv_range {
        let yrow = &scratch.ypad[jv * pad..(jv + 1) * pad];
        for kv in jv.saturating_sub(dv)..(jv + dv + 1).min(mv) {
            let iv_lo = jv.max(kv).saturating_sub(dv).max(rv.start);
            let iv_hi = (jv.min(kv) + dv + 1).min(rv.end);
            if iv_lo >= iv_hi {
                continue;
            }
            let zrow = &scratch.zpad[kv * pad..(kv + 1) * pad];
            let (pd, pe) = (&mut scratch.pd[..n], &mut scratch.pe[..n]);
            pair_sums::<AVX2>(yrow, zrow, d_u, e_u, mu, du, ru.start, pd, pe);
            for iv in iv_lo..iv_hi {
                let idx = ((jv + dv - iv) * wv + (kv + dv - iv)) * mv + iv;
                let (ev, dvv) = (e_v[idx], d_v[idx]);
                if ev == 0.0 && dvv == 0.0 {
                    continue;
                }
                let o = &mut out[iv * mu + ru.start..iv * mu + ru.end];
                combine::<AVX2>(o, ev, pd, -dvv, pe);
            }
        }
    }
}

/// Copies coordinate `axis` of the patch's control points, minus `center[axis]`, into `out`.
pub(crate) fn gather(
    points: &[DVec3],
    indices: &[u32],
    axis: usize,
    center: DVec3,
    out: &mut Vec<f64>,
) {
    out.clear();
    let c = center[axis];
    out.extend(indices.iter().map(|&g| points[g as usize][axis] - c));
}

/// The trilinear-form volume `Σ_patches x · G(y, z)` with coordinates taken relative to
/// `center`, summed with compensation. Meaningful for closed surfaces.
pub(crate) fn trilinear_volume(
    surface: &Surface,
    thetas: &[[Arc<Theta>; 2]],
    center: DVec3,
) -> f64 {
    let mut scratch = KernelScratch::default();
    let (mut x, mut y, mut z, mut g) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut sum = NeumaierSum::default();
    for (patch, [tu, tv]) in surface.patches().iter().zip(thetas) {
        let [mu, mv] = patch.size();
        gather(surface.points(), patch.indices(), 0, center, &mut x);
        gather(surface.points(), patch.indices(), 1, center, &mut y);
        gather(surface.points(), patch.indices(), 2, center, &mut z);
        g.resize(mu * mv, 0.0);
        volume_gradient(tu, tv, &y, &z, [0..mu, 0..mv], &mut scratch, &mut g);
        for (a, b) in x.iter().zip(&g) {
            sum.add(a * b);
        }
    }
    sum.value()
}

impl Surface {
    /// The exact enclosed volume (paper eqs. 5–8: the trilinear form with θ tensors computed
    /// exactly), positive when the patches' normals `S_u × S_v` point outward. The surface must
    /// be closed ([`crate::Error::NotClosed`] otherwise).
    pub fn volume(&self) -> Result<f64> {
        self.topology()?.check_closed(self)?;
        let thetas = ThetaCache::default().for_surface(self);
        let (center, _) = self.center_and_size();
        Ok(trilinear_volume(self, &thetas, center))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spline::knot_vector::clamped_uniform;

    /// G from eq. (13) with explicit sums over all (j, k) — the reference.
    fn brute(tu: &Theta, tv: &Theta, y: &[f64], z: &[f64], iu: usize, iv: usize) -> f64 {
        let (mu, mv) = (tu.count(), tv.count());
        let mut s = 0.0;
        for jv in 0..mv {
            for ju in 0..mu {
                for kv in 0..mv {
                    for ku in 0..mu {
                        let c = tu.get(ju, ku, iu) * tv.get(iv, kv, jv)
                            - tu.get(iu, ku, ju) * tv.get(jv, kv, iv);
                        s += y[ju + mu * jv] * z[ku + mu * kv] * c;
                    }
                }
            }
        }
        s
    }

    #[test]
    fn kernel_matches_equation_13() {
        let ku = vec![0., 0., 0., 0., 0.2, 0.5, 0.5, 0.8, 1., 1., 1., 1.];
        let kv = clamped_uniform(2, 4);
        let (tu, tv) = (Theta::new(&ku, 3), Theta::new(&kv, 2));
        let (mu, mv) = (tu.count(), tv.count());
        let y: Vec<f64> = (0..mu * mv)
            .map(|i| ((i * 7) % 11) as f64 * 0.1 - 0.4)
            .collect();
        let z: Vec<f64> = (0..mu * mv)
            .map(|i| ((i * 5) % 13) as f64 * 0.07 + 0.1)
            .collect();
        let mut out = vec![0.0; mu * mv];
        let mut scratch = KernelScratch::default();
        volume_gradient(&tu, &tv, &y, &z, [0..mu, 0..mv], &mut scratch, &mut out);
        for iv in 0..mv {
            for iu in 0..mu {
                let e = brute(&tu, &tv, &y, &z, iu, iv);
                assert!((out[iu + mu * iv] - e).abs() < 1e-14, "({iu},{iv})");
            }
        }
        // A sub-region gives the same numbers there and zeros elsewhere.
        let mut part = vec![1.0; mu * mv];
        volume_gradient(&tu, &tv, &y, &z, [2..5, 1..3], &mut scratch, &mut part);
        for iv in 0..mv {
            for iu in 0..mu {
                let k = iu + mu * iv;
                if (2..5).contains(&iu) && (1..3).contains(&iv) {
                    assert!((part[k] - out[k]).abs() < 1e-15);
                } else {
                    assert_eq!(part[k], 0.0);
                }
            }
        }
    }
}
