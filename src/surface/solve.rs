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
