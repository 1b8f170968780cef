//! The `.take.json` file format (version 1).
//!
//! ```json
//! {"format": "isovol.take", "version": 1, "name": "Twist", "rate": 30,
//!  "lattice": {"basis": "bspline", "degree": [3,3,3], "dims": [4,4,4], "frame": {...}, "points": [...]},
//!  "keys": [
//!    {"time": 0},
//!    {"time": 1, "presets": [{"preset": "twist", "axis": "y", "amount": 90}]},
//!    {"time": 2, "points": [[x,y,z], ...]}
//!  ]}
//! ```
//!
//! - `format` and `version` are required: `"isovol.take"` and `1`.
//! - `name`: the animation's name in the baked file (default `"isovol take"`).
//! - `rate`: in-between samples per second, 0 to 1000 (default 30; 0 bakes the keys only).
//! - `tolerance`: the worst relative volume error a player's linear blend of two neighbouring
//!   samples may have, in [0, 1) (default 1e-4): a bake halves the intervals that miss by more
//!   (0: the rate's samples only).
//! - `lattice`: a `.lattice.json` object ([`crate::ffd::json`]): the lattice the keys pose,
//!   its points the pose of a key that gives none. Without it the lattice is fitted to the
//!   asset as `isovol deform` fits one.
//! - `keys`: at least one; `time` in seconds, ≥ 0 and increasing; at most one of `points`
//!   (every control point, node order) and `presets` (applied in order to the lattice's
//!   points; `preset` twist, bend, taper or squash, `axis` x, y or z, `amount` in degrees or
//!   as a factor).
//!
//! Unknown fields are refused; errors name the field (`keys[2].points`). Numbers are written in
//! shortest round-trip form, so a take survives write → read bit-exactly.

use glam::DVec3;
use serde::{Deserialize, Serialize};

use super::{DEFAULT_RATE, DEFAULT_TOLERANCE, Key, Pose, PresetStep, Take};
use crate::ffd::json as lattice_json;
use crate::ffd::presets::Preset;
use crate::{Axis, Error, Result};

/// The value of the `format` field.
pub const FORMAT: &str = "isovol.take";

/// The format version this crate reads and writes.
pub const VERSION: u32 = 1;

