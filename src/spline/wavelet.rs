//! Endpoint-interpolating B-spline wavelets (Stollnitz, DeRose & Salesin, *Wavelets for
//! Computer Graphics*, 1996; Finkelstein & Salesin 1994): the filter banks of the paper's
//! multiresolution editing (sections 3.3, 4.4).
//!
//! Level `j` is the space `V^j` of B-splines of degree `d` on the clamped *uniform* knot vector
//! with `p·2^j` spans. `V^{j−1} ⊂ V^j`, and
//!
//! - the *synthesis* filters are `P^j` (the knot-insertion matrix from level `j−1` to `j`: every
//!   new knot is a span midpoint) and `Q^j`, whose columns are the wavelets `ψ^{j−1}` written in
//!   the level-`j` B-splines: `p^j = P^j p^{j−1} + Q^j d^{j−1}`;
//! - the wavelets are *semi-orthogonal* — every `ψ^{j−1}` is L²-orthogonal to every coarse
//!   B-spline, `(P^j)ᵀ I^j Q^j = 0` with `I^j` the Gram matrix of `V^j` — and have *minimal
//!   support*: away from the ends each is a combination of `3d + 2` consecutive fine B-splines
//!   (the Chui–Wang wavelet); near the ends shorter boundary wavelets take their place;
//! - the *analysis* filters `[A^j; B^j] = [P^j Q^j]⁻¹` are dense, so they are applied by
//!   banded solves instead (Finkelstein & Salesin): semi-orthogonality splits the inverse into
//!   `p^{j−1} = (PᵀIP)⁻¹ PᵀI p^j` (the least-squares coarse approximation) and
//!   `d^{j−1} = (QᵀIQ)⁻¹ QᵀI p^j`, both SPD band systems. Cost `O(m d²)` per level.
//!
//! Coefficients are rows of `row_len` numbers, as in [`super::KnotInsertion`].

use super::banded::{BandCholesky, null_vector};
use super::gauss::GaussLegendre;
use super::knot_vector::clamped_uniform;
use super::{KnotInsertion, basis_funs, find_span};
use crate::{Error, Result};

/// Inner products `⟨B^a_r, B^b_c⟩ = ∫₀¹ B^a_r B^b_c` between two B-spline bases of the same
/// degree whose knots are both contained in `fine` (the union): row `r` of basis `a`, column `c`
/// of basis `b`. Stored per row as a dense run of columns.
#[derive(Debug, Clone, PartialEq)]
pub struct InnerProducts {
    /// Per row: first column and values.
    rows: Vec<(usize, Vec<f64>)>,
    cols: usize,
}

impl InnerProducts {
    /// Exact (Gauss–Legendre with `d + 1` nodes per span of `union`) inner products.
    pub fn new(a: &[f64], b: &[f64], union: &[f64], degree: usize) -> Self {
        let d = degree;
        let (na, nb) = (a.len() - d - 1, b.len() - d - 1);
        let nu = union.len() - d - 1;
        // Column range per row from the supports (open intervals overlap).
        let mut rows: Vec<(usize, Vec<f64>)> = (0..na)
            .map(|r| {
                let (lo, hi) = (a[r], a[r + d + 1]);
                let first = (0..nb).find(|&c| b[c + d + 1] > lo).unwrap_or(nb);
                let last = (0..nb).rev().find(|&c| b[c] < hi).map_or(first, |c| c + 1);
                (first, vec![0.0; last.saturating_sub(first)])
            })
            .collect();
        let rule = GaussLegendre::new(d + 1);
        let (mut va, mut vb) = (vec![0.0; d + 1], vec![0.0; d + 1]);
        for s in d..nu {
            let (t0, t1) = (union[s], union[s + 1]);
            if t1 <= t0 {
                continue;
            }
            let mid = 0.5 * (t0 + t1);
            let sa = find_span(a, d, na, mid);
            let sb = find_span(b, d, nb, mid);
            for (&x, &w) in rule.nodes.iter().zip(&rule.weights) {
                let t = t0 + (t1 - t0) * x;
                basis_funs(a, d, sa, t, &mut va);
                basis_funs(b, d, sb, t, &mut vb);
                let wh = w * (t1 - t0);
                for (i, &x_a) in va.iter().enumerate() {
                    let r = sa - d + i;
                    let (first, vals) = &mut rows[r];
                    for (k, &x_b) in vb.iter().enumerate() {
                        let c = sb - d + k;
                        if c >= *first && c - *first < vals.len() {
                            vals[c - *first] += wh * x_a * x_b;
                        }
                    }
                }
            }
        }
        InnerProducts { rows, cols: nb }
    }

