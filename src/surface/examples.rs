//! Built-in example surfaces: the paper's unit cube (section 5, Fig. 4) and a closed surface of
//! revolution of three bi-quadratic patches with fine detail (after the paper's Figs. 5–7).

use std::collections::HashMap;

use glam::DVec3;

use super::{Patch, Surface};
use crate::spline::knot_vector::{check_clamped, clamped_uniform};
use crate::{Error, Result};

/// Greville abscissae of a knot vector: where control values reproduce `t` exactly.
fn greville(knots: &[f64], degree: usize) -> Vec<f64> {
    let m = knots.len() - degree - 1;
    (0..m)
        .map(|i| knots[i + 1..=i + degree].iter().sum::<f64>() / degree as f64)
        .collect()
}

/// The names of the cube's patches, in order.
pub const CUBE_PATCHES: [&str; 6] = ["top", "bottom", "+x", "-x", "+y", "-y"];

/// The unit cube `[0, 1]³` as six flat patches of `n × n` control points and `degree` on
/// uniform clamped knots, with outward normals. Control points sit at the Greville abscissae,
/// so each face is parametrised linearly (the top face is `S(u, v) = (u, v, 1)`) and the
/// trilinear-form volume is exactly 1. Points on cube edges and corners are shared by index.
///
/// The paper's example is `cube(15, 3)`: six uniform bicubic 15×15 patches.
pub fn cube(n: usize, degree: usize) -> Result<Surface> {
    lattice_cube(n, degree, |p| p)
}

/// [`cube`] with every control point pushed radially onto the sphere of radius ½ around the
/// cube's centre: a smooth, closed, everywhere-curved surface for benchmarks and convergence
/// tests.
pub fn sphere_cube(n: usize, degree: usize) -> Result<Surface> {
    let c = DVec3::splat(0.5);
    lattice_cube(n, degree, |p| c + 0.5 * (p - c).normalize())
}

fn lattice_cube(n: usize, degree: usize, map: impl Fn(DVec3) -> DVec3) -> Result<Surface> {
    if degree == 0 || n < degree + 1 {
        return Err(Error::arg(
            "n",
            format!(
                "{n} points per side are too few for degree {degree} (need degree ≥ 1 and n ≥ degree + 1)"
            ),
        ));
    }
    let knots = clamped_uniform(degree, n - degree);
    let g = greville(&knots, degree);
    let last = n - 1;
    let mut ids: HashMap<[usize; 3], u32> = HashMap::new();
    let mut points = Vec::new();
    type Face = fn(usize, usize, usize) -> [usize; 3];
    let faces: [Face; 6] = [
        |i, j, l| [i, j, l], // top, z = 1: u → x, v → y
        |i, j, _| [j, i, 0], // bottom, z = 0: u → y, v → x
        |i, j, l| [l, i, j], // +x: u → y, v → z
        |i, j, _| [0, j, i], // -x: u → z, v → y
        |i, j, l| [j, l, i], // +y: u → z, v → x
        |i, j, _| [i, 0, j], // -y: u → x, v → z
    ];
    let mut patches = Vec::with_capacity(6);
    for (face, name) in faces.iter().zip(CUBE_PATCHES) {
        let mut indices = Vec::with_capacity(n * n);
        for j in 0..n {
            for i in 0..n {
                let key = face(i, j, last);
                let next = points.len() as u32;
                let id = *ids.entry(key).or_insert(next);
                if id == next {
                    points.push(map(DVec3::new(g[key[0]], g[key[1]], g[key[2]])));
                }
                indices.push(id);
            }
        }
        patches.push(
            Patch::new([degree; 2], [knots.clone(), knots.clone()], indices)?.with_name(name),
        );
    }
    Surface::new(points, patches)
}

/// Options of [`vase`].
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct VaseOptions {
    /// Polynomial degree of all three patches.
    ///
    /// # Default value
    /// `2` (bi-quadratic, as the paper's knight pieces).
    pub degree: usize,
    /// Knot spans around each half of the vase (the two side patches and the bottom's
    /// rim-aligned direction).
    ///
    /// # Default value
    /// `16`.
    pub half_spans: usize,
    /// Interior knots of the profile direction of the side patches (`None`: uniform with
    /// `profile_spans` spans). Non-uniform knots give a surface for two-scale editing.
    ///
    /// # Default value
    /// `None`.
    pub profile_knots: Option<Vec<f64>>,
    /// Uniform spans along the profile when `profile_knots` is `None`.
    ///
    /// # Default value
    /// `16`.
    pub profile_spans: usize,
    /// Knot spans across the bottom disc.
    ///
    /// # Default value
    /// `8`.
    pub bottom_spans: usize,
    /// Amplitude of the fine radial ripples on the sides (`0` for a smooth vase).
    ///
    /// # Default value
    /// `0.03`.
    pub ripple: f64,
}

impl Default for VaseOptions {
    fn default() -> Self {
        VaseOptions {
            degree: 2,
            half_spans: 16,
            profile_knots: None,
            profile_spans: 16,
            bottom_spans: 8,
            ripple: 0.03,
        }
    }
}

