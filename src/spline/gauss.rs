//! Gauss–Legendre quadrature: `n` nodes integrate polynomials of degree `2n − 1` exactly.
//!
//! The surface code integrates products of B-splines span by span; on one knot span every
//! integrand is a polynomial, so a rule of the right size gives the exact integral (up to
//! rounding), which is what "θ tensors computed exactly" means.

/// Nodes and weights of the `n`-point Gauss–Legendre rule on `[0, 1]`.
#[derive(Debug, Clone, PartialEq)]
pub struct GaussLegendre {
    /// Nodes in `(0, 1)`, increasing.
    pub nodes: Vec<f64>,
    /// Weights, summing to 1.
    pub weights: Vec<f64>,
}

impl GaussLegendre {
    /// The `n`-point rule (`n ≥ 1`), exact for polynomials of degree `2n − 1`.
    ///
    /// The nodes are the roots of the Legendre polynomial `P_n`, found by Newton's method from
    /// Tricomi's initial guesses; the iteration is run to convergence in `f64`, so nodes and
    /// weights are correct to a few ulps for any `n` used here (≤ 64).
    pub fn new(n: usize) -> Self {
        let n = n.max(1);
        let mut nodes = vec![0.0; n];
        let mut weights = vec![0.0; n];
        let nf = n as f64;
        // Roots are symmetric; compute the upper half on [-1, 1] and mirror.
        for i in 0..n.div_ceil(2) {
            let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (nf + 0.5)).cos();
            let mut derivative = 0.0;
            for _ in 0..100 {
                let (p, dp) = legendre(n, x);
                derivative = dp;
                let step = p / dp;
                x -= step;
                if step.abs() <= 1e-17 {
                    break;
                }
            }
            let (_, dp) = legendre(n, x);
            if dp != 0.0 {
                derivative = dp;
            }
            // Weight on [-1, 1] is 2 / ((1 - x²) P'_n(x)²); halved for [0, 1].
            let w = 1.0 / ((1.0 - x * x) * derivative * derivative);
            nodes[i] = 0.5 * (1.0 - x);
            nodes[n - 1 - i] = 0.5 * (1.0 + x);
            weights[i] = w;
            weights[n - 1 - i] = w;
        }
        if n % 2 == 1 {
            // The middle node is exactly 1/2.
            nodes[n / 2] = 0.5;
        }
        GaussLegendre { nodes, weights }
    }

    /// The smallest rule exact for polynomials of degree `degree`.
    pub fn for_degree(degree: usize) -> Self {
        GaussLegendre::new(degree / 2 + 1)
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Never true (a rule has at least one node); for clippy's `len_without_is_empty`.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }
}

/// `P_n(x)` and `P'_n(x)` by the three-term recurrence.
fn legendre(n: usize, x: f64) -> (f64, f64) {
    let (mut p0, mut p1) = (1.0, x);
    for k in 2..=n {
        let kf = k as f64;
        let p2 = ((2.0 * kf - 1.0) * x * p1 - (kf - 1.0) * p0) / kf;
        p0 = p1;
        p1 = p2;
    }
    if n == 0 {
        return (1.0, 0.0);
    }
    let dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
    (p1, dp)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_for_monomials_up_to_degree_2n_minus_1() {
        for n in 1..=24 {
            let rule = GaussLegendre::new(n);
            assert!(
                (rule.weights.iter().sum::<f64>() - 1.0).abs() < 1e-14,
                "n={n}"
            );
            for k in 0..2 * n {
                let q: f64 = rule
                    .nodes
                    .iter()
                    .zip(&rule.weights)
                    .map(|(x, w)| w * x.powi(k as i32))
                    .sum();
                let exact = 1.0 / (k as f64 + 1.0);
                assert!(
                    (q - exact).abs() < 2e-15,
                    "n={n} k={k}: {q} vs {exact} ({:e})",
                    q - exact
                );
            }
            // One degree more is not exact (checks we did not over-count).
            if n <= 4 {
                let k = 2 * n;
                let q: f64 = rule
                    .nodes
                    .iter()
                    .zip(&rule.weights)
                    .map(|(x, w)| w * x.powi(k as i32))
                    .sum();
                assert!((q - 1.0 / (k as f64 + 1.0)).abs() > 1e-6, "n={n}");
            }
        }
    }

    #[test]
    fn nodes_increase_inside_the_interval() {
        for n in 1..=30 {
            let rule = GaussLegendre::new(n);
            assert!(rule.nodes.windows(2).all(|w| w[0] < w[1]), "n={n}");
            assert!(rule.nodes[0] > 0.0 && rule.nodes[n - 1] < 1.0);
            assert_eq!(GaussLegendre::for_degree(2 * n - 1).len(), n);
        }
    }
}
