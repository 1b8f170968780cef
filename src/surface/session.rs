//! The surface editing session the npm package wraps (`Surface` in JavaScript): one closed
//! surface, the editors of the scales used so far (their set-up, paper step iii, is the costly
//! part and does not depend on the points), the current exact volume, and edits that report
//! what they measured from the result.
//!
//! Every edit measures the volume after it from the moved control points (the trilinear form,
//! section 4.1) and the dragged point by evaluating the surface, so a report never repeats the
//! solver's own claim; the volume before is the one measured after the previous edit.

use std::sync::Arc;

use glam::DVec3;
use serde::Serialize;

use super::editor::EditProbe;
use super::volume::{ThetaCache, trilinear_volume};
use super::{EditTarget, Editor, Extent, MAX_PINS, Multiresolution, Scale, Surface, SurfacePoint};
use crate::spline::Theta;
use crate::time::now_ms;
use crate::{Error, Result};

/// Editors kept per session; the least recently used is dropped beyond this.
const CACHED_EDITORS: usize = 8;

/// One edit of a [`SurfaceSession`].
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct SurfaceEdit {
    /// What moves: a surface point or a control point of the scale.
    pub target: EditTarget,
    /// How far the target moves.
    pub displacement: DVec3,
    /// The scale of the deformation.
    ///
    /// # Default value
    /// [`Scale::Fine`].
    pub scale: Scale,
    /// The free control points.
    ///
    /// # Default value
    /// [`Extent::All`].
    pub extent: Extent,
    /// Keep the enclosed volume.
    ///
    /// # Default value
    /// `true`.
    pub preserve_volume: bool,
    /// Surface points held where they are (at most [`MAX_PINS`]).
    ///
    /// # Default value
    /// None.
    pub pins: Vec<SurfacePoint>,
}

impl SurfaceEdit {
    /// An edit with the defaults: fine scale, every control point free, volume kept.
    pub fn new(target: EditTarget, displacement: DVec3) -> SurfaceEdit {
        SurfaceEdit {
            target,
            displacement,
            scale: Scale::Fine,
            extent: Extent::All,
            preserve_volume: true,
            pins: Vec::new(),
        }
    }
}

/// What an edit did, measured from its result (camelCase in JSON).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct SurfaceEditReport {
    /// Exact volume before the edit.
    pub volume_before: f64,
    /// Exact volume after it, measured from the moved control points.
    pub volume_after: f64,
    /// `|after − before| / |before|`.
    pub relative_error: f64,
    /// Where the target was asked to go: its position before plus the displacement (`None` for
    /// a two-scale control point, which has no position of its own).
    pub target: Option<[f64; 3]>,
    /// Where it is after the edit (evaluated on the surface, or the control point or coarse
    /// polyhedron vertex).
    pub reached: Option<[f64; 3]>,
    /// `|reached − target|` (for a two-scale control point: of the applied displacement).
    pub reach_error: f64,
    /// The largest distance a pin moved, evaluated on the surface before and after (0 without
    /// pins).
    pub pin_error: f64,
    /// Level edits: the largest change of any detail coefficient finer than the level (they
    /// should not change); `None` for other scales.
    pub max_detail_change: Option<f64>,
    /// Free coarse control points `|F|`.
    pub free_points: usize,
    /// Fine control points that moved.
    pub moved_points: usize,
    /// Milliseconds per stage: `setup` (0 when the scale's editor was cached), `prepare`,
    /// `gradient`, `solve`, `apply`, `measure`.
    pub stage_ms: Vec<(&'static str, f64)>,
}

/// A control net to draw: points and the edges between them.
#[derive(Debug, Clone, PartialEq)]
pub struct ControlNet {
    /// One point per coarse control point of the scale, by its coarse index (unused indices
    /// are NaN).
    pub points: Vec<DVec3>,
    /// Pairs of coarse indices, each edge once.
    pub edges: Vec<[u32; 2]>,
    /// `true`: `points` are the control points (fine scale) or the coarse control polyhedron
    /// (multiresolution level); `false`: a two-scale basis has no control points of its own,
    /// so each point is the surface at the coarse basis function's Greville abscissae.
    pub exact: bool,
}

/// An editing session on one surface.
#[derive(Debug, Clone)]
pub struct SurfaceSession {
    surface: Surface,
    thetas: Vec<[Arc<Theta>; 2]>,
    center: DVec3,
    volume: f64,
    editors: Vec<(Scale, Editor)>,
}

