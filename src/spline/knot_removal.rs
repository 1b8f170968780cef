//! Knot removal for constraint vectors: the paper's Appendix A (Boehm's recurrence run
//! backwards, Algorithm 1).
//!
//! A linear functional `Θ` of a spline — in the paper the volume gradient `Θ_YZ(i)` — has values
//! per fine basis function, `Θ(i) = ∫ … B_i …`. Its values per *coarse* basis function follow
//! from `B̃_k = ω_k B_k + (1 − ω_{k+1}) B_{k+1}` for one removed knot (eq. 23), and, knot after
//! knot, for any coarse sub-sequence. The result equals `Tᵀ Θ` with `T` the
//! [knot-insertion matrix](super::KnotInsertion); Algorithm 1 computes it in place in
//! `O(count · degree)` without forming `T`. The weights depend on the knots only, so they are
//! computed once ([`KnotRemoval::new`]) and replayed for every column ([`KnotRemoval::apply`]).

use super::knot_vector::is_subsequence;
use crate::{Error, Result};

/// One step of Algorithm 1: the fine knot `u(l)` is kept or removed.
#[derive(Debug, Clone, PartialEq)]
enum Step {
    /// `Θ(to) ← Θ(from)`.
    Keep { from: usize, to: usize },
    /// For `r < d`: `Θ(m−d−1+r) ← a_r Θ(m−d−1+r) + b_r Θ(m−d+r)`; then
    /// `Θ(m−1) ← last · Θ(m−1) + Θ(from)`.
    Remove {
        m: usize,
        from: usize,
        a: Vec<f64>,
        b: Vec<f64>,
        last: f64,
    },
}

/// The paper's Algorithm 1 for one direction: maps values on a fine basis to values on a coarse
/// basis (a sub-sequence of the fine knots), in place.
#[derive(Debug, Clone, PartialEq)]
pub struct KnotRemoval {
    degree: usize,
    fine_count: usize,
    coarse_count: usize,
    steps: Vec<Step>,
}

impl KnotRemoval {
    /// The removal program from `fine` to `coarse ⊂ fine` (full clamped knot vectors of
    /// `degree`). `field` names the coarse vector in errors.
    pub fn new(coarse: &[f64], fine: &[f64], degree: usize, field: &str) -> Result<Self> {
        let d = degree;
        if coarse.len() < 2 * (d + 1)
            || fine.len() < coarse.len()
            || !is_subsequence(coarse, fine)
            || coarse[..=d] != fine[..=d]
            || coarse[coarse.len() - d - 1..] != fine[fine.len() - d - 1..]
        {
            return Err(Error::arg(
                field,
                "the coarse knots must be a sub-sequence of the fine knots with the same end knots"
                    .to_string(),
            ));
        }
        let n = fine.len() - d - 1;
        let coarse_interior = &coarse[d + 1..coarse.len() - d - 1];
        let mut u = fine.to_vec();
        let mut next = 0; // next coarse interior knot to match
        let mut m = d + 1; // boundary knots are preserved
        let mut steps = Vec::new();
        for l in d + 1..n {
            if next < coarse_interior.len() && coarse_interior[next] == u[l] {
                next += 1;
                steps.push(Step::Keep { from: l, to: m });
                u[m] = u[l];
                m += 1;
            } else {
                let x = u[l];
                let mut a = Vec::with_capacity(d);
                let mut b = Vec::with_capacity(d);
                for r in 0..d {
                    // Then m−d−1 ≤ m−d−1+r ≤ m−2.
                    a.push((x - u[m - d - 1 + r]) / (u[l + r] - u[m - d - 1 + r]));
                    b.push((u[l + r + 1] - x) / (u[l + r + 1] - u[m - d + r]));
                }
                let last = (x - u[m - 1]) / (u[l + d] - u[m - 1]);
                steps.push(Step::Remove {
                    m,
                    from: l,
                    a,
                    b,
                    last,
                });
            }
        }
        let coarse_count = coarse.len() - d - 1;
        if next != coarse_interior.len() || m != coarse_count {
            return Err(Error::Internal(format!(
                "knot removal matched {next} of {} coarse knots",
                coarse_interior.len()
            )));
        }
        Ok(KnotRemoval {
            degree,
            fine_count: n,
            coarse_count,
            steps,
        })
    }

