//! Clamped knot vectors on `[0, 1]`: validation, sub-sequences, uniform spans.
//!
//! The surface code (and the two-scale / multiresolution editing built on it) works with
//! *clamped* (open, endpoint-interpolating) knot vectors: `degree + 1` copies of `0.0`, interior
//! knots in `(0, 1)` of multiplicity at most `degree`, and `degree + 1` copies of `1.0`. Boundary
//! curves of a patch then depend on its boundary control points only, which is what makes C0
//! joins between patches a matter of sharing those points.

use crate::{Error, Result};

/// Checks that `knots` is a clamped knot vector of `degree` on `[0, 1]` and returns the number of
/// basis functions (`knots.len() - degree - 1`). `field` names the vector in errors.
///
/// Requirements: finite, non-decreasing, `degree + 1` leading `0.0` and trailing `1.0`, interior
/// knots strictly inside `(0, 1)` with multiplicity at most `degree` (so every basis function is
/// continuous), and at least one span.
pub fn check_clamped(knots: &[f64], degree: usize, field: &str) -> Result<usize> {
    let bad = |message: String| Err(Error::arg(field, message));
    if degree == 0 {
        return bad("degree 0 is not supported (need at least 1)".into());
    }
    if knots.len() < 2 * (degree + 1) {
        return bad(format!(
            "{} knots are too few for degree {degree} (a clamped vector needs at least {})",
            knots.len(),
            2 * (degree + 1)
        ));
    }
    if let Some(i) = knots.iter().position(|k| !k.is_finite()) {
        return bad(format!("knot {i} is not finite ({})", knots[i]));
    }
    if let Some(i) = knots.windows(2).position(|w| w[1] < w[0]) {
        return bad(format!(
            "knots must be non-decreasing, but knot {} = {} > knot {} = {}",
            i,
            knots[i],
            i + 1,
            knots[i + 1]
        ));
    }
    let n = knots.len();
    if knots[..=degree].iter().any(|&k| k != 0.0) {
        return bad(format!(
            "the first {} knots must be 0 (clamped start), got {:?}",
            degree + 1,
            &knots[..=degree]
        ));
    }
    if knots[n - degree - 1..].iter().any(|&k| k != 1.0) {
        return bad(format!(
            "the last {} knots must be 1 (clamped end), got {:?}",
            degree + 1,
            &knots[n - degree - 1..]
        ));
    }
    let interior = &knots[degree + 1..n - degree - 1];
    if let Some(i) = interior.iter().position(|&k| k <= 0.0 || k >= 1.0) {
        return bad(format!(
            "interior knot {} = {} must lie strictly inside (0, 1) (an end knot may appear \
             only degree + 1 = {} times)",
            i + degree + 1,
            interior[i],
            degree + 1
        ));
    }
    let mut run = 1;
    for i in 1..interior.len() {
        run = if interior[i] == interior[i - 1] {
            run + 1
        } else {
            1
        };
        if run > degree {
            return bad(format!(
                "interior knot {} appears {run} times; at most degree = {degree} keeps the \
                 patch continuous",
                interior[i]
            ));
        }
    }
    Ok(n - degree - 1)
}

/// The interior knots (everything but the `degree + 1` end knots on each side).
pub fn interior_knots(knots: &[f64], degree: usize) -> &[f64] {
    &knots[degree + 1..knots.len() - degree - 1]
}

/// Number of non-empty knot spans.
pub fn span_count(knots: &[f64]) -> usize {
    knots.windows(2).filter(|w| w[1] > w[0]).count()
}

/// True when `coarse` is a sub-sequence of `fine` (as multisets of sorted values) with the same
/// end knots: the coarse spline space is then contained in the fine one.
pub fn is_subsequence(coarse: &[f64], fine: &[f64]) -> bool {
    let mut f = fine.iter().peekable();
    'outer: for &c in coarse {
        for &x in f.by_ref() {
            if x == c {
                continue 'outer;
            }
            if x > c {
                return false;
            }
        }
        return false;
    }
    true
}