    /// Entry `(r, c)`.
    pub fn get(&self, r: usize, c: usize) -> f64 {
        let (first, vals) = &self.rows[r];
        if c >= *first && c - first < vals.len() {
            vals[c - first]
        } else {
            0.0
        }
    }

    /// Number of rows.
    pub fn row_count(&self) -> usize {
        self.rows.len()
    }

    /// Number of columns.
    pub fn col_count(&self) -> usize {
        self.cols
    }

    /// `out = M · x` for rows of `row_len` numbers.
    pub fn apply(&self, x: &[f64], row_len: usize, out: &mut [f64]) {
        for (r, (first, vals)) in self.rows.iter().enumerate() {
            let o = &mut out[r * row_len..(r + 1) * row_len];
            o.iter_mut().for_each(|v| *v = 0.0);
            for (k, &m) in vals.iter().enumerate() {
                let c = first + k;
                for (v, &y) in o.iter_mut().zip(&x[c * row_len..(c + 1) * row_len]) {
                    *v += m * y;
                }
            }
        }
    }
}

/// The filter bank between level `j − 1` (`coarse_spans` spans) and level `j` (twice as many).
#[derive(Debug, Clone, PartialEq)]
pub struct FilterBank {
    degree: usize,
    coarse_spans: usize,
    p: KnotInsertion,
    /// Wavelet columns of `Q`: first fine row and coefficients.
    q: Vec<(usize, Vec<f64>)>,
    fine_gram: InnerProducts,
    coarse_factor: BandCholesky,
    wavelet_factor: BandCholesky,
}

impl FilterBank {
    /// The filters for degree `degree` (≥ 1) from `coarse_spans` (≥ 1) to `2·coarse_spans`
    /// uniform spans.
    pub fn new(degree: usize, coarse_spans: usize) -> Result<Self> {
        let d = degree;
        if d == 0 || coarse_spans == 0 {
            return Err(Error::arg(
                "degree",
                format!("wavelets need degree ≥ 1 and ≥ 1 span, got {d} and {coarse_spans}"),
            ));
        }
        let coarse = clamped_uniform(d, coarse_spans);
        let fine = clamped_uniform(d, 2 * coarse_spans);
        let p = KnotInsertion::new(&coarse, &fine, d, "coarse")?;
        let (mc, mf) = (coarse.len() - d - 1, fine.len() - d - 1);
        let cross = InnerProducts::new(&coarse, &fine, &fine, d);
        let q = minimal_support_wavelets(&cross, &coarse, &fine, d, mf - mc)?;
        let fine_gram = InnerProducts::new(&fine, &fine, &fine, d);
        let coarse_gram = InnerProducts::new(&coarse, &coarse, &fine, d);
        let coarse_factor =
            BandCholesky::new(mc, d, "coarse Gram matrix", |i, j| coarse_gram.get(i, j))?;
        // Wavelet Gram matrix QᵀIQ; wavelets k, k' interact when their windows widened by the
        // Gram band overlap.
        let iq: Vec<Vec<f64>> = q
            .iter()
            .map(|(first, c)| {
                let mut dense = vec![0.0; mf];
                dense[*first..first + c.len()].copy_from_slice(c);
                let mut out = vec![0.0; mf];
                fine_gram.apply(&dense, 1, &mut out);
                out
            })
            .collect();
        let gw = |k: usize, l: usize| -> f64 {
            let (first, c) = &q[l];
            c.iter()
                .enumerate()
                .map(|(i, &v)| v * iq[k][first + i])
                .sum()
        };
        let mut band = 0;
        for k in 0..q.len() {
            for l in 0..k {
                let (fk, ck) = &q[k];
                let (fl, cl) = &q[l];
                if fl + cl.len() + d > *fk && fk + ck.len() + d > *fl {
                    band = band.max(k - l);
                }
            }
        }
        let wavelet_factor = BandCholesky::new(q.len(), band, "wavelet Gram matrix", gw)?;
        Ok(FilterBank {
            degree,
            coarse_spans,
            p,
            q,
            fine_gram,
            coarse_factor,
            wavelet_factor,
        })
    }

