//! The interactive edit (paper sections 2, 4.2–4.5): set-up for a scale (step iii), a target
//! and extent (steps iv–v), then the volume-preserving deformation (step vi), one pass per axis.
//!
//! Per pass along axis `a` with target component `t_a ≠ 0`:
//!
//! 1. the fine volume gradient `Θ_YZ(i)` (eq. 13, [`volume`](super::volume)) on every patch that
//!    holds a free point, only on the fine indices that feed the free coarse points;
//! 2. the coarse gradient `Θ̃_YZ = Tᵀ Θ_YZ` by the paper's knot removal (Appendix A,
//!    [`KnotRemoval`]) along `u` then `v`; shared points sum their patches' entries (section
//!    4.5);
//! 3. the closed form (15)/(21) or (16)/(22) over the free set `F` ([`super::solve`]);
//! 4. the fine displacement `δ = T δ̃` by knot insertion ([`KnotInsertion`]) and `x += δ` —
//!    every fine point once, through the global index, so seams stay C0 exactly.
//!
//! The volume is trilinear, so with `y` and `z` fixed it is *linear* in `x`: the pass changes it
//! by exactly `Σ Θ̃ δ̃ = 0` (paper section 4.2, "linearized … without loosening mathematical
//! exactness"); the next pass starts from the moved surface. Cost: linear in the control points
//! touched.

use std::ops::Range;
use std::sync::Arc;

use glam::DVec3;

use super::solve::{Constraint, Sums, solve, solve_pinned};
use super::volume::{KernelScratch, ThetaCache, gather, volume_gradient};
use super::{Extent, Scale, Surface};
use crate::spline::knot_vector::{knots_close, mirrored};
use crate::spline::{KnotInsertion, KnotRemoval, Theta, basis_funs, find_span};
use crate::time::now_ms;
use crate::{Axis, Error, Result};

mod probe;
mod report;
mod target;

pub(crate) use probe::EditProbe;
pub use report::{AxisPass, EditOptions, EditOutcome, EditReport, EditTimes, measured_edit};
pub use target::{EditTarget, MAX_PINS, PreparedTarget, SurfacePoint};

/// Per patch: the coarse basis and how it maps to the fine one.
#[derive(Debug, Clone)]
struct PatchScale {
    fine_size: [usize; 2],
    coarse_size: [usize; 2],
    coarse_knots: [Vec<f64>; 2],
    degree: [usize; 2],
    /// `None`: the direction is not coarsened.
    insertion: [Option<KnotInsertion>; 2],
    removal: [Option<KnotRemoval>; 2],
    /// Global coarse index of coarse node `(i, j)` at `i + m̃_u j`.
    coarse_index: Vec<u32>,
    /// Fine points this patch writes (their first patch): `(local, global)`.
    owned: Vec<(u32, u32)>,
}

impl PatchScale {
    fn coarsened(&self) -> bool {
        self.insertion[0].is_some() || self.insertion[1].is_some()
    }

    /// Fine index range fed by coarse indices `lo..=hi` in direction `a`.
    fn fine_rows(&self, a: usize, lo: usize, hi: usize) -> Range<usize> {
        match &self.insertion[a] {
            None => lo..hi + 1,
            Some(t) => t.column_rows(lo).start..t.column_rows(hi).end,
        }
    }
}

/// The set-up of one scale on one surface (paper step iii): coarse bases, knot insertion and
/// removal programs, θ tensors, the global coarse numbering and its neighbourhood graph.
#[derive(Debug, Clone)]
pub struct Editor {
    scale: Scale,
    patches: Vec<PatchScale>,
    thetas: Vec<[Arc<Theta>; 2]>,
    coarse_count: usize,
    /// Coarse indices used by some patch.
    referenced: Vec<bool>,
    /// CSR neighbourhood graph of the coarse nets.
    offsets: Vec<usize>,
    neighbours: Vec<u32>,
    point_count: usize,
    scratch: Scratch,
}

#[derive(Debug, Clone, Default)]
struct Scratch {
    kernel: KernelScratch,
    a: Vec<f64>,
    b: Vec<f64>,
    grid: Vec<f64>,
    coarse: Vec<f64>,
    dense: Vec<f64>,
}

