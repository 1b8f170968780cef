//! The `.lattice.json` file format.
//!
//! ```json
//! {"basis": "bspline", "degree": [3,3,3], "knots": "uniform", "dims": [4,4,4],
//!  "frame": {"origin": [0,0,0], "axes": [[1,0,0],[0,1,0],[0,0,1]], "size": [1,1,1]},
//!  "points": [[x,y,z], ...]}
//! ```
//!
//! `points` are world-space control points, node `(i,j,k)` at index `i + nu*(j + nv*k)`.
//! `knots` is `"uniform"` or `"clamped"` (default `"uniform"`; ignored for `"bernstein"`, whose
//! `degree` must be `dims - 1`). Unknown fields are refused. Numbers are written in shortest
//! round-trip form, so a lattice survives write → read bit-exactly.

use glam::DVec3;
use serde::{Deserialize, Serialize};

use super::{Frame, Lattice};
use crate::spline::{BasisFamily, BasisKind, KnotKind};
use crate::{Error, Result};

/// Limit on a lattice file's size (64³ points of three numbers fit comfortably).
pub const MAX_LATTICE_JSON_BYTES: usize = 64 << 20;

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct FrameFile {
    origin: [f64; 3],
    axes: [[f64; 3]; 3],
    size: [f64; 3],
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct LatticeFile {
    basis: BasisFamily,
    degree: [usize; 3],
    #[serde(default, skip_serializing_if = "Option::is_none")]
    knots: Option<KnotKind>,
    dims: [usize; 3],
    frame: FrameFile,
    points: Vec<[f64; 3]>,
}

/// Parses a lattice file. Errors name the offending field.
pub fn from_json(text: &str) -> Result<Lattice> {
    if text.len() > MAX_LATTICE_JSON_BYTES {
        return Err(Error::parse(
            "lattice JSON",
            format!(
                "{} bytes exceed the limit of {MAX_LATTICE_JSON_BYTES}",
                text.len()
            ),
        ));
    }
    let file: LatticeFile =
        serde_json::from_str(text).map_err(|e| Error::parse("lattice JSON", e.to_string()))?;
    let kind = BasisKind::of(file.basis, file.knots.unwrap_or_default());
    for (a, &n) in file.dims.iter().enumerate() {
        if !(crate::spline::MIN_POINTS..=crate::spline::MAX_POINTS).contains(&n) {
            return Err(Error::lattice(
                format!("dims[{a}]"),
                format!("{n} control points; each axis takes 2..=64"),
            ));
        }
    }
    let frame = Frame {
        origin: DVec3::from_array(file.frame.origin),
        axes: file.frame.axes.map(DVec3::from_array),
        size: DVec3::from_array(file.frame.size),
    };
    let mut lattice = Lattice::new(frame, file.dims, kind, file.degree)?;
    let points: Vec<DVec3> = file.points.iter().map(|p| DVec3::from_array(*p)).collect();
    lattice.set_points(&points)?;
    Ok(lattice)
}

/// Writes a lattice file (pretty-printed, one point per line).
pub fn to_json(lattice: &Lattice) -> String {
    let frame = lattice.frame();
    let file = LatticeFile {
        basis: lattice.kind().family(),
        degree: lattice.degree(),
        knots: lattice.kind().knots(),
        dims: lattice.dims(),
        frame: FrameFile {
            origin: frame.origin.to_array(),
            axes: frame.axes.map(|a| a.to_array()),
            size: frame.size.to_array(),
        },
        points: lattice.points().iter().map(|p| p.to_array()).collect(),
    };
    // Compact points, readable header: serialize compactly, then break lines between points.
    let text = serde_json::to_string(&file).unwrap_or_default();
    text.replace("],[", "],\n  [")
        .replace("\"points\":[[", "\"points\":[\n  [")
}