    /// Polynomial degree.
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// Spans of the coarse level (the fine level has twice as many).
    pub fn coarse_spans(&self) -> usize {
        self.coarse_spans
    }

    /// Scaling functions of the coarse level, `p·2^{j−1} + d`.
    pub fn coarse_count(&self) -> usize {
        self.p.coarse_count()
    }

    /// Scaling functions of the fine level, `p·2^j + d`.
    pub fn fine_count(&self) -> usize {
        self.p.fine_count()
    }

    /// Wavelets (detail coefficients), `fine_count − coarse_count = p·2^{j−1}`.
    pub fn detail_count(&self) -> usize {
        self.q.len()
    }

    /// The synthesis filter `P^j` (knot insertion of the span midpoints).
    pub fn p(&self) -> &KnotInsertion {
        &self.p
    }

    /// Column `k` of the synthesis filter `Q^j`: first fine row and coefficients.
    pub fn q_column(&self, k: usize) -> (usize, &[f64]) {
        (self.q[k].0, &self.q[k].1)
    }

    /// Decomposition step: `coarse = A^j fine`, `detail = B^j fine`.
    pub fn analyze(&self, fine: &[f64], row_len: usize, coarse: &mut [f64], detail: &mut [f64]) {
        let w = row_len;
        let mut ip = vec![0.0; self.fine_count() * w];
        self.fine_gram.apply(fine, w, &mut ip);
        self.p.apply_transpose(&ip, w, coarse);
        self.coarse_factor
            .solve(&mut coarse[..self.coarse_count() * w], w);
        for (k, (first, c)) in self.q.iter().enumerate() {
            let out = &mut detail[k * w..(k + 1) * w];
            out.iter_mut().for_each(|x| *x = 0.0);
            for (i, &v) in c.iter().enumerate() {
                let src = &ip[(first + i) * w..(first + i + 1) * w];
                for (o, &s) in out.iter_mut().zip(src) {
                    *o += v * s;
                }
            }
        }
        self.wavelet_factor
            .solve(&mut detail[..self.detail_count() * w], w);
    }

    /// Reconstruction step: `fine = P^j coarse + Q^j detail`.
    pub fn synthesize(&self, coarse: &[f64], detail: &[f64], row_len: usize, fine: &mut [f64]) {
        let w = row_len;
        self.p.apply(coarse, w, fine);
        for (k, (first, c)) in self.q.iter().enumerate() {
            let src = &detail[k * w..(k + 1) * w];
            for (i, &v) in c.iter().enumerate() {
                let out = &mut fine[(first + i) * w..(first + i + 1) * w];
                for (o, &s) in out.iter_mut().zip(src) {
                    *o += v * s;
                }
            }
        }
    }
}

/// Rows of `cross` (coarse functions) whose support overlaps fine functions `lo..hi`.
fn overlapping_rows(coarse: &[f64], fine: &[f64], d: usize, lo: usize, hi: usize) -> Vec<usize> {
    let (a, b) = (fine[lo], fine[hi + d]);
    let mc = coarse.len() - d - 1;
    (0..mc)
        .filter(|&l| coarse[l] < b && coarse[l + d + 1] > a)
        .collect()
}

/// Dimension of the space of coarse-orthogonal combinations of fine functions `lo..hi`,
/// assuming (as total positivity of the B-spline inner-product kernel guarantees) that the
/// overlapping rows have full rank.
fn nullity(coarse: &[f64], fine: &[f64], d: usize, lo: usize, hi: usize) -> usize {
    if hi <= lo {
        return 0;
    }
    (hi - lo).saturating_sub(overlapping_rows(coarse, fine, d, lo, hi).len())
}