impl SurfaceSession {
    /// Opens a session: the surface must be closed (its volume is what the edits keep).
    pub fn new(surface: Surface) -> Result<SurfaceSession> {
        surface.topology()?.check_closed(&surface)?;
        let thetas = ThetaCache::default().for_surface(&surface);
        let (center, _) = surface.center_and_size();
        let volume = trilinear_volume(&surface, &thetas, center);
        Ok(SurfaceSession {
            surface,
            thetas,
            center,
            volume,
            editors: Vec::new(),
        })
    }

    /// The surface as it is now.
    pub fn surface(&self) -> &Surface {
        &self.surface
    }

    /// The exact enclosed volume now (measured at the start and after every edit).
    pub fn volume(&self) -> f64 {
        self.volume
    }

    /// The uniform multiresolution levels `0..=n` this surface has (`None`: its knots are not
    /// uniform with `p·2^n` spans, so only the fine scale and two-scale coarse knots apply).
    pub fn levels(&self) -> Option<usize> {
        Scale::levels(&self.surface).ok()
    }

    /// The slot of `scale`'s editor, set up once (and the set-up time in ms, 0 when cached).
    fn editor(&mut self, scale: &Scale) -> Result<(usize, f64)> {
        let t0 = now_ms();
        if let Some(k) = self.editors.iter().position(|(s, _)| s == scale) {
            return Ok((k, 0.0));
        }
        let editor = Editor::new(&self.surface, scale)?;
        if self.editors.len() == CACHED_EDITORS {
            self.editors.remove(0);
        }
        self.editors.push((scale.clone(), editor));
        Ok((self.editors.len() - 1, now_ms() - t0))
    }

    /// Runs one edit and measures it. On an error the surface is unchanged.
    pub fn edit(&mut self, edit: &SurfaceEdit) -> Result<SurfaceEditReport> {
        let (slot, setup_ms) = self.editor(&edit.scale)?;
        let editor = &mut self.editors[slot].1;
        let t0 = now_ms();
        let prepared =
            editor.prepare_pinned(&self.surface, edit.target, &edit.extent, &edit.pins)?;
        let prepare_ms = now_ms() - t0;
        let probe = EditProbe::new(editor, &self.surface, edit.target, &edit.pins)?;
        let mut surface = self.surface.clone();
        let outcome = editor.edit(
            &mut surface,
            &prepared,
            edit.displacement,
            edit.preserve_volume,
        )?;
        let m0 = now_ms();
        let volume_after = trilinear_volume(&surface, &self.thetas, self.center);
        let m = probe.measure(
            &surface,
            self.surface.points(),
            &outcome,
            prepared.fixed(),
            edit.displacement,
        )?;
        if !volume_after.is_finite() || surface.points().iter().any(|p| !p.is_finite()) {
            return Err(Error::arg(
                "displacement",
                "the edit produced non-finite control points (the displacement is too large \
                 for f64)"
                    .to_string(),
            ));
        }
        let measure_ms = now_ms() - m0;
        let volume_before = self.volume;
        self.surface = surface;
        self.volume = volume_after;
        let t = outcome.times;
        Ok(SurfaceEditReport {
            volume_before,
            volume_after,
            relative_error: ((volume_after - volume_before) / volume_before).abs(),
            target: m.target_position.map(|p| p.to_array()),
            reached: m.position_after.map(|p| p.to_array()),
            reach_error: m.reach_error,
            pin_error: m.pin_error,
            max_detail_change: m.max_detail_change,
            free_points: prepared.free().len(),
            moved_points: m.moved_points,
            stage_ms: vec![
                ("setup", setup_ms),
                ("prepare", prepare_ms),
                ("gradient", t.gradient_ms),
                ("solve", t.solve_ms),
                ("apply", t.apply_ms),
                ("measure", measure_ms),
            ],
        })
    }

