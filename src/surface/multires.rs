//! Multiresolution representation of a uniform surface (paper section 3.3, Fig. 2, Table 1):
//! every patch decomposed with endpoint-interpolating B-spline wavelets
//! ([`crate::spline::wavelet`]) into the level-`e` control points `p^e` — the coarse control
//! polyhedron — and the detail coefficients `d₀^j, d₁^j, d₂^j` of levels `e ≤ j < n`.
//!
//! The 2D filter bank is the paper's tensor-product (non-standard) one: a step from level `j`
//! to `j − 1` analyses along `u` then along `v`, giving `p^{j−1} = A p^j Aᵀ`,
//! `d₀ = B p^j Aᵀ` (wavelets in `u`), `d₁ = A p^j Bᵀ` (wavelets in `v`), `d₂ = B p^j Bᵀ`.
//!
//! An edit at level `e` changes `p^e` only (eq. 4): the surface `S + Δ` has exactly the old
//! details. [`Editor`](super::Editor) applies the same `δ^e` to the fine control points through
//! knot insertion (`P^n ⋯ P^{e+1} δ^e`), which is the same surface; [`Multiresolution::add_coarse`]
//! applies it here.

use std::collections::HashMap;
use std::sync::Arc;

use glam::DVec3;

use super::{Editor, Scale, Surface};
use crate::spline::WaveletHierarchy;
use crate::spline::knot_vector::uniform_spans;
use crate::{Error, Result};

/// The detail coefficients between levels `level` and `level + 1` of one patch. Arrays are
/// `u`-fastest with the given sizes `[along u, along v]`.
#[derive(Debug, Clone, PartialEq)]
pub struct LevelDetails {
    /// The level `j` (details refine `V^j` to `V^{j+1}`).
    pub level: usize,
    /// `d₀^j`: wavelets in `u` × scaling functions in `v`.
    pub d0: Vec<DVec3>,
    /// Size of `d0`.
    pub d0_size: [usize; 2],
    /// `d₁^j`: scaling functions in `u` × wavelets in `v`.
    pub d1: Vec<DVec3>,
    /// Size of `d1`.
    pub d1_size: [usize; 2],
    /// `d₂^j`: wavelets in both.
    pub d2: Vec<DVec3>,
    /// Size of `d2`.
    pub d2_size: [usize; 2],
}

/// One patch in the multiresolution basis at level `e`.
#[derive(Debug, Clone, PartialEq)]
pub struct PatchMultiresolution {
    coarse_size: [usize; 2],
    coarse: Vec<DVec3>,
    /// Levels `e..n`, coarsest first.
    details: Vec<LevelDetails>,
    hierarchy: [Arc<WaveletHierarchy>; 2],
}

impl PatchMultiresolution {
    /// The level-`e` control points (vertices of the coarse control polyhedron), `u` fastest.
    pub fn coarse(&self) -> &[DVec3] {
        &self.coarse
    }

    /// Mutable level-`e` control points.
    pub fn coarse_mut(&mut self) -> &mut [DVec3] {
        &mut self.coarse
    }

    /// Size `[m^e_u, m^e_v]` of the coarse net.
    pub fn coarse_size(&self) -> [usize; 2] {
        self.coarse_size
    }

    /// Detail coefficients of levels `e..n`, coarsest first.
    pub fn details(&self) -> &[LevelDetails] {
        &self.details
    }

    /// The fine control points `p^n` (synthesis, paper Fig. 2 right to left).
    pub fn reconstruct(&self) -> Vec<DVec3> {
        let mut grid = to_flat(&self.coarse);
        let [hu, hv] = &self.hierarchy;
        for det in &self.details {
            let j = det.level + 1;
            let (bu, bv) = (hu.bank(j), hv.bank(j));
            let (cu, nu, fu) = (bu.coarse_count(), bu.detail_count(), bu.fine_count());
            let fv = bv.fine_count();
            // Along v: A = synth(p, d1), D = synth(d0, d2).
            let mut a = vec![0.0; 3 * cu * fv];
            bv.synthesize(&grid, &to_flat(&det.d1), 3 * cu, &mut a);
            let mut d = vec![0.0; 3 * nu * fv];
            bv.synthesize(&to_flat(&det.d0), &to_flat(&det.d2), 3 * nu, &mut d);
            // Along u, row by row.
            let mut fine = vec![0.0; 3 * fu * fv];
            for r in 0..fv {
                bu.synthesize(
                    &a[3 * cu * r..3 * cu * (r + 1)],
                    &d[3 * nu * r..3 * nu * (r + 1)],
                    3,
                    &mut fine[3 * fu * r..3 * fu * (r + 1)],
                );
            }
            grid = fine;
        }
        from_flat(&grid)
    }
}

