//! # isovol — exact volume-preserving free-form deformation
//!
//! A trivariate spline lattice deforms a triangle mesh (free-form deformation, FFD); an exact,
//! closed-form correction then moves the lattice minimally so that the mesh keeps its volume
//! (Hahmann, Bonneau, Barbier, Elber, Hagen: *Volume preserving FFD for programmable graphics
//! hardware*, The Visual Computer 2011).
//!
//! ## Example
//!
//! ```
//! use isovol::ffd::{Lattice, LatticeOptions, presets};
//! use isovol::mesh::primitives::icosphere;
//! use isovol::corrector::{Correction, Deformer};
//! use isovol::{Axis, DVec3};
//!
//! let mesh = icosphere(8, 1.0, DVec3::ZERO);
//! let (lo, hi) = mesh.bounds().unwrap();
//! // A 10³ uniform cubic B-spline lattice around the mesh, squashed to 60% along z.
//! let mut lattice = Lattice::fit(lo, hi, &LatticeOptions::default())?;
//! presets::squash(&mut lattice, Axis::W, 0.6);
//!
//! let mut deformer = Deformer::new(&mesh, &lattice)?;
//! let solution = deformer.solve(&lattice, &Correction::default().with_axes("xy")?)?;
//! let r = &solution.report;
//! assert!((r.plain_volume / r.rest_volume - 0.6).abs() < 0.01); // plain FFD loses 40%
//! assert!(r.relative_error < 1e-12); // the correction gives it back, exactly
//! # Ok::<(), isovol::Error>(())
//! ```
//!
//! ## Conventions
//!
//! - **Units and precision**: everything on the CPU is `f64` ([`glam::DVec3`]).
//! - **Lattice frame**: an oriented box with `origin`, three orthonormal `axes` and a `size`
//!   per axis. A point `p` has lattice parameter `u_a = ((p - origin) · axes[a]) / size[a]`, so the
//!   box is the unit cube `[0,1]³` in parameter space. Points outside it are not deformed.
//! - **Axes**: [`Axis::U`], [`Axis::V`], [`Axis::W`] are the lattice frame's axes; for an
//!   axis-aligned lattice they are world x, y, z, and the CLI calls them `x`, `y`, `z`.
//! - **Control-point index**: node `(i, j, k)` is stored at `i + nu * (j + nv * k)`.
//! - **Rest state**: control points sit at the Greville abscissae of each axis' knot vector, which
//!   makes the rest lattice the exact identity (linear precision). Deformation is evaluated in
//!   displacement form, `x = p + Σ (P - P_rest) B(u)`, so at rest the output is bit-identical to
//!   the input.
//! - **Orientation**: faces are counter-clockwise seen from outside; the enclosed volume of such a
//!   closed mesh is positive.
//!
//! ## Modules
//!
//! - [`mesh`]: indexed triangle meshes, readers/writers (glTF/GLB, OBJ, STL, PLY, OFF),
//!   validation, volume.
//! - [`spline`]: univariate bases (uniform cubic B-spline fast path, general B-spline of degree
//!   1..=5 with clamped or uniform knots, Bernstein).
//! - [`surface`]: closed multi-patch B-spline surfaces, their exact volume, and detail- and
//!   volume-preserving editing (Sauvage, Hahmann, Bonneau, Elber, CAGD 2008).
//! - [`ffd`]: the lattice (frame, bases, control points), per-vertex embedding, presets, the
//!   `.lattice.json` format.
//! - [`corrector`]: the closed-form volume corrector (paper problems 1 and 2, weighted, with
//!   fixed nodes).
//! - [`session`]: an interactive editing session (lattice, drags, pins, weights, backend and
//!   its CPU fallback) — what the JS package wraps.
//!
//! The math modules import no GPU or web code.

pub mod corrector;
pub mod error;
pub mod ffd;
#[cfg(feature = "gpu")]
pub mod gpu;
pub mod mesh;
mod par;
pub mod session;
pub mod spline;
pub mod surface;
pub mod take;
mod time;

pub use error::{DegenerateKind, Error, Result};
pub use glam::{DMat3, DVec3};
pub use mesh::TriMesh;
pub use par::threads;
#[cfg(all(feature = "parallel", target_arch = "wasm32"))]
#[doc(hidden)]
pub use par::{note_wasm_panic, set_wasm_workers};

/// The README's and the reference's code blocks, compiled as doctests so they stay true.
#[cfg(doctest)]
pub mod doc_examples {
    #[doc = include_str!("../README.md")]
    pub struct Readme;
    #[doc = include_str!("../docs/library.md")]
    pub struct Library;
    #[doc = include_str!("../docs/gpu.md")]
    pub struct Gpu;
    #[doc = include_str!("../docs/surfaces.md")]
    pub struct Surfaces;
}

/// One of the lattice frame's three axes (`U`, `V`, `W`; world x, y, z for an axis-aligned
/// lattice).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Axis {
    /// First lattice axis (x).
    U = 0,
    /// Second lattice axis (y).
    V = 1,
    /// Third lattice axis (z).
    W = 2,
}

impl Axis {
    /// All three axes in order.
    pub const ALL: [Axis; 3] = [Axis::U, Axis::V, Axis::W];

    /// 0, 1 or 2.
    pub fn index(self) -> usize {
        self as usize
    }

    /// The axis with index 0, 1 or 2.
    pub fn from_index(i: usize) -> Option<Axis> {
        Axis::ALL.get(i).copied()
    }

    /// Parses `x|y|z` (or `u|v|w`).
    pub fn from_char(c: char) -> Option<Axis> {
        match c.to_ascii_lowercase() {
            'x' | 'u' => Some(Axis::U),
            'y' | 'v' => Some(Axis::V),
            'z' | 'w' => Some(Axis::W),
            _ => None,
        }
    }
}

impl std::fmt::Display for Axis {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Axis::U => "x",
            Axis::V => "y",
            Axis::W => "z",
        })
    }
}
