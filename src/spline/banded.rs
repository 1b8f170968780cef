//! Small linear-algebra helpers for the wavelet filter banks: a banded Cholesky solver and a
//! dense Householder least-squares solver. Sizes are small (band ≤ a few dozen), so clarity wins.

use crate::{Error, Result};

/// Cholesky factor `L` of a symmetric positive-definite band matrix with half-bandwidth `b`.
#[derive(Debug, Clone, PartialEq)]
pub struct BandCholesky {
    n: usize,
    b: usize,
    /// Row `i` holds `L[i][i-b ..= i]` at `l[i·(b+1) + (j + b − i)]`.
    l: Vec<f64>,
}

impl BandCholesky {
    /// Factors the `n × n` matrix whose entry `(i, j)`, `|i − j| ≤ b`, is `entry(i, j)` (only
    /// `j ≤ i` is asked for). Fails with [`Error::Internal`] naming `what` if the matrix is not
    /// positive definite.
    pub fn new(
        n: usize,
        b: usize,
        what: &str,
        entry: impl Fn(usize, usize) -> f64,
    ) -> Result<Self> {
        let w = b + 1;
        let mut l = vec![0.0; n * w];
        for i in 0..n {
            let j0 = i.saturating_sub(b);
            for j in j0..=i {
                let mut s = entry(i, j);
                let k0 = j0.max(j.saturating_sub(b));
                for k in k0..j {
                    s -= l[i * w + k + b - i] * l[j * w + k + b - j];
                }
                if j == i {
                    if s.is_nan() || s <= 0.0 || !s.is_finite() {
                        return Err(Error::Internal(format!(
                            "{what}: band matrix is not positive definite at row {i} (pivot {s:e})"
                        )));
                    }
                    l[i * w + b] = s.sqrt();
                } else {
                    l[i * w + j + b - i] = s / l[j * w + b];
                }
            }
        }
        Ok(BandCholesky { n, b, l })
    }

    /// Order `n`.
    pub fn len(&self) -> usize {
        self.n
    }

    /// True for a 0 × 0 matrix.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Solves `A x = rhs` in place for `row_len` right-hand sides stored as rows
    /// (`rhs[i·row_len + c]` is component `c` of unknown `i`).
    pub fn solve(&self, rhs: &mut [f64], row_len: usize) {
        let (n, b, w, r) = (self.n, self.b, self.b + 1, row_len);
        // Forward: L y = rhs.
        for i in 0..n {
            let k0 = i.saturating_sub(b);
            for k in k0..i {
                let f = self.l[i * w + k + b - i];
                let (lo, hi) = rhs.split_at_mut(i * r);
                for (x, &y) in hi[..r].iter_mut().zip(&lo[k * r..(k + 1) * r]) {
                    *x -= f * y;
                }
            }
            let d = self.l[i * w + b];
            rhs[i * r..(i + 1) * r].iter_mut().for_each(|x| *x /= d);
        }
        // Backward: Lᵀ x = y.
        for i in (0..n).rev() {
            let d = self.l[i * w + b];
            rhs[i * r..(i + 1) * r].iter_mut().for_each(|x| *x /= d);
            let k0 = i.saturating_sub(b);
            for k in k0..i {
                let f = self.l[i * w + k + b - i];
                let (lo, hi) = rhs.split_at_mut(i * r);
                for (x, &y) in lo[k * r..(k + 1) * r].iter_mut().zip(&hi[..r]) {
                    *x -= f * y;
                }
            }
        }
    }
}

/// Least-squares solution of `A x = b` for a dense `rows × cols` matrix (`rows ≥ cols`, full
/// column rank), by Householder QR. `a` is column-major and is overwritten; returns `x` and the
/// residual norm `‖A x − b‖`.
pub fn least_squares(a: &mut [f64], rows: usize, cols: usize, b: &[f64]) -> (Vec<f64>, f64) {
    let mut rhs = b.to_vec();
    let col = |j: usize| j * rows;
    let mut diag = vec![0.0; cols];
    for j in 0..cols {
        let norm = (j..rows)
            .map(|i| a[col(j) + i] * a[col(j) + i])
            .sum::<f64>()
            .sqrt();
        let alpha = if a[col(j) + j] > 0.0 { -norm } else { norm };
        diag[j] = alpha;
        if norm == 0.0 {
            continue;
        }
        // v = x - alpha e1, stored in place of the column below the diagonal.
        a[col(j) + j] -= alpha;
        let vnorm2: f64 = (j..rows).map(|i| a[col(j) + i] * a[col(j) + i]).sum();
        if vnorm2 == 0.0 {
            continue;
        }
        for k in j + 1..cols {
            let dot: f64 = (j..rows).map(|i| a[col(j) + i] * a[col(k) + i]).sum();
            let f = 2.0 * dot / vnorm2;
            for i in j..rows {
                a[col(k) + i] -= f * a[col(j) + i];
            }
        }
        let dot: f64 = (j..rows).map(|i| a[col(j) + i] * rhs[i]).sum();
        let f = 2.0 * dot / vnorm2;
        for i in j..rows {
            rhs[i] -= f * a[col(j) + i];
        }
    }
    let mut x = vec![0.0; cols];
    for j in (0..cols).rev() {
        let s: f64 = (j + 1..cols).map(|k| a[col(k) + j] * x[k]).sum();
        x[j] = (rhs[j] - s) / diag[j];
    }
    let residual = rhs[cols..].iter().map(|r| r * r).sum::<f64>().sqrt();
    (x, residual)
}

