//! The paper's θ tensors (section 4.1, eqs. 9–10): `θ_abc = ∫₀¹ B_a(t) B_b(t) B'_c(t) dt`.
//!
//! They separate the volume of a tensor-product patch into univariate factors (eq. 8). Each is
//! computed *exactly*: on one knot span the integrand is a polynomial of degree `3d − 1`, which
//! a Gauss–Legendre rule of `⌈3d/2⌉` nodes integrates without error. Because a B-spline is
//! non-zero on `d + 1` spans only, `θ_abc ≠ 0` needs `|a − c|, |b − c|, |a − b| ≤ d`: the tensor
//! is stored as a dense band of `(2d+1)²` entries per index `c` (`O(m d²)` numbers).

use super::gauss::GaussLegendre;
use super::{basis_funs_with_derivatives, find_span};

/// θ for one knot vector, in two band layouts laid out for the volume kernels.
///
/// With the *output* index `c` contiguous (fastest) and offsets `a' = a − c + d`,
/// `b' = b − c + d` in `0..=2d`:
/// - [`Theta::derivative_on_output`]: `D[(a'·(2d+1) + b')·m + c] = θ(a, b, c)` — the derivative
///   falls on the output index;
/// - [`Theta::derivative_on_first`]: `E[(a'·(2d+1) + b')·m + c] = θ(c, b, a)` — the derivative
///   falls on `a`.
///
/// Entries whose indices fall outside `0..m` are zero.
#[derive(Debug, Clone, PartialEq)]
pub struct Theta {
    degree: usize,
    count: usize,
    d_form: Vec<f64>,
    e_form: Vec<f64>,
}

impl Theta {
    /// θ for the B-splines of `degree` over `knots` (any valid knot vector; clamped on `[0, 1]`
    /// for surfaces).
    pub fn new(knots: &[f64], degree: usize) -> Self {
        let d = degree;
        let m = knots.len() - d - 1;
        let w = 2 * d + 1;
        let mut d_form = vec![0.0; w * w * m];
        let rule = GaussLegendre::for_degree(3 * d - 1);
        let mut values = vec![0.0; d + 1];
        let mut derivs = vec![0.0; d + 1];
        for s in d..m {
            let (t0, t1) = (knots[s], knots[s + 1]);
            if t1 <= t0 {
                continue;
            }
            let h = t1 - t0;
            for (&x, &wq) in rule.nodes.iter().zip(&rule.weights) {
                let t = t0 + h * x;
                let span = find_span(knots, d, m, t);
                debug_assert_eq!(span, s);
                basis_funs_with_derivatives(knots, d, s, t, &mut values, &mut derivs);
                let wh = wq * h;
                for (r, &dv) in derivs.iter().enumerate().take(d + 1) {
                    let c = s - d + r;
                    let dr = dv * wh;
                    for p in 0..=d {
                        let a_off = p + d - r; // a - c + d with a = s - d + p
                        for q in 0..=d {
                            let b_off = q + d - r;
                            // (B_p B_q) first, so θ_abc = θ_bac bit for bit.
                            d_form[(a_off * w + b_off) * m + c] += values[p] * values[q] * dr;
                        }
                    }
                }
            }
        }
        // E(c; a, b) = θ(c, b, a) = D(a; c, b): re-index the band.
        let mut e_form = vec![0.0; w * w * m];
        for c in 0..m {
            for a_off in 0..w {
                let Some(a) = (c + a_off).checked_sub(d).filter(|&a| a < m) else {
                    continue;
                };
                for b_off in 0..w {
                    let Some(b) = (c + b_off).checked_sub(d).filter(|&b| b < m) else {
                        continue;
                    };
                    // θ(c, b, a): output index a, offsets c - a + d and b - a + d.
                    let (ca, ba) = (c + d - a, b + d - a);
                    if ca < w && ba < w {
                        e_form[(a_off * w + b_off) * m + c] = d_form[(ca * w + ba) * m + a];
                    }
                }
            }
        }
        Theta {
            degree,
            count: m,
            d_form,
            e_form,
        }
    }

    /// Polynomial degree `d`.
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// Number of basis functions `m`.
    pub fn count(&self) -> usize {
        self.count
    }

    /// Band width `2d + 1`.
    pub fn band(&self) -> usize {
        2 * self.degree + 1
    }

    /// `θ_abc = ∫ B_a B_b B'_c` (zero outside the band).
    pub fn get(&self, a: usize, b: usize, c: usize) -> f64 {
        let d = self.degree;
        let w = self.band();
        let (a_off, b_off) = (a + d, b + d);
        if a_off < c || b_off < c || a_off - c >= w || b_off - c >= w || c >= self.count {
            return 0.0;
        }
        self.d_form[((a_off - c) * w + (b_off - c)) * self.count + c]
    }