/// If `knots` is the clamped uniform vector of `degree` with `s` spans (interior knots `k/s`,
/// to 1e-12), returns `s`.
pub fn uniform_spans(knots: &[f64], degree: usize) -> Option<usize> {
    let interior = interior_knots(knots, degree);
    let s = interior.len() + 1;
    interior
        .iter()
        .enumerate()
        .all(|(k, &t)| (t - (k + 1) as f64 / s as f64).abs() <= 1e-12)
        .then_some(s)
}

/// The clamped uniform knot vector of `degree` with `spans` spans (`spans + 2·degree + 1`
/// knots); interior knots are `k / spans`, computed the same way everywhere so equal levels give
/// bit-equal vectors.
pub fn clamped_uniform(degree: usize, spans: usize) -> Vec<f64> {
    super::clamped_knots(degree, spans + degree)
}

/// `knots` mirrored to `1 − t`, reversed: the knot vector of the same spline run backwards.
pub fn mirrored(knots: &[f64]) -> Vec<f64> {
    knots.iter().rev().map(|&t| 1.0 - t).collect()
}

/// True when two knot vectors agree to `tol` knot by knot.
pub fn knots_close(a: &[f64], b: &[f64], tol: f64) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tol)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn message(r: Result<usize>) -> String {
        match r {
            Err(Error::InvalidArgument { name, message }) => {
                assert_eq!(name, "k");
                message
            }
            other => panic!("expected an argument error, got {other:?}"),
        }
    }

    #[test]
    fn clamped_vectors_are_checked_with_the_reason() {
        assert_eq!(check_clamped(&[0., 0., 1., 1.], 1, "k").unwrap(), 2);
        assert_eq!(
            check_clamped(&[0., 0., 0., 0.3, 0.3, 1., 1., 1.], 2, "k").unwrap(),
            5
        );
        assert!(message(check_clamped(&[0., 0., 1., 1.], 0, "k")).contains("degree 0"));
        assert!(message(check_clamped(&[0., 0., 1.], 1, "k")).contains("too few"));
        assert!(
            message(check_clamped(&[0., 0., 0.5, 0.4, 1., 1.], 1, "k")).contains("non-decreasing")
        );
        assert!(message(check_clamped(&[0., 0.1, 1., 1.], 1, "k")).contains("must be 0"));
        assert!(message(check_clamped(&[0., 0., 0.9, 1.], 1, "k")).contains("must be 1"));
        assert!(message(check_clamped(&[0., 0., 0., 1., 1.], 1, "k")).contains("strictly inside"));
        assert!(message(check_clamped(&[0., 0., 0.5, 0.5, 1., 1.], 1, "k")).contains("2 times"));
        assert!(message(check_clamped(&[0., 0., f64::NAN, 1., 1.], 1, "k")).contains("finite"));
    }

    #[test]
    fn subsequences_uniform_spans_and_mirrors() {
        let fine = [0., 0., 0., 0.25, 0.5, 0.5, 0.75, 1., 1., 1.];
        assert!(is_subsequence(&[0., 0., 0., 0.5, 1., 1., 1.], &fine));
        assert!(is_subsequence(&[0., 0., 0., 0.5, 0.5, 1., 1., 1.], &fine));
        assert!(!is_subsequence(
            &[0., 0., 0., 0.5, 0.5, 0.5, 1., 1., 1.],
            &fine
        ));
        assert!(!is_subsequence(&[0., 0., 0., 0.6, 1., 1., 1.], &fine));
        assert_eq!(span_count(&fine), 4);
        assert_eq!(uniform_spans(&clamped_uniform(3, 12), 3), Some(12));
        assert_eq!(uniform_spans(&fine, 2), None);
        let m = mirrored(&[0., 0., 0.25, 1., 1.]);
        assert_eq!(m, vec![0., 0., 0.75, 1., 1.]);
        assert!(knots_close(
            &mirrored(&clamped_uniform(2, 7)),
            &clamped_uniform(2, 7),
            1e-15
        ));
    }
}
