//! The `.surface.json` format.
//!
//! ```json
//! {"format": "isovol-surface", "version": 1,
//!  "patches": [
//!   {"name": "top", "degree": [3, 3], "size": [15, 15],
//!    "knots": [[0, 0, 0, 0, 0.0833…, …, 1, 1, 1, 1], […]],
//!    "indices": [0, 1, 2, …]}],
//!  "points": [[x, y, z], …]}
//! ```
//!
//! - `points`: the shared control points.
//! - `patches[q]`: `degree` `[d_u, d_v]` (≥ 1), `size` `[m_u, m_v]`, `knots` `[U, V]` — full
//!   clamped knot vectors on `[0, 1]` of `m + d + 1` knots each — and `indices`, `m_u·m_v`
//!   indices into `points`, control point `(i, j)` at `i + m_u·j`. `name` is optional.
//! - `format` and `version` are optional on input and must then be `"isovol-surface"` and `1`.
//!
//! Unknown fields are refused ([`Error::Parse`] names them); every inconsistency is an
//! [`Error::InvalidArgument`] naming its field (`patches[2].knots[0]`, `patches[1].indices[17]`,
//! `points[4]`). Numbers are written in shortest round-trip form and read back bit-exactly.

use std::fmt::Write;
use std::path::Path;

use glam::DVec3;
use serde::{Deserialize, Serialize};

use super::{Patch, Surface};
use crate::{Error, Result};

/// Largest `.surface.json` accepted, in bytes.
pub const MAX_SURFACE_JSON_BYTES: usize = 256 << 20;

/// The value of the `format` field.
pub const FORMAT: &str = "isovol-surface";

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct PatchFile {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    name: Option<String>,
    degree: [usize; 2],
    size: [usize; 2],
    knots: [Vec<f64>; 2],
    indices: Vec<u32>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct SurfaceFile {
    #[serde(default)]
    format: Option<String>,
    #[serde(default)]
    version: Option<u64>,
    patches: Vec<PatchFile>,
    points: Vec<[f64; 3]>,
}

/// Parses a `.surface.json` document.
pub fn from_json(text: &str) -> Result<Surface> {
    if text.len() > MAX_SURFACE_JSON_BYTES {
        return Err(Error::parse(
            "surface JSON",
            format!(
                "{} bytes exceed the limit of {MAX_SURFACE_JSON_BYTES}",
                text.len()
            ),
        ));
    }
    let file: SurfaceFile =
        serde_json::from_str(text).map_err(|e| Error::parse("surface JSON", e.to_string()))?;
    if let Some(f) = &file.format
        && f != FORMAT
    {
        return Err(Error::arg(
            "format",
            format!("`{f}` is not a surface file (expected `{FORMAT}`)"),
        ));
    }
    if let Some(v) = file.version
        && v != 1
    {
        return Err(Error::arg(
            "version",
            format!("version {v} is not supported (this build reads version 1)"),
        ));
    }
    let mut patches = Vec::with_capacity(file.patches.len());
    for (q, p) in file.patches.into_iter().enumerate() {
        let field = format!("patches[{q}]");
        for a in 0..2 {
            let expected = p.size[a]
                .checked_add(p.degree[a])
                .and_then(|n| n.checked_add(1));
            if expected != Some(p.knots[a].len()) {
                return Err(Error::arg(
                    format!("{field}.knots[{a}]"),
                    format!(
                        "{} knots, but size[{a}] = {} and degree[{a}] = {} need size + degree + 1 = {}",
                        p.knots[a].len(),
                        p.size[a],
                        p.degree[a],
                        p.size[a].saturating_add(p.degree[a]).saturating_add(1)
                    ),
                ));
            }
        }
        let mut patch = Patch::checked(p.degree, p.knots, p.indices, &field)?;
        if let Some(name) = p.name {
            patch = patch.with_name(name);
        }
        patches.push(patch);
    }
    let points = file.points.iter().map(|p| DVec3::from_array(*p)).collect();
    Surface::new(points, patches)
}

/// Writes a `.surface.json` document (one patch and one point per line).
pub fn to_json(surface: &Surface) -> String {
    let mut out = String::new();
    let _ = write!(
        out,
        "{{\"format\": \"{FORMAT}\", \"version\": 1,\n \"patches\": ["
    );
    for (q, p) in surface.patches().iter().enumerate() {
        out.push_str(if q == 0 { "\n  {" } else { ",\n  {" });
        if let Some(n) = p.name() {
            let _ = write!(out, "\"name\": {}, ", num(n));
        }
        let _ = write!(
            out,
            "\"degree\": {}, \"size\": {},\n   \"knots\": [{}, {}],\n   \"indices\": {}}}",
            num(&p.degree()),
            num(&p.size()),
            num(p.knots(0)),
            num(p.knots(1)),
            num(p.indices())
        );
    }
    out.push_str("],\n \"points\": [");
    for (i, p) in surface.points().iter().enumerate() {
        out.push_str(if i == 0 { "\n  " } else { ",\n  " });
        out.push_str(&num(&p.to_array()));
    }
    out.push_str("]}\n");
    out
}

/// Compact JSON of a value (numbers in shortest round-trip form).
fn num<T: Serialize + ?Sized>(x: &T) -> String {
    serde_json::to_string(x).unwrap_or_default()
}

/// Reads a `.surface.json` file.
pub fn read_surface(path: &Path) -> Result<Surface> {
    let io = |source| Error::Io {
        path: path.display().to_string(),
        source,
    };
    let size = std::fs::metadata(path).map_err(io)?.len();
    if size > MAX_SURFACE_JSON_BYTES as u64 {
        return Err(Error::parse(
            "surface JSON",
            format!("{size} bytes exceed the limit of {MAX_SURFACE_JSON_BYTES}"),
        ));
    }
    from_json(&std::fs::read_to_string(path).map_err(io)?)
}

/// Writes a `.surface.json` file.
pub fn write_surface(surface: &Surface, path: &Path) -> Result<()> {
    std::fs::write(path, to_json(surface)).map_err(|source| Error::Io {
        path: path.display().to_string(),
        source,
    })
}