impl Editor {
    /// Sets up `scale` on `surface`, which must be closed. Coarse knots must agree along seams
    /// (mirrored where the sides run opposite ways), as the fine knots do.
    pub fn new(surface: &Surface, scale: &Scale) -> Result<Editor> {
        let topology = surface.topology()?;
        topology.check_closed(surface)?;
        let coarse_knots = scale.coarse_knots(surface)?;
        let mut patches = Vec::with_capacity(surface.patches().len());
        for (q, (patch, ck)) in surface.patches().iter().zip(&coarse_knots).enumerate() {
            let d = patch.degree();
            let mut insertion = [None, None];
            let mut removal = [None, None];
            let mut coarse_size = [0; 2];
            for a in 0..2 {
                let field = format!("coarse_knots[{q}][{a}]");
                coarse_size[a] = ck[a].len() - d[a] - 1;
                if ck[a].len() != patch.knots(a).len() {
                    insertion[a] = Some(KnotInsertion::new(&ck[a], patch.knots(a), d[a], &field)?);
                    removal[a] = Some(KnotRemoval::new(&ck[a], patch.knots(a), d[a], &field)?);
                }
            }
            patches.push(PatchScale {
                fine_size: patch.size(),
                coarse_size,
                coarse_knots: ck.clone(),
                degree: d,
                insertion,
                removal,
                coarse_index: Vec::new(),
                owned: Vec::new(),
            });
        }
        for seam in &topology.seams {
            let [(qa, ea), (qb, eb)] = seam.sides;
            let ka = &patches[qa].coarse_knots[ea.direction()];
            let kb = &patches[qb].coarse_knots[eb.direction()];
            let kb = if seam.reversed {
                mirrored(kb)
            } else {
                kb.clone()
            };
            if !knots_close(ka, &kb, 1e-12) {
                return Err(Error::arg(
                    "coarse_knots",
                    format!(
                        "patch {qa} side {} and patch {qb} side {} form a seam but would get \
                         different coarse knots along it; remove the same knots on both sides",
                        ea.name(),
                        eb.name()
                    ),
                ));
            }
        }
        let coarsened = patches.iter().any(PatchScale::coarsened);
        let coarse_count = if coarsened {
            let grids: Vec<[usize; 2]> = patches.iter().map(|p| p.coarse_size).collect();
            let (ids, count) = topology.number_grid_nodes(surface, &grids)?;
            for (p, ids) in patches.iter_mut().zip(ids) {
                p.coarse_index = ids;
            }
            count
        } else {
            for (p, patch) in patches.iter_mut().zip(surface.patches()) {
                p.coarse_index = patch.indices().to_vec();
            }
            surface.points().len()
        };
        // Owners of fine points, and the coarse neighbourhood graph.
        let mut seen = vec![false; surface.points().len()];
        let mut referenced = vec![false; coarse_count];
        let mut edges: Vec<(u32, u32)> = Vec::new();
        for (p, patch) in patches.iter_mut().zip(surface.patches()) {
            for (i, &g) in patch.indices().iter().enumerate() {
                if !std::mem::replace(&mut seen[g as usize], true) {
                    p.owned.push((i as u32, g));
                }
            }
            let [nu, nv] = p.coarse_size;
            for j in 0..nv {
                for i in 0..nu {
                    let a = p.coarse_index[i + nu * j];
                    referenced[a as usize] = true;
                    for (di, dj) in [(1, 0), (0, 1), (1, 1), (1, usize::MAX)] {
                        let (i2, j2) = (i + di, j.wrapping_add(dj));
                        if i2 < nu && j2 < nv {
                            let b = p.coarse_index[i2 + nu * j2];
                            if a != b {
                                edges.push((a, b));
                                edges.push((b, a));
                            }
                        }
                    }
                }
            }
        }
        edges.sort_unstable();
        edges.dedup();
        let mut offsets = vec![0usize; coarse_count + 1];
        for &(a, _) in &edges {
            offsets[a as usize + 1] += 1;
        }
        for i in 0..coarse_count {
            offsets[i + 1] += offsets[i];
        }
        let neighbours = edges.iter().map(|&(_, b)| b).collect();
        let thetas = ThetaCache::default().for_surface(surface);
        Ok(Editor {
            scale: scale.clone(),
            patches,
            thetas,
            coarse_count,
            referenced,
            offsets,
            neighbours,
            point_count: surface.points().len(),
            scratch: Scratch::default(),
        })
    }

    /// The scale this editor was set up for.
    pub fn scale(&self) -> &Scale {
        &self.scale
    }

    /// Number of coarse control points (global numbering, shared points once).
    pub fn coarse_count(&self) -> usize {
        self.coarse_count
    }

    /// Coarse net size `[m̃_u, m̃_v]` of patch `q`.
    pub fn coarse_size(&self, q: usize) -> [usize; 2] {
        self.patches[q].coarse_size
    }

