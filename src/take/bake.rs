//! Baking a [`Take`]: every sample solved exactly, written as morph targets and an animation,
//! and the volume of what a player draws measured.

use glam::DVec3;
use serde::Serialize;

use super::{MAX_SAMPLES, Sample, Take};
use crate::corrector::{Correction, Deformer};
use crate::ffd::{Lattice, LatticeOptions};
use crate::mesh::io::{Asset, MeshFormat};
use crate::mesh::signed_volume;
use crate::time::now_ms;
use crate::{Error, Result};

/// The volume of the blend `(1 − s)·a + s·b` of two shapes over one triangle list, as the
/// coefficients of its cubic in `s` (`V(s) = c₀ + c₁s + c₂s² + c₃s³`): each triangle's
/// `p₀·(p₁×p₂)/6` with `pₖ = aₖ + s·dₖ` expanded. One pass over the faces gives the blend's
/// volume everywhere in the interval, so its worst error is found exactly (at an end or where
/// the derivative vanishes), not sampled; and both ends' volumes, `V(0)` and `V(1)`, on the
/// way. Chunked as the corrector's loops are: the same sums for every thread count.
fn blend_cubic(a: &[DVec3], b: &[DVec3], triangles: &[[u32; 3]], center: DVec3) -> [f64; 4] {
    let partials = crate::par::map_chunks(triangles.len(), |range| {
        let (mut c0, mut c1, mut c2, mut c3) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        for t in &triangles[range] {
            let [a0, a1, a2] = t.map(|i| a[i as usize]);
            let [b0, b1, b2] = t.map(|i| b[i as usize]);
            let [p0, p1, p2] = [a0 - center, a1 - center, a2 - center];
            let [d0, d1, d2] = [b0 - a0, b1 - a1, b2 - a2];
            // Four cross products serve all four coefficients.
            let e = p1.cross(p2);
            let f = d1.cross(d2);
            let g = p1.cross(d2) + d1.cross(p2);
            c0 += p0.dot(e);
            c1 += d0.dot(e) + p0.dot(g);
            c2 += p0.dot(f) + d0.dot(g);
            c3 += d0.dot(f);
        }
        [c0, c1, c2, c3]
    });
    let mut c = [0.0; 4];
    for p in partials {
        for k in 0..4 {
            c[k] += p[k];
        }
    }
    c.map(|c| c / 6.0)
}

/// Where in `[0, 1]` the cubic `c` is farthest from `reference` (relative), and how far.
fn worst_on_interval(c: [f64; 4], reference: f64) -> (f64, f64) {
    let v = |s: f64| c[0] + s * (c[1] + s * (c[2] + s * c[3]));
    // Critical points: roots of c₁ + 2c₂s + 3c₃s².
    let (qa, qb, qc) = (3.0 * c[3], 2.0 * c[2], c[1]);
    let mut candidates = vec![0.0, 0.5, 1.0];
    if qa.abs() > f64::EPSILON * (qb.abs() + qc.abs()) {
        let disc = qb * qb - 4.0 * qa * qc;
        if disc >= 0.0 {
            let r = disc.sqrt();
            candidates.extend([(-qb - r) / (2.0 * qa), (-qb + r) / (2.0 * qa)]);
        }
    } else if qb != 0.0 {
        candidates.push(-qc / qb);
    }
    candidates
        .into_iter()
        .filter(|s| (0.0..=1.0).contains(s))
        .map(|s| (((v(s) - reference) / reference).abs(), s))
        .fold((0.0, 0.5), |w, x| if x.0 > w.0 { x } else { w })
}

/// A baked take: the file and what was measured.
pub struct Baked {
    /// The glTF or GLB file.
    pub bytes: Vec<u8>,
    /// Volumes and times.
    pub report: BakeReport,
}

impl std::fmt::Debug for Baked {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Baked")
            .field("bytes", &self.bytes.len())
            .field("report", &self.report)
            .finish()
    }
}

