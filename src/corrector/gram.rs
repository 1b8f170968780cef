//! The small dense solve of a correction pass: the Gram system `G λ = r` of the constraint rows
//! (volume gradient α and drag rows b_k) under the inverse weights, with rank detection.

use crate::DegenerateKind;

/// Rows whose remaining pivot is below this fraction of their own squared norm are taken as
/// linearly dependent on the rows before them: `sin²(angle to their span) < 1e-12`.
const DEPENDENCE_TOLERANCE: f64 = 1e-12;

/// Solves `G λ = rhs` for symmetric positive semi-definite `G` (row-major `k×k`) by Cholesky in
/// the given row order, so that a dependency is reported at the first row that causes it.
/// The first `volume_rows` rows are volume gradients (the total's, or one per object), the rest
/// drags (for naming the failure).
pub(crate) fn solve_gram(
    g: &[f64],
    rhs: &[f64],
    volume_rows: usize,
) -> Result<Vec<f64>, DegenerateKind> {
    let k = rhs.len();
    let mut l = vec![0.0; k * k];
    for i in 0..k {
        let gii = g[i * k + i];
        if gii == f64::INFINITY {
            return Err(DegenerateKind::NonFinite {
                what: "gram system",
            });
        }
        if gii.is_nan() || gii <= 0.0 {
            return Err(if i < volume_rows {
                DegenerateKind::ZeroVolumeGradient
            } else {
                DegenerateKind::UnreachableConstraint {
                    constraint: i - volume_rows,
                }
            });
        }
        for j in 0..=i {
            let mut s = g[i * k + j];
            for p in 0..j {
                s -= l[i * k + p] * l[j * k + p];
            }
            if i == j {
                if s <= DEPENDENCE_TOLERANCE * gii {
                    // 0: a volume row; k: drag k - 1.
                    return Err(DegenerateKind::DependentConstraints {
                        row: if i < volume_rows {
                            0
                        } else {
                            i - volume_rows + 1
                        },
                    });
                }
                l[i * k + i] = s.sqrt();
            } else {
                l[i * k + j] = s / l[j * k + j];
            }
        }
    }
    // Forward then back substitution.
    let mut y = vec![0.0; k];
    for i in 0..k {
        let mut s = rhs[i];
        for p in 0..i {
            s -= l[i * k + p] * y[p];
        }
        y[i] = s / l[i * k + i];
    }
    let mut x = vec![0.0; k];
    for i in (0..k).rev() {
        let mut s = y[i];
        for p in i + 1..k {
            s -= l[p * k + i] * x[p];
        }
        x[i] = s / l[i * k + i];
    }
    Ok(x)
}