    /// The control net of `scale`, to draw: see [`ControlNet`].
    pub fn control_net(&mut self, scale: &Scale) -> Result<ControlNet> {
        let (slot, _) = self.editor(scale)?;
        let editor = &self.editors[slot].1;
        let surface = &self.surface;
        let count = editor.coarse_count();
        let mut points = vec![DVec3::NAN; count];
        let mut edges = Vec::new();
        let exact = matches!(scale, Scale::Fine | Scale::Level(_));
        let mr = match scale {
            Scale::Level(e) => Some(Multiresolution::decompose(surface, *e)?),
            _ => None,
        };
        for (q, patch) in surface.patches().iter().enumerate() {
            let [nu, nv] = editor.coarse_size(q);
            let index = |i: usize, j: usize| editor.coarse_index(q, i, j);
            let greville = |a: usize, i: usize| {
                let knots = editor.coarse_knots(q, a);
                let p = patch.degree()[a];
                knots[i + 1..=i + p].iter().sum::<f64>() / p as f64
            };
            for j in 0..nv {
                for i in 0..nu {
                    let g = index(i, j) as usize;
                    points[g] = match (scale, &mr) {
                        (Scale::Fine, _) => surface.points()[g],
                        (Scale::Level(_), Some(mr)) => mr.patch(q).coarse()[i + nu * j],
                        _ => surface.eval(q, greville(0, i), greville(1, j))?,
                    };
                    if i + 1 < nu {
                        edges.push(ordered(index(i, j), index(i + 1, j)));
                    }
                    if j + 1 < nv {
                        edges.push(ordered(index(i, j), index(i, j + 1)));
                    }
                }
            }
        }
        edges.sort_unstable();
        edges.dedup();
        edges.retain(|[a, b]| a != b);
        Ok(ControlNet {
            points,
            edges,
            exact,
        })
    }

    /// The coarse index of node `(i, j)` of patch `patch`'s net at `scale`.
    pub fn coarse_index(&mut self, scale: &Scale, patch: usize, i: usize, j: usize) -> Result<u32> {
        self.surface.patch(patch)?;
        let (slot, _) = self.editor(scale)?;
        let editor = &self.editors[slot].1;
        let [nu, nv] = editor.coarse_size(patch);
        if i >= nu || j >= nv {
            return Err(Error::arg(
                "controlPoint",
                format!("({i}, {j}) is outside the {nu}×{nv} net of patch {patch} at this scale"),
            ));
        }
        Ok(editor.coarse_index(patch, i, j))
    }
}

fn ordered(a: u32, b: u32) -> [u32; 2] {
    if a <= b { [a, b] } else { [b, a] }
}

/// The JSON form of a [`SurfaceEdit`] (the npm package's `s.edit(options)`), camelCase:
///
/// ```json
/// { "target": { "patch": 0, "u": 0.7, "v": 0.8 },        // or "top"; or { "controlPoint": 12 },
///                                                        // or { "controlPoint": { "patch": 0, "i": 3, "j": 4 } }
///   "displacement": [0.2, 0.2, 0.9],
///   "scale": "fine",                  // or { "level": 1 }, { "coarseKnots": "every:2" },
///                                     // or { "coarseKnots": [0.25, 0.5] } (interior knots kept)
///   "extent": "all",                  // or { "rings": 2 }
///   "preserve": true,
///   "pins": [{ "patch": "top", "u": 0.2, "v": 0.3 }] }     // held where they are
/// ```
mod wire {
    use serde::Deserialize;

    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    pub struct Edit {
        pub target: Target,
        pub displacement: [f64; 3],
        #[serde(default)]
        pub scale: Option<Scale>,
        #[serde(default)]
        pub extent: Option<Extent>,
        #[serde(default)]
        pub preserve: Option<bool>,
        #[serde(default)]
        pub pins: Vec<Pin>,
    }

    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    pub struct Pin {
        pub patch: Patch,
        pub u: f64,
        pub v: f64,
    }

    #[derive(Deserialize)]
    #[serde(untagged)]
    pub enum Target {
        Point {
            patch: Patch,
            u: f64,
            v: f64,
        },
        Control {
            #[serde(rename = "controlPoint")]
            control_point: Control,
        },
    }

    #[derive(Deserialize)]
    #[serde(untagged)]
    pub enum Patch {
        Index(usize),
        Name(String),
    }

    #[derive(Deserialize)]
    #[serde(untagged)]
    pub enum Control {
        Index(u32),
        Node { patch: Patch, i: usize, j: usize },
    }

    #[derive(Deserialize)]
    #[serde(untagged)]
    pub enum Scale {
        Named(String),
        Level {
            level: usize,
        },
        Coarse {
            #[serde(rename = "coarseKnots")]
            coarse_knots: Coarse,
        },
    }

    #[derive(Deserialize)]
    #[serde(untagged)]
    pub enum Coarse {
        Rule(String),
        Keep(Vec<f64>),
    }

    #[derive(Deserialize)]
    #[serde(untagged)]
    pub enum Extent {
        Named(String),
        Rings { rings: usize },
    }
}