    /// Global coarse index of coarse node `(i, j)` of patch `q`.
    pub fn coarse_index(&self, q: usize, i: usize, j: usize) -> u32 {
        let p = &self.patches[q];
        p.coarse_index[i + p.coarse_size[0] * j]
    }

    /// Global coarse indices of patch `q`, node `(i, j)` at `i + m̃_u j`.
    pub fn coarse_indices(&self, q: usize) -> &[u32] {
        &self.patches[q].coarse_index
    }

    /// Coarse knot vector of patch `q`, direction `a`.
    pub fn coarse_knots(&self, q: usize, a: usize) -> &[f64] {
        &self.patches[q].coarse_knots[a]
    }

    /// The two-scale (knot-insertion) matrix of patch `q`, direction `a`; `None` when that
    /// direction is not coarsened.
    pub fn refinement(&self, q: usize, a: usize) -> Option<&KnotInsertion> {
        self.patches[q].insertion[a].as_ref()
    }

    /// The neighbours of coarse point `g` in the coarse nets.
    pub fn neighbours(&self, g: u32) -> &[u32] {
        &self.neighbours[self.offsets[g as usize]..self.offsets[g as usize + 1]]
    }

    /// The fine control points (surface indices) whose displacement depends on the coarse
    /// points `coarse`: outside this set an edit leaves points bit-identical.
    pub fn fine_support(&self, surface: &Surface, coarse: &[u32]) -> Vec<u32> {
        let mut mark = vec![false; self.coarse_count];
        for &g in coarse {
            if let Some(m) = mark.get_mut(g as usize) {
                *m = true;
            }
        }
        let mut out = vec![false; surface.points().len()];
        for (p, patch) in self.patches.iter().zip(surface.patches()) {
            let [nu, nv] = p.coarse_size;
            for j in 0..nv {
                for i in 0..nu {
                    if !mark[p.coarse_index[i + nu * j] as usize] {
                        continue;
                    }
                    let ru = p.fine_rows(0, i, i);
                    let rv = p.fine_rows(1, j, j);
                    for fj in rv {
                        for fi in ru.clone() {
                            out[patch.index(fi, fj) as usize] = true;
                        }
                    }
                }
            }
        }
        (0..out.len() as u32).filter(|&g| out[g as usize]).collect()
    }

    fn check_surface(&self, surface: &Surface) -> Result<()> {
        let same = surface.points().len() == self.point_count
            && surface.patches().len() == self.patches.len()
            && surface
                .patches()
                .iter()
                .zip(&self.patches)
                .all(|(a, b)| a.size() == b.fine_size && a.degree() == b.degree);
        if same {
            Ok(())
        } else {
            Err(Error::arg(
                "surface",
                "this editor was set up for a surface with other patches or points".to_string(),
            ))
        }
    }

    /// The coarse basis functions of patch `q` that are non-zero at `(u, v)`, summed per
    /// coarse index.
    pub fn coarse_basis(&self, q: usize, u: f64, v: f64) -> Vec<(u32, f64)> {
        let p = &self.patches[q];
        let eval = |a: usize, t: f64| {
            let k = &p.coarse_knots[a];
            let d = p.degree[a];
            let m = p.coarse_size[a];
            let span = find_span(k, d, m, t);
            let mut b = vec![0.0; d + 1];
            basis_funs(k, d, span, t, &mut b);
            (span - d, b)
        };
        let (fu, bu) = eval(0, u);
        let (fv, bv) = eval(1, v);
        let mut out: Vec<(u32, f64)> = Vec::with_capacity(bu.len() * bv.len());
        for (b, &wv) in bv.iter().enumerate() {
            for (a, &wu) in bu.iter().enumerate() {
                let w = wu * wv;
                if w == 0.0 {
                    continue;
                }
                let g = p.coarse_index[fu + a + p.coarse_size[0] * (fv + b)];
                match out.iter_mut().find(|(h, _)| *h == g) {
                    Some((_, x)) => *x += w,
                    None => out.push((g, w)),
                }
            }
        }
        out
    }

