//! The volume-preserving deformer: plain FFD of a mesh, then the paper's closed-form correction
//! passes along the lattice axes (problems 1 and 2, weighted, with fixed nodes): set-up (the
//! working vertex order, the embedding, the rest volume), the checked inputs every backend
//! shares (`Deformer::prepare`), the solve's loop over passes and its output checks. One
//! pass's stages, with the paper's equations, are in `pass.rs`; what to correct in
//! `correction.rs`.

use glam::{DMat3, DVec3};

use super::objects::Objects;
use super::pass::FacesAround;
use super::report::{PassReport, PassTimes, Report, Solution, Timings, relative_error};
use super::{Correction, MAX_CONSTRAINTS};
use crate::ffd::{Embedding, Frame, Lattice};
use crate::mesh::{NeumaierSum, TriMesh, Validation, validate};
use crate::par;
use crate::spline::BasisKind;
use crate::time::now_ms;
use crate::{Axis, DegenerateKind, Error, Result};

/// A solve's checked inputs, shared by the CPU and GPU backends (see [`Deformer::prepare`]).
#[derive(Debug, Clone)]
pub(crate) struct SolveInputs {
    pub nodes: usize,
    /// Reference volume (world).
    pub reference: f64,
    /// Inverse weights per node (0 = fixed).
    pub inv_w: Vec<f64>,
    /// Drag rows, dense over nodes.
    pub rows: Vec<Vec<f64>>,
    /// Drag sources: (working vertex, weight).
    pub sources: Vec<Vec<(u32, f64)>>,
    /// Drag targets, local and centred.
    pub targets: Vec<DVec3>,
    /// (axis, carries the volume constraint), in order.
    pub passes: Vec<(Axis, bool)>,
}

/// A [`Deformer`]'s set-up in its working vertex order, by name: what another backend (the GPU
/// pipeline) uploads to run the same frame.
#[cfg(feature = "gpu")]
#[derive(Debug, Clone, Copy)]
pub(crate) struct WorkingMesh<'a> {
    /// The rest mesh (original order).
    pub mesh: &'a TriMesh,
    /// `order[working] = original`; inside vertices first, sorted by cell.
    pub order: &'a [u32],
    /// `rank[original] = working`.
    pub rank: &'a [u32],
    /// Triangles in working indices.
    pub triangles: &'a [[u32; 3]],
    /// Rest coordinates, local and centred, per axis.
    pub rest: &'a [Vec<f64>; 3],
    /// The inside vertices' cells and basis weights.
    pub embedding: &'a Embedding,
    /// Local → world rotation of the lattice frame.
    pub rotation: DMat3,
    /// `det(axes)` = ±1 (a left-handed frame mirrors local volumes).
    pub orientation: f64,
    /// World volume of the rest mesh.
    pub rest_volume: f64,
}

/// A mesh embedded in a lattice, ready to be deformed any number of times by lattices with the
/// same frame, dims and basis. Holds scratch buffers, so solves allocate little.
#[derive(Debug, Clone)]
pub struct Deformer {
    pub(crate) mesh: TriMesh,
    /// Working vertex order: inside vertices sorted by lattice cell (so the kernels see runs of
    /// vertices sharing their 64 nodes, and faces touch nearby memory), then the outside ones.
    /// `order[working] = original`, `rank[original] = working`.
    pub(crate) order: Vec<u32>,
    pub(crate) rank: Vec<u32>,
    /// The triangles in working indices.
    pub(crate) triangles: Vec<[u32; 3]>,
    pub(crate) validation: Validation,
    pub(crate) frame: Frame,
    pub(crate) structure: ([usize; 3], BasisKind, [usize; 3]),
    pub(crate) rotation: DMat3,
    pub(crate) embedding: Embedding,
    /// Rest centroid in local coordinates; every working coordinate is relative to it.
    pub(crate) center: DVec3,
    /// Rest positions, local and centred, per axis.
    pub(crate) rest: [Vec<f64>; 3],
    /// World volume of the rest mesh.
    pub(crate) rest_volume: f64,
    /// `det(axes)` = ±1: local coordinates of a left-handed frame are mirrored, so volumes
    /// measured in them carry this sign relative to world volumes.
    pub(crate) orientation: f64,
    // Scratch.
    pub(crate) x: [Vec<f64>; 3],
    pub(crate) g: Vec<f64>,
    /// The faces around each vertex, for the gradient on several threads (built on first
    /// use: 44 bytes per vertex that one thread never needs).
    pub(crate) faces_around: Option<FacesAround>,
    pub(crate) alpha: Vec<f64>,
    /// The objects, for [`VolumeScope::Each`](super::VolumeScope::Each) (built on first use).
    pub(crate) objects: Option<Objects>,
}

