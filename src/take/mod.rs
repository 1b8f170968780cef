//! Takes: a deformation over time, baked to a glTF animation.
//!
//! A [`Take`] is a list of [`Key`]s, each a time and a pose of one lattice: its control points
//! as given, presets applied to the take's lattice, or that lattice as it is. [`Take::samples`]
//! turns the keys into the frames a bake solves: every key, and between two keys as many
//! in-between frames as the sample rate asks for (default [`DEFAULT_RATE`] per second). An
//! in-between pose is the two keys' preset amounts interpolated linearly when both keys apply
//! the same presets along the same axes (a twist halfway is a twist by half the angle), and
//! their control points interpolated linearly otherwise.
//!
//! [`bake`](bake::bake) solves every sample exactly, as a frame is solved, and writes the asset
//! with one morph target per sample and an animation whose `weights` channel shows sample `k`
//! at its time. A player blends two neighbouring targets linearly between their times; that
//! blend is not exactly volume-preserving, so the bake measures it (the worst relative volume
//! error of the blend between any two samples) and reports it beside the samples' own errors.
//!
//! The file format, `.take.json`, is in [`json`].

pub mod bake;
pub mod json;

use glam::DVec3;

use crate::ffd::Lattice;
use crate::ffd::presets::Preset;
use crate::{Axis, Error, Result};

/// Samples per second between keys unless a take says otherwise.
pub const DEFAULT_RATE: f64 = 30.0;

/// The worst relative volume error a player's blend between two samples may have unless a
/// take says otherwise: intervals whose blend misses by more get samples in between.
pub const DEFAULT_TOLERANCE: f64 = 1e-4;

/// At most this many keys in a take.
pub const MAX_KEYS: usize = 10_000;

/// At most this many samples (keys and in-betweens) in a bake: each is a morph target, and the
/// animation's weights grow with the square of their number (one weight per target per key).
pub const MAX_SAMPLES: usize = 1_200;

/// A deformation over time (see the [module docs](self)).
#[derive(Debug, Clone, PartialEq)]
pub struct Take {
    /// The animation's name in the written file.
    pub name: String,
    /// In-between samples per second (0: the keys only).
    pub rate: f64,
    /// The worst relative volume error allowed in a player's linear blend of two neighbouring
    /// samples: a bake halves an interval whose blend misses by more, until none does or
    /// [`MAX_SAMPLES`] are reached (0: no refinement, the rate's samples only).
    pub tolerance: f64,
    /// The lattice the keys pose (its frame, basis and control-point count), with the points a
    /// key without its own starts from; `None`: a lattice fitted to the asset.
    pub lattice: Option<Lattice>,
    /// The keys, in increasing time.
    pub keys: Vec<Key>,
}

/// One key of a [`Take`].
#[derive(Debug, Clone, PartialEq)]
pub struct Key {
    /// Seconds from the animation's start (≥ 0, increasing from key to key).
    pub time: f64,
    /// The lattice at that time.
    pub pose: Pose,
}

/// How a [`Key`] poses the take's lattice.
#[derive(Debug, Clone, PartialEq)]
pub enum Pose {
    /// The take's lattice as it is.
    Lattice,
    /// These control points (world space, in the lattice's node order).
    Points(Vec<DVec3>),
    /// These presets applied in order to the take's lattice points.
    Presets(Vec<PresetStep>),
}

/// One preset of a [`Pose::Presets`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PresetStep {
    /// Which preset.
    pub preset: Preset,
    /// The box axis it acts along.
    pub axis: Axis,
    /// Its amount (degrees for twist and bend, a factor for taper and squash).
    pub amount: f64,
}

/// One frame a bake solves.
#[derive(Debug, Clone)]
pub struct Sample {
    /// Seconds from the start.
    pub time: f64,
    /// The key it is (`None`: an in-between frame).
    pub key: Option<usize>,
    /// The lattice to solve.
    pub lattice: Lattice,
}

impl Take {
    /// A take of `keys` with the default name and rate, on a fitted lattice.
    pub fn new(keys: Vec<Key>) -> Take {
        Take {
            name: "isovol take".into(),
            rate: DEFAULT_RATE,
            tolerance: DEFAULT_TOLERANCE,
            lattice: None,
            keys,
        }
    }

    /// The demo page's *Bounce*: a squash along `y` of `1.12 − 0.35·|sin(1.2πt)|`, keyed at
    /// `rate` per second for `seconds` (one bounce is 1/1.2 s).
    pub fn bounce(seconds: f64, rate: f64) -> Result<Take> {
        check_rate(rate, "rate")?;
        if !(seconds.is_finite() && seconds > 0.0) {
            return Err(Error::arg(
                "duration",
                format!("{seconds} is not a positive time"),
            ));
        }
        let steps = (seconds * rate.max(1.0)).ceil().max(1.0) as usize;
        if steps + 1 > MAX_SAMPLES {
            return Err(too_many_samples(steps + 1));
        }
        let keys = (0..=steps)
            .map(|k| {
                let t = seconds * k as f64 / steps as f64;
                let s = 1.12 - 0.35 * (std::f64::consts::PI * 1.2 * t).sin().abs();
                Key {
                    time: t,
                    pose: Pose::Presets(vec![PresetStep {
                        preset: Preset::Squash,
                        axis: Axis::V,
                        amount: s,
                    }]),
                }
            })
            .collect();
        Ok(Take {
            name: "Bounce".into(),
            rate: 0.0,
            tolerance: DEFAULT_TOLERANCE,
            lattice: None,
            keys,
        })
    }