/// A unit null vector of a full-row-rank `rows × (rows + 1)` matrix `m` (row-major): the last
/// column of the orthogonal factor of `mᵀ = Q R` (Householder), which is stable however small
/// the vector's individual entries are.
pub fn null_vector(m: &[f64], rows: usize) -> Vec<f64> {
    let n = rows + 1;
    // A = mᵀ is n × rows; column j of A is row j of m.
    let mut a: Vec<Vec<f64>> = (0..rows).map(|j| m[j * n..(j + 1) * n].to_vec()).collect();
    let mut vs: Vec<Vec<f64>> = Vec::with_capacity(rows);
    for j in 0..rows {
        let norm = (j..n).map(|i| a[j][i] * a[j][i]).sum::<f64>().sqrt();
        let alpha = if a[j][j] > 0.0 { -norm } else { norm };
        let mut v = vec![0.0; n];
        v[j..n].copy_from_slice(&a[j][j..n]);
        v[j] -= alpha;
        let vn: f64 = v.iter().map(|x| x * x).sum();
        if vn > 0.0 {
            for col in a.iter_mut().skip(j) {
                let dot: f64 = (j..n).map(|i| v[i] * col[i]).sum();
                let f = 2.0 * dot / vn;
                for i in j..n {
                    col[i] -= f * v[i];
                }
            }
        }
        vs.push(v);
    }
    // Q e_n = H_1 (H_2 (… H_rows e_n)).
    let mut z = vec![0.0; n];
    z[n - 1] = 1.0;
    for v in vs.iter().rev() {
        let vn: f64 = v.iter().map(|x| x * x).sum();
        if vn > 0.0 {
            let dot: f64 = v.iter().zip(&z).map(|(a, b)| a * b).sum();
            let f = 2.0 * dot / vn;
            for (zi, vi) in z.iter_mut().zip(v) {
                *zi -= f * vi;
            }
        }
    }
    z
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn band_cholesky_solves_a_tridiagonal_system() {
        let n = 9;
        let entry = |i: usize, j: usize| if i == j { 4.0 } else { -1.0 };
        let ch = BandCholesky::new(n, 1, "test", entry).unwrap();
        let x: Vec<f64> = (0..n * 2).map(|i| (i as f64).sin()).collect();
        let mut b = vec![0.0; n * 2];
        for i in 0..n {
            for c in 0..2 {
                let mut s = 4.0 * x[i * 2 + c];
                if i > 0 {
                    s -= x[(i - 1) * 2 + c];
                }
                if i + 1 < n {
                    s -= x[(i + 1) * 2 + c];
                }
                b[i * 2 + c] = s;
            }
        }
        ch.solve(&mut b, 2);
        for (a, e) in b.iter().zip(&x) {
            assert!((a - e).abs() < 1e-15);
        }
        assert!(BandCholesky::new(3, 1, "neg", |i, j| if i == j { -1.0 } else { 0.0 }).is_err());
    }

    #[test]
    fn least_squares_recovers_a_consistent_solution() {
        // 4 × 3, column-major.
        let a = [1.0, 2.0, 0.5, 1.0, 0.0, 1.0, 3.0, -1.0, 2.0, 0.0, 1.0, 1.0];
        let x = [0.3, -1.2, 2.0];
        let b: Vec<f64> = (0..4)
            .map(|i| (0..3).map(|j| a[j * 4 + i] * x[j]).sum())
            .collect();
        let mut m = a;
        let (got, res) = least_squares(&mut m, 4, 3, &b);
        assert!(res < 1e-14);
        for (g, e) in got.iter().zip(&x) {
            assert!((g - e).abs() < 1e-14);
        }
    }

    #[test]
    fn null_vector_of_a_wide_matrix() {
        // 2 × 3, null space spanned by (1, -2, 1) · scale with a tiny last entry variant.
        let m = [1.0, 1.0, 1.0, 0.0, 1.0, 2.0];
        let z = null_vector(&m, 2);
        let r0 = z[0] + z[1] + z[2];
        let r1 = z[1] + 2.0 * z[2];
        assert!(r0.abs() < 1e-15 && r1.abs() < 1e-15);
        assert!((z.iter().map(|x| x * x).sum::<f64>() - 1.0).abs() < 1e-15);
        assert!((z[0] / z[2] - 1.0).abs() < 1e-14 && (z[1] / z[2] + 2.0).abs() < 1e-14);
    }
}