/// Every patch of a surface decomposed to level `e` (paper eq. 3).
#[derive(Debug, Clone, PartialEq)]
pub struct Multiresolution {
    level: usize,
    levels: usize,
    patches: Vec<PatchMultiresolution>,
}

fn to_flat(points: &[DVec3]) -> Vec<f64> {
    points.iter().flat_map(|p| p.to_array()).collect()
}

fn from_flat(values: &[f64]) -> Vec<DVec3> {
    values
        .chunks_exact(3)
        .map(|c| DVec3::new(c[0], c[1], c[2]))
        .collect()
}

impl Multiresolution {
    /// Decomposes every patch of `surface` (uniform knots, see [`Scale::levels`]) to level `e`
    /// (`0 ≤ e ≤ n`; `e = n` keeps the fine control points and no details).
    pub fn decompose(surface: &Surface, e: usize) -> Result<Multiresolution> {
        let n = Scale::levels(surface)?;
        if e > n {
            return Err(Error::arg(
                "level",
                format!("level {e} does not exist: this surface has levels 0..={n}"),
            ));
        }
        let mut cache: HashMap<(usize, usize), Arc<WaveletHierarchy>> = HashMap::new();
        let mut patches = Vec::with_capacity(surface.patches().len());
        for (q, patch) in surface.patches().iter().enumerate() {
            let mut hier = Vec::with_capacity(2);
            for a in 0..2 {
                let d = patch.degree()[a];
                let spans = uniform_spans(patch.knots(a), d).ok_or_else(|| {
                    Error::arg(
                        format!("patches[{q}].knots[{a}]"),
                        "not uniform".to_string(),
                    )
                })?;
                let key = (d, spans);
                let h = match cache.get(&key) {
                    Some(h) => h.clone(),
                    None => {
                        let h = Arc::new(WaveletHierarchy::new(d, spans >> n, n)?);
                        cache.insert(key, h.clone());
                        h
                    }
                };
                hier.push(h);
            }
            let hierarchy = [hier[0].clone(), hier[1].clone()];
            let fine: Vec<DVec3> = patch
                .indices()
                .iter()
                .map(|&g| surface.points()[g as usize])
                .collect();
            let mut grid = to_flat(&fine);
            let mut details = Vec::new();
            let [hu, hv] = &hierarchy;
            for j in (e + 1..=n).rev() {
                let (bu, bv) = (hu.bank(j), hv.bank(j));
                let (cu, nu, fu) = (bu.coarse_count(), bu.detail_count(), bu.fine_count());
                let (cv, nv, fv) = (bv.coarse_count(), bv.detail_count(), bv.fine_count());
                // Along u, row by row: A (cu × fv), D (nu × fv).
                let mut a = vec![0.0; 3 * cu * fv];
                let mut d = vec![0.0; 3 * nu * fv];
                for r in 0..fv {
                    bu.analyze(
                        &grid[3 * fu * r..3 * fu * (r + 1)],
                        3,
                        &mut a[3 * cu * r..3 * cu * (r + 1)],
                        &mut d[3 * nu * r..3 * nu * (r + 1)],
                    );
                }
                // Along v.
                let mut p = vec![0.0; 3 * cu * cv];
                let mut d1 = vec![0.0; 3 * cu * nv];
                bv.analyze(&a, 3 * cu, &mut p, &mut d1);
                let mut d0 = vec![0.0; 3 * nu * cv];
                let mut d2 = vec![0.0; 3 * nu * nv];
                bv.analyze(&d, 3 * nu, &mut d0, &mut d2);
                details.push(LevelDetails {
                    level: j - 1,
                    d0: from_flat(&d0),
                    d0_size: [nu, cv],
                    d1: from_flat(&d1),
                    d1_size: [cu, nv],
                    d2: from_flat(&d2),
                    d2_size: [nu, nv],
                });
                grid = p;
            }
            details.reverse();
            let coarse_size = [hu.count(e), hv.count(e)];
            patches.push(PatchMultiresolution {
                coarse_size,
                coarse: from_flat(&grid),
                details,
                hierarchy,
            });
        }
        Ok(Multiresolution {
            level: e,
            levels: n,
            patches,
        })
    }

