//! Knot insertion: Boehm's single-knot algorithm and the Oslo algorithm's two-scale matrix.
//!
//! If the knot vector `τ` (coarse) is a sub-sequence of `t` (fine), every coarse B-spline is a
//! combination of fine ones, `B̃_j = Σ_i T_ij B_i`, and a spline's coefficients transform as
//! `c = T c̃`. `T` (`fine × coarse`) is the *knot-insertion* or *two-scale* matrix; each of its
//! rows has at most `degree + 1` consecutive non-zeros, so applying `T` or `Tᵀ` costs
//! `O(fine · degree)`.
//!
//! Coefficients are handled as *rows*: `row_len` consecutive `f64` form one coefficient, so the
//! same code transforms scalars (`row_len = 1`), points (`row_len = 3`) or whole grid rows
//! (`row_len = m_u`, for the second direction of a tensor-product patch).

use super::find_span;
use super::knot_vector::is_subsequence;
use crate::{Error, Result};

/// Boehm's algorithm: inserts `x` once into `knots` (degree `degree`) and returns the new knots
/// and coefficients. `x` must lie in `[knots[degree], knots[count])`, the domain, and may equal an
/// existing knot (raising its multiplicity).
pub fn insert_knot(
    knots: &[f64],
    degree: usize,
    coefficients: &[f64],
    row_len: usize,
    x: f64,
) -> (Vec<f64>, Vec<f64>) {
    let count = knots.len() - degree - 1;
    let l = find_span(knots, degree, count, x);
    let mut new_knots = Vec::with_capacity(knots.len() + 1);
    new_knots.extend_from_slice(&knots[..=l]);
    new_knots.push(x);
    new_knots.extend_from_slice(&knots[l + 1..]);
    let mut out = vec![0.0; (count + 1) * row_len];
    for i in 0..=count {
        let row = &mut out[i * row_len..(i + 1) * row_len];
        if i + degree <= l {
            row.copy_from_slice(&coefficients[i * row_len..(i + 1) * row_len]);
        } else if i > l {
            row.copy_from_slice(&coefficients[(i - 1) * row_len..i * row_len]);
        } else {
            // l - d + 1 <= i <= l: the new point divides the old leg (i-1, i) at ω_i.
            let w = (x - knots[i]) / (knots[i + degree] - knots[i]);
            let a = &coefficients[i * row_len..(i + 1) * row_len];
            let b = &coefficients[(i - 1) * row_len..i * row_len];
            for ((o, &a), &b) in row.iter_mut().zip(a).zip(b) {
                *o = w * a + (1.0 - w) * b;
            }
        }
    }
    (new_knots, out)
}

/// The knot-insertion matrix `T` from a coarse knot vector to a fine one that contains it
/// (Oslo algorithm 1, Lyche & Mørken): fine coefficients are `T ·` coarse coefficients.
#[derive(Debug, Clone, PartialEq)]
pub struct KnotInsertion {
    degree: usize,
    coarse_count: usize,
    fine_count: usize,
    /// Per fine row, the first coarse column with a (possibly) non-zero weight.
    first: Vec<usize>,
    /// `fine_count × (degree + 1)` weights, row-major.
    weights: Vec<f64>,
}

impl KnotInsertion {
    /// The matrix for `coarse ⊂ fine` (both full knot vectors of `degree`, same end knots).
    /// `field` names the coarse vector in errors.
    pub fn new(coarse: &[f64], fine: &[f64], degree: usize, field: &str) -> Result<Self> {
        if coarse.len() < 2 * (degree + 1) || fine.len() < coarse.len() {
            return Err(Error::arg(
                field,
                format!(
                    "{} coarse knots cannot refine to {} fine knots of degree {degree}",
                    coarse.len(),
                    fine.len()
                ),
            ));
        }
        if !is_subsequence(coarse, fine)
            || coarse[..=degree] != fine[..=degree]
            || coarse[coarse.len() - degree - 1..] != fine[fine.len() - degree - 1..]
        {
            return Err(Error::arg(
                field,
                "the coarse knots must be a sub-sequence of the fine knots with the same end knots"
                    .to_string(),
            ));
        }
        let d = degree;
        let coarse_count = coarse.len() - d - 1;
        let fine_count = fine.len() - d - 1;
        let mut first = Vec::with_capacity(fine_count);
        let mut weights = vec![0.0; fine_count * (d + 1)];
        let mut b = vec![0.0; d + 1];
        for i in 0..fine_count {
            // τ_μ <= t_i < τ_{μ+1}, μ in [d, coarse_count - 1].
            let mu = find_span(coarse, d, coarse_count, fine[i]);
            b.iter_mut().for_each(|x| *x = 0.0);
            b[0] = 1.0;
            for k in 1..=d {
                let x = fine[i + k];
                let mut saved = 0.0;
                for r in 0..k {
                    let right = coarse[mu + r + 1];
                    let left = coarse[mu + r + 1 - k];
                    // α = 0 exactly at the start of the domain and 1 exactly at its end, so the
                    // end rows of T are exact unit vectors (clamped ends interpolate).
                    let alpha = (x - left) / (right - left);
                    let temp = b[r];
                    b[r] = saved + (1.0 - alpha) * temp;
                    saved = alpha * temp;
                }
                b[k] = saved;
            }
            first.push(mu - d);
            weights[i * (d + 1)..(i + 1) * (d + 1)].copy_from_slice(&b);
        }
        Ok(KnotInsertion {
            degree,
            coarse_count,
            fine_count,
            first,
            weights,
        })
    }

