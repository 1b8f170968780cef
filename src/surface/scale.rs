//! The *scale* of an edit (paper section 2, step ii): which coarse basis the deformation is
//! written in. Details finer than the scale are preserved.

use super::Surface;
use crate::spline::knot_vector::{check_clamped, interior_knots, is_subsequence, uniform_spans};
use crate::{Error, Result};

/// The basis the deformation `Δ` lives in.
#[derive(Debug, Clone, PartialEq, Default)]
#[non_exhaustive]
pub enum Scale {
    /// The fine B-splines themselves: `Δ` moves control points directly (no coarsening).
    #[default]
    Fine,
    /// Uniform multiresolution level `e` (section 3.3): the B-splines of level `e` of every
    /// patch's endpoint-interpolating wavelet hierarchy. Needs uniform knots whose span counts
    /// are `p·2^n`; level `n` ([`Scale::levels`]) is the fine level.
    Level(usize),
    /// Two-scale (section 3.2): keep every `k`-th distinct interior knot of every patch and
    /// direction (with all its copies) and remove the others. `1` keeps all (the fine scale).
    EveryNthKnot(usize),
    /// Two-scale with explicit coarse knot vectors `[U, V]` per patch: full clamped vectors that
    /// are sub-sequences of the patch's knots.
    Knots(Vec<[Vec<f64>; 2]>),
}

impl Scale {
    /// Two-scale with the coarse knots of every patch and direction: the fine knots with only
    /// the listed interior knot values kept (matched within 1e-12; all copies of a kept value
    /// stay).
    pub fn keeping(surface: &Surface, values: &[f64]) -> Result<Scale> {
        if let Some(v) = values.iter().find(|v| !v.is_finite()) {
            return Err(Error::arg(
                "scale.coarseKnots",
                format!("{v} is not a finite knot value"),
            ));
        }
        let knots = surface
            .patches()
            .iter()
            .map(|p| {
                [0, 1].map(|a| {
                    let d = p.degree()[a];
                    let k = p.knots(a);
                    let mut out: Vec<f64> = k[..=d].to_vec();
                    out.extend(
                        k[d + 1..k.len() - d - 1]
                            .iter()
                            .filter(|t| values.iter().any(|v| (*t - v).abs() <= 1e-12)),
                    );
                    out.extend_from_slice(&k[k.len() - d - 1..]);
                    out
                })
            })
            .collect();
        Ok(Scale::Knots(knots))
    }

    /// Number of multiresolution levels `n` of `surface`: every patch direction must have
    /// uniform knots with `p·2^{n'}` spans, `n' ≥ n`; `n` is the smallest `n'`.
    pub fn levels(surface: &Surface) -> Result<usize> {
        let mut n = usize::MAX;
        for (q, p) in surface.patches().iter().enumerate() {
            for a in 0..2 {
                let spans = uniform_spans(p.knots(a), p.degree()[a]).ok_or_else(|| {
                    Error::arg(
                        format!("patches[{q}].knots[{a}]"),
                        "knots are not uniform: multiresolution levels need uniform knots \
                         (two-scale editing with coarse knots works on any knots)"
                            .to_string(),
                    )
                })?;
                n = n.min(spans.trailing_zeros() as usize);
            }
        }
        Ok(n)
    }

    /// The coarse knot vectors `[Ũ, Ṽ]` of every patch.
    pub fn coarse_knots(&self, surface: &Surface) -> Result<Vec<[Vec<f64>; 2]>> {
        let patches = surface.patches();
        let keep = |knots: &[f64], degree: usize, rule: &dyn Fn(usize) -> bool| -> Vec<f64> {
            // `rule(rank)` on the 1-based rank of the distinct interior value.
            let interior = interior_knots(knots, degree);
            let mut out = vec![0.0; degree + 1];
            let mut rank = 0;
            for (i, &t) in interior.iter().enumerate() {
                if i == 0 || t != interior[i - 1] {
                    rank += 1;
                }
                if rule(rank) {
                    out.push(t);
                }
            }
            out.extend(std::iter::repeat_n(1.0, degree + 1));
            out
        };
        match self {
            Scale::Fine => Ok(patches
                .iter()
                .map(|p| [p.knots(0).to_vec(), p.knots(1).to_vec()])
                .collect()),
            Scale::Level(e) => {
                let n = Scale::levels(surface)?;
                if *e > n {
                    return Err(Error::arg(
                        "level",
                        format!("level {e} does not exist: this surface has levels 0..={n}"),
                    ));
                }
                let step = 1usize << (n - e);
                Ok(patches
                    .iter()
                    .map(|p| {
                        let d = p.degree();
                        [0, 1].map(|a| keep(p.knots(a), d[a], &|rank| rank % step == 0))
                    })
                    .collect())
            }
            Scale::EveryNthKnot(k) => {
                if *k == 0 {
                    return Err(Error::arg(
                        "coarse_knots",
                        "every:0 keeps no knot rank; use every:K with K ≥ 1".to_string(),
                    ));
                }
                Ok(patches
                    .iter()
                    .map(|p| {
                        let d = p.degree();
                        [0, 1].map(|a| keep(p.knots(a), d[a], &|rank| rank % k == 0))
                    })
                    .collect())
            }
            Scale::Knots(list) => {
                if list.len() != patches.len() {
                    return Err(Error::arg(
                        "coarse_knots",
                        format!(
                            "{} coarse knot pairs for {} patches",
                            list.len(),
                            patches.len()
                        ),
                    ));
                }
                for (q, (p, pair)) in patches.iter().zip(list).enumerate() {
                    for (a, coarse) in pair.iter().enumerate() {
                        let field = format!("coarse_knots[{q}][{a}]");
                        check_clamped(coarse, p.degree()[a], &field)?;
                        if !is_subsequence(coarse, p.knots(a)) {
                            return Err(Error::arg(
                                field,
                                "is not a sub-sequence of the patch's knots (a coarse knot \
                                 vector may only remove knots)"
                                    .to_string(),
                            ));
                        }
                    }
                }
                Ok(list.clone())
            }
        }
    }
}
