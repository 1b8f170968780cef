//! The closed-form minimal-norm solutions of one axis pass (paper eqs. 15, 16, 21, 22) and the
//! singular cases (eq. 14 and the three causes of `α = 0`).
//!
//! The two-scale (eqs. 15, 16) and multiresolution (eqs. 21, 22) forms are the same formulas in
//! different bases, so one implementation serves both: `θ` is the coarse volume-gradient vector
//! over the free set `F` (`Θ̃_YZ` or `Θ^e_YZ`), `φ` the coarse basis functions at the displaced
//! point over `F`.

use crate::DegenerateKind;

/// What one pass constrains.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Constraint {
    /// A surface point moves by `t` (eqs. 16, 22).
    Point,
    /// A control point outside `F` moves by `t`; `theta_fixed` is its gradient entry (eqs. 15,
    /// 21).
    ControlPoint { theta_fixed: f64 },
}

/// Thresholds for "vanishes": the paper's conditions are exact, rounding is not.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Tolerances {
    /// `‖θ_F‖` at or below this is zero (cause 2 / eq. 14): `1e-12 · L²` with `L` the size
    /// of the surface (θ has units of area).
    pub theta: f64,
    /// `‖φ_F‖` at or below this is zero (cause 1): the point's basis functions sum to 1.
    pub phi: f64,
    /// `α / (Σφ² Σθ²) = sin²∠(φ, θ)` at or below this is colinear (cause 3).
    pub sin2: f64,
}

/// Sums and multipliers of one solve, for reports.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub(crate) struct Sums {
    pub theta2: f64,
    pub phi2: f64,
    pub phi_theta: f64,
    pub alpha: f64,
    pub lambda: f64,
    pub mu: f64,
}

/// Writes the coarse displacement along this axis of every free point into `delta` (aligned
/// with `theta` and `phi`), for a displacement `t` of the point or control point.
/// `preserve = false` drops the volume constraint (minimal-norm positional edit).
pub(crate) fn solve(
    theta: &[f64],
    phi: &[f64],
    constraint: Constraint,
    t: f64,
    preserve: bool,
    tol: Tolerances,
    delta: &mut [f64],
) -> Result<Sums, DegenerateKind> {
    let mut s = Sums::default();
    if preserve {
        s.theta2 = theta.iter().map(|x| x * x).sum();
    }
    match constraint {
        Constraint::ControlPoint { theta_fixed } => {
            if !preserve {
                delta.iter_mut().for_each(|d| *d = 0.0);
                return Ok(s);
            }
            if s.theta2.sqrt() <= tol.theta {
                return Err(DegenerateKind::NoVolumeSupport);
            }
            // Eq. (15)/(21): δ_i = −t Θ(ī) Θ(i) / Σ Θ².
            let lambda = 2.0 * t * theta_fixed / s.theta2;
            s.lambda = lambda;
            for (d, &th) in delta.iter_mut().zip(theta) {
                *d = -0.5 * lambda * th;
            }
            Ok(s)
        }
        Constraint::Point => {
            s.phi2 = phi.iter().map(|x| x * x).sum();
            if s.phi2.sqrt() <= tol.phi {
                return Err(DegenerateKind::NoPointSupport);
            }
            if !preserve {
                for (d, &p) in delta.iter_mut().zip(phi) {
                    *d = t * p / s.phi2;
                }
                s.mu = -2.0 * t / s.phi2;
                return Ok(s);
            }
            if s.theta2.sqrt() <= tol.theta {
                return Err(DegenerateKind::NoVolumeSupport);
            }
            s.phi_theta = phi.iter().zip(theta).map(|(a, b)| a * b).sum();
            s.alpha = s.phi2 * s.theta2 - s.phi_theta * s.phi_theta;
            if s.alpha <= tol.sin2 * s.phi2 * s.theta2 {
                return Err(DegenerateKind::ColinearConstraints);
            }
            // Eq. (16)/(22).
            s.lambda = 2.0 * t * s.phi_theta / s.alpha;
            s.mu = -2.0 * t * s.theta2 / s.alpha;
            let (a, b) = (t * s.theta2 / s.alpha, t * s.phi_theta / s.alpha);
            for ((d, &p), &th) in delta.iter_mut().zip(phi).zip(theta) {
                *d = a * p - b * th;
            }
            Ok(s)
        }
    }
}