    /// Polynomial degree.
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// Number of coarse basis functions (columns).
    pub fn coarse_count(&self) -> usize {
        self.coarse_count
    }

    /// Number of fine basis functions (rows).
    pub fn fine_count(&self) -> usize {
        self.fine_count
    }

    /// Row `i`: the first coarse column and the `degree + 1` weights from there.
    pub fn row(&self, i: usize) -> (usize, &[f64]) {
        let o = self.degree + 1;
        (self.first[i], &self.weights[i * o..(i + 1) * o])
    }

    /// The entry `T_ij`.
    pub fn entry(&self, i: usize, j: usize) -> f64 {
        let (first, w) = self.row(i);
        if j >= first && j - first < w.len() {
            w[j - first]
        } else {
            0.0
        }
    }

    /// The range of fine rows in which column `j` (coarse function `j`) is non-zero.
    pub fn column_rows(&self, j: usize) -> std::ops::Range<usize> {
        let lo = self.first.partition_point(|&f| f + self.degree < j);
        let hi = self.first.partition_point(|&f| f <= j);
        lo..hi
    }

    /// `fine = T · coarse`, with `row_len` numbers per coefficient.
    pub fn apply(&self, coarse: &[f64], row_len: usize, fine: &mut [f64]) {
        let o = self.degree + 1;
        for i in 0..self.fine_count {
            let out = &mut fine[i * row_len..(i + 1) * row_len];
            out.iter_mut().for_each(|x| *x = 0.0);
            let f = self.first[i];
            for (r, &w) in self.weights[i * o..(i + 1) * o].iter().enumerate() {
                let j = f + r;
                if j >= self.coarse_count || w == 0.0 {
                    continue;
                }
                let src = &coarse[j * row_len..(j + 1) * row_len];
                for (o, &s) in out.iter_mut().zip(src) {
                    *o += w * s;
                }
            }
        }
    }

    /// `coarse = Tᵀ · fine`, with `row_len` numbers per coefficient.
    pub fn apply_transpose(&self, fine: &[f64], row_len: usize, coarse: &mut [f64]) {
        let o = self.degree + 1;
        coarse[..self.coarse_count * row_len]
            .iter_mut()
            .for_each(|x| *x = 0.0);
        for i in 0..self.fine_count {
            let src = &fine[i * row_len..(i + 1) * row_len];
            let f = self.first[i];
            for (r, &w) in self.weights[i * o..(i + 1) * o].iter().enumerate() {
                let j = f + r;
                if j >= self.coarse_count || w == 0.0 {
                    continue;
                }
                let out = &mut coarse[j * row_len..(j + 1) * row_len];
                for (o, &s) in out.iter_mut().zip(src) {
                    *o += w * s;
                }
            }
        }
    }

    /// The matrix as dense rows (for tests and small problems).
    pub fn to_dense(&self) -> Vec<Vec<f64>> {
        (0..self.fine_count)
            .map(|i| (0..self.coarse_count).map(|j| self.entry(i, j)).collect())
            .collect()
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::spline::{basis_funs, find_span};

    /// Value of the spline with coefficients `c` (row_len 1) at `t`.
    pub(crate) fn eval(knots: &[f64], degree: usize, c: &[f64], t: f64) -> f64 {
        let n = knots.len() - degree - 1;
        let span = find_span(knots, degree, n, t);
        let mut b = vec![0.0; degree + 1];
        basis_funs(knots, degree, span, t, &mut b);
        (0..=degree).map(|r| b[r] * c[span - degree + r]).sum()
    }

    /// A deterministic pseudo-random sequence in [0, 1).
    pub(crate) fn lcg(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*seed >> 11) as f64 / (1u64 << 53) as f64
    }