impl Deformer {
    /// Embeds `mesh` in `lattice`'s box (the lattice's current points do not matter here).
    pub fn new(mesh: &TriMesh, lattice: &Lattice) -> Result<Self> {
        mesh.check()?;
        let frame = *lattice.frame();
        let first = Embedding::new(lattice, &mesh.positions);
        // Sort key: the cell, then a Morton code of the position, so that vertices and (below)
        // faces that are close in space are close in memory whatever the input order.
        let mut keyed: Vec<(u32, u32, u32)> = first
            .base()
            .iter()
            .zip(first.inside())
            .map(|(&b, &v)| (b, morton(frame.param(mesh.positions[v as usize])), v))
            .collect();
        keyed.sort_unstable();
        let mut order: Vec<u32> = keyed.into_iter().map(|(_, _, v)| v).collect();
        let mut is_inside = vec![false; mesh.vertex_count()];
        for &v in first.inside() {
            is_inside[v as usize] = true;
        }
        order.extend((0..mesh.vertex_count() as u32).filter(|&v| !is_inside[v as usize]));
        // Collected in place over the 12-byte keys: give back the other 8 bytes per vertex.
        order.shrink_to_fit();
        let mut rank = vec![0u32; mesh.vertex_count()];
        for (w, &o) in order.iter().enumerate() {
            rank[o as usize] = w as u32;
        }
        let positions: Vec<DVec3> = order.iter().map(|&o| mesh.positions[o as usize]).collect();
        let mut triangles: Vec<[u32; 3]> = mesh
            .triangles
            .iter()
            .map(|t| t.map(|i| rank[i as usize]))
            .collect();
        triangles.sort_unstable_by_key(|t| t[0].min(t[1]).min(t[2]));
        let embedding = Embedding::new(lattice, &positions);
        let (center, rest) = frame.centred_local(&positions);
        let validation = validate(mesh);
        let mut d = Deformer {
            mesh: mesh.clone(),
            order,
            rank,
            faces_around: None,
            triangles,
            validation,
            frame,
            structure: (lattice.dims(), lattice.kind(), lattice.degree()),
            rotation: frame.rotation(),
            embedding,
            center,
            x: rest.clone(),
            rest,
            rest_volume: 0.0,
            orientation: if frame.rotation().determinant() < 0.0 {
                -1.0
            } else {
                1.0
            },
            g: vec![0.0; mesh.vertex_count()],
            alpha: vec![0.0; lattice.node_count()],
            objects: None,
        };
        d.rest_volume = d.orientation * volume_of(&d.triangles, &d.rest);
        Ok(d)
    }

    /// The rest mesh.
    pub fn mesh(&self) -> &TriMesh {
        &self.mesh
    }

    /// Validation of the rest mesh (closedness decides whether volume can be preserved).
    pub fn validation(&self) -> &Validation {
        &self.validation
    }

    /// Volume of the rest mesh.
    pub fn rest_volume(&self) -> f64 {
        self.rest_volume
    }

    /// Number of objects (vertex-connected components of the faces): what
    /// [`VolumeScope::Each`](super::VolumeScope::Each) keeps the volume of one by one.
    pub fn object_count(&self) -> usize {
        match &self.objects {
            Some(o) => o.count,
            None => Objects::new(&self.triangles, self.rank.len()).count,
        }
    }

