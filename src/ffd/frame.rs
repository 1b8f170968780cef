//! The lattice's oriented box.

use glam::{DMat3, DVec3};

use crate::{Error, Result};

/// How far from orthonormal the frame axes may be (dot products and lengths).
const ORTHONORMAL_TOLERANCE: f64 = 1e-9;

/// An oriented box: `origin` is the corner at parameter `(0,0,0)`, `axes` are orthonormal, and
/// `size[a]` is the box's length along `axes[a]`. Parameter of a point:
/// `u_a = ((p - origin) · axes[a]) / size[a]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// Corner of the box at parameter `(0, 0, 0)`.
    pub origin: DVec3,
    /// Orthonormal box axes.
    pub axes: [DVec3; 3],
    /// Edge lengths along each axis (positive).
    pub size: DVec3,
}

impl Frame {
    /// The axis-aligned box from `min` to `max`.
    pub fn axis_aligned(min: DVec3, max: DVec3) -> Frame {
        Frame {
            origin: min,
            axes: [DVec3::X, DVec3::Y, DVec3::Z],
            size: max - min,
        }
    }

    /// The axis-aligned box around `min..max`, grown by `margin` × the largest extent on every
    /// side. A flat direction (zero extent, e.g. a planar mesh) still gets a positive size.
    pub fn fit(min: DVec3, max: DVec3, margin: f64) -> Frame {
        let extent = max - min;
        let largest = extent.max_element();
        let pad = if largest > 0.0 {
            largest * margin.max(0.0)
        } else {
            0.0
        };
        // A box needs positive size on every axis: flat directions get 5% of the largest extent
        // (or 1 for a single point).
        let fallback = if largest > 0.0 { largest * 0.05 } else { 1.0 };
        let pad = DVec3::new(
            if extent.x > 0.0 {
                pad
            } else {
                pad.max(fallback / 2.0)
            },
            if extent.y > 0.0 {
                pad
            } else {
                pad.max(fallback / 2.0)
            },
            if extent.z > 0.0 {
                pad
            } else {
                pad.max(fallback / 2.0)
            },
        );
        Frame::axis_aligned(min - pad, max + pad)
    }

    /// Checks that the axes are orthonormal and the size positive and finite; `field` prefixes
    /// the field names in errors (e.g. `frame`).
    pub fn check(&self, field: &str) -> Result<()> {
        if !self.origin.is_finite() {
            return Err(Error::lattice(format!("{field}.origin"), "must be finite"));
        }
        for a in 0..3 {
            let s = self.size[a];
            if !(s.is_finite() && s > 0.0) {
                return Err(Error::lattice(
                    format!("{field}.size[{a}]"),
                    format!("must be positive and finite, got {s}"),
                ));
            }
            let axis = self.axes[a];
            if !axis.is_finite() || (axis.length() - 1.0).abs() > ORTHONORMAL_TOLERANCE {
                return Err(Error::lattice(
                    format!("{field}.axes[{a}]"),
                    format!("must have unit length, got {:?}", axis.to_array()),
                ));
            }
            for b in a + 1..3 {
                let d = axis.dot(self.axes[b]);
                if d.abs() > ORTHONORMAL_TOLERANCE {
                    return Err(Error::lattice(
                        format!("{field}.axes"),
                        format!("axes {a} and {b} are not orthogonal (dot product {d:e})"),
                    ));
                }
            }
        }
        Ok(())
    }

    /// Rotation whose columns are the axes (local → world).
    pub fn rotation(&self) -> DMat3 {
        DMat3::from_cols(self.axes[0], self.axes[1], self.axes[2])
    }

    /// Local (unscaled) coordinates `(p - origin) · axes[a]`.
    pub fn to_local(&self, p: DVec3) -> DVec3 {
        let d = p - self.origin;
        DVec3::new(
            d.dot(self.axes[0]),
            d.dot(self.axes[1]),
            d.dot(self.axes[2]),
        )
    }

    /// World point of local coordinates.
    pub fn from_local(&self, q: DVec3) -> DVec3 {
        self.origin + self.axes[0] * q.x + self.axes[1] * q.y + self.axes[2] * q.z
    }

    /// Lattice parameter of a world point (`[0,1]³` inside the box).
    pub fn param(&self, p: DVec3) -> DVec3 {
        self.to_local(p) / self.size
    }

    /// World point at a lattice parameter.
    pub fn point_at(&self, u: DVec3) -> DVec3 {
        self.from_local(u * self.size)
    }

    /// Local coordinates of `points` relative to their local centroid, one array per axis,
    /// and that centroid: the working coordinates of the correctors (no precision lost to a
    /// far-away origin; translation does not change a volume).
    pub fn centred_local(&self, points: &[DVec3]) -> (DVec3, [Vec<f64>; 3]) {
        let local: Vec<DVec3> = points.iter().map(|&p| self.to_local(p)).collect();
        let center = crate::mesh::centroid(&local);
        let coords = std::array::from_fn(|a| local.iter().map(|q| q[a] - center[a]).collect());
        (center, coords)
    }

    /// Centre of the box.
    pub fn center(&self) -> DVec3 {
        self.point_at(DVec3::splat(0.5))
    }
}