impl SurfaceSession {
    /// Parses an edit request (see `wire` above) against this session's surface: patch names,
    /// coarse knots and control-point nodes are resolved here; errors name the field
    /// (`edit.target.patch`, `edit.scale`, …).
    pub fn edit_from_json(&mut self, text: &str) -> Result<SurfaceEdit> {
        let w: wire::Edit = Error::json_arg(text, "edit")?;
        let scale = match w.scale {
            None => Scale::Fine,
            Some(s) => self.scale_from_wire(s)?,
        };
        let extent = match w.extent {
            None => Extent::All,
            Some(wire::Extent::Named(n)) if n == "all" => Extent::All,
            Some(wire::Extent::Named(n)) => {
                return Err(Error::arg(
                    "edit.extent",
                    format!("`{n}`: use 'all' or {{ rings: R }}"),
                ));
            }
            Some(wire::Extent::Rings { rings }) => Extent::Rings(rings),
        };
        // The library names the argument `patch`; the caller knows it by its path.
        let named = |e: Error, field: &str| match e {
            Error::InvalidArgument { message, .. } => Error::arg(field, message),
            other => other,
        };
        let patch = |p: wire::Patch, field: &str| -> Result<usize> {
            match p {
                wire::Patch::Index(q) => {
                    self.surface.patch(q).map_err(|e| named(e, field))?;
                    Ok(q)
                }
                wire::Patch::Name(n) => self.surface.find_patch(&n).map_err(|e| named(e, field)),
            }
        };
        if w.pins.len() > MAX_PINS {
            return Err(Error::arg(
                "edit.pins",
                format!("{} pins; the limit is {MAX_PINS}", w.pins.len()),
            ));
        }
        let mut pins = Vec::with_capacity(w.pins.len());
        for (k, pin) in w.pins.into_iter().enumerate() {
            pins.push(SurfacePoint {
                patch: patch(pin.patch, &format!("edit.pins[{k}].patch"))?,
                u: pin.u,
                v: pin.v,
            });
        }
        let target = match w.target {
            wire::Target::Point { patch: p, u, v } => EditTarget::SurfacePoint {
                patch: patch(p, "edit.target.patch")?,
                u,
                v,
            },
            wire::Target::Control {
                control_point: wire::Control::Index(index),
            } => EditTarget::ControlPoint { index },
            wire::Target::Control {
                control_point: wire::Control::Node { patch: p, i, j },
            } => {
                let q = patch(p, "edit.target.controlPoint.patch")?;
                EditTarget::ControlPoint {
                    index: self.coarse_index(&scale, q, i, j)?,
                }
            }
        };
        let displacement = DVec3::from_array(w.displacement);
        if !displacement.is_finite() {
            return Err(Error::arg(
                "edit.displacement",
                "must be finite".to_string(),
            ));
        }
        Ok(SurfaceEdit {
            target,
            displacement,
            scale,
            extent,
            preserve_volume: w.preserve.unwrap_or(true),
            pins,
        })
    }

    /// A scale from its JSON form (`"fine"`, `{ level }`, `{ coarseKnots }`).
    pub fn scale_from_json(&self, text: &str) -> Result<Scale> {
        let w: wire::Scale = serde_json::from_str(text).map_err(|e| {
            Error::arg(
                "scale",
                format!(
                    "{e}: use 'fine', {{ level: E }} or {{ coarseKnots: 'every:K' | [knots] }}"
                ),
            )
        })?;
        self.scale_from_wire(w)
    }

    fn scale_from_wire(&self, w: wire::Scale) -> Result<Scale> {
        match w {
            wire::Scale::Named(n) if n == "fine" => Ok(Scale::Fine),
            wire::Scale::Named(n) => Err(Error::arg(
                "scale",
                format!(
                    "`{n}`: use 'fine', {{ level: E }} or {{ coarseKnots: 'every:K' | [knots] }}"
                ),
            )),
            wire::Scale::Level { level } => Ok(Scale::Level(level)),
            wire::Scale::Coarse {
                coarse_knots: wire::Coarse::Rule(rule),
            } => {
                let k = rule
                    .strip_prefix("every:")
                    .and_then(|k| k.trim().parse::<usize>().ok())
                    .filter(|&k| k >= 1)
                    .ok_or_else(|| {
                        Error::arg(
                            "scale.coarseKnots",
                            format!("`{rule}`: use 'every:K' (K ≥ 1) or a list of interior knots to keep"),
                        )
                    })?;
                Ok(Scale::EveryNthKnot(k))
            }
            wire::Scale::Coarse {
                coarse_knots: wire::Coarse::Keep(values),
            } => Scale::keeping(&self.surface, &values),
        }
    }
}
