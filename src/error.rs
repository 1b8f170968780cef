//! The crate's error type.
//!
//! User errors (bad files, bad arguments, meshes that cannot be volume-preserved, degenerate
//! systems) are separate variants that name the offending field, count or limit; a bug inside
//! isovol is reported as [`Error::Internal`], never as a panic.

use crate::Axis;

/// Why a linear volume/position system on one axis pass has no unique minimal-norm solution.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum DegenerateKind {
    /// Σ α²/ω = 0: moving the free lattice nodes along this axis cannot change the volume
    /// (e.g. a flat mesh, every influencing node fixed, or no vertex inside the lattice).
    ZeroVolumeGradient,
    /// A drag constraint whose point is not influenced by any free node along this axis.
    UnreachableConstraint {
        /// Index of the constraint in the order they were given.
        constraint: usize,
    },
    /// The passes ran but missed the volume by `relative_error` (far above rounding): the
    /// system was numerically singular. The result is refused rather than returned.
    IllConditioned {
        /// The relative volume error the passes reached.
        relative_error: f64,
    },
    /// A number of the pass overflowed `f64` (the volume, its gradient, the Gram system or the
    /// offsets are not finite): the mesh or the lattice moves are too large in magnitude (e.g.
    /// coordinates of 1e200 make volumes of 1e600). Nothing is returned rather than NaN.
    NonFinite {
        /// What overflowed: `volume`, `gram system` or `offsets`.
        what: &'static str,
    },
    /// The passes ran but a drag missed its target by far more than rounding (e.g. a lattice
    /// moved by 1e250 cannot be brought back to a target near 1 in `f64`). The result is
    /// refused rather than returned.
    MissedConstraint {
        /// Index of the constraint in the order they were given.
        constraint: usize,
        /// Distance from the dragged point to its target.
        residual: f64,
    },
    /// The constraint rows (volume gradient and drag points) are linearly dependent, e.g. two
    /// drags of the same point, or a drag whose basis row is parallel to the volume gradient.
    DependentConstraints {
        /// Index of the first constraint found to depend on the earlier ones
        /// (0 = the volume constraint, k = drag constraint k-1).
        row: usize,
    },
    /// Surface editing (eq. 14, and cause 2 of `α = 0`): the volume gradient `Θ̃(j)` vanishes
    /// for every free control point `j`, so moving them along this axis cannot change the
    /// volume (e.g. the extent covers only a face perpendicular to the axis).
    NoVolumeSupport,
    /// Surface editing, cause 1 of `α = 0`: every free control point's basis function vanishes
    /// at the displaced point, so moving them cannot move it (the extent misses the point).
    NoPointSupport,
    /// Surface editing, cause 3 of `α = 0`: over the free control points the basis values at
    /// the point and the volume gradient are colinear vectors, so the position and volume
    /// constraints cannot both be met (e.g. a single free control point).
    ColinearConstraints,
    /// Surface editing with pins: no free control point's basis function is non-zero at pin
    /// `pin`, yet the displaced control point moves it, so it cannot be held (widen the extent
    /// or move the pin away from the displaced control point).
    UnheldPin {
        /// Index of the pin in the order they were given.
        pin: usize,
    },
    /// Surface editing with pins: over the free control points the basis values at pin `pin`
    /// depend (to rounding) on the rows before it, so the constraints cannot all be met or
    /// are redundant: a pin at the displaced point, a repeated pin, or more pins than the free
    /// control points can hold.
    DependentPin {
        /// Index of the pin in the order they were given.
        pin: usize,
        /// What it depends on: `the displaced point`, `pin J`, or `the volume constraint and
        /// the displaced point and the other pins`.
        on: String,
    },
}