/// What a bake measured. Volumes are measured from the solved positions (`f64`); errors are
/// relative to the reference volume.
#[derive(Debug, Clone, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct BakeReport {
    /// Keys in the take.
    pub keys: usize,
    /// Frames solved and written (keys and in-betweens), one morph target each.
    pub samples: usize,
    /// Each sample's time, seconds.
    pub times: Vec<f64>,
    /// The volume kept.
    pub reference_volume: f64,
    /// The worst relative volume error of a sample (what a player shows at a sample's time).
    pub worst_sample_error: f64,
    /// The worst relative volume error of the linear blend of two neighbouring samples, as a
    /// player draws between their times (exact over each interval: the blend's volume is a
    /// cubic in the blend weight).
    pub worst_blend_error: f64,
    /// When that worst blend is played, seconds.
    pub worst_blend_time: f64,
    /// Samples whose corrected lattice folds somewhere (the mesh turns inside out there).
    pub folded_samples: usize,
    /// Milliseconds solving the samples (including the deformer's set-up).
    pub solve_ms: f64,
    /// Milliseconds measuring the blends.
    pub measure_ms: f64,
    /// Milliseconds writing the file.
    pub write_ms: f64,
    /// Size of the file.
    pub bytes: usize,
}

impl Take {
    /// The lattice the keys pose: the take's own, or one fitted to `mesh` with `options`.
    pub fn lattice_for(&self, asset: &Asset, options: &LatticeOptions) -> Result<Lattice> {
        if let Some(l) = &self.lattice {
            return Ok(l.clone());
        }
        let (lo, hi) = asset
            .surface()
            .bounds()
            .ok_or_else(|| Error::InvalidMesh("the mesh has no vertices".into()))?;
        Lattice::fit(lo, hi, options)
    }
}

/// Bakes `take` posing `lattice` ([`Take::lattice_for`]) on `asset` with `correction`: the
/// asset written as `format` (glTF or GLB) with one morph target per sample and an animation
/// playing them (see [`crate::take`]). Nothing is written when a sample fails to solve.
/// [`Baking`] does the same a sample at a time.
pub fn bake(
    asset: &Asset,
    take: &Take,
    lattice: &Lattice,
    correction: &Correction,
    format: MeshFormat,
) -> Result<Baked> {
    check_format(format)?;
    let baking = Baking::new(asset, take.clone(), lattice.clone(), correction.clone())?;
    baking.finish(format)
}

fn check_format(format: MeshFormat) -> Result<()> {
    if !matches!(format, MeshFormat::Gltf | MeshFormat::Glb) {
        return Err(Error::UnsupportedFormat(format!(
            "a take is baked to glTF (.glb or .gltf), not {}",
            format.name()
        )));
    }
    Ok(())
}

/// A bake in progress, one sample solved per [`Baking::step`] (so that a caller can show
/// progress, or hand the browser's main thread back between samples), then written by
/// [`Baking::finish`] or handed over as frames by [`Baking::into_frames`]. It holds the asset
/// as any `A: AsRef<Asset>` (`&Asset`, `Rc<Asset>`), and its own take, lattice and correction.
///
/// The samples of [`Take::samples`] are solved in time order, and the blend between each two
/// neighbours is measured as soon as both are solved. Then, for a volume-preserving take with
/// a tolerance, every interval whose blend misses by more than the tolerance is halved (its
/// middle solved and both halves measured), round after round until none misses, up to 16
/// times the rate's samples, [`MAX_SAMPLES`], and what glTF's buffer holds.
pub struct Baking<A: AsRef<Asset>> {
    asset: A,
    take: Take,
    lattice: Lattice,
    correction: Correction,
    deformer: Deformer,
    samples: Vec<Sample>,
    /// Solved positions, one per surface vertex; `frames[k]` is `samples[k]`'s once the first
    /// pass is over (during it, the first `frames.len()` samples').
    frames: Vec<Vec<DVec3>>,
    /// `blends[k]`: the worst relative error of the blend of frames `k` and `k + 1`, and where
    /// in the interval (0..1).
    blends: Vec<(f64, f64)>,
    /// Intervals still to halve this round, ascending (taken from the end, so that inserting a
    /// sample leaves the smaller indices valid).
    halve: Vec<usize>,
    limit: usize,
    center: DVec3,
    reference: f64,
    preserving: bool,
    done: bool,
    worst_sample_error: f64,
    folded_samples: usize,
    solve_ms: f64,
    measure_ms: f64,
}

