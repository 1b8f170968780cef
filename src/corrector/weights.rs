//! Per-node weights of the weighted least-squares cost `Σ ω_n ‖δ_n‖²` (paper, remark 2).
//!
//! Stored as inverse weights `1/ω`: the closed form only ever needs `ω⁻¹`, and a fixed node is
//! simply `ω⁻¹ = 0` (ω = ∞) with no special case.

use glam::DVec3;

use crate::ffd::Lattice;
use crate::{Error, Result};

/// Inverse weights `1/ω_n`, one per lattice node; `0` fixes a node.
#[derive(Debug, Clone, PartialEq)]
pub struct NodeWeights {
    inverse: Vec<f64>,
}

impl NodeWeights {
    /// All weights 1 (the paper's unweighted problem).
    pub fn uniform(nodes: usize) -> Self {
        NodeWeights {
            inverse: vec![1.0; nodes],
        }
    }

    /// From weights `ω_n > 0`; `f64::INFINITY` fixes a node. Zero, negative or NaN weights are
    /// refused, naming the node.
    pub fn from_weights(weights: &[f64]) -> Result<Self> {
        let mut inverse = Vec::with_capacity(weights.len());
        for (n, &w) in weights.iter().enumerate() {
            if w.is_nan() || w <= 0.0 {
                return Err(Error::arg(
                    format!("weights[{n}]"),
                    format!("weight must be positive (or infinite to fix the node), got {w}"),
                ));
            }
            inverse.push(1.0 / w);
        }
        Ok(NodeWeights { inverse })
    }

    /// Exponential falloff from `center`: `ω_n = exp(‖P_n − center‖ / radius)` over the lattice's
    /// current points, so the correction concentrates within about `radius` of `center` and far
    /// nodes stay (measurably) still — the localisation of the paper's figure 7.
    pub fn falloff(lattice: &Lattice, center: DVec3, radius: f64) -> Result<Self> {
        if !(radius.is_finite() && radius > 0.0) {
            return Err(Error::arg(
                "radius",
                format!("must be positive and finite, got {radius}"),
            ));
        }
        if !center.is_finite() {
            return Err(Error::arg("center", "must be finite"));
        }
        let inverse = lattice
            .points()
            .iter()
            .map(|p| (-(p.distance(center)) / radius).exp())
            .collect();
        Ok(NodeWeights { inverse })
    }

    /// Fixes the nodes whose `mask` entry is true.
    pub fn with_fixed(mut self, mask: &[bool]) -> Result<Self> {
        if mask.len() != self.inverse.len() {
            return Err(Error::arg(
                "fixed",
                format!(
                    "mask has {} entries, the lattice has {} nodes",
                    mask.len(),
                    self.inverse.len()
                ),
            ));
        }
        for (w, &fixed) in self.inverse.iter_mut().zip(mask) {
            if fixed {
                *w = 0.0;
            }
        }
        Ok(self)
    }

    /// Fixes the listed nodes.
    pub fn fix(&mut self, nodes: &[usize]) -> Result<()> {
        for &n in nodes {
            let len = self.inverse.len();
            let w = self.inverse.get_mut(n).ok_or_else(|| {
                Error::arg(
                    "fixed",
                    format!("node {n} is out of range (lattice has {len} nodes)"),
                )
            })?;
            *w = 0.0;
        }
        Ok(())
    }

    /// The inverse weights.
    pub fn inverse(&self) -> &[f64] {
        &self.inverse
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.inverse.len()
    }

    /// True when there are no nodes.
    pub fn is_empty(&self) -> bool {
        self.inverse.is_empty()
    }
}
