//! General B-splines: knot vectors, span search, Cox–de Boor evaluation (Piegl & Tiller,
//! *The NURBS Book*, algorithms A2.1–A2.3).

/// Highest degree [`basis_funs`] and [`basis_funs_with_derivatives`] evaluate (their scratch
/// arrays live on the stack).
pub const MAX_KNOT_DEGREE: usize = 15;

/// Uniform knots for `count` functions of `degree`: spacing `h = 1/(count - degree)`,
/// `t_i = (i - degree)·h`, so the valid domain `[t_d, t_n]` is exactly `[0, 1]`.
pub fn uniform_knots(degree: usize, count: usize) -> Vec<f64> {
    let spans = (count - degree) as f64;
    (0..count + degree + 1)
        .map(|i| (i as f64 - degree as f64) / spans)
        .collect()
}

/// Clamped (open) knots: `degree+1` zeros, uniform interior knots, `degree+1` ones.
pub fn clamped_knots(degree: usize, count: usize) -> Vec<f64> {
    let spans = count - degree;
    (0..count + degree + 1)
        .map(|i| {
            if i <= degree {
                0.0
            } else if i >= count {
                1.0
            } else {
                (i - degree) as f64 / spans as f64
            }
        })
        .collect()
}

/// The knot span `s` with `t_s <= t < t_{s+1}` and `degree <= s < count`; `t` at the domain's
/// upper end belongs to the last span.
pub fn find_span(knots: &[f64], degree: usize, count: usize, t: f64) -> usize {
    if t >= knots[count] {
        return count - 1;
    }
    if t <= knots[degree] {
        return degree;
    }
    // Binary search over [degree, count).
    let (mut lo, mut hi) = (degree, count);
    while hi - lo > 1 {
        let mid = (lo + hi) / 2;
        if t < knots[mid] { hi = mid } else { lo = mid }
    }
    lo
}

/// The `degree + 1` non-zero functions `N_{span-degree..=span}` at `t`.
pub fn basis_funs(knots: &[f64], degree: usize, span: usize, t: f64, out: &mut [f64]) {
    let mut left = [0.0; MAX_KNOT_DEGREE + 1];
    let mut right = [0.0; MAX_KNOT_DEGREE + 1];
    out[0] = 1.0;
    for j in 1..=degree {
        left[j] = t - knots[span + 1 - j];
        right[j] = knots[span + j] - t;
        let mut saved = 0.0;
        for r in 0..j {
            let temp = out[r] / (right[r + 1] + left[j - r]);
            out[r] = saved + right[r + 1] * temp;
            saved = left[j - r] * temp;
        }
        out[j] = saved;
    }
}

/// Values and first derivatives of the `degree + 1` non-zero functions at `t`.
pub fn basis_funs_with_derivatives(
    knots: &[f64],
    degree: usize,
    span: usize,
    t: f64,
    values: &mut [f64],
    derivatives: &mut [f64],
) {
    if degree == 0 {
        values[0] = 1.0;
        derivatives[0] = 0.0;
        return;
    }
    // Degree d-1 functions, then N'_{i,d} = d (N_{i,d-1}/(t_{i+d}-t_i) - N_{i+1,d-1}/(t_{i+d+1}-t_{i+1})).
    let mut lower = [0.0; MAX_KNOT_DEGREE + 1];
    basis_funs(knots, degree - 1, span, t, &mut lower);
    basis_funs(knots, degree, span, t, values);
    let first = span - degree;
    for (r, d) in derivatives.iter_mut().enumerate().take(degree + 1) {
        let i = first + r;
        // lower[q] is N_{span-degree+1+q, degree-1}.
        let a = if r >= 1 { lower[r - 1] } else { 0.0 };
        let b = if r < degree { lower[r] } else { 0.0 };
        let da = knots[i + degree] - knots[i];
        let db = knots[i + degree + 1] - knots[i + 1];
        let ta = if da > 0.0 { a / da } else { 0.0 };
        let tb = if db > 0.0 { b / db } else { 0.0 };
        *d = degree as f64 * (ta - tb);
    }
}