/// Bytes of morph targets one sample adds per stored vertex (positions and normals, `f32`).
const TARGET_BYTES_PER_VERTEX: u64 = 24;

/// What glTF's one buffer holds (a GLB's chunk length is a `u32`), halved for the rest.
const BUFFER_LIMIT: u64 = u32::MAX as u64 / 2;

impl<A: AsRef<Asset>> Baking<A> {
    /// Plans the bake (checking the take against `lattice` and the file's size) and sets up
    /// the deformer; nothing is solved yet.
    pub fn new(
        asset: A,
        take: Take,
        lattice: Lattice,
        correction: Correction,
    ) -> Result<Baking<A>> {
        let started = now_ms();
        let samples = take.samples(&lattice)?;
        let a = asset.as_ref();
        let per_sample = a.stored().vertex_count().max(1) as u64 * TARGET_BYTES_PER_VERTEX;
        let bytes = samples.len() as u64 * per_sample;
        if bytes > BUFFER_LIMIT {
            return Err(Error::arg(
                "keys",
                format!(
                    "{} samples of {} stored vertices need ~{} MB of morph targets, more than \
                     glTF's buffer can hold ({} MB): lower the rate or shorten the take",
                    samples.len(),
                    a.stored().vertex_count(),
                    bytes >> 20,
                    BUFFER_LIMIT >> 20
                ),
            ));
        }
        let mesh = a.surface();
        let deformer = Deformer::new(mesh, &lattice)?;
        let center = mesh.centroid();
        let reference = correction
            .reference_volume
            .unwrap_or_else(|| signed_volume(&mesh.positions, &mesh.triangles, center));
        let limit = MAX_SAMPLES
            .min(samples.len().max(1) * 16)
            .min((BUFFER_LIMIT / per_sample) as usize);
        Ok(Baking {
            preserving: !correction.axes.is_empty(),
            asset,
            take,
            lattice,
            correction,
            deformer,
            frames: Vec::with_capacity(samples.len()),
            blends: Vec::with_capacity(samples.len()),
            samples,
            halve: Vec::new(),
            limit,
            center,
            reference,
            done: false,
            worst_sample_error: 0.0,
            folded_samples: 0,
            solve_ms: now_ms() - started,
            measure_ms: 0.0,
        })
    }

    /// Solves the next sample and measures the blends it ends; `false` once every sample is
    /// solved (then [`Baking::finish`]). An error names the key or in-between frame.
    pub fn step(&mut self) -> Result<bool> {
        if self.done {
            return Ok(false);
        }
        if self.frames.len() < self.samples.len() {
            // The first pass, in time order.
            let k = self.frames.len();
            let sample = self.samples[k].clone();
            let frame = self.solve(&sample)?;
            self.frames.push(frame);
            if k > 0 {
                let b = self.measure(k - 1)?;
                self.blends.push(b);
            } else if self.samples.len() == 1 {
                let started = now_ms();
                let mesh = self.asset.as_ref().surface();
                let v = signed_volume(&self.frames[0], &mesh.triangles, self.center);
                self.check_sample(v)?;
                self.measure_ms += now_ms() - started;
            }
            if self.frames.len() == self.samples.len() {
                self.plan_round();
            }
            return Ok(!self.done);
        }
        let Some(i) = self.halve.pop() else {
            self.done = true;
            return Ok(false);
        };
        let time = 0.5 * (self.samples[i].time + self.samples[i + 1].time);
        let k = self.take.interval_of(time);
        let sample = Sample {
            time,
            key: None,
            lattice: self.take.pose_between(&self.lattice, k, time),
        };
        let frame = self.solve(&sample)?;
        self.samples.insert(i + 1, sample);
        self.frames.insert(i + 1, frame);
        self.blends[i] = self.measure(i)?;
        let next = self.measure(i + 1)?;
        self.blends.insert(i + 1, next);
        if self.halve.is_empty() {
            self.plan_round();
        }
        Ok(!self.done)
    }

