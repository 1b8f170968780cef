//! An editing session: what an interactive editor holds between frames. One mesh; the user's
//! lattice (what the gizmo edits) and the corrected lattice of the last frame; the correction
//! settings (preserved axes, reference volume, drags and pins, falloff and fixed nodes); the
//! backend (the GPU pipeline or the f64 CPU corrector) with its fallback; the last frame's
//! positions, normals and report. The JS package is this type behind `wasm-bindgen`.
//!
//! Rules the session keeps, whatever drives it:
//! - Drags and pins are points of the rest surface, so they survive every lattice change;
//!   a lattice of another box, dims, basis or degree re-embeds the mesh (on every backend, and
//!   on failure nothing changes) and drops the fixed-node mask, which names nodes of the old
//!   lattice.
//! - Backend [`BackendChoice::Auto`] takes the GPU when a device is attached and builds, and
//!   otherwise (or once the device is lost, a GPU frame fails its own f64 check
//!   ([`Error::GpuInaccurate`]) or the GPU refuses an input by its limits ([`Error::GpuLimit`]))
//!   runs the frame on the CPU and stays there; [`Session::backend_reason`] says why.
//!   [`BackendChoice::WebGpu`] returns those errors instead, except a lost device, which no
//!   retry on it can fix.
//! - A frame is started with [`Session::begin_frame`], run with [`Frame::run`] (the only
//!   asynchronous part: the GPU) and stored with [`Session::finish_frame`], which takes only a
//!   frame that ran, of this session; a frame dropped unfinished gives the session (and its
//!   GPU pipeline) back; while it runs, the
//!   lattice points and settings may change (they apply to the next frame), but re-embedding
//!   (a new lattice structure) and another frame are refused with [`Error::Busy`].

mod frame;
mod options;
mod report;

pub use frame::{Frame, RanFrame};
pub use options::{Backend, BackendChoice, Falloff, SessionOptions};
pub use report::FrameReport;

use glam::DVec3;

use crate::corrector::{
    Correction, Deformer, NodeWeights, PointConstraint, SurfacePoint, VolumeScope, parse_axes,
};
use crate::ffd::{Lattice, json, presets::Preset};
#[cfg(feature = "gpu")]
use crate::gpu::{GpuDeformer, GpuOutputs};
use crate::mesh::{TriMesh, Validation, vertex_normals};
use crate::{Axis, Error, Result};
use frame::{FrameSlot, NEXT_SESSION, lock};
use std::sync::atomic::Ordering;
use std::sync::{Arc, Mutex};

/// The editing session (see the [module docs](self)).
pub struct Session {
    mesh: TriMesh,
    lattice: Lattice,
    corrected: Option<Lattice>,
    cpu: Deformer,
    #[cfg(feature = "gpu")]
    gpu: Option<GpuDeformer>,
    backend: Backend,
    choice: BackendChoice,
    reason: String,
    axes: Vec<Axis>,
    volume: VolumeScope,
    /// Objects of the mesh (vertex-connected components).
    objects: usize,
    reference: Option<f64>,
    falloff: Option<Falloff>,
    fixed: Option<Vec<bool>>,
    drags: Vec<PointConstraint>,
    positions: Vec<DVec3>,
    normals: Vec<DVec3>,
    report: Option<FrameReport>,
    /// This session's stamp on its frames.
    id: u64,
    /// Shared with the frame in flight (see [`Frame`]).
    slot: Arc<Mutex<FrameSlot>>,
    /// The last frame stayed on the GPU: [`Session::positions`] are an older frame's.
    positions_on_gpu: bool,
    /// The last CPU frame's folded vertices (`None` after a GPU frame or a lattice change:
    /// [`Session::folded_vertices`] then checks on request).
    folded: Option<Vec<u32>>,
    /// The GPU was given up (lost device or an `auto` fallback): frames run on the CPU.
    fell_back: bool,
}