/// The coarse basis values of one pin over the free set: `(k, φ̃_pin(free[k]))` sorted by `k`,
/// and the value of the displaced control point's basis function (0 for a surface point).
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct PinRow {
    pub entries: Vec<(u32, f64)>,
    pub fixed: f64,
}

/// A pin's Gram pivot `sin²(angle to the span of the rows before it)` at or below this is a
/// dependent row. Looser than rounding so that a nearly dependent system, whose solution would
/// be dominated by rounding (large multipliers), is refused rather than returned.
const PIN_SIN2: f64 = 1e-10;

/// One constraint row of the pinned system, normalised to unit length over `F`.
enum Row<'a> {
    Dense(&'a [f64], f64),
    Sparse(&'a [(u32, f64)], f64),
}

impl Row<'_> {
    fn dot(&self, other: &Row) -> f64 {
        match (self, other) {
            (Row::Dense(a, sa), Row::Dense(b, sb)) => {
                a.iter().zip(*b).map(|(x, y)| x * y).sum::<f64>() * sa * sb
            }
            (Row::Dense(a, sa), Row::Sparse(b, sb)) | (Row::Sparse(b, sb), Row::Dense(a, sa)) => {
                b.iter().map(|&(k, w)| a[k as usize] * w).sum::<f64>() * sa * sb
            }
            (Row::Sparse(a, sa), Row::Sparse(b, sb)) => {
                let (mut i, mut j, mut s) = (0, 0, 0.0);
                while i < a.len() && j < b.len() {
                    match a[i].0.cmp(&b[j].0) {
                        std::cmp::Ordering::Less => i += 1,
                        std::cmp::Ordering::Greater => j += 1,
                        std::cmp::Ordering::Equal => {
                            s += a[i].1 * b[j].1;
                            i += 1;
                            j += 1;
                        }
                    }
                }
                s * sa * sb
            }
        }
    }

    /// `delta += c · row`.
    fn add_to(&self, c: f64, delta: &mut [f64]) {
        match self {
            Row::Dense(a, s) => {
                for (d, &x) in delta.iter_mut().zip(*a) {
                    *d += c * s * x;
                }
            }
            Row::Sparse(a, s) => {
                for &(k, w) in *a {
                    delta[k as usize] += c * s * w;
                }
            }
        }
    }
}

/// What a row of the pinned system stands for, to name a failure.
#[derive(Clone, Copy, PartialEq)]
enum RowKind {
    Volume,
    Point,
    Pin(usize),
}