    /// The set-up in working order, for the GPU pipeline.
    #[cfg(feature = "gpu")]
    pub(crate) fn working(&self) -> WorkingMesh<'_> {
        WorkingMesh {
            mesh: &self.mesh,
            order: &self.order,
            rank: &self.rank,
            triangles: &self.triangles,
            rest: &self.rest,
            embedding: &self.embedding,
            rotation: self.rotation,
            orientation: self.orientation,
            rest_volume: self.rest_volume,
        }
    }

    /// The embedding (per-vertex set-up data), in the deformer's working vertex order.
    pub fn embedding(&self) -> &Embedding {
        &self.embedding
    }

    pub(crate) fn check_lattice(&self, lattice: &Lattice) -> Result<()> {
        let s = (lattice.dims(), lattice.kind(), lattice.degree());
        if *lattice.frame() != self.frame || s != self.structure {
            return Err(Error::arg(
                "lattice",
                "its frame, dims, basis or degree differ from the lattice this deformer was built \
                 with; build a new Deformer for it",
            ));
        }
        if let Some(n) = lattice.points().iter().position(|p| !p.is_finite()) {
            return Err(Error::lattice(
                format!("points[{n}]"),
                "coordinate is not finite",
            ));
        }
        Ok(())
    }

    /// Plain FFD (no correction): deformed world positions.
    pub fn deform(&mut self, lattice: &Lattice) -> Result<Vec<DVec3>> {
        self.check_lattice(lattice)?;
        self.plain_ffd(lattice);
        self.check_finite()?;
        let positions = self.world_positions();
        check_finite_positions(&positions)?;
        Ok(positions)
    }

    /// Refuses working coordinates that overflowed (finite control points whose displacement
    /// or weighted sum is not), so no caller ever sees a NaN or infinite position.
    fn check_finite(&self) -> Result<()> {
        let x = &self.x;
        let finite = par::map_chunks(x[0].len(), |r| {
            x.iter().all(|c| c[r.clone()].iter().all(|v| v.is_finite()))
        });
        if finite.into_iter().all(|f| f) {
            return Ok(());
        }
        Err(overflow())
    }

    fn plain_ffd(&mut self, lattice: &Lattice) {
        let displacement = lattice.local_displacements();
        let coords: [Vec<f64>; 3] =
            std::array::from_fn(|a| displacement.iter().map(|d| d[a]).collect());
        // Inside vertices come first in working order, so point p is vertex p; the outside ones
        // keep their rest coordinates (set at construction, never moved).
        let [x0, x1, x2] = &mut self.x;
        let [r0, r1, r2] = &self.rest;
        self.embedding.gather3_onto(
            [&coords[0], &coords[1], &coords[2]],
            [r0, r1, r2],
            [x0, x1, x2],
        );
    }

    /// The deformed world positions, in the mesh's own vertex order: the rest positions, each
    /// inside vertex's world displacement added in working order (sequential reads of the
    /// working coordinates, one write per vertex).
    fn world_positions(&self) -> Vec<DVec3> {
        let mut out = self.mesh.positions.clone();
        let dst = DisjointWrites(out.as_mut_ptr());
        par::map_chunks(self.embedding.inside().len(), |r| {
            for w in r {
                let d = DVec3::new(
                    self.x[0][w] - self.rest[0][w],
                    self.x[1][w] - self.rest[1][w],
                    self.x[2][w] - self.rest[2][w],
                );
                let o = self.order[w] as usize;
                debug_assert!(o < self.mesh.vertex_count());
                // SAFETY: `order` is a permutation of the vertices, so each `o` is written by
                // exactly one `w`, on one thread, and lies inside `out`.
                unsafe { *dst.at(o) += self.rotation * d };
            }
        });
        out
    }

    /// Checks a solve's inputs and builds what every backend needs: inverse weights, drag rows
    /// `b_k = Σ_i w_i B(u_{v_i})` (dense over nodes), drag sources in working vertex order and
    /// targets in local centred coordinates, and the pass plan. Drag-only passes run first on
    /// the axes without volume correction, then the volume passes, so the volume is the last
    /// thing fixed and both hold exactly at the end.
    pub(crate) fn prepare(
        &self,
        lattice: &Lattice,
        correction: &Correction,
    ) -> Result<SolveInputs> {
        self.check_lattice(lattice)?;
        let nodes = lattice.node_count();
        let volume_axes = &correction.axes;
        if !volume_axes.is_empty() && !self.validation.closed {
            return Err(Error::not_closed(&self.validation));
        }
        if correction.constraints.len() > MAX_CONSTRAINTS {
            return Err(Error::LimitExceeded {
                what: "drag constraints".into(),
                value: correction.constraints.len() as u64,
                limit: MAX_CONSTRAINTS as u64,
            });
        }
        let reference = correction.reference_volume.unwrap_or(self.rest_volume);
        if !reference.is_finite() {
            return Err(Error::arg(
                "reference_volume",
                format!("must be finite, got {reference}"),
            ));
        }
        let inv_w = match &correction.weights {
            Some(w) if w.len() != nodes => {
                return Err(Error::arg(
                    "weights",
                    format!("{} weights for a lattice of {nodes} nodes", w.len()),
                ));
            }
            Some(w) => w.inverse().to_vec(),
            None => vec![1.0; nodes],
        };

        // Drag rows b_k = Σ_i w_i B(u_{v_i}) (dense over nodes) and targets in local coordinates.
        let mut rows: Vec<Vec<f64>> = Vec::with_capacity(correction.constraints.len());
        let mut sources: Vec<Vec<(u32, f64)>> = Vec::with_capacity(correction.constraints.len());
        let mut targets = Vec::with_capacity(correction.constraints.len());
        for (k, c) in correction.constraints.iter().enumerate() {
            if !c.target.is_finite() {
                return Err(Error::arg(
                    format!("constraints[{k}].target"),
                    "must be finite",
                ));
            }
            let weights = c.source.vertex_weights(&self.mesh)?;
            let mut row = vec![0.0; nodes];
            for &(v, w) in &weights {
                let u = self.frame.param(self.mesh.positions[v as usize]);
                for (n, b) in lattice.basis_row(u) {
                    row[n] += w * b;
                }
            }
            rows.push(row);
            // In working vertex order.
            sources.push(
                weights
                    .into_iter()
                    .map(|(v, w)| (self.rank[v as usize], w))
                    .collect(),
            );
            targets.push(self.frame.to_local(c.target) - self.center);
        }

        let mut passes: Vec<(Axis, bool)> = Vec::new();
        if !correction.constraints.is_empty() {
            passes.extend(
                Axis::ALL
                    .iter()
                    .filter(|a| !volume_axes.contains(a))
                    .map(|&a| (a, false)),
            );
        }
        passes.extend(volume_axes.iter().map(|&a| (a, true)));
        Ok(SolveInputs {
            nodes,
            reference,
            inv_w,
            rows,
            sources,
            targets,
            passes,
        })
    }

    /// Deforms by `lattice`, then corrects per `correction`: the plain FFD, then per pass the
    /// stages of the module docs (gradient, α, offsets, vertex update), then the independent
    /// measurement and the world-space output, each checked.
    pub fn solve(&mut self, lattice: &Lattice, correction: &Correction) -> Result<Solution> {
        let t_start = now_ms();
        let inputs = self.prepare(lattice, correction)?;
        let nodes = inputs.nodes;

        let t0 = now_ms();
        self.plain_ffd(lattice);
        self.check_finite()?;
        let mut times = Timings {
            ffd_ms: now_ms() - t0,
            ..Default::default()
        };

        // Drag-only passes first on the axes without volume correction, then the volume passes,
        // so the volume is the last thing fixed and both hold exactly at the end.
        let mut volume_passes_left = correction.axes.len();
        let mut offsets = vec![DVec3::ZERO; nodes];
        let mut delta = vec![0.0; nodes];
        let mut reports = Vec::with_capacity(inputs.passes.len());
        // The plain FFD's volume: the first pass measures it when it is a volume pass; before
        // drag-only passes (or without passes) it is measured here, as they change it.
        let t = now_ms();
        let mut plain_volume = match inputs.passes.first() {
            Some(&(_, true)) => None,
            _ => Some(self.orientation * volume_of(&self.triangles, &self.x)),
        };
        times.measure_ms = now_ms() - t;
        let mut area_scale = None;
        // `each` with several objects: one volume row per object that has a vertex inside the
        // lattice (the others cannot change), each aiming at its own rest volume, scaled.
        let each = self.each_targets(correction, &inputs)?;
        for &(axis, is_volume) in &inputs.passes {
            let a = axis.index();
            let mut pt = PassTimes::default();

            let t = now_ms();
            let volume_before = if is_volume {
                let v = self.pass_gradient(axis, &mut area_scale)?;
                plain_volume.get_or_insert(v);
                v
            } else {
                f64::NAN
            };
            pt.gradient_ms = now_ms() - t;

            let t = now_ms();
            if is_volume && each.is_none() {
                self.pass_alpha();
            }
            let object_rows = match (&each, is_volume) {
                (Some(targets), true) => self.object_rows(a, targets, volume_passes_left),
                _ => Vec::new(),
            };
            pt.alpha_ms = now_ms() - t;

            let t = now_ms();
            let target_change = if is_volume {
                let change = (inputs.reference - volume_before) / volume_passes_left as f64;
                volume_passes_left -= 1;
                Some(change)
            } else {
                None
            };
            let volume_rows: Vec<(&[f64], f64)> = match (target_change, each.is_some()) {
                (Some(_), true) => object_rows.iter().map(|(r, c)| (&r[..], *c)).collect(),
                // α is the gradient of the local-coordinate volume.
                (Some(change), false) => vec![(&self.alpha[..], self.orientation * change)],
                (None, _) => Vec::new(),
            };
            let (lambda, sum_alpha2) =
                self.pass_offsets(axis, &inputs, &volume_rows, &mut delta)?;
            let offset_norm = delta.iter().map(|d| d * d).sum::<f64>().sqrt();
            for (o, d) in offsets.iter_mut().zip(&delta) {
                o[a] += d;
            }
            pt.solve_ms = now_ms() - t;

            let t = now_ms();
            self.embedding.gather_add(&delta, &mut self.x[a]);
            pt.update_ms = now_ms() - t;

            reports.push(PassReport {
                axis,
                volume: is_volume,
                volume_before,
                target_change: target_change.unwrap_or(0.0),
                sum_alpha2,
                offset_norm,
                multipliers: lambda,
                offsets: delta.clone(),
            });
            times.passes.push(pt);
        }

        let t = now_ms();
        let corrected_volume = self.orientation * volume_of(&self.triangles, &self.x);
        let plain_volume = plain_volume.unwrap_or(corrected_volume);
        times.measure_ms += now_ms() - t;

        let t = now_ms();
        let last_axis = inputs.passes.last().map_or(Axis::U, |p| p.0);
        let (positions, corrected) = self.output(lattice, &offsets)?;
        let constraint_residual =
            self.check_constraints(&positions, correction, &inputs.sources, last_axis)?;
        times.output_ms = now_ms() - t;
        times.total_ms = now_ms() - t_start;

        let reference = inputs.reference;
        let relative_error = match (&each, &self.objects) {
            // The worst object's.
            (Some(targets), Some(objects)) => objects
                .volumes(&self.triangles, &self.x)
                .iter()
                .zip(targets)
                .filter_map(|(v, t)| t.map(|t| relative_error(self.orientation * v, t)))
                .fold(0.0, f64::max),
            _ => relative_error(corrected_volume, reference),
        };
        // The passes are exact up to rounding; a result this far off means the system was
        // numerically singular in a way the checks above did not catch. Never return it.
        if let Some(&axis) = correction.axes.last()
            && (relative_error.is_nan() || relative_error > ILL_CONDITIONED)
        {
            return Err(Error::Degenerate {
                axis,
                kind: DegenerateKind::IllConditioned { relative_error },
            });
        }
        Ok(Solution {
            positions,
            lattice: corrected,
            report: Report {
                rest_volume: self.rest_volume,
                reference_volume: reference,
                plain_volume,
                corrected_volume,
                relative_error,
                constraint_residual,
                inside_vertices: self.embedding.inside().len(),
                passes: reports,
                times,
            },
        })
    }

    /// The world-space positions and the corrected lattice (`lattice` plus the local
    /// `offsets`), refused when they overflow.
    fn output(&self, lattice: &Lattice, offsets: &[DVec3]) -> Result<(Vec<DVec3>, Lattice)> {
        self.check_finite()?;
        let positions = self.world_positions();
        check_finite_positions(&positions)?;
        let mut corrected = lattice.clone();
        for (p, o) in corrected.points_mut().iter_mut().zip(offsets) {
            *p += self.rotation * *o;
        }
        if corrected.points().iter().any(|p| !p.is_finite()) {
            return Err(overflow());
        }
        Ok((positions, corrected))
    }

    /// The largest drag residual of `positions`. Drags are exact up to rounding in the
    /// positions; one missed by far more means the system lost everything to rounding (huge
    /// lattice moves): never return it as met.
    fn check_constraints(
        &self,
        positions: &[DVec3],
        correction: &Correction,
        sources: &[Vec<(u32, f64)>],
        last_axis: Axis,
    ) -> Result<f64> {
        let diagonal = if correction.constraints.is_empty() {
            0.0
        } else {
            self.mesh.bounds().map_or(0.0, |(lo, hi)| lo.distance(hi))
        };
        let mut constraint_residual: f64 = 0.0;
        for (k, (c, s)) in correction.constraints.iter().zip(sources).enumerate() {
            let at = |positions: &[DVec3]| -> DVec3 {
                s.iter()
                    .map(|&(v, w)| positions[self.order[v as usize] as usize] * w)
                    .sum()
            };
            let residual = at(positions).distance(c.target);
            let tolerance = MISSED_CONSTRAINT
                * (diagonal + at(&self.mesh.positions).distance(c.target))
                + 64.0 * f64::EPSILON * c.target.abs().max_element();
            if residual.is_nan() || residual > tolerance {
                return Err(Error::Degenerate {
                    axis: last_axis,
                    kind: DegenerateKind::MissedConstraint {
                        constraint: k,
                        residual,
                    },
                });
            }
            constraint_residual = constraint_residual.max(residual);
        }
        Ok(constraint_residual)
    }
}

