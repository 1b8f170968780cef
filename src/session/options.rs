//! The session's options and backend choice (JSON: camelCase, as the npm package sends them).

use glam::DVec3;
use serde::{Deserialize, Deserializer, Serialize};

use crate::corrector::VolumeScope;
use crate::ffd::LatticeOptions;
use crate::spline::{BasisFamily, BasisKind, KnotKind};
use crate::{Error, Result};

/// The backend a frame runs on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Backend {
    /// The wgpu compute pipeline (WebGPU in browsers; Vulkan, Metal or DX12 natively), f32.
    #[serde(rename = "webgpu")]
    WebGpu,
    /// The f64 CPU corrector.
    #[serde(rename = "cpu")]
    Cpu,
}

impl Backend {
    /// `webgpu` or `cpu`.
    pub fn name(self) -> &'static str {
        match self {
            Backend::WebGpu => "webgpu",
            Backend::Cpu => "cpu",
        }
    }
}

/// The backend asked for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum BackendChoice {
    /// The GPU when a device is attached, the CPU otherwise and after any GPU failure.
    #[default]
    #[serde(rename = "auto")]
    Auto,
    /// The GPU only: its errors are returned (a lost device still falls back to the CPU).
    #[serde(rename = "webgpu")]
    WebGpu,
    /// The CPU only.
    #[serde(rename = "cpu")]
    Cpu,
}

/// Options of a session (`{dims, basis, degree, knots, margin, preserve, backend}` in JSON,
/// camelCase, unknown keys refused). Every field is optional.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "camelCase")]
#[non_exhaustive]
pub struct SessionOptions {
    /// Control points per axis, one number or three.
    ///
    /// # Default value
    /// [`LatticeOptions::default`]'s (10³).
    #[serde(default, deserialize_with = "per_axis")]
    pub dims: Option<[usize; 3]>,
    /// Basis family.
    ///
    /// # Default value
    /// `bspline`.
    #[serde(default)]
    pub basis: Option<BasisFamily>,
    /// B-spline degree, one number or three (Bernstein: `dims − 1`).
    ///
    /// # Default value
    /// 3.
    #[serde(default, deserialize_with = "per_axis")]
    pub degree: Option<[usize; 3]>,
    /// B-spline knot layout.
    ///
    /// # Default value
    /// `uniform`.
    #[serde(default)]
    pub knots: Option<KnotKind>,
    /// Box margin around the mesh bounds, a fraction of the largest extent.
    ///
    /// # Default value
    /// 0.05.
    #[serde(default)]
    pub margin: Option<f64>,
    /// Volume-correction axes (`xyz`, `zx`, ..., `none`).
    ///
    /// # Default value
    /// `xyz` for a closed mesh, `none` otherwise.
    #[serde(default)]
    pub preserve: Option<String>,
    /// Backend.
    ///
    /// # Default value
    /// `auto`.
    #[serde(default)]
    pub backend: Option<BackendChoice>,
    /// Whose volume is kept when the mesh has several objects: `total` or `each` (see
    /// [`VolumeScope`]; `each` runs on the CPU when there are several objects).
    ///
    /// # Default value
    /// `total`.
    #[serde(default)]
    pub volume: Option<VolumeScope>,
    /// Weld tolerance for a mesh read from file bytes, relative to its bounding-box diagonal
    /// (see [`crate::mesh::weld`]); the session itself always gets the welded surface.
    ///
    /// # Default value
    /// 0: bitwise-equal positions weld.
    #[serde(default)]
    pub weld: Option<f64>,
}

/// `n` or `[nu, nv, nw]` of positive integers.
fn per_axis<'de, D: Deserializer<'de>>(d: D) -> std::result::Result<Option<[usize; 3]>, D::Error> {
    #[derive(Deserialize)]
    #[serde(untagged)]
    enum PerAxis {
        One(usize),
        Each([usize; 3]),
    }
    match Option::<serde_json::Value>::deserialize(d)? {
        None | Some(serde_json::Value::Null) => Ok(None),
        Some(v) => match PerAxis::deserialize(v) {
            Ok(PerAxis::One(n)) => Ok(Some([n; 3])),
            Ok(PerAxis::Each(a)) => Ok(Some(a)),
            Err(_) => Err(serde::de::Error::custom(
                "must be a non-negative integer or an array of three",
            )),
        },
    }
}

impl SessionOptions {
    /// Parses options from JSON (empty text: all defaults). Errors are `invalid_argument`
    /// naming the field, `options.<field>`.
    pub fn from_json(text: &str) -> Result<SessionOptions> {
        if text.trim().is_empty() {
            return Ok(SessionOptions::default());
        }
        Error::json_arg(text, "options")
    }

    /// The lattice options these set (defaults where unset).
    pub fn lattice_options(&self) -> Result<LatticeOptions> {
        let mut o = LatticeOptions::default();
        if let Some(d) = self.dims {
            o.dims = d;
        }
        if let Some(d) = self.degree {
            o.degree = d;
        }
        if let Some(m) = self.margin {
            if !(m.is_finite() && m >= 0.0) {
                return Err(Error::arg(
                    "options.margin",
                    format!("must be a non-negative number, got {m}"),
                ));
            }
            o.margin = m;
        }
        o.basis = BasisKind::of(
            self.basis.unwrap_or_default(),
            self.knots.unwrap_or_default(),
        );
        Ok(o)
    }

    /// Refuses the fields that are not lattice options (for [`Session::configure`](super::Session::configure)).
    pub(super) fn lattice_only(&self) -> Result<()> {
        let extra = [
            ("preserve", self.preserve.is_some()),
            ("backend", self.backend.is_some()),
            ("volume", self.volume.is_some()),
        ];
        match extra.iter().find(|(_, set)| *set) {
            Some((name, _)) => Err(Error::arg(
                format!("options.{name}"),
                "is not a lattice option (known: dims, basis, degree, knots, margin)",
            )),
            None => Ok(()),
        }
    }
}

/// Local correction weights `exp(distance / radius)` from `center` (see [`NodeWeights::falloff`](crate::corrector::NodeWeights::falloff)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Falloff {
    /// Centre, world space.
    pub center: DVec3,
    /// Radius (> 0), world units.
    pub radius: f64,
}