/// The minimal-norm pass with pins: minimise `Σ δ²` over `F` subject to the volume row
/// (with `preserve`), the position row (surface-point targets) and one row per pin (`pin · δ =
/// −pin.fixed · t`), by the Gram system `(A Aᵀ) λ = b` of the unit-normalised rows, `δ = Aᵀ λ`.
/// Cholesky in the order volume, point, pins names the first dependent row; one step of
/// iterative refinement brings the residuals to rounding. A pin with no free basis function
/// is dropped when the displaced control point does not move it (it stays where it is).
#[allow(clippy::too_many_arguments)]
pub(crate) fn solve_pinned(
    theta: &[f64],
    phi: &[f64],
    constraint: Constraint,
    t: f64,
    preserve: bool,
    tol: Tolerances,
    pins: &[PinRow],
    delta: &mut [f64],
) -> Result<Sums, DegenerateKind> {
    let mut s = Sums::default();
    let mut rows: Vec<(Row, f64, RowKind)> = Vec::with_capacity(pins.len() + 2);
    if preserve {
        s.theta2 = theta.iter().map(|x| x * x).sum();
        let norm = s.theta2.sqrt();
        if norm <= tol.theta {
            return Err(DegenerateKind::NoVolumeSupport);
        }
        let b = match constraint {
            Constraint::ControlPoint { theta_fixed } => -theta_fixed * t,
            Constraint::Point => 0.0,
        };
        rows.push((Row::Dense(theta, 1.0 / norm), b / norm, RowKind::Volume));
    }
    if constraint == Constraint::Point {
        s.phi2 = phi.iter().map(|x| x * x).sum();
        let norm = s.phi2.sqrt();
        if norm <= tol.phi {
            return Err(DegenerateKind::NoPointSupport);
        }
        if preserve {
            s.phi_theta = phi.iter().zip(theta).map(|(a, b)| a * b).sum();
            s.alpha = s.phi2 * s.theta2 - s.phi_theta * s.phi_theta;
        }
        rows.push((Row::Dense(phi, 1.0 / norm), t / norm, RowKind::Point));
    }
    for (k, pin) in pins.iter().enumerate() {
        let norm = pin.entries.iter().map(|e| e.1 * e.1).sum::<f64>().sqrt();
        let b = -pin.fixed * t;
        if norm <= tol.phi {
            if pin.fixed.abs() <= tol.phi {
                continue;
            }
            return Err(DegenerateKind::UnheldPin { pin: k });
        }
        rows.push((
            Row::Sparse(&pin.entries, 1.0 / norm),
            b / norm,
            RowKind::Pin(k),
        ));
    }
    delta.iter_mut().for_each(|d| *d = 0.0);
    let n = rows.len();
    if n == 0 {
        return Ok(s);
    }
    let mut g = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..=i {
            let x = if i == j {
                1.0
            } else {
                rows[i].0.dot(&rows[j].0)
            };
            if !x.is_finite() {
                return Err(DegenerateKind::NonFinite {
                    what: "gram system",
                });
            }
            g[i * n + j] = x;
            g[j * n + i] = x;
        }
    }
    // Cholesky G = L Lᵀ; the unit diagonal makes each pivot the row's sin² to the span of
    // the rows before it.
    let mut l = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..=i {
            let mut x = g[i * n + j];
            for p in 0..j {
                x -= l[i * n + p] * l[j * n + p];
            }
            if i == j {
                let limit = match rows[i].2 {
                    RowKind::Pin(_) => PIN_SIN2,
                    _ => tol.sin2,
                };
                if x <= limit {
                    return Err(dependence(&rows, &g, i));
                }
                l[i * n + i] = x.sqrt();
            } else {
                l[i * n + j] = x / l[j * n + j];
            }
        }
    }
    let solve_l = |rhs: &[f64]| {
        let mut y = rhs.to_vec();
        for i in 0..n {
            for p in 0..i {
                y[i] -= l[i * n + p] * y[p];
            }
            y[i] /= l[i * n + i];
        }
        for i in (0..n).rev() {
            for p in i + 1..n {
                y[i] -= l[p * n + i] * y[p];
            }
            y[i] /= l[i * n + i];
        }
        y
    };
    let b: Vec<f64> = rows.iter().map(|r| r.1).collect();
    let mut lambda = solve_l(&b);
    // One step of iterative refinement on the residual of A Aᵀ λ = b.
    let r: Vec<f64> = (0..n)
        .map(|i| b[i] - (0..n).map(|j| g[i * n + j] * lambda[j]).sum::<f64>())
        .collect();
    for (x, c) in lambda.iter_mut().zip(solve_l(&r)) {
        *x += c;
    }
    for ((row, _, _), &c) in rows.iter().zip(&lambda) {
        row.add_to(c, delta);
    }
    if !delta.iter().all(|d| d.is_finite()) {
        return Err(DegenerateKind::NonFinite { what: "offsets" });
    }
    // Multipliers in the closed forms' convention, 2δ + λθ + μφ + … = 0.
    for ((row, _, kind), &c) in rows.iter().zip(&lambda) {
        let scale = match row {
            Row::Dense(_, sc) | Row::Sparse(_, sc) => *sc,
        };
        match kind {
            RowKind::Volume => s.lambda = -2.0 * c * scale,
            RowKind::Point => s.mu = -2.0 * c * scale,
            RowKind::Pin(_) => {}
        }
    }
    Ok(s)
}