/// The names of the vase's patches, in order.
pub const VASE_PATCHES: [&str; 3] = ["front", "back", "bottom"];

/// The vase's profile: radius and height at profile parameter `s ∈ [0, 1]` (rim at 0, the
/// top pole at 1, on the axis).
fn profile(s: f64) -> (f64, f64) {
    use std::f64::consts::PI;
    const LIP: f64 = 0.85;
    let radius = |t: f64| 0.45 + 0.3 * (PI * t).sin() + 0.25 * (2.0 * PI * t).sin() - 0.03 * t;
    if s <= LIP {
        let t = s / LIP;
        (radius(t), 1.7 * t)
    } else {
        // A dome closing the top.
        let phi = (s - LIP) / (1.0 - LIP) * PI / 2.0;
        (radius(1.0) * phi.cos(), 1.7 + 0.25 * phi.sin())
    }
}

/// A closed surface of revolution (a lidded vase, axis `z`, bottom at `z = 0`) made of three
/// patches: the front (angles 0..π) and back (π..2π) side patches, which close at a pole on the
/// axis at the top (a collapsed side), and a bottom disc whose two other sides collapse to the
/// rim points at angles 0 and π. The control net is the profile rotated about the axis; the
/// sides carry fine radial ripples `ripple · cos(10θ) · sin²(πs)`, detail that multiresolution
/// editing at a coarse level preserves.
pub fn vase(options: &VaseOptions) -> Result<Surface> {
    use std::f64::consts::PI;
    let d = options.degree;
    if d == 0 || options.half_spans == 0 || options.bottom_spans == 0 || options.profile_spans == 0
    {
        return Err(Error::arg(
            "vase",
            "degree and span counts must be at least 1".to_string(),
        ));
    }
    if !options.ripple.is_finite() {
        return Err(Error::arg(
            "ripple",
            format!("{} is not finite", options.ripple),
        ));
    }
    let ku = clamped_uniform(d, options.half_spans);
    let kv = match &options.profile_knots {
        None => clamped_uniform(d, options.profile_spans),
        Some(interior) => {
            let mut k = vec![0.0; d + 1];
            k.extend(interior);
            k.extend(vec![1.0; d + 1]);
            check_clamped(&k, d, "profile_knots")?;
            k
        }
    };
    let kb = clamped_uniform(d, options.bottom_spans);
    let (gu, gv, gb) = (greville(&ku, d), greville(&kv, d), greville(&kb, d));
    let (mu, mv, mb) = (gu.len(), gv.len(), gb.len());
    let mut points: Vec<DVec3> = Vec::new();
    fn add(points: &mut Vec<DVec3>, p: DVec3) -> u32 {
        points.push(p);
        (points.len() - 1) as u32
    }
    let side_point = |theta: f64, s: f64| {
        let (r, z) = profile(s);
        let ripple = if s < 1.0 - 1e-12 {
            options.ripple * (10.0 * theta).cos() * (PI * s.min(0.85) / 0.85).sin().powi(2)
        } else {
            0.0
        };
        let r = r + ripple;
        DVec3::new(r * theta.cos(), r * theta.sin(), z)
    };
    let pole = add(&mut points, side_point(0.0, 1.0));
    // Front: angles π·gu; its u = 0 column (angle 0) and u = 1 column (angle π) are shared
    // with the back patch.
    let mut front = vec![0u32; mu * mv];
    for j in 0..mv {
        for i in 0..mu {
            front[i + mu * j] = if j == mv - 1 {
                pole
            } else {
                add(&mut points, side_point(PI * gu[i], gv[j]))
            };
        }
    }
    let mut back = vec![0u32; mu * mv];
    for j in 0..mv {
        for i in 0..mu {
            back[i + mu * j] = if j == mv - 1 {
                pole
            } else if i == 0 {
                front[mu - 1 + mu * j] // angle π
            } else if i == mu - 1 {
                front[mu * j] // angle 2π ≡ 0
            } else {
                add(&mut points, side_point(PI + PI * gu[i], gv[j]))
            };
        }
    }
    // Bottom: v = 0 is the back rim (mirrored), v = 1 the front rim, u = 0 and u = 1 collapse
    // to the rim points at angles 0 and π. S_u × S_v points down (outward).
    let front_rim = |i: usize| front[i];
    let back_rim = |i: usize| back[mu - 1 - i];
    let mut bottom = vec![0u32; mu * mb];
    for j in 0..mb {
        for i in 0..mu {
            bottom[i + mu * j] = if i == 0 || i == mu - 1 || j == mb - 1 {
                front_rim(i)
            } else if j == 0 {
                back_rim(i)
            } else {
                let (a, b) = (points[back_rim(i) as usize], points[front_rim(i) as usize]);
                add(&mut points, a + (b - a) * gb[j])
            };
        }
    }
    let patches = vec![
        Patch::new([d, d], [ku.clone(), kv.clone()], front)?.with_name(VASE_PATCHES[0]),
        Patch::new([d, d], [ku.clone(), kv], back)?.with_name(VASE_PATCHES[1]),
        Patch::new([d, d], [ku, kb], bottom)?.with_name(VASE_PATCHES[2]),
    ];
    Surface::new(points, patches)
}