impl std::fmt::Display for DegenerateKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            DegenerateKind::ZeroVolumeGradient => write!(
                f,
                "sum of alpha^2 is zero or rounding noise: no free lattice node along this axis changes the volume (is the mesh flat along it, or are all its nodes fixed?)"
            ),
            DegenerateKind::UnreachableConstraint { constraint } => write!(
                f,
                "drag constraint {constraint} lies where no free lattice node can move it"
            ),
            DegenerateKind::IllConditioned { relative_error } => write!(
                f,
                "the system is numerically singular (the volume was missed by {relative_error:.1e} \
                 relative); try other axes or a less extreme lattice"
            ),
            DegenerateKind::NoVolumeSupport => write!(
                f,
                "the volume gradient vanishes on every free control point (alpha = 0, cause 2: \
                 no free point can change the volume along this axis; widen the extent)"
            ),
            DegenerateKind::NoPointSupport => write!(
                f,
                "no free control point's basis function is non-zero at the displaced point \
                 (alpha = 0, cause 1: the extent does not reach the point)"
            ),
            DegenerateKind::ColinearConstraints => write!(
                f,
                "the basis values at the point and the volume gradient are colinear over the \
                 free control points (alpha = 0, cause 3: they cannot meet both constraints; \
                 widen the extent)"
            ),
            DegenerateKind::UnheldPin { pin } => write!(
                f,
                "pin {pin} cannot be held: no free control point's basis function is non-zero \
                 there, but the displaced control point moves it (widen the extent)"
            ),
            DegenerateKind::DependentPin { pin, on } => write!(
                f,
                "pin {pin} depends on {on} over the free control points (a pin at the displaced \
                 point, a repeated pin, or more pins than the free points can hold)"
            ),
            DegenerateKind::MissedConstraint {
                constraint,
                residual,
            } => write!(
                f,
                "drag constraint {constraint} missed its target by {residual:.1e}: the system is \
                 numerically singular or the lattice moves are too large for f64"
            ),
            DegenerateKind::NonFinite { what } => write!(
                f,
                "the {what} overflowed f64 (not finite): mesh coordinates or lattice moves are too \
                 large in magnitude"
            ),
            DegenerateKind::DependentConstraints { row } => {
                if *row == 0 {
                    write!(
                        f,
                        "the volume constraint depends on the drag constraints (colinear rows)"
                    )
                } else {
                    write!(
                        f,
                        "drag constraint {} is linearly dependent on the constraints before it (colinear rows)",
                        row - 1
                    )
                }
            }
        }
    }
}

/// Everything that can go wrong in isovol.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// A mesh file could not be parsed.
    #[error("{format} parse error: {message}")]
    Parse {
        /// Format name (`glTF`, `OBJ`, `STL`, `PLY`, `OFF`, `lattice JSON`).
        format: &'static str,
        /// What was wrong, and where.
        message: String,
    },
    /// The bytes or file extension match no supported format.
    #[error("unsupported mesh format: {0}")]
    UnsupportedFormat(String),
    /// The mesh data is inconsistent (index out of range, non-finite coordinate, ...).
    #[error("invalid mesh: {0}")]
    InvalidMesh(String),
    /// An input is larger than a documented limit (e.g. [`crate::mesh::MAX_VERTICES`]); names
    /// the quantity, its value and the limit. Files and headers past the readers' limits are
    /// [`Error::Parse`] errors that name the same.
    #[error("{what}: {value} exceeds the limit of {limit}")]
    LimitExceeded {
        /// What is too large, e.g. `mesh vertices`.
        what: String,
        /// Its value.
        value: u64,
        /// The limit.
        limit: u64,
    },
    /// A mesh that is not a closed, consistently oriented surface was given to volume
    /// preservation, which needs a well-defined enclosed volume.
    #[error(
        "volume preservation needs a closed, consistently oriented mesh, but this one has \
         {boundary_edges} boundary edge(s), {non_manifold_edges} non-manifold edge(s) and \
         {inconsistent_edges} inconsistently oriented edge(s){}",
        if hint.is_empty() { String::new() } else { format!("; {hint}") }
    )]
    NotClosed {
        /// Edges used by one face only.
        boundary_edges: usize,
        /// Edges used by more than two faces.
        non_manifold_edges: usize,
        /// Edges whose two faces traverse them in the same direction.
        inconsistent_edges: usize,
        /// Extra advice, e.g. `it has no faces (a point cloud): ...`; empty for none.
        hint: String,
    },
    /// A lattice description is invalid; names the field (JSON key, CLI flag or API argument).
    #[error("lattice field `{field}`: {message}")]
    Lattice {
        /// The offending field, e.g. `dims[1]` or `points[17]`.
        field: String,
        /// What is wrong with it.
        message: String,
    },
    /// An argument to an API call or CLI flag is invalid.
    #[error("invalid argument `{name}`: {message}")]
    InvalidArgument {
        /// The argument or flag.
        name: String,
        /// What is wrong with it.
        message: String,
    },
    /// The correction on one axis has no unique solution.
    #[error("volume correction along {axis}: {kind}")]
    Degenerate {
        /// The axis pass that failed.
        axis: Axis,
        /// Which degeneracy.
        kind: DegenerateKind,
    },
    /// No usable GPU adapter or device (or a GPU operation failed to start).
    #[error("GPU unavailable: {0}")]
    GpuUnavailable(String),
    /// The mesh or lattice needs more than the GPU adapter allows.
    #[error("GPU limit exceeded: {what} needs {needed}, the adapter allows {limit}")]
    GpuLimit {
        /// What needed it (e.g. `vertex positions (16 bytes per vertex)` or `drag constraints`).
        what: String,
        /// How much it needs.
        needed: u64,
        /// The adapter's limit (e.g. `max_storage_buffer_binding_size`).
        limit: u64,
    },
    /// The GPU device was lost or reported an error; the CPU path still works and nothing of
    /// the caller's state (mesh, lattice) is lost.
    #[error("GPU device lost: {0}")]
    DeviceLost(String),
    /// A GPU frame failed its own invariant, measured in f64 from its read-back positions (the
    /// volume missed the reference, a drag missed its target, or a position is not finite)
    /// by more than f32 rounding explains. The frame is refused, never returned; the f64 CPU
    /// corrector gives the exact answer for the same input.
    #[error(
        "GPU result refused: its {what} is {measured:.2e}, above the bound of {bound:.0e} for f32 \
         (the CPU backend gives the exact answer)"
    )]
    GpuInaccurate {
        /// What was measured, e.g. `relative volume error`.
        what: String,
        /// The measured value.
        measured: f64,
        /// The bound it exceeded.
        bound: f64,
    },
    /// A change that would race a frame still running on the GPU (see
    /// [`Session::begin_frame`](crate::session::Session::begin_frame)): finish that frame first.
    #[error("{call} while a frame is still running; await the update first")]
    Busy {
        /// What was asked for, e.g. `loading a lattice`.
        call: String,
    },
    /// A bug in isovol (an invariant it should have kept). Please report it.
    #[error("internal error (a bug in isovol, please report): {0}")]
    Internal(String),
}