/// A minimal-support basis of `{ q : (Pᵀ I) q = 0 }`: scanning right ends `hi`, each time the
/// prefix null space grows a wavelet ending at `hi − 1` is added, on the shortest window
/// `[lo, hi)` that still holds a new null vector (unique up to scale there). Interior wavelets
/// come out as translates on `3d + 2` fine functions; the construction is mirror-symmetric.
fn minimal_support_wavelets(
    cross: &InnerProducts,
    coarse: &[f64],
    fine: &[f64],
    d: usize,
    expected: usize,
) -> Result<Vec<(usize, Vec<f64>)>> {
    let mf = fine.len() - d - 1;
    let mut out = Vec::with_capacity(expected);
    for hi in 1..=mf {
        if nullity(coarse, fine, d, 0, hi) <= nullity(coarse, fine, d, 0, hi - 1) {
            continue;
        }
        let lo = (0..hi)
            .rev()
            .find(|&lo| nullity(coarse, fine, d, lo, hi) > nullity(coarse, fine, d, lo, hi - 1))
            .ok_or_else(|| Error::Internal("wavelet window not found".into()))?;
        if nullity(coarse, fine, d, lo, hi) != 1 {
            return Err(Error::Internal(format!(
                "wavelet window [{lo}, {hi}) is not unique (degree {d}, {mf} functions)"
            )));
        }
        // The unique null vector of the overlapping rows restricted to the window.
        let rows = overlapping_rows(coarse, fine, d, lo, hi);
        let cols = hi - lo;
        if rows.len() + 1 != cols {
            return Err(Error::Internal(format!(
                "wavelet window [{lo}, {hi}) has {} rows for {cols} columns",
                rows.len()
            )));
        }
        let mut m = vec![0.0; rows.len() * cols];
        for (i, &r) in rows.iter().enumerate() {
            for j in 0..cols {
                m[i * cols + j] = cross.get(r, lo + j);
            }
        }
        let mut coef = null_vector(&m, rows.len());
        let scale = m.iter().map(|x| x.abs()).fold(0.0, f64::max);
        let residual = (0..rows.len())
            .map(|i| {
                (0..cols)
                    .map(|j| m[i * cols + j] * coef[j])
                    .sum::<f64>()
                    .abs()
            })
            .fold(0.0, f64::max);
        if residual > 1e-12 * scale || coef.iter().any(|c| !c.is_finite()) {
            return Err(Error::Internal(format!(
                "wavelet on [{lo}, {hi}) misses orthogonality by {residual:e}"
            )));
        }
        // Normalise: largest coefficient +1.
        let (imax, _) = coef.iter().enumerate().fold((0, 0.0), |(bi, bv), (i, &v)| {
            if v.abs() > bv { (i, v.abs()) } else { (bi, bv) }
        });
        let s = 1.0 / coef[imax];
        coef.iter_mut().for_each(|c| *c *= s);
        out.push((lo, coef));
    }
    if out.len() != expected {
        return Err(Error::Internal(format!(
            "found {} wavelets, expected {expected} (degree {d})",
            out.len()
        )));
    }
    Ok(out)
}

/// The filter banks of a whole hierarchy: level `0` has `base_spans` spans, level `levels` has
/// `base_spans · 2^levels`. `bank(j)` maps level `j − 1` ↔ `j`.
#[derive(Debug, Clone, PartialEq)]
pub struct WaveletHierarchy {
    degree: usize,
    base_spans: usize,
    banks: Vec<FilterBank>,
}

impl WaveletHierarchy {
    /// Filter banks for `levels` levels above `base_spans` spans.
    pub fn new(degree: usize, base_spans: usize, levels: usize) -> Result<Self> {
        let banks = (0..levels)
            .map(|j| FilterBank::new(degree, base_spans << j))
            .collect::<Result<Vec<_>>>()?;
        Ok(WaveletHierarchy {
            degree,
            base_spans,
            banks,
        })
    }

    /// The hierarchy of a uniform clamped vector with `spans` spans, as deep as possible:
    /// `spans = p·2^n` with `p` odd gives `n` levels above `p` spans.
    pub fn for_spans(degree: usize, spans: usize) -> Result<Self> {
        let n = spans.trailing_zeros() as usize;
        WaveletHierarchy::new(degree, spans >> n, n)
    }

    /// Polynomial degree.
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// Number of levels above level 0.
    pub fn levels(&self) -> usize {
        self.banks.len()
    }

    /// Spans of level `j`.
    pub fn spans(&self, j: usize) -> usize {
        self.base_spans << j
    }