    /// Checks the keys against the lattice they pose: at least one key, times finite, ≥ 0 and
    /// increasing, points as many as the lattice's nodes and finite, amounts finite. Errors
    /// name the key and field (`keys[3].time`).
    pub fn check(&self, lattice: &Lattice) -> Result<()> {
        check_rate(self.rate, "rate")?;
        if !(self.tolerance.is_finite() && (0.0..1.0).contains(&self.tolerance)) {
            return Err(Error::arg(
                "tolerance",
                format!(
                    "{} is not a relative volume error in [0, 1)",
                    self.tolerance
                ),
            ));
        }
        if self.keys.is_empty() {
            return Err(Error::arg("keys", "a take needs at least one key"));
        }
        if self.keys.len() > MAX_KEYS {
            return Err(Error::arg(
                "keys",
                format!(
                    "{} keys, more than the limit of {MAX_KEYS}",
                    self.keys.len()
                ),
            ));
        }
        let mut previous: Option<f64> = None;
        for (k, key) in self.keys.iter().enumerate() {
            let t = key.time;
            if !(t.is_finite() && t >= 0.0) {
                return Err(Error::arg(
                    format!("keys[{k}].time"),
                    format!("{t} is not a time ≥ 0 (seconds)"),
                ));
            }
            if let Some(p) = previous
                && t <= p
            {
                return Err(Error::arg(
                    format!("keys[{k}].time"),
                    format!(
                        "{t} is not after keys[{}].time {p}: times must increase",
                        k - 1
                    ),
                ));
            }
            previous = Some(t);
            match &key.pose {
                Pose::Lattice => {}
                Pose::Points(points) => {
                    if points.len() != lattice.node_count() {
                        return Err(Error::arg(
                            format!("keys[{k}].points"),
                            format!(
                                "{} points for a lattice of {} nodes ({:?})",
                                points.len(),
                                lattice.node_count(),
                                lattice.dims()
                            ),
                        ));
                    }
                    if let Some(i) = points.iter().position(|p| !p.is_finite()) {
                        return Err(Error::arg(
                            format!("keys[{k}].points[{i}]"),
                            format!("{:?} is not finite", points[i].to_array()),
                        ));
                    }
                }
                Pose::Presets(steps) => {
                    if let Some(i) = steps.iter().position(|s| !s.amount.is_finite()) {
                        return Err(Error::arg(
                            format!("keys[{k}].presets[{i}].amount"),
                            format!("{} is not finite", steps[i].amount),
                        ));
                    }
                }
            }
        }
        let count = self.sample_count();
        if count > MAX_SAMPLES {
            return Err(too_many_samples(count));
        }
        Ok(())
    }

    /// How many samples [`Take::samples`] gives.
    pub fn sample_count(&self) -> usize {
        self.keys.len()
            + self
                .keys
                .windows(2)
                .map(|w| self.inbetweens(w[0].time, w[1].time))
                .sum::<usize>()
    }

    /// In-between samples from `a` to `b`: the interval split into steps of at most `1/rate`.
    fn inbetweens(&self, a: f64, b: f64) -> usize {
        if self.rate <= 0.0 {
            return 0;
        }
        // A tolerance keeps a whole number of steps from gaining one to rounding.
        let steps = ((b - a) * self.rate - 1e-9).ceil().max(1.0);
        (steps.min(MAX_SAMPLES as f64) as usize).saturating_sub(1)
    }

    /// The frames to solve, in time order: every key, with the in-betweens the rate asks for
    /// (see the [module docs](self)). `lattice` is the take's own lattice or the fitted one.
    pub fn samples(&self, lattice: &Lattice) -> Result<Vec<Sample>> {
        self.check(lattice)?;
        let mut out = Vec::with_capacity(self.sample_count());
        for (k, key) in self.keys.iter().enumerate() {
            out.push(Sample {
                time: key.time,
                key: Some(k),
                lattice: pose(lattice, &key.pose),
            });
            let Some(next) = self.keys.get(k + 1) else {
                break;
            };
            let n = self.inbetweens(key.time, next.time) + 1;
            for i in 1..n {
                let time = key.time + (next.time - key.time) * (i as f64 / n as f64);
                out.push(Sample {
                    time,
                    key: None,
                    lattice: self.pose_between(lattice, k, time),
                });
            }
        }
        Ok(out)
    }