/// Shorthand for results in this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// Every [`Error::code`], in declaration order: what the JS bindings export
    /// (`errorCodes()`), so the npm package's tests fail when a code has no TypeScript
    /// counterpart. A new variant adds its code here and an example to this module's tests.
    pub const CODES: &'static [&'static str] = &[
        "io",
        "parse",
        "unsupported_format",
        "invalid_mesh",
        "limit_exceeded",
        "not_closed",
        "invalid_lattice",
        "invalid_argument",
        "degenerate",
        "gpu_unavailable",
        "gpu_limit",
        "device_lost",
        "gpu_inaccurate",
        "busy",
        "internal",
    ];

    /// A short, stable, machine-readable code for the error kind (used by the CLI's JSON output
    /// and the JS bindings).
    pub fn code(&self) -> &'static str {
        match self {
            Error::Io { .. } => "io",
            Error::Parse { .. } => "parse",
            Error::UnsupportedFormat(_) => "unsupported_format",
            Error::InvalidMesh(_) => "invalid_mesh",
            Error::LimitExceeded { .. } => "limit_exceeded",
            Error::NotClosed { .. } => "not_closed",
            Error::Lattice { .. } => "invalid_lattice",
            Error::InvalidArgument { .. } => "invalid_argument",
            Error::Degenerate { .. } => "degenerate",
            Error::GpuUnavailable(_) => "gpu_unavailable",
            Error::GpuLimit { .. } => "gpu_limit",
            Error::DeviceLost(_) => "device_lost",
            Error::GpuInaccurate { .. } => "gpu_inaccurate",
            Error::Busy { .. } => "busy",
            Error::Internal(_) => "internal",
        }
    }

    /// [`Error::NotClosed`] for a mesh's validation, with the advice that follows from it (a
    /// point cloud, non-finite vertices).
    pub fn not_closed(v: &crate::mesh::Validation) -> Self {
        Error::NotClosed {
            boundary_edges: v.boundary_edges,
            non_manifold_edges: v.non_manifold_edges,
            inconsistent_edges: v.inconsistent_edges,
            hint: if v.faces == 0 {
                "it has no faces (a point cloud): deform it with preservation off".into()
            } else if v.non_finite_vertices > 0 {
                format!("{} vertices are not finite", v.non_finite_vertices)
            } else {
                String::new()
            },
        }
    }

    /// The same error with `advice` added to a [`Error::NotClosed`]'s hint (other errors are
    /// returned unchanged).
    pub fn with_hint(self, advice: &str) -> Self {
        match self {
            Error::NotClosed {
                boundary_edges,
                non_manifold_edges,
                inconsistent_edges,
                hint,
            } => Error::NotClosed {
                boundary_edges,
                non_manifold_edges,
                inconsistent_edges,
                hint: if hint.is_empty() {
                    advice.to_string()
                } else {
                    format!("{hint}; {advice}")
                },
            },
            other => other,
        }
    }

    pub(crate) fn lattice(field: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Lattice {
            field: field.into(),
            message: message.into(),
        }
    }

    pub(crate) fn arg(name: impl Into<String>, message: impl Into<String>) -> Self {
        Error::InvalidArgument {
            name: name.into(),
            message: message.into(),
        }
    }

    /// Deserialises JSON `text` as a `root` argument; an error names the field it is in
    /// (`root.path.to.field`, or `root` itself).
    pub(crate) fn json_arg<T: serde::de::DeserializeOwned>(text: &str, root: &str) -> Result<T> {
        let mut de = serde_json::Deserializer::from_str(text);
        serde_path_to_error::deserialize(&mut de).map_err(|e| {
            let path = e.path().to_string();
            let name = if matches!(path.as_str(), "" | "." | "?") {
                root.to_string()
            } else {
                format!("{root}.{path}")
            };
            Error::arg(name, e.into_inner().to_string())
        })
    }

    /// A parse error whose message is one short line: crates' messages can span lines and
    /// quote a whole (possibly huge) offending line or token.
    pub(crate) fn parse(format: &'static str, message: impl Into<String>) -> Self {
        Error::Parse {
            format,
            message: one_line(&message.into(), MAX_MESSAGE_CHARS),
        }
    }
}