    /// The decomposition level `e`.
    pub fn level(&self) -> usize {
        self.level
    }

    /// The fine level `n`.
    pub fn levels(&self) -> usize {
        self.levels
    }

    /// Patch `q`'s decomposition.
    pub fn patch(&self, q: usize) -> &PatchMultiresolution {
        &self.patches[q]
    }

    /// All patches.
    pub fn patches(&self) -> &[PatchMultiresolution] {
        &self.patches
    }

    /// The coarse control polyhedron of patch `q`: its level-`e` control points and net size.
    pub fn control_polyhedron(&self, q: usize) -> (&[DVec3], [usize; 2]) {
        (&self.patches[q].coarse, self.patches[q].coarse_size)
    }

    /// Writes the reconstructed fine control points into `surface` (each shared point from its
    /// first patch).
    pub fn reconstruct(&self, surface: &mut Surface) -> Result<()> {
        if surface.patches().len() != self.patches.len() {
            return Err(Error::arg(
                "surface",
                "the decomposition belongs to a surface with other patches".to_string(),
            ));
        }
        let fine: Vec<Vec<DVec3>> = self.patches.iter().map(|p| p.reconstruct()).collect();
        let mut seen = vec![false; surface.points().len()];
        let indices: Vec<Vec<u32>> = surface
            .patches()
            .iter()
            .map(|p| p.indices().to_vec())
            .collect();
        let points = surface.points_mut();
        for (ids, values) in indices.iter().zip(&fine) {
            for (&g, &x) in ids.iter().zip(values) {
                if !std::mem::replace(&mut seen[g as usize], true) {
                    points[g as usize] = x;
                }
            }
        }
        Ok(())
    }

    /// Adds a level-`e` displacement `δ^e` (as [`EditOutcome::coarse_displacement`] of an
    /// editor at [`Scale::Level`]`(e)` gives it) to every patch's coarse points: shared coarse
    /// points move on both sides of a seam (paper section 4.5).
    ///
    /// [`EditOutcome::coarse_displacement`]: super::EditOutcome::coarse_displacement
    pub fn add_coarse(&mut self, editor: &Editor, displacement: &[(u32, DVec3)]) -> Result<()> {
        if editor.scale() != &Scale::Level(self.level) {
            return Err(Error::arg(
                "editor",
                format!("the editor is not at level {}", self.level),
            ));
        }
        let map: HashMap<u32, DVec3> = displacement.iter().copied().collect();
        for (q, p) in self.patches.iter_mut().enumerate() {
            for (k, &g) in editor.coarse_indices(q).iter().enumerate() {
                if let Some(d) = map.get(&g) {
                    p.coarse[k] += *d;
                }
            }
        }
        Ok(())
    }

    /// The largest coordinate difference between the detail coefficients of two
    /// decompositions of the same shape of surface.
    pub fn max_detail_difference(&self, other: &Multiresolution) -> f64 {
        let mut m: f64 = 0.0;
        for (a, b) in self.patches.iter().zip(&other.patches) {
            for (da, db) in a.details.iter().zip(&b.details) {
                for (x, y) in [(&da.d0, &db.d0), (&da.d1, &db.d1), (&da.d2, &db.d2)] {
                    for (p, q) in x.iter().zip(y.iter()) {
                        m = m.max((*p - *q).abs().max_element());
                    }
                }
            }
        }
        m
    }
}