    /// The volume-preserving deformation (paper step vi): moves `surface`'s control points so
    /// that the target moves by `displacement` and (with `preserve_volume`) the enclosed volume
    /// stays what it was. Passes run x, y, z; a zero component is skipped.
    ///
    /// `surface` must be the surface the editor was set up for (same patches and knots; its
    /// points may have moved, e.g. by earlier edits of a drag). Patch sizes and degrees are
    /// checked; knots are not.
    pub fn edit(
        &mut self,
        surface: &mut Surface,
        prepared: &PreparedTarget,
        displacement: DVec3,
        preserve_volume: bool,
    ) -> Result<EditOutcome> {
        self.check_surface(surface)?;
        if prepared.slot.len() != self.coarse_count {
            return Err(Error::arg(
                "prepared",
                "this target was prepared by another editor".to_string(),
            ));
        }
        if !displacement.is_finite() {
            return Err(Error::arg(
                "displacement",
                format!("{:?} is not finite", displacement.to_array()),
            ));
        }
        let start = now_ms();
        let mut times = EditTimes::default();
        let mut passes = Vec::with_capacity(3);
        let n = prepared.free.len();
        let mut theta = vec![0.0; n];
        let mut delta = vec![0.0; n];
        let mut moved = vec![DVec3::ZERO; n];
        for axis in 0..3 {
            let t = displacement[axis];
            let ax = Axis::from_index(axis).unwrap_or(Axis::U);
            if t == 0.0 {
                passes.push(AxisPass {
                    axis: ax,
                    skipped: true,
                    sum_theta2: 0.0,
                    sum_phi2: 0.0,
                    sum_phi_theta: 0.0,
                    alpha: 0.0,
                    lambda: 0.0,
                    mu: 0.0,
                });
                continue;
            }
            let t0 = now_ms();
            theta.iter_mut().for_each(|x| *x = 0.0);
            let mut theta_fixed = 0.0;
            if preserve_volume {
                self.coarse_gradient(surface, prepared, axis, &mut theta, &mut theta_fixed);
            }
            let t1 = now_ms();
            let constraint = match prepared.fixed {
                Some(_) => Constraint::ControlPoint { theta_fixed },
                None => Constraint::Point,
            };
            let sums: Sums = if prepared.pin_rows.is_empty() {
                solve(
                    &theta,
                    &prepared.phi,
                    constraint,
                    t,
                    preserve_volume,
                    prepared.tolerances,
                    &mut delta,
                )
            } else {
                solve_pinned(
                    &theta,
                    &prepared.phi,
                    constraint,
                    t,
                    preserve_volume,
                    prepared.tolerances,
                    &prepared.pin_rows,
                    &mut delta,
                )
            }
            .map_err(|kind| Error::Degenerate { axis: ax, kind })?;
            let t2 = now_ms();
            self.apply(surface, prepared, axis, &delta, t);
            for (m, &d) in moved.iter_mut().zip(&delta) {
                m[axis] = d;
            }
            let t3 = now_ms();
            times.gradient_ms += t1 - t0;
            times.solve_ms += t2 - t1;
            times.apply_ms += t3 - t2;
            passes.push(AxisPass {
                axis: ax,
                skipped: false,
                sum_theta2: sums.theta2,
                sum_phi2: sums.phi2,
                sum_phi_theta: sums.phi_theta,
                alpha: sums.alpha,
                lambda: sums.lambda,
                mu: sums.mu,
            });
        }
        let mut coarse_displacement: Vec<(u32, DVec3)> = prepared
            .free
            .iter()
            .zip(&moved)
            .filter(|(_, d)| **d != DVec3::ZERO)
            .map(|(&g, &d)| (g, d))
            .collect();
        if let Some(f) = prepared.fixed {
            coarse_displacement.push((f, displacement));
            coarse_displacement.sort_by_key(|&(g, _)| g);
        }
        times.total_ms = now_ms() - start;
        Ok(EditOutcome {
            passes,
            coarse_displacement,
            times,
        })
    }

    /// The coarse volume gradient along `axis` (0, 1, 2 for x, y, z) of every coarse control
    /// point: `Θ̃_YZ`, `Θ̃_ZX` or `Θ̃_XY` summed over the patches sharing the point, i.e. the
    /// change of the enclosed volume per unit move of the coarse point along the axis (the
    /// volume is linear in each coordinate). Entries of unused indices are 0.
    pub fn volume_gradient(&mut self, surface: &Surface, axis: usize) -> Result<Vec<f64>> {
        if axis > 2 {
            return Err(Error::arg("axis", format!("{axis} is not 0, 1 or 2")));
        }
        let any = (0..self.coarse_count as u32)
            .find(|&g| self.referenced[g as usize])
            .ok_or_else(|| Error::Internal("no control point".into()))?;
        let prepared = self.prepare(
            surface,
            EditTarget::ControlPoint { index: any },
            &Extent::All,
        )?;
        let mut theta = vec![0.0; prepared.free.len()];
        let mut fixed = 0.0;
        self.coarse_gradient(surface, &prepared, axis, &mut theta, &mut fixed);
        let mut out = vec![0.0; self.coarse_count];
        for (&g, &t) in prepared.free.iter().zip(&theta) {
            out[g as usize] = t;
        }
        out[any as usize] = fixed;
        Ok(out)
    }