    /// Samples solved so far, and how many the bake plans now (the plan grows while intervals
    /// are halved, and stops at the limit).
    pub fn progress(&self) -> (usize, usize) {
        (self.frames.len(), self.samples.len() + self.halve.len())
    }

    /// The intervals of this round that miss the tolerance, or done when none does (or no
    /// refinement applies, or the limit is reached).
    fn plan_round(&mut self) {
        let refine = self.preserving && self.take.tolerance > 0.0;
        let room = self.limit.saturating_sub(self.samples.len());
        let mut over: Vec<usize> = (0..self.blends.len())
            .filter(|&i| refine && self.blends[i].0 > self.take.tolerance)
            .collect();
        // The limit keeps the latest intervals of a round (as they are taken first).
        over.drain(..over.len().saturating_sub(room));
        self.done = over.is_empty();
        self.halve = over;
    }

    /// Solves `sample`; an error names its key or time.
    fn solve(&mut self, sample: &Sample) -> Result<Vec<DVec3>> {
        let started = now_ms();
        let result = (|| {
            let solution = self.deformer.solve(&sample.lattice, &self.correction)?;
            if !self
                .deformer
                .fold_check(&solution.lattice)?
                .folded
                .is_empty()
            {
                self.folded_samples += 1;
            }
            Ok(solution.positions)
        })();
        self.solve_ms += now_ms() - started;
        result.map_err(|e| at(sample, e))
    }

    /// Measures the blend of frames `i` and `i + 1` and checks both samples' volumes.
    fn measure(&mut self, i: usize) -> Result<(f64, f64)> {
        let started = now_ms();
        let mesh = self.asset.as_ref().surface();
        let c = blend_cubic(
            &self.frames[i],
            &self.frames[i + 1],
            &mesh.triangles,
            self.center,
        );
        // The samples' own volumes, at the interval's ends.
        self.check_sample(c[0])?;
        self.check_sample((c[0] + c[1]) + (c[2] + c[3]))?;
        self.measure_ms += now_ms() - started;
        Ok(worst_on_interval(c, self.reference))
    }

    /// Nothing silently wrong: a solved sample that misses the volume is an error.
    fn check_sample(&mut self, volume: f64) -> Result<()> {
        let e = ((volume - self.reference) / self.reference).abs();
        if self.preserving && (e.is_nan() || e > 1e-9) {
            return Err(Error::Internal(format!(
                "a baked sample misses the volume by {e:.3e} (relative)"
            )));
        }
        self.worst_sample_error = self.worst_sample_error.max(e);
        Ok(())
    }

    /// The solved frames (one position per surface vertex each), with their times, target
    /// names and the report (without the writing: `write_ms` and `bytes` are 0). Steps to the
    /// end first if the caller has not.
    pub fn into_frames(self) -> Result<BakedFrames> {
        Ok(self.into_parts()?.1)
    }

    /// Steps to the end; the asset and the frames.
    fn into_parts(mut self) -> Result<(A, BakedFrames)> {
        while self.step()? {}
        let (mut worst_blend_error, mut worst_blend_time) = (0.0, self.samples[0].time);
        for (i, &(e, t)) in self.blends.iter().enumerate() {
            if e > worst_blend_error {
                worst_blend_error = e;
                let (t0, t1) = (self.samples[i].time, self.samples[i + 1].time);
                worst_blend_time = t0 + t * (t1 - t0);
            }
        }
        let times: Vec<f64> = self.samples.iter().map(|s| s.time).collect();
        let names = self
            .samples
            .iter()
            .map(|s| match s.key {
                Some(k) => format!("key {k} @ {:.3} s", s.time),
                None => format!("{:.3} s", s.time),
            })
            .collect();
        let frames = BakedFrames {
            report: BakeReport {
                keys: self.take.keys.len(),
                samples: self.samples.len(),
                times: times.clone(),
                reference_volume: self.reference,
                worst_sample_error: self.worst_sample_error,
                worst_blend_error,
                worst_blend_time,
                folded_samples: self.folded_samples,
                solve_ms: self.solve_ms,
                measure_ms: self.measure_ms,
                write_ms: 0.0,
                bytes: 0,
            },
            times,
            names,
            frames: self.frames,
        };
        Ok((self.asset, frames))
    }