impl Session {
    /// A session on the CPU: the lattice fitted around the mesh per `options`, the volume kept
    /// along `options.preserve` (default: every axis for a closed mesh, none otherwise). A GPU
    /// is attached afterwards with [`Session::attach_gpu`] (or use [`Session::open`]);
    /// `backend: webgpu` without one is refused at the first frame.
    pub fn new(mesh: TriMesh, options: &SessionOptions) -> Result<Session> {
        let (lo, hi) = mesh
            .bounds()
            .ok_or_else(|| Error::InvalidMesh("the mesh has no vertices".into()))?;
        let lattice = Lattice::fit(lo, hi, &options.lattice_options()?)?;
        let cpu = Deformer::new(&mesh, &lattice)?;
        let closed = cpu.validation().closed;
        let axes = match &options.preserve {
            Some(p) => parse_axes(p)?,
            None if closed => Axis::ALL.to_vec(),
            None => Vec::new(),
        };
        if !axes.is_empty() && !closed {
            return Err(Error::not_closed(cpu.validation())
                .with_hint("pass preserve: 'none' for a plain FFD"));
        }
        let choice = options.backend.unwrap_or_default();
        let reason = match choice {
            BackendChoice::Cpu => "requested",
            _ => "no GPU device attached",
        };
        let positions = mesh.positions.clone();
        let normals = vertex_normals(&positions, &mesh.triangles);
        let objects = cpu.object_count();
        Ok(Session {
            mesh,
            lattice,
            corrected: None,
            cpu,
            #[cfg(feature = "gpu")]
            gpu: None,
            backend: Backend::Cpu,
            choice,
            reason: reason.into(),
            axes,
            volume: options.volume.unwrap_or_default(),
            objects,
            reference: None,
            falloff: None,
            fixed: None,
            drags: Vec::new(),
            positions,
            normals,
            report: None,
            id: NEXT_SESSION.fetch_add(1, Ordering::Relaxed),
            slot: Arc::default(),
            positions_on_gpu: false,
            folded: None,
            fell_back: false,
        })
    }

    /// [`Session::new`], then (unless the CPU was asked for) [`Session::attach_gpu`] with the
    /// device of [`crate::gpu::request_device`].
    #[cfg(feature = "gpu")]
    pub async fn open(mesh: TriMesh, options: &SessionOptions) -> Result<Session> {
        let mut session = Session::new(mesh, options)?;
        if session.wants_gpu() {
            let device = crate::gpu::request_device()
                .await
                .map(|c| (c.device, c.queue));
            session.attach_gpu(device)?;
        }
        Ok(session)
    }

    /// Whether the backend choice would use a GPU device ([`BackendChoice::Cpu`] would not).
    pub fn wants_gpu(&self) -> bool {
        self.choice != BackendChoice::Cpu
    }

    /// Moves the session to the GPU pipeline on `device` (the outcome of asking for one). With
    /// [`BackendChoice::Auto`] a missing device or a pipeline that does not build leaves the
    /// session on the CPU with the reason; with [`BackendChoice::WebGpu`] that is the error;
    /// with [`BackendChoice::Cpu`] nothing happens.
    #[cfg(feature = "gpu")]
    pub fn attach_gpu(&mut self, device: Result<(wgpu::Device, wgpu::Queue)>) -> Result<()> {
        if self.frame_out() {
            return Err(busy("attaching a GPU"));
        }
        if self.choice == BackendChoice::Cpu {
            return Ok(());
        }
        let built = device.and_then(|(device, queue)| {
            GpuDeformer::new(&device, &queue, &self.mesh, &self.lattice)
        });
        match (built, self.choice) {
            (Ok(gpu), choice) => {
                self.gpu = Some(gpu);
                self.backend = Backend::WebGpu;
                self.reason = match choice {
                    BackendChoice::Auto => "a WebGPU adapter is available".into(),
                    _ => "requested".into(),
                };
                Ok(())
            }
            (Err(e), BackendChoice::Auto) => {
                self.reason = format!("WebGPU not used: {e}");
                Ok(())
            }
            (Err(e), _) => Err(e),
        }
    }

