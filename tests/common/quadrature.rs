//! A surface's volume measured independently of the editor: Gauss–Legendre quadrature of the
//! divergence theorem over every knot span (exact for polynomial patches up to rounding).
//!
//! Used by tests/surface_pins.rs, and included by the CLI's tests for cli/tests/surface.rs.

use isovol::surface::Surface;

/// Gauss–Legendre nodes and weights on `[-1, 1]` (Newton on the Legendre recurrence).
fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    (1..=n)
        .map(|i| {
            let mut x = (std::f64::consts::PI * (i as f64 - 0.25) / (n as f64 + 0.5)).cos();
            let mut dp = 1.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=n {
                    let k = k as f64;
                    let p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
                    p0 = p1;
                    p1 = p2;
                }
                dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                let dx = p1 / dp;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            (x, 2.0 / ((1.0 - x * x) * dp * dp))
        })
        .collect()
}

/// The enclosed volume `⅓ ∮ S · (S_u × S_v)`, integrated span by span with enough
/// Gauss–Legendre points to be exact for the patches' polynomial degree.
pub fn quadrature_volume(s: &Surface) -> f64 {
    let mut total = 0.0;
    for (q, patch) in s.patches().iter().enumerate() {
        let d = patch.degree();
        let spans = |a: usize| {
            let mut k: Vec<f64> = patch.knots(a).to_vec();
            k.dedup();
            k
        };
        let (ku, kv) = (spans(0), spans(1));
        // Degree of S·(S_u×S_v) in u: d_u + (d_u - 1) + d_u.
        let gu = gauss_legendre((3 * d[0]).div_ceil(2) + 1);
        let gv = gauss_legendre((3 * d[1]).div_ceil(2) + 1);
        for wu in ku.windows(2) {
            let (hu, cu) = ((wu[1] - wu[0]) / 2.0, (wu[1] + wu[0]) / 2.0);
            for wv in kv.windows(2) {
                let (hv, cv) = ((wv[1] - wv[0]) / 2.0, (wv[1] + wv[0]) / 2.0);
                for &(xu, au) in &gu {
                    for &(xv, av) in &gv {
                        let [p, du, dv] = s
                            .eval_derivatives(q, (cu + hu * xu).clamp(0.0, 1.0), cv + hv * xv)
                            .unwrap();
                        total += au * av * hu * hv * p.dot(du.cross(dv));
                    }
                }
            }
        }
    }
    total / 3.0
}