    /// Steps to the end and writes the file (glTF or GLB).
    pub fn finish(self, format: MeshFormat) -> Result<Baked> {
        check_format(format)?;
        let name = self.take.name.clone();
        let (asset, mut baked) = self.into_parts()?;
        let started = now_ms();
        let bytes = asset.as_ref().write_animation_bytes(
            &baked.frames,
            &baked.times,
            &baked.names,
            &name,
            format,
        )?;
        baked.report.write_ms = now_ms() - started;
        baked.report.bytes = bytes.len();
        Ok(Baked {
            bytes,
            report: baked.report,
        })
    }
}

/// A bake's solved frames, before any file is written ([`Baking::into_frames`]).
pub struct BakedFrames {
    /// Each sample's positions, one per surface vertex (the welded mesh the deformer sees).
    pub frames: Vec<Vec<DVec3>>,
    /// Each sample's time, seconds, increasing.
    pub times: Vec<f64>,
    /// Each sample's target name (`key 2 @ 1.000 s`, or `0.500 s` for an in-between).
    pub names: Vec<String>,
    /// What was measured (`write_ms` and `bytes` 0).
    pub report: BakeReport,
}

/// `e` as an error of the key (or in-between frame) it happened at, its own code kept in
/// the message.
fn at(s: &Sample, e: Error) -> Error {
    let what = match s.key {
        Some(k) => format!("keys[{k}]"),
        None => format!("in-between frame at {} s", s.time),
    };
    Error::arg(what, format!("{} ({}) at {} s", e, e.code(), s.time))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::primitives::icosphere;

    #[test]
    fn the_blend_cubic_is_the_volume_of_the_blended_mesh_and_its_worst_is_the_grids_worst() {
        let mesh = icosphere(6, 1.0, DVec3::new(0.3, -0.1, 0.2));
        let b: Vec<DVec3> = mesh
            .positions
            .iter()
            .map(|p| {
                DVec3::new(
                    p.x * 1.3 + 0.2 * p.y * p.y,
                    p.y / 1.3,
                    p.z + 0.3 * p.x * p.z,
                )
            })
            .collect();
        let center = mesh.centroid();
        let c = blend_cubic(&mesh.positions, &b, &mesh.triangles, center);
        // Its ends are the two shapes' volumes (the samples' own check).
        for (end, shape) in [(c[0], &mesh.positions), ((c[0] + c[1]) + (c[2] + c[3]), &b)] {
            let direct = signed_volume(shape, &mesh.triangles, center);
            assert!(
                (end - direct).abs() <= 1e-13 * direct.abs(),
                "{end} vs {direct}"
            );
        }
        let blended = |s: f64| -> Vec<DVec3> {
            mesh.positions
                .iter()
                .zip(&b)
                .map(|(p, q)| p.lerp(*q, s))
                .collect()
        };
        let reference = mesh.signed_volume();
        let mut grid_worst: f64 = 0.0;
        for i in 0..=200 {
            let s = f64::from(i) / 200.0;
            let direct = signed_volume(&blended(s), &mesh.triangles, center);
            let cubic = c[0] + s * (c[1] + s * (c[2] + s * c[3]));
            assert!(
                (cubic - direct).abs() <= 1e-12 * direct.abs(),
                "s = {s}: {cubic} vs {direct}"
            );
            grid_worst = grid_worst.max(((direct - reference) / reference).abs());
        }
        let (worst, at) = worst_on_interval(c, reference);
        assert!(worst >= grid_worst * (1.0 - 1e-9), "{worst} < {grid_worst}");
        assert!(
            worst <= grid_worst * 1.01,
            "{worst} vs {grid_worst} at {at}"
        );
    }
}