    /// `theta[k] = Θ̃(free[k])` and `theta_fixed = Θ̃(fixed)` for the pass along `axis`.
    fn coarse_gradient(
        &mut self,
        surface: &Surface,
        prepared: &PreparedTarget,
        axis: usize,
        theta: &mut [f64],
        theta_fixed: &mut f64,
    ) {
        let (b, c) = ((axis + 1) % 3, (axis + 2) % 3);
        let s = &mut self.scratch;
        for (q, region) in &prepared.gradient {
            let patch = &surface.patches()[*q];
            let p = &self.patches[*q];
            let [tu, tv] = &self.thetas[*q];
            let [mu, mv] = p.fine_size;
            gather(
                surface.points(),
                patch.indices(),
                b,
                prepared.center,
                &mut s.a,
            );
            gather(
                surface.points(),
                patch.indices(),
                c,
                prepared.center,
                &mut s.b,
            );
            s.grid.resize(mu * mv, 0.0);
            volume_gradient(
                tu,
                tv,
                &s.a,
                &s.b,
                region.clone(),
                &mut s.kernel,
                &mut s.grid,
            );
            // Θ̃ = T_uᵀ Θ T_v (Appendix A along u, then along v).
            let [cu, cv] = p.coarse_size;
            let coarse: &[f64] = if p.coarsened() {
                s.coarse.resize(cu * mv, 0.0);
                for j in 0..mv {
                    let row = &mut s.grid[j * mu..(j + 1) * mu];
                    if let Some(r) = &p.removal[0] {
                        r.apply(row, 1);
                    }
                    s.coarse[j * cu..(j + 1) * cu].copy_from_slice(&row[..cu]);
                }
                if let Some(r) = &p.removal[1] {
                    r.apply(&mut s.coarse, cu);
                }
                &s.coarse[..cu * cv]
            } else {
                &s.grid[..mu * mv]
            };
            for (k, &g) in p.coarse_index.iter().enumerate() {
                let slot = prepared.slot[g as usize];
                if slot != 0 {
                    theta[slot as usize - 1] += coarse[k];
                } else if prepared.fixed == Some(g) {
                    *theta_fixed += coarse[k];
                }
            }
        }
    }

    /// Adds the fine displacement `T δ̃` along `axis` to the surface.
    fn apply(
        &mut self,
        surface: &mut Surface,
        prepared: &PreparedTarget,
        axis: usize,
        delta: &[f64],
        t: f64,
    ) {
        let points = surface.points_mut();
        if !self.patches.iter().any(PatchScale::coarsened) {
            // Coarse = fine, numbered like the surface's points.
            for (&g, &d) in prepared.free.iter().zip(delta) {
                if d != 0.0 {
                    points[g as usize][axis] += d;
                }
            }
            if let Some(f) = prepared.fixed {
                points[f as usize][axis] += t;
            }
            return;
        }
        let s = &mut self.scratch;
        s.dense.resize(self.coarse_count, 0.0);
        for (&g, &d) in prepared.free.iter().zip(delta) {
            s.dense[g as usize] = d;
        }
        if let Some(f) = prepared.fixed {
            s.dense[f as usize] = t;
        }
        for &q in &prepared.apply {
            let p = &self.patches[q];
            let [cu, cv] = p.coarse_size;
            let [mu, mv] = p.fine_size;
            s.coarse.clear();
            s.coarse
                .extend(p.coarse_index.iter().map(|&g| s.dense[g as usize]));
            // Along u per coarse row, then along v (rows of m_u).
            s.a.resize(mu * cv, 0.0);
            for j in 0..cv {
                let src = &s.coarse[j * cu..(j + 1) * cu];
                let dst = &mut s.a[j * mu..(j + 1) * mu];
                match &p.insertion[0] {
                    Some(tu) => tu.apply(src, 1, dst),
                    None => dst.copy_from_slice(src),
                }
            }
            s.b.resize(mu * mv, 0.0);
            match &p.insertion[1] {
                Some(tv) => tv.apply(&s.a, mu, &mut s.b),
                None => s.b.copy_from_slice(&s.a),
            }
            for &(local, g) in &p.owned {
                let d = s.b[local as usize];
                if d != 0.0 {
                    points[g as usize][axis] += d;
                }
            }
        }
        for &g in &prepared.free {
            s.dense[g as usize] = 0.0;
        }
        if let Some(f) = prepared.fixed {
            s.dense[f as usize] = 0.0;
        }
    }
}