    /// Scaling functions of level `j`.
    pub fn count(&self, j: usize) -> usize {
        self.spans(j) + self.degree
    }

    /// The bank between levels `j − 1` and `j` (`1 ≤ j ≤ levels`).
    pub fn bank(&self, j: usize) -> &FilterBank {
        &self.banks[j - 1]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spline::knot_insertion::tests::lcg;

    #[test]
    fn wavelets_are_semi_orthogonal_minimal_and_symmetric() {
        for d in 1..=5 {
            for spans in 1..=12 {
                let bank =
                    FilterBank::new(d, spans).unwrap_or_else(|e| panic!("d={d} p={spans}: {e}"));
                let coarse = clamped_uniform(d, spans);
                let fine = clamped_uniform(d, 2 * spans);
                let cross = InnerProducts::new(&coarse, &fine, &fine, d);
                assert_eq!(bank.detail_count(), spans);
                for k in 0..bank.detail_count() {
                    let (first, c) = bank.q_column(k);
                    for l in 0..bank.coarse_count() {
                        let dot: f64 = c
                            .iter()
                            .enumerate()
                            .map(|(i, &v)| v * cross.get(l, first + i))
                            .sum();
                        assert!(dot.abs() < 1e-14, "d={d} p={spans} k={k} l={l}: {dot:e}");
                    }
                    // Interior wavelets span 3d + 2 fine functions; none is longer.
                    assert!(c.len() <= 3 * d + 2, "d={d} p={spans} k={k}: {}", c.len());
                    // Mirror symmetry: wavelet k reversed is ± wavelet (n-1-k).
                    let (f2, c2) = bank.q_column(bank.detail_count() - 1 - k);
                    assert_eq!(c.len(), c2.len());
                    assert_eq!(first, bank.fine_count() - f2 - c2.len());
                    let sign = (c[0] / c2[c2.len() - 1]).signum();
                    for (a, b) in c.iter().zip(c2.iter().rev()) {
                        assert!(
                            (a - sign * b).abs() < 1e-12,
                            "d={d} p={spans} k={k}: {c:?} vs {c2:?}"
                        );
                    }
                }
                if spans >= 2 * d + 2 {
                    // Far from the ends: the Chui–Wang length.
                    let (_, c) = bank.q_column(spans / 2);
                    assert_eq!(c.len(), 3 * d + 2, "d={d} p={spans}");
                }
            }
        }
    }

    #[test]
    fn perfect_reconstruction() {
        let mut seed = 3;
        for d in 1..=5 {
            for spans in [1, 2, 3, 5, 8, 16, 40] {
                let bank = FilterBank::new(d, spans).unwrap();
                let w = 3;
                let fine: Vec<f64> = (0..bank.fine_count() * w)
                    .map(|_| lcg(&mut seed) - 0.5)
                    .collect();
                let mut c = vec![0.0; bank.coarse_count() * w];
                let mut dd = vec![0.0; bank.detail_count() * w];
                bank.analyze(&fine, w, &mut c, &mut dd);
                let mut back = vec![0.0; fine.len()];
                bank.synthesize(&c, &dd, w, &mut back);
                for (a, b) in back.iter().zip(&fine) {
                    assert!((a - b).abs() < 1e-13, "d={d} p={spans}: {:e}", a - b);
                }
                // A coarse spline has no details, and analysis returns it.
                let coarse: Vec<f64> = (0..bank.coarse_count() * w)
                    .map(|_| lcg(&mut seed))
                    .collect();
                let mut f = vec![0.0; bank.fine_count() * w];
                bank.p().apply(&coarse, w, &mut f);
                bank.analyze(&f, w, &mut c, &mut dd);
                assert!(dd.iter().all(|x| x.abs() < 1e-13));
                for (a, b) in c.iter().zip(&coarse) {
                    assert!((a - b).abs() < 1e-13);
                }
            }
        }
    }

    #[test]
    fn hierarchy_levels() {
        let h = WaveletHierarchy::for_spans(3, 12).unwrap();
        assert_eq!(h.levels(), 2);
        assert_eq!([h.count(0), h.count(1), h.count(2)], [6, 9, 15]);
        assert_eq!(h.bank(2).fine_count(), 15);
    }
}