    /// The GPU's output buffers (positions, normals, indices; see [`GpuOutputs`]) when the
    /// session runs on the GPU and no frame is in flight.
    #[cfg(feature = "gpu")]
    pub fn gpu_outputs(&self) -> Option<GpuOutputs<'_>> {
        self.gpu.as_ref().map(GpuDeformer::outputs)
    }

    /// The GPU pipeline, if the session runs on it (for testing hooks and device access).
    #[cfg(feature = "gpu")]
    pub fn gpu_mut(&mut self) -> Option<&mut GpuDeformer> {
        self.gpu.as_mut()
    }

    // --- What the session holds -------------------------------------------------------------

    /// The rest mesh.
    pub fn mesh(&self) -> &TriMesh {
        &self.mesh
    }

    /// The rest mesh's validation (closedness decides whether volume can be kept).
    pub fn validation(&self) -> &Validation {
        self.cpu.validation()
    }

    /// The backend the next frame runs on.
    pub fn backend(&self) -> Backend {
        self.backend
    }

    /// The backend asked for.
    pub fn backend_choice(&self) -> BackendChoice {
        self.choice
    }

    /// Why [`Session::backend`] is what it is (chosen, or fallen back to).
    pub fn backend_reason(&self) -> &str {
        &self.reason
    }

    /// The user's lattice (what an editor edits).
    pub fn lattice(&self) -> &Lattice {
        &self.lattice
    }

    /// The corrected lattice of the last frame (the user's before the first, and after a
    /// change of lattice).
    pub fn corrected_lattice(&self) -> &Lattice {
        self.corrected.as_ref().unwrap_or(&self.lattice)
    }

    /// The volume-correction axes, in pass order (empty: a plain FFD).
    pub fn preserve(&self) -> &[Axis] {
        &self.axes
    }

    /// The volume kept, `None` for the rest volume.
    pub fn reference_volume(&self) -> Option<f64> {
        self.reference
    }

    /// The drags and pins, in the order they were added (their indices).
    pub fn drags(&self) -> &[PointConstraint] {
        &self.drags
    }

    /// The falloff, if any.
    pub fn falloff(&self) -> Option<Falloff> {
        self.falloff
    }

    /// The fixed-node mask, if any.
    pub fn fixed_nodes(&self) -> Option<&[bool]> {
        self.fixed.as_deref()
    }

    /// The last read-back frame's positions (the rest positions before the first); see
    /// [`Session::positions_current`].
    pub fn positions(&self) -> &[DVec3] {
        &self.positions
    }

    /// Whether [`Session::positions`] and [`Session::normals`] are the last frame's (false after
    /// a frame kept on the GPU).
    pub fn positions_current(&self) -> bool {
        !self.positions_on_gpu
    }

    /// The last read-back frame's unit vertex normals.
    pub fn normals(&self) -> &[DVec3] {
        &self.normals
    }

    /// The last frame's report (`None` before the first).
    pub fn report(&self) -> Option<&FrameReport> {
        self.report.as_ref()
    }

    /// The output mesh: the last frame's positions with the rest triangles.
    pub fn output_mesh(&self) -> TriMesh {
        TriMesh {
            positions: self.positions.clone(),
            triangles: self.mesh.triangles.clone(),
        }
    }

    /// Whether a frame has begun and is neither finished nor dropped.
    pub fn in_flight(&self) -> bool {
        lock(&self.slot).in_flight
    }

    /// [`Session::in_flight`], taking back the GPU pipeline of a frame dropped unfinished.
    #[cfg_attr(not(feature = "gpu"), allow(unused_mut))]
    fn frame_out(&mut self) -> bool {
        let mut slot = lock(&self.slot);
        #[cfg(feature = "gpu")]
        if let Some(gpu) = slot.returned_gpu.take() {
            self.gpu = Some(gpu);
        }
        slot.in_flight
    }

    /// The vertices (rest-mesh indices, ascending) where the last frame's (corrected)
    /// deformation folds: Jacobian determinant ≤ 0. A CPU frame checks as it runs (its report's
    /// `folds` is their count); otherwise they are checked here, by the same per-cell bound
    /// with per-vertex Jacobians only where it cannot decide. After a frame kept on the GPU the
    /// corrected lattice is not known here, so the user's lattice's.
    pub fn folded_vertices(&self) -> Result<Vec<u32>> {
        match &self.folded {
            Some(f) => Ok(f.clone()),
            None => Ok(self.cpu.fold_check(self.corrected_lattice())?.folded),
        }
    }

    /// Jacobian determinant of the last frame's (corrected) deformation at each rest vertex:
    /// non-positive where the lattice folds. After a frame kept on the GPU the corrected lattice
    /// is not known here, so the user's lattice's.
    pub fn fold_determinants(&self) -> Vec<f64> {
        let l = self.corrected_lattice();
        self.mesh
            .positions
            .iter()
            .map(|&p| l.jacobian(p).determinant())
            .collect()
    }

    // --- Settings -----------------------------------------------------------------------------

    /// Sets the volume-correction axes (`xyz`, `zx`, ..., `none`); any axis needs a closed mesh.
    pub fn set_preserve(&mut self, axes: &str) -> Result<()> {
        let parsed = parse_axes(axes)?;
        if !parsed.is_empty() && !self.validation().closed {
            return Err(Error::not_closed(self.validation()));
        }
        self.axes = parsed;
        Ok(())
    }

    /// Sets whose volume is kept when the mesh has several objects.
    pub fn set_volume_scope(&mut self, volume: VolumeScope) {
        self.volume = volume;
    }

    /// Whose volume is kept.
    pub fn volume_scope(&self) -> VolumeScope {
        self.volume
    }

    /// Number of objects (vertex-connected components) of the mesh.
    pub fn object_count(&self) -> usize {
        self.objects
    }

    /// Sets the volume to keep (`None`: the rest volume).
    pub fn set_reference_volume(&mut self, volume: Option<f64>) -> Result<()> {
        if let Some(v) = volume.filter(|v| !v.is_finite()) {
            return Err(Error::arg(
                "referenceVolume",
                format!("must be finite, got {v}"),
            ));
        }
        self.reference = volume;
        Ok(())
    }

    /// Sets both weight settings at once: a falloff (or none) and a fixed-node mask, one entry
    /// per lattice node (or none). On error neither changes.
    pub fn set_weights(
        &mut self,
        falloff: Option<Falloff>,
        fixed: Option<Vec<bool>>,
    ) -> Result<()> {
        if let Some(f) = falloff {
            NodeWeights::falloff(&self.lattice, f.center, f.radius)?;
        }
        if let Some(mask) = &fixed {
            NodeWeights::uniform(self.lattice.node_count()).with_fixed(mask)?;
        }
        self.falloff = falloff;
        self.fixed = fixed;
        Ok(())
    }

    // --- Drags and pins -----------------------------------------------------------------------

    /// Drags the rest-surface point nearest to `source` to `target`; returns its index.
    pub fn drag(&mut self, source: DVec3, target: DVec3) -> Result<usize> {
        check_finite(target, "target")?;
        let source = SurfacePoint::closest(&self.mesh, source)?;
        self.drags.push(PointConstraint { source, target });
        Ok(self.drags.len() - 1)
    }

    /// Pins the rest-surface point nearest to `point` where the last frame shows it; returns its
    /// index among drags and pins.
    pub fn pin(&mut self, point: DVec3) -> Result<usize> {
        if self.positions_on_gpu {
            return Err(Error::arg(
                "pin",
                "the last frame stayed on the GPU, so where the surface is shown is not known \
                 here: run a frame with read-back first",
            ));
        }
        let source = SurfacePoint::closest(&self.mesh, point)?;
        let target = source.position(&self.mesh, &self.positions)?;
        self.drags.push(PointConstraint { source, target });
        Ok(self.drags.len() - 1)
    }

    /// Moves the target of drag or pin `index`.
    pub fn set_drag_target(&mut self, index: usize, target: DVec3) -> Result<()> {
        check_finite(target, "target")?;
        let n = self.drags.len();
        let drag = self.drags.get_mut(index).ok_or_else(|| {
            Error::arg("index", format!("drag {index} does not exist ({n} drags)"))
        })?;
        drag.target = target;
        Ok(())
    }

    /// Removes every drag and pin.
    pub fn clear_drags(&mut self) {
        self.drags.clear();
    }

    // --- The lattice --------------------------------------------------------------------------

    /// Replaces the user's control points (`node_count` of them).
    pub fn set_lattice_points(&mut self, points: &[DVec3]) -> Result<()> {
        self.lattice.set_points(points)
    }

    /// Moves the listed nodes by `delta`.
    pub fn move_nodes(&mut self, nodes: &[u32], delta: DVec3) -> Result<()> {
        check_finite(delta, "delta")?;
        let n = self.lattice.node_count();
        if let Some(&bad) = nodes.iter().find(|&&k| k as usize >= n) {
            return Err(Error::arg(
                "nodes",
                format!("node {bad} is out of range (lattice has {n})"),
            ));
        }
        let points = self.lattice.points_mut();
        for &k in nodes {
            points[k as usize] += delta;
        }
        Ok(())
    }

    /// Applies a preset along a box axis (twist/bend in degrees, taper/squash factors).
    pub fn apply_preset(&mut self, preset: Preset, axis: Axis, amount: f64) -> Result<()> {
        if !amount.is_finite() {
            return Err(Error::arg(
                "amount",
                format!("must be finite, got {amount}"),
            ));
        }
        preset.apply(&mut self.lattice, axis, amount);
        Ok(())
    }

    /// Puts every control point back at rest and removes every drag and pin.
    pub fn reset_lattice(&mut self) {
        self.lattice.reset();
        self.drags.clear();
        self.corrected = None;
        self.folded = None;
    }

    /// Loads a `.lattice.json` as the user's lattice (see [`Session::set_lattice`]).
    pub fn load_lattice_json(&mut self, text: &str) -> Result<()> {
        if self.frame_out() {
            return Err(busy("loading a lattice"));
        }
        self.set_lattice(json::from_json(text)?)
    }

    /// The user's lattice as `.lattice.json`.
    pub fn lattice_json(&self) -> String {
        json::to_json(&self.lattice)
    }

    /// A new lattice at rest, fitted around the mesh per the lattice fields of `options`
    /// (`preserve` and `backend` are refused here).
    pub fn configure(&mut self, options: &SessionOptions) -> Result<()> {
        if self.frame_out() {
            return Err(busy("configuring the lattice"));
        }
        options.lattice_only()?;
        let (lo, hi) = self
            .mesh
            .bounds()
            .ok_or_else(|| Error::InvalidMesh("the mesh has no vertices".into()))?;
        self.set_lattice(Lattice::fit(lo, hi, &options.lattice_options()?)?)
    }

    /// Makes `lattice` the user's lattice. Another box, dims, basis or degree re-embeds the
    /// mesh on every backend (on failure nothing changes) and drops the fixed-node mask; drags
    /// and pins stay.
    pub fn set_lattice(&mut self, lattice: Lattice) -> Result<()> {
        if self.frame_out() {
            return Err(busy("replacing the lattice"));
        }
        let same = lattice.frame() == self.lattice.frame()
            && lattice.dims() == self.lattice.dims()
            && lattice.kind() == self.lattice.kind()
            && lattice.degree() == self.lattice.degree();
        if !same {
            let cpu = Deformer::new(&self.mesh, &lattice)?;
            #[cfg(feature = "gpu")]
            if let Some(g) = &self.gpu {
                let (device, queue) = g.device_queue();
                match GpuDeformer::new(&device, &queue, &self.mesh, &lattice) {
                    Ok(gpu) => self.gpu = Some(gpu),
                    Err(e @ Error::GpuLimit { .. }) if self.choice == BackendChoice::Auto => {
                        self.fall_back(format!("{e}; the CPU takes this lattice"));
                    }
                    Err(e) => return Err(e),
                }
            }
            self.cpu = cpu;
            self.fixed = None;
            if self
                .falloff
                .is_some_and(|f| NodeWeights::falloff(&lattice, f.center, f.radius).is_err())
            {
                self.falloff = None;
            }
        }
        self.lattice = lattice;
        self.corrected = None;
        self.folded = None;
        Ok(())
    }

    // --- Frames -------------------------------------------------------------------------------

    /// The correction the current settings ask for.
    pub fn correction(&self) -> Result<Correction> {
        let nodes = self.lattice.node_count();
        let weights = match (self.falloff, &self.fixed) {
            (Some(f), fixed) => {
                let w = NodeWeights::falloff(&self.lattice, f.center, f.radius)?;
                Some(match fixed {
                    Some(mask) => w.with_fixed(mask)?,
                    None => w,
                })
            }
            (None, Some(mask)) => Some(NodeWeights::uniform(nodes).with_fixed(mask)?),
            (None, None) => None,
        };
        Ok(Correction {
            axes: self.axes.clone(),
            reference_volume: self.reference,
            weights,
            constraints: self.drags.clone(),
            volume: self.volume,
        })
    }
}

fn busy(call: &str) -> Error {
    Error::Busy { call: call.into() }
}

fn check_finite(v: DVec3, name: &str) -> Result<()> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(Error::arg(
            name,
            format!("{:?} is not finite", v.to_array()),
        ))
    }
}
