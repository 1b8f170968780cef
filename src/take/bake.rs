//! Baking a [`Take`]: every sample solved exactly, written as morph targets and an animation,
//! and the volume of what a player draws measured.

use glam::DVec3;
use serde::Serialize;

use super::{MAX_SAMPLES, Take};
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
/// the derivative vanishes), not sampled. Chunked as the corrector's loops are: the same sums
/// for every thread count.
fn blend_cubic(a: &[DVec3], b: &[DVec3], triangles: &[[u32; 3]], center: DVec3) -> [f64; 4] {
    let partials = crate::par::map_chunks(triangles.len(), |range| {
        let mut c = [0.0f64; 4];
        for t in &triangles[range] {
            let [p0, p1, p2] = t.map(|i| a[i as usize] - center);
            let [d0, d1, d2] = t.map(|i| b[i as usize] - a[i as usize]);
            c[0] += p0.dot(p1.cross(p2));
            c[1] += d0.dot(p1.cross(p2)) + p0.dot(d1.cross(p2)) + p0.dot(p1.cross(d2));
            c[2] += p0.dot(d1.cross(d2)) + d0.dot(p1.cross(d2)) + d0.dot(d1.cross(p2));
            c[3] += d0.dot(d1.cross(d2));
        }
        c
    });
    let mut c = [0.0; 4];
    for p in partials {
        for k in 0..4 {
            c[k] += p[k] / 6.0;
        }
    }
    c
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
pub fn bake(
    asset: &Asset,
    take: &Take,
    lattice: &Lattice,
    correction: &Correction,
    format: MeshFormat,
) -> Result<Baked> {
    if !matches!(format, MeshFormat::Gltf | MeshFormat::Glb) {
        return Err(Error::UnsupportedFormat(format!(
            "a take is baked to glTF (.glb or .gltf), not {}",
            format.name()
        )));
    }
    let mut samples = take.samples(lattice)?;
    let mesh = asset.surface();
    // Each sample is a morph target of every stored vertex (positions and normals).
    let per_sample = asset.stored().vertex_count().max(1) as u64 * 24;
    let bytes = samples.len() as u64 * per_sample;
    let byte_limit = u64::from(u32::MAX) / 2;
    if bytes > byte_limit {
        return Err(Error::arg(
            "keys",
            format!(
                "{} samples of {} stored vertices need ~{} MB of morph targets, more than \
                 glTF's buffer can hold ({} MB): lower the rate or shorten the take",
                samples.len(),
                asset.stored().vertex_count(),
                bytes >> 20,
                byte_limit >> 20
            ),
        ));
    }

    let started = now_ms();
    let mut deformer = Deformer::new(mesh, lattice)?;
    let mut folded_samples = 0;
    let mut solve = |s: &super::Sample| -> Result<Vec<DVec3>> {
        let solution = deformer
            .solve(&s.lattice, correction)
            .map_err(|e| at(s, e))?;
        if !deformer.fold_check(&solution.lattice)?.folded.is_empty() {
            folded_samples += 1;
        }
        Ok(solution.positions)
    };
    let mut frames = samples.iter().map(&mut solve).collect::<Result<Vec<_>>>()?;
    let mut solve_ms = now_ms() - started;

    let started = now_ms();
    let center = mesh.centroid();
    let volume = |p: &[DVec3]| signed_volume(p, &mesh.triangles, center);
    let reference = correction
        .reference_volume
        .unwrap_or_else(|| volume(&mesh.positions));
    let error = |v: f64| ((v - reference) / reference).abs();
    let preserving = !correction.axes.is_empty();
    // Nothing silently wrong: a solved sample that misses the volume is an error.
    let checked = |e: f64| {
        if preserving && (e.is_nan() || e > 1e-9) {
            return Err(Error::Internal(format!(
                "a baked sample misses the volume by {e:.3e} (relative)"
            )));
        }
        Ok(e)
    };
    let mut worst_sample_error = 0.0f64;
    for f in &frames {
        worst_sample_error = worst_sample_error.max(checked(error(volume(f)))?);
    }
    // The blend between samples i and i + 1: its worst error over the interval, and where.
    let blend = |a: &[DVec3], b: &[DVec3]| -> (f64, f64) {
        worst_on_interval(blend_cubic(a, b, &mesh.triangles, center), reference)
    };
    let mut blends: Vec<(f64, f64)> = frames.windows(2).map(|w| blend(&w[0], &w[1])).collect();
    let measure_ms = now_ms() - started;

    // Halve the intervals whose blend misses by more than the tolerance (volume-preserving
    // takes only: without preservation the volume is not kept anywhere), up to 16 times the
    // rate's samples, MAX_SAMPLES, and what glTF's buffer holds. Counted as solving time.
    let limit = MAX_SAMPLES
        .min(samples.len().max(1) * 16)
        .min((byte_limit / per_sample) as usize);
    while preserving && take.tolerance > 0.0 && samples.len() < limit {
        let over: Vec<usize> = (0..blends.len())
            .filter(|&i| blends[i].0 > take.tolerance)
            .collect();
        if over.is_empty() {
            break;
        }
        let started = now_ms();
        for &i in over.iter().rev().take(limit - samples.len()) {
            let time = 0.5 * (samples[i].time + samples[i + 1].time);
            let k = take.interval_of(time);
            let sample = super::Sample {
                time,
                key: None,
                lattice: take.pose_between(lattice, k, time),
            };
            let frame = solve(&sample)?;
            worst_sample_error = worst_sample_error.max(checked(error(volume(&frame)))?);
            samples.insert(i + 1, sample);
            frames.insert(i + 1, frame);
            blends[i] = blend(&frames[i], &frames[i + 1]);
            let next = blend(&frames[i + 1], &frames[i + 2]);
            blends.insert(i + 1, next);
        }
        solve_ms += now_ms() - started;
    }
    let (mut worst_blend_error, mut worst_blend_time) = (0.0, samples[0].time);
    for (i, &(e, t)) in blends.iter().enumerate() {
        if e > worst_blend_error {
            worst_blend_error = e;
            worst_blend_time = samples[i].time + t * (samples[i + 1].time - samples[i].time);
        }
    }

    let started = now_ms();
    let times: Vec<f64> = samples.iter().map(|s| s.time).collect();
    let names: Vec<String> = samples
        .iter()
        .map(|s| match s.key {
            Some(k) => format!("key {k} @ {:.3} s", s.time),
            None => format!("{:.3} s", s.time),
        })
        .collect();
    let bytes = asset.write_animation_bytes(&frames, &times, &names, &take.name, format)?;
    let write_ms = now_ms() - started;
    Ok(Baked {
        report: BakeReport {
            keys: take.keys.len(),
            samples: samples.len(),
            times,
            reference_volume: reference,
            worst_sample_error,
            worst_blend_error,
            worst_blend_time,
            folded_samples,
            solve_ms,
            measure_ms,
            write_ms,
            bytes: bytes.len(),
        },
        bytes,
    })
}

/// `e` as an error of the key (or in-between frame) it happened at, its own code kept in
/// the message.
fn at(s: &super::Sample, e: Error) -> Error {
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