    fn random_fine(degree: usize, seed: &mut u64) -> Vec<f64> {
        let mut interior: Vec<f64> = (0..9).map(|_| 0.05 + 0.9 * lcg(seed)).collect();
        // A double knot (allowed up to multiplicity `degree`).
        if degree >= 2 {
            interior.push(interior[2]);
        }
        interior.sort_by(f64::total_cmp);
        let mut k = vec![0.0; degree + 1];
        k.extend(interior);
        k.extend(vec![1.0; degree + 1]);
        k
    }

    #[test]
    fn oslo_matches_boehm_and_reproduces_the_curve() {
        let mut seed = 7;
        for degree in 1..=5 {
            let fine = random_fine(degree, &mut seed);
            // Coarse: keep every other interior knot.
            let d = degree;
            let interior = &fine[d + 1..fine.len() - d - 1];
            let mut coarse = vec![0.0; d + 1];
            coarse.extend(interior.iter().step_by(2));
            coarse.extend(vec![1.0; d + 1]);
            let removed: Vec<f64> = interior.iter().skip(1).step_by(2).copied().collect();
            let m = coarse.len() - d - 1;
            let c: Vec<f64> = (0..m).map(|_| lcg(&mut seed) - 0.5).collect();
            // Boehm, one knot at a time.
            let (mut k, mut coef) = (coarse.clone(), c.clone());
            for &x in &removed {
                (k, coef) = insert_knot(&k, d, &coef, 1, x);
            }
            assert_eq!(k, fine);
            let t = KnotInsertion::new(&coarse, &fine, d, "coarse").unwrap();
            let mut oslo = vec![0.0; t.fine_count()];
            t.apply(&c, 1, &mut oslo);
            for (a, b) in oslo.iter().zip(&coef) {
                assert!((a - b).abs() < 1e-14, "degree {d}: {a} vs {b}");
            }
            for s in 0..=200 {
                let x = s as f64 / 200.0;
                let (a, b) = (eval(&coarse, d, &c, x), eval(&fine, d, &oslo, x));
                assert!((a - b).abs() < 1e-14, "degree {d} t={x}");
            }
            // Rows are partitions of unity; end rows are unit vectors, exactly.
            for i in 0..t.fine_count() {
                let (_, w) = t.row(i);
                assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-14);
            }
            assert_eq!(t.entry(0, 0), 1.0);
            assert_eq!(t.entry(t.fine_count() - 1, m - 1), 1.0);
            // Transpose and column ranges agree with the dense matrix.
            let dense = t.to_dense();
            let f: Vec<f64> = (0..t.fine_count()).map(|_| lcg(&mut seed)).collect();
            let mut tt = vec![0.0; m];
            t.apply_transpose(&f, 1, &mut tt);
            for j in 0..m {
                let e: f64 = (0..t.fine_count()).map(|i| dense[i][j] * f[i]).sum();
                assert!((e - tt[j]).abs() < 1e-14);
                let rows = t.column_rows(j);
                for (i, row) in dense.iter().enumerate() {
                    if row[j] != 0.0 {
                        assert!(rows.contains(&i), "column {j} row {i}");
                    }
                }
            }
        }
    }

    #[test]
    fn identity_and_rows_of_points() {
        let k = crate::spline::knot_vector::clamped_uniform(3, 5);
        let t = KnotInsertion::new(&k, &k, 3, "c").unwrap();
        for i in 0..t.fine_count() {
            for j in 0..t.coarse_count() {
                assert_eq!(t.entry(i, j), if i == j { 1.0 } else { 0.0 });
            }
        }
        let fine = crate::spline::knot_vector::clamped_uniform(3, 10);
        let t = KnotInsertion::new(&k, &fine, 3, "c").unwrap();
        let c: Vec<f64> = (0..t.coarse_count() * 3).map(|i| i as f64).collect();
        let mut f = vec![0.0; t.fine_count() * 3];
        t.apply(&c, 3, &mut f);
        for comp in 0..3 {
            let cc: Vec<f64> = c.iter().skip(comp).step_by(3).copied().collect();
            let mut ff = vec![0.0; t.fine_count()];
            t.apply(&cc, 1, &mut ff);
            for i in 0..t.fine_count() {
                assert_eq!(ff[i], f[3 * i + comp]);
            }
        }
        assert!(KnotInsertion::new(&fine, &k, 3, "c").is_err());
        let other = crate::spline::knot_vector::clamped_uniform(3, 7);
        assert!(KnotInsertion::new(&other, &fine, 3, "c").is_err());
    }
}