/// Longest error message kept from a parser, in characters.
const MAX_MESSAGE_CHARS: usize = 300;

/// `text` with runs of whitespace (newlines, tabs) collapsed to one space, cut to `max` chars.
fn one_line(text: &str, max: usize) -> String {
    let collapsed = text.split_whitespace().collect::<Vec<_>>().join(" ");
    if collapsed.chars().count() <= max {
        return collapsed;
    }
    let cut: String = collapsed.chars().take(max).collect();
    format!("{cut}…")
}

#[cfg(test)]
mod tests {
    use super::{Axis, DegenerateKind, Error};

    #[test]
    fn every_error_kind_has_its_code_listed_once() {
        let examples = [
            Error::Io {
                path: "f".into(),
                source: std::io::Error::other("x"),
            },
            Error::parse("OBJ", "x"),
            Error::UnsupportedFormat("x".into()),
            Error::InvalidMesh("x".into()),
            Error::LimitExceeded {
                what: "x".into(),
                value: 2,
                limit: 1,
            },
            Error::NotClosed {
                boundary_edges: 1,
                non_manifold_edges: 0,
                inconsistent_edges: 0,
                hint: String::new(),
            },
            Error::Lattice {
                field: "dims".into(),
                message: "x".into(),
            },
            Error::InvalidArgument {
                name: "x".into(),
                message: "x".into(),
            },
            Error::Degenerate {
                axis: Axis::U,
                kind: DegenerateKind::ZeroVolumeGradient,
            },
            Error::GpuUnavailable("x".into()),
            Error::GpuLimit {
                what: "x".into(),
                needed: 2,
                limit: 1,
            },
            Error::DeviceLost("x".into()),
            Error::GpuInaccurate {
                what: "x".into(),
                measured: 1.0,
                bound: 0.5,
            },
            Error::Busy { call: "x".into() },
            Error::Internal("x".into()),
        ];
        let codes: Vec<&str> = examples.iter().map(Error::code).collect();
        assert_eq!(
            codes,
            Error::CODES,
            "one example per variant, in declaration order"
        );
    }

    #[test]
    fn parse_messages_are_one_short_line() {
        let e = super::Error::parse("PLY", format!("bad\n\tline {}", "x".repeat(10_000)));
        let text = e.to_string();
        assert!(!text.contains('\n') && !text.contains('\t'));
        assert!(text.chars().count() < 340, "{}", text.len());
        assert!(text.starts_with("PLY parse error: bad line xxx"));
    }
}