/// The error for deformed coordinates that overflow `f64`: the lattice's control points are
/// finite, but so far from rest (or the mesh so large) that displacements or their weighted
/// sums are not.
fn overflow() -> Error {
    Error::lattice(
        "points",
        "the deformed positions overflow f64: control points are too far from rest for this \
         mesh's coordinates",
    )
}

fn check_finite_positions(positions: &[DVec3]) -> Result<()> {
    if positions.iter().all(|p| p.is_finite()) {
        Ok(())
    } else {
        Err(overflow())
    }
}

/// A drag missed by more than this fraction of the mesh diagonal plus the drag's length (plus
/// the rounding of the target's coordinates) is refused (exact passes reach ~1e-15).
const MISSED_CONSTRAINT: f64 = 1e-8;

/// A corrected relative volume error above this is refused as ill-conditioned (exact passes
/// reach ~1e-15).
const ILL_CONDITIONED: f64 = 1e-8;

/// 30-bit Morton (Z-order) code of a lattice parameter in `[0, 1]³` (10 bits per axis).
fn morton(u: DVec3) -> u32 {
    fn spread(x: f64) -> u32 {
        let mut v = (x.clamp(0.0, 1.0) * 1023.0) as u32;
        v = (v | (v << 16)) & 0x0300_00ff;
        v = (v | (v << 8)) & 0x0300_f00f;
        v = (v | (v << 4)) & 0x030c_30c3;
        (v | (v << 2)) & 0x0924_9249
    }
    spread(u.x) | (spread(u.y) << 1) | (spread(u.z) << 2)
}

/// Volume of the triangles over coordinate arrays (already centred), compensated; per-chunk
/// partials merged in chunk order.
fn volume_of(triangles: &[[u32; 3]], x: &[Vec<f64>; 3]) -> f64 {
    let p = |i: u32| DVec3::new(x[0][i as usize], x[1][i as usize], x[2][i as usize]);
    let partials = par::map_chunks(triangles.len(), |r| {
        let mut s = NeumaierSum::default();
        for t in &triangles[r] {
            s.add(p(t[0]).dot(p(t[1]).cross(p(t[2]))));
        }
        s
    });
    let mut s = NeumaierSum::default();
    for partial in partials {
        s.merge(partial);
    }
    s.value() / 6.0
}

/// A pointer shared by chunks that write disjoint elements (see [`Deformer::world_positions`]).
struct DisjointWrites(*mut DVec3);

// SAFETY: only used for writes to distinct elements from different threads.
unsafe impl Sync for DisjointWrites {}

impl DisjointWrites {
    /// The element `i` (the caller keeps writes disjoint and in bounds).
    fn at(&self, i: usize) -> *mut DVec3 {
        self.0.wrapping_add(i)
    }
}