/// Names the dependency found at Cholesky row `i`.
fn dependence(rows: &[(Row, f64, RowKind)], g: &[f64], i: usize) -> DegenerateKind {
    let n = rows.len();
    let RowKind::Pin(pin) = rows[i].2 else {
        // Only the point row can depend on the (single) volume row before it.
        return DegenerateKind::ColinearConstraints;
    };
    // A single earlier row it (nearly) repeats: cos² ≥ 1 − PIN_SIN2.
    for j in 0..i {
        let c = g[i * n + j];
        if 1.0 - c * c <= PIN_SIN2 {
            let on = match rows[j].2 {
                RowKind::Point => "the displaced point".to_string(),
                RowKind::Pin(k) => format!("pin {k}"),
                RowKind::Volume => "the volume constraint".to_string(),
            };
            return DegenerateKind::DependentPin { pin, on };
        }
    }
    DegenerateKind::DependentPin {
        pin,
        on: "the volume constraint, the displaced point and the pins before it".to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TOL: Tolerances = Tolerances {
        theta: 1e-14,
        phi: 1e-10,
        sin2: 1e-12,
    };

    #[test]
    fn point_solution_meets_both_constraints_with_minimal_norm() {
        let theta = [0.3, -0.1, 0.7, 0.2];
        let phi = [0.1, 0.6, 0.3, 0.0];
        let mut d = [0.0; 4];
        let s = solve(&theta, &phi, Constraint::Point, 0.5, true, TOL, &mut d).unwrap();
        let vol: f64 = d.iter().zip(&theta).map(|(a, b)| a * b).sum();
        let pos: f64 = d.iter().zip(&phi).map(|(a, b)| a * b).sum();
        assert!(vol.abs() < 1e-16 && (pos - 0.5).abs() < 1e-15);
        // KKT: 2δ + λθ + μφ = 0.
        for i in 0..4 {
            assert!((2.0 * d[i] + s.lambda * theta[i] + s.mu * phi[i]).abs() < 1e-15);
        }
    }

    #[test]
    fn control_point_solution_cancels_the_volume_change() {
        let theta = [0.3, -0.1, 0.7];
        let mut d = [0.0; 3];
        solve(
            &theta,
            &[],
            Constraint::ControlPoint { theta_fixed: 0.4 },
            2.0,
            true,
            TOL,
            &mut d,
        )
        .unwrap();
        let vol: f64 = 0.4 * 2.0 + d.iter().zip(&theta).map(|(a, b)| a * b).sum::<f64>();
        assert!(vol.abs() < 1e-15);
    }

    #[test]
    fn the_three_causes_of_alpha_zero() {
        let mut d = [0.0; 3];
        let run = |theta: &[f64], phi: &[f64], d: &mut [f64]| {
            solve(theta, phi, Constraint::Point, 1.0, true, TOL, d).unwrap_err()
        };
        assert_eq!(
            run(&[1.0, 2.0, 0.0], &[0.0; 3], &mut d),
            DegenerateKind::NoPointSupport
        );
        assert_eq!(
            run(&[0.0; 3], &[0.2, 0.3, 0.5], &mut d),
            DegenerateKind::NoVolumeSupport
        );
        assert_eq!(
            run(&[0.4, 0.6, 1.0], &[0.2, 0.3, 0.5], &mut d),
            DegenerateKind::ColinearConstraints
        );
        assert_eq!(
            solve(
                &[0.0; 3],
                &[],
                Constraint::ControlPoint { theta_fixed: 1.0 },
                1.0,
                true,
                TOL,
                &mut d
            )
            .unwrap_err(),
            DegenerateKind::NoVolumeSupport
        );
        // Without the volume constraint only cause 1 remains.
        solve(
            &[0.0; 3],
            &[0.2, 0.3, 0.5],
            Constraint::Point,
            1.0,
            false,
            TOL,
            &mut d,
        )
        .unwrap();
    }
}
