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

/// Where in each interval between two samples the linear blend's volume is measured.
pub const BLEND_PROBES: [f64; 3] = [0.25, 0.5, 0.75];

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
    /// player draws between their times (probed at [`BLEND_PROBES`] of each interval).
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
    // The blend between samples i and i + 1: its worst error over the probes, and where.
    let mut scratch = vec![DVec3::ZERO; mesh.positions.len()];
    let mut blend = |a: &[DVec3], b: &[DVec3]| -> (f64, f64) {
        let mut worst = (0.0, 0.5);
        for t in BLEND_PROBES {
            for ((x, p), q) in scratch.iter_mut().zip(a).zip(b) {
                *x = p.lerp(*q, t);
            }
            let e = error(volume(&scratch));
            if e > worst.0 {
                worst = (e, t);
            }
        }
        worst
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