    /// Number of fine basis functions (input length, in rows).
    pub fn fine_count(&self) -> usize {
        self.fine_count
    }

    /// Number of coarse basis functions (output length, in rows).
    pub fn coarse_count(&self) -> usize {
        self.coarse_count
    }

    /// Polynomial degree.
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// True when nothing is removed (coarse = fine).
    pub fn is_identity(&self) -> bool {
        self.fine_count == self.coarse_count
    }

    /// Runs Algorithm 1 on `values` (`fine_count` rows of `row_len` numbers); afterwards the first
    /// `coarse_count` rows hold the coarse values, the rest is scratch.
    pub fn apply(&self, values: &mut [f64], row_len: usize) {
        let w = row_len;
        for step in &self.steps {
            match step {
                Step::Keep { from, to } => {
                    if from != to {
                        values.copy_within(from * w..(from + 1) * w, to * w);
                    }
                }
                Step::Remove {
                    m,
                    from,
                    a,
                    b,
                    last,
                } => {
                    let (m, d) = (*m, self.degree);
                    for r in 0..d {
                        let (lo, hi) = values.split_at_mut((m - d + r) * w);
                        let dst = &mut lo[(m - d - 1 + r) * w..];
                        let src = &hi[..w];
                        for (x, &y) in dst.iter_mut().zip(src) {
                            *x = a[r] * *x + b[r] * y;
                        }
                    }
                    let (lo, hi) = values.split_at_mut(from * w);
                    let dst = &mut lo[(m - 1) * w..m * w];
                    for (x, &y) in dst.iter_mut().zip(&hi[..w]) {
                        *x = last * *x + y;
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spline::KnotInsertion;
    use crate::spline::knot_insertion::tests::lcg;

    #[test]
    fn algorithm_1_equals_the_transposed_insertion_matrix() {
        let mut seed = 11;
        for degree in 1..=5 {
            for trial in 0..6 {
                let d = degree;
                let mut interior: Vec<f64> =
                    (0..12).map(|_| 0.02 + 0.96 * lcg(&mut seed)).collect();
                if d >= 2 {
                    interior.push(interior[0]);
                    interior.push(interior[5]);
                }
                if d >= 3 && trial % 2 == 0 {
                    interior.push(interior[5]);
                }
                interior.sort_by(f64::total_cmp);
                let mut fine = vec![0.0; d + 1];
                fine.extend(&interior);
                fine.extend(vec![1.0; d + 1]);
                // Keep a pseudo-random subset (including some copies of multiple knots).
                let mut coarse = vec![0.0; d + 1];
                coarse.extend(interior.iter().filter(|_| lcg(&mut seed) < 0.4));
                coarse.extend(vec![1.0; d + 1]);
                let t = KnotInsertion::new(&coarse, &fine, d, "c").unwrap();
                let r = KnotRemoval::new(&coarse, &fine, d, "c").unwrap();
                assert_eq!(r.coarse_count(), t.coarse_count());
                let row_len = 2;
                let theta: Vec<f64> = (0..t.fine_count() * row_len)
                    .map(|_| lcg(&mut seed) - 0.5)
                    .collect();
                let mut expected = vec![0.0; t.coarse_count() * row_len];
                t.apply_transpose(&theta, row_len, &mut expected);
                let mut got = theta.clone();
                r.apply(&mut got, row_len);
                for (j, e) in expected.iter().enumerate() {
                    assert!(
                        (got[j] - e).abs() < 1e-14,
                        "degree {d} trial {trial} entry {j}: {} vs {e}",
                        got[j]
                    );
                }
            }
        }
    }

    #[test]
    fn removing_nothing_is_the_identity() {
        let k = crate::spline::knot_vector::clamped_uniform(2, 6);
        let r = KnotRemoval::new(&k, &k, 2, "c").unwrap();
        assert!(r.is_identity());
        let mut v: Vec<f64> = (0..r.fine_count()).map(|i| i as f64 * 0.1).collect();
        let before = v.clone();
        r.apply(&mut v, 1);
        assert_eq!(v, before);
        let bad = [0.0, 0.0, 0.0, 0.33, 1.0, 1.0, 1.0];
        assert!(matches!(
            KnotRemoval::new(&bad, &k, 2, "coarse_knots"),
            Err(Error::InvalidArgument { name, .. }) if name == "coarse_knots"
        ));
    }
}