/// Limit on a take file's size.
pub const MAX_TAKE_JSON_BYTES: usize = 64 << 20;

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct TakeFile {
    format: String,
    version: u32,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    name: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    rate: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    tolerance: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    lattice: Option<serde_json::Value>,
    keys: Vec<KeyFile>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct KeyFile {
    time: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    points: Option<Vec<[f64; 3]>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    presets: Option<Vec<PresetFile>>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct PresetFile {
    preset: Preset,
    axis: String,
    amount: f64,
}

/// Parses a take file. Its keys are checked against its lattice when it is baked
/// ([`Take::check`]); the format, fields and axes here.
pub fn from_json(text: &str) -> Result<Take> {
    let parse = |message: String| Error::parse("take JSON", message);
    if text.len() > MAX_TAKE_JSON_BYTES {
        return Err(parse(format!(
            "{} bytes exceed the limit of {MAX_TAKE_JSON_BYTES}",
            text.len()
        )));
    }
    let file: TakeFile = serde_json::from_str(text).map_err(|e| parse(e.to_string()))?;
    if file.format != FORMAT {
        return Err(parse(format!(
            "format is {:?}, not {FORMAT:?}",
            file.format
        )));
    }
    if file.version != VERSION {
        return Err(parse(format!(
            "version {} is not supported (this build reads version {VERSION})",
            file.version
        )));
    }
    let lattice = match &file.lattice {
        None => None,
        Some(v) => Some(
            lattice_json::from_json(&v.to_string()).map_err(|e| parse(format!("lattice: {e}")))?,
        ),
    };
    let mut keys = Vec::with_capacity(file.keys.len());
    for (k, key) in file.keys.into_iter().enumerate() {
        let pose = match (key.points, key.presets) {
            (Some(_), Some(_)) => {
                return Err(parse(format!(
                    "keys[{k}] has both points and presets; give one"
                )));
            }
            (Some(points), None) => Pose::Points(points.into_iter().map(DVec3::from).collect()),
            (None, Some(presets)) => {
                let mut steps = Vec::with_capacity(presets.len());
                for (i, p) in presets.into_iter().enumerate() {
                    let mut chars = p.axis.chars();
                    let axis = match (chars.next().and_then(Axis::from_char), chars.next()) {
                        (Some(a), None) => a,
                        _ => {
                            return Err(parse(format!(
                                "keys[{k}].presets[{i}].axis {:?} is not x, y or z",
                                p.axis
                            )));
                        }
                    };
                    steps.push(PresetStep {
                        preset: p.preset,
                        axis,
                        amount: p.amount,
                    });
                }
                Pose::Presets(steps)
            }
            (None, None) => Pose::Lattice,
        };
        keys.push(Key {
            time: key.time,
            pose,
        });
    }
    Ok(Take {
        name: file.name.unwrap_or_else(|| "isovol take".into()),
        rate: file.rate.unwrap_or(DEFAULT_RATE),
        tolerance: file.tolerance.unwrap_or(DEFAULT_TOLERANCE),
        lattice,
        keys,
    })
}

/// Writes a take file.
pub fn to_json(take: &Take) -> String {
    let axis = |a: Axis| ["x", "y", "z"][a.index()].to_string();
    let file = TakeFile {
        format: FORMAT.into(),
        version: VERSION,
        name: Some(take.name.clone()),
        rate: Some(take.rate),
        tolerance: Some(take.tolerance),
        lattice: take
            .lattice
            .as_ref()
            .and_then(|l| serde_json::from_str(&lattice_json::to_json(l)).ok()),
        keys: take
            .keys
            .iter()
            .map(|k| {
                let (points, presets) = match &k.pose {
                    Pose::Lattice => (None, None),
                    Pose::Points(p) => (Some(p.iter().map(|v| v.to_array()).collect()), None),
                    Pose::Presets(s) => (
                        None,
                        Some(
                            s.iter()
                                .map(|s| PresetFile {
                                    preset: s.preset,
                                    axis: axis(s.axis),
                                    amount: s.amount,
                                })
                                .collect(),
                        ),
                    ),
                };
                KeyFile {
                    time: k.time,
                    points,
                    presets,
                }
            })
            .collect(),
    };
    serde_json::to_string(&file).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    const TWIST: &str = r#"{"format": "isovol.take", "version": 1, "rate": 10,
        "keys": [{"time": 0}, {"time": 1.5, "presets": [{"preset": "twist", "axis": "y", "amount": 90}]}]}"#;

    #[test]
    fn a_take_survives_write_and_read_bit_exactly() {
        let take = from_json(TWIST).unwrap();
        assert_eq!(take.rate, 10.0);
        assert_eq!(take.keys.len(), 2);
        assert_eq!(from_json(&to_json(&take)).unwrap(), take);
    }

    #[test]
    fn bad_files_are_refused_naming_the_field() {
        let bad = |text: &str| from_json(text).unwrap_err().to_string();
        assert!(bad(&TWIST.replace("isovol.take", "other")).contains("format"));
        assert!(bad(&TWIST.replace("\"version\": 1", "\"version\": 2")).contains("version 2"));
        assert!(
            bad(&TWIST.replace("\"axis\": \"y\"", "\"axis\": \"q\""))
                .contains("keys[1].presets[0].axis")
        );
        assert!(bad(&TWIST.replace("\"time\": 0}", "\"time\": 0, \"spin\": 1}")).contains("spin"));
        assert!(
            bad(&TWIST.replace(
                "\"time\": 0}",
                "\"time\": 0, \"points\": [], \"presets\": []}"
            ))
            .contains("keys[0]")
        );
        assert!(
            bad(&TWIST.replace(
                "\"rate\": 10,",
                "\"rate\": 10, \"lattice\": {\"dims\": [1,1,1]},"
            ))
            .contains("lattice")
        );
    }
}