    /// The `D` layout (derivative on the output index); see the type's docs.
    pub fn derivative_on_output(&self) -> &[f64] {
        &self.d_form
    }

    /// The `E` layout (derivative on the first index); see the type's docs.
    pub fn derivative_on_first(&self) -> &[f64] {
        &self.e_form
    }

    /// Stored numbers (both layouts): `2 (2d+1)² m`.
    pub fn stored_len(&self) -> usize {
        self.d_form.len() + self.e_form.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spline::knot_vector::clamped_uniform;

    /// θ by brute force: a fine composite Gauss rule over every span.
    fn brute(knots: &[f64], d: usize, a: usize, b: usize, c: usize) -> f64 {
        let m = knots.len() - d - 1;
        let rule = GaussLegendre::new(20);
        let mut sum = 0.0;
        let (mut v, mut dv) = (vec![0.0; d + 1], vec![0.0; d + 1]);
        for s in d..m {
            let (t0, t1) = (knots[s], knots[s + 1]);
            if t1 <= t0 {
                continue;
            }
            for (&x, &w) in rule.nodes.iter().zip(&rule.weights) {
                let t = t0 + (t1 - t0) * x;
                basis_funs_with_derivatives(knots, d, s, t, &mut v, &mut dv);
                let f = |i: usize, arr: &[f64]| {
                    if i + d >= s && i <= s {
                        arr[i + d - s]
                    } else {
                        0.0
                    }
                };
                sum += w * (t1 - t0) * f(a, &v) * f(b, &v) * f(c, &dv);
            }
        }
        sum
    }

    #[test]
    fn linear_bezier_by_hand() {
        // B0 = 1 - t, B1 = t: θ_000 = ∫(1-t)²(-1) = -1/3, θ_011 = ∫(1-t)t = 1/6, θ_110 = -1/3.
        let th = Theta::new(&[0., 0., 1., 1.], 1);
        assert!((th.get(0, 0, 0) + 1.0 / 3.0).abs() < 1e-15);
        assert!((th.get(0, 1, 1) - 1.0 / 6.0).abs() < 1e-15);
        assert!((th.get(1, 1, 0) + 1.0 / 3.0).abs() < 1e-15);
        assert!((th.get(1, 1, 1) - 1.0 / 3.0).abs() < 1e-15);
    }

    #[test]
    fn matches_brute_force_and_identities() {
        let knots_list = vec![
            (clamped_uniform(3, 12), 3),
            (clamped_uniform(2, 5), 2),
            (
                vec![0., 0., 0., 0., 0.1, 0.45, 0.45, 0.7, 1., 1., 1., 1.],
                3,
            ),
            (
                vec![0., 0., 0., 0., 0., 0., 0.3, 0.6, 1., 1., 1., 1., 1., 1.],
                5,
            ),
        ];
        for (knots, d) in knots_list {
            let th = Theta::new(&knots, d);
            let m = th.count();
            for c in 0..m {
                // Σ_c B'_c = 0 ⇒ Σ_c θ_abc = 0; the band contains every non-zero entry.
                for a in 0..m {
                    for b in 0..m {
                        let e = th.get(a, b, c);
                        if a.abs_diff(c) > d || b.abs_diff(c) > d {
                            assert_eq!(e, 0.0);
                            continue;
                        }
                        let bf = brute(&knots, d, a, b, c);
                        assert!((e - bf).abs() < 1e-15, "d={d} ({a},{b},{c}) {e} vs {bf}");
                        assert_eq!(e, th.get(b, a, c), "symmetric in a, b");
                    }
                }
            }
            for a in 0..m {
                for b in 0..m {
                    let s: f64 = (0..m).map(|c| th.get(a, b, c)).sum();
                    assert!(s.abs() < 1e-15);
                }
            }
            // The two layouts hold the same numbers.
            let (dd, ee, w) = (
                th.derivative_on_output(),
                th.derivative_on_first(),
                th.band(),
            );
            for c in 0..m {
                for a_off in 0..w {
                    for b_off in 0..w {
                        let (a, b) = (
                            (c + a_off) as isize - d as isize,
                            (c + b_off) as isize - d as isize,
                        );
                        let idx = (a_off * w + b_off) * m + c;
                        if a < 0 || b < 0 || a as usize >= m || b as usize >= m {
                            assert_eq!(dd[idx], 0.0);
                            assert_eq!(ee[idx], 0.0);
                            continue;
                        }
                        assert_eq!(dd[idx], th.get(a as usize, b as usize, c));
                        assert_eq!(ee[idx], th.get(c, b as usize, a as usize));
                    }
                }
            }
        }
    }
}