    /// The lattice at `time`, between keys `k` and `k + 1` (see the [module docs](self)).
    pub(crate) fn pose_between(&self, lattice: &Lattice, k: usize, time: f64) -> Lattice {
        let (a, b) = (&self.keys[k], &self.keys[k + 1]);
        let s = ((time - a.time) / (b.time - a.time)).clamp(0.0, 1.0);
        match (&a.pose, &b.pose) {
            (Pose::Presets(x), Pose::Presets(y)) if same_presets(x, y) => {
                let steps: Vec<PresetStep> = x
                    .iter()
                    .zip(y)
                    .map(|(p, q)| PresetStep {
                        amount: p.amount + (q.amount - p.amount) * s,
                        ..*p
                    })
                    .collect();
                pose(lattice, &Pose::Presets(steps))
            }
            _ => {
                let mut l = pose(lattice, &a.pose);
                let to = pose(lattice, &b.pose);
                for (p, q) in l.points_mut().iter_mut().zip(to.points()) {
                    *p = p.lerp(*q, s);
                }
                l
            }
        }
    }

    /// The key interval `time` lies in (`k` with `keys[k].time ≤ time < keys[k + 1].time`).
    pub(crate) fn interval_of(&self, time: f64) -> usize {
        let after = self.keys.partition_point(|k| k.time <= time);
        after.clamp(1, self.keys.len().max(2) - 1) - 1
    }
}

/// `lattice` posed as `pose` says.
fn pose(lattice: &Lattice, pose: &Pose) -> Lattice {
    let mut l = lattice.clone();
    match pose {
        Pose::Lattice => {}
        Pose::Points(points) => l.points_mut().copy_from_slice(points),
        Pose::Presets(steps) => {
            for s in steps {
                s.preset.apply(&mut l, s.axis, s.amount);
            }
        }
    }
    l
}

/// Whether two keys apply the same presets along the same axes (their amounts may differ).
fn same_presets(a: &[PresetStep], b: &[PresetStep]) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(x, y)| x.preset == y.preset && x.axis == y.axis)
}

fn check_rate(rate: f64, field: &str) -> Result<()> {
    if !(rate.is_finite() && (0.0..=1000.0).contains(&rate)) {
        return Err(Error::arg(
            field,
            format!("{rate} is not a sample rate from 0 to 1000 per second"),
        ));
    }
    Ok(())
}

fn too_many_samples(count: usize) -> Error {
    Error::arg(
        "keys",
        format!(
            "the take needs {count} samples (keys and in-betweens at its rate), more than the \
             limit of {MAX_SAMPLES}: lower the rate or shorten the take"
        ),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ffd::LatticeOptions;

    fn lattice() -> Lattice {
        Lattice::fit(DVec3::ZERO, DVec3::ONE, &LatticeOptions::default()).unwrap()
    }

    fn twist(time: f64, amount: f64) -> Key {
        Key {
            time,
            pose: Pose::Presets(vec![PresetStep {
                preset: Preset::Twist,
                axis: Axis::W,
                amount,
            }]),
        }
    }

    #[test]
    fn samples_split_each_interval_into_steps_of_at_most_one_over_the_rate() {
        let take = Take::new(vec![twist(0.0, 0.0), twist(1.0, 90.0), twist(1.05, 90.0)]);
        let times: Vec<f64> = take
            .samples(&lattice())
            .unwrap()
            .iter()
            .map(|s| s.time)
            .collect();
        // 30 steps over the first second, 2 over the next 0.05 s.
        assert_eq!(times.len(), 31 + 2);
        for w in times.windows(2) {
            assert!(w[1] > w[0] && w[1] - w[0] <= 1.0 / 30.0 + 1e-12, "{w:?}");
        }
    }

    #[test]
    fn an_inbetween_of_two_twists_is_the_twist_by_the_interpolated_angle() {
        let take = Take::new(vec![twist(0.0, 0.0), twist(1.0, 90.0)]);
        let l = lattice();
        let samples = take.samples(&l).unwrap();
        let half = samples
            .iter()
            .find(|s| (s.time - 0.5).abs() < 1e-12)
            .unwrap();
        let mut expected = l.clone();
        crate::ffd::presets::twist(&mut expected, Axis::W, 45.0);
        assert_eq!(half.lattice.points(), expected.points());
        assert_eq!(half.key, None);
    }

    #[test]
    fn keys_out_of_order_or_not_finite_are_refused_naming_the_key() {
        let l = lattice();
        let bad = |keys: Vec<Key>| Take::new(keys).check(&l).unwrap_err().to_string();
        assert!(bad(vec![twist(1.0, 0.0), twist(1.0, 5.0)]).contains("keys[1].time"));
        assert!(bad(vec![twist(f64::NAN, 0.0)]).contains("keys[0].time"));
        assert!(bad(vec![twist(0.0, f64::INFINITY)]).contains("keys[0].presets[0].amount"));
        let short = Key {
            time: 0.0,
            pose: Pose::Points(vec![DVec3::ZERO; 3]),
        };
        assert!(bad(vec![short]).contains("keys[0].points"));
        assert!(bad(vec![]).contains("keys"));
        assert!(bad(vec![twist(0.0, 0.0), twist(100.0, 1.0)]).contains("limit of 1200"));
    }
}
