//! A frame: begun by the session, run (the GPU part, asynchronous), finished by the session.

use super::{Backend, BackendChoice, FrameReport, Session, busy};
use crate::corrector::{Correction, VolumeScope};
use crate::ffd::Lattice;
#[cfg(feature = "gpu")]
use crate::gpu::{GpuDeformer, GpuFrameCheck, GpuSolution};
use crate::mesh::vertex_normals;
use crate::time::now_ms;
use crate::{Error, Result};
use std::sync::atomic::AtomicU64;
use std::sync::{Arc, Mutex};

/// A frame begun and not yet run: the inputs it was started with and, on the GPU backend,
/// the pipeline. [`Frame::run`] turns it into a [`RanFrame`], the only kind
/// [`Session::finish_frame`] takes, so a frame cannot be finished without running:
///
/// ```compile_fail
/// # fn f(s: &mut isovol::session::Session) {
/// let frame = s.begin_frame().unwrap();
/// s.finish_frame(frame).unwrap(); // expected `RanFrame`, found `Frame`
/// # }
/// ```
///
/// A frame belongs to the session that began it ([`Session::finish_frame`] refuses another's).
/// Dropped without being finished, it gives the session back: the GPU pipeline it held and the
/// right to begin the next frame.
#[must_use = "a frame does nothing until it is run and finished"]
pub struct Frame(FrameInner);

/// A frame that has run ([`Frame::run`]), to hand to [`Session::finish_frame`].
#[must_use = "a run frame is stored by Session::finish_frame"]
pub struct RanFrame(FrameInner);

/// What a session and its frame in flight share: whether a frame is out and, once a frame is
/// dropped unfinished, the GPU pipeline it gave back.
#[derive(Default)]
pub(super) struct FrameSlot {
    pub(super) in_flight: bool,
    #[cfg(feature = "gpu")]
    pub(super) returned_gpu: Option<GpuDeformer>,
}

pub(super) fn lock(slot: &Mutex<FrameSlot>) -> std::sync::MutexGuard<'_, FrameSlot> {
    slot.lock().unwrap_or_else(|e| e.into_inner())
}

/// Every session's stamp, so a frame knows its session.
pub(super) static NEXT_SESSION: AtomicU64 = AtomicU64::new(1);

struct FrameInner {
    session: u64,
    slot: Arc<Mutex<FrameSlot>>,
    /// Set once the session took the frame back ([`Session::finish_frame`]).
    finished: bool,
    lattice: Lattice,
    correction: Correction,
    started_ms: f64,
    /// Read the GPU's positions back (otherwise they stay in the GPU's outputs).
    #[cfg_attr(not(feature = "gpu"), allow(dead_code))]
    readback: bool,
    #[cfg(feature = "gpu")]
    gpu: Option<GpuDeformer>,
    #[cfg(feature = "gpu")]
    gpu_result: Option<GpuOutcome>,
}

impl Drop for FrameInner {
    fn drop(&mut self) {
        if self.finished {
            return;
        }
        let mut slot = lock(&self.slot);
        slot.in_flight = false;
        #[cfg(feature = "gpu")]
        if let Some(gpu) = self.gpu.take() {
            slot.returned_gpu = Some(gpu);
        }
    }
}

/// A GPU frame's outcome: read back, or kept on the GPU.
#[cfg(feature = "gpu")]
enum GpuOutcome {
    ReadBack(Box<Result<GpuSolution>>),
    OnGpu(Result<GpuFrameCheck>),
}

impl Frame {
    /// Runs the GPU part of the frame (nothing on the CPU backend: the CPU solve runs in
    /// [`Session::finish_frame`], which may also need it as the fallback).
    #[cfg_attr(not(feature = "gpu"), allow(unused_mut))]
    pub async fn run(self) -> RanFrame {
        let Frame(mut f) = self;
        #[cfg(feature = "gpu")]
        if let Some(gpu) = &mut f.gpu {
            f.gpu_result = Some(if f.readback {
                GpuOutcome::ReadBack(Box::new(gpu.solve(&f.lattice, &f.correction).await))
            } else {
                GpuOutcome::OnGpu(gpu.solve_on_gpu(&f.lattice, &f.correction).await)
            });
        }
        RanFrame(f)
    }
}

impl Session {
    /// Starts a frame with the current lattice and settings (see [`Frame`]); its positions and
    /// normals come back to [`Session::positions`] and its report is exact.
    pub fn begin_frame(&mut self) -> Result<Frame> {
        self.start_frame(true)
    }

    /// Starts a frame whose outputs stay on the GPU ([`Session::gpu_outputs`]), for drawing
    /// with no read-back: only the GPU's 144-byte frame state is read, its report holds the
    /// GPU's f32 volume (`exact: false`, volume refused past the f32 bound) and
    /// [`Session::positions`] keep the last read-back frame's. On the CPU backend it is
    /// [`Session::begin_frame`].
    pub fn begin_frame_on_gpu(&mut self) -> Result<Frame> {
        self.start_frame(false)
    }

    fn start_frame(&mut self, readback: bool) -> Result<Frame> {
        if self.frame_out() {
            return Err(busy("starting a frame"));
        }
        if self.choice == BackendChoice::WebGpu && self.backend == Backend::Cpu && !self.fell_back {
            return Err(Error::GpuUnavailable(format!(
                "backend webgpu was asked for but no GPU pipeline is attached ({})",
                self.reason
            )));
        }
        let started_ms = now_ms();
        let correction = self.correction()?;
        // Each object's own volume is the CPU corrector's: such frames run there (`auto`).
        let cpu_only =
            self.volume == VolumeScope::Each && self.objects > 1 && !self.axes.is_empty();
        if cpu_only && self.choice == BackendChoice::WebGpu {
            return Err(Error::arg(
                "volume",
                format!(
                    "`each` on a mesh of {} objects runs on the CPU corrector only; use volume \
                     'total' with backend webgpu, or backend auto",
                    self.objects
                ),
            ));
        }
        lock(&self.slot).in_flight = true;
        Ok(Frame(FrameInner {
            session: self.id,
            slot: self.slot.clone(),
            finished: false,
            lattice: self.lattice.clone(),
            correction,
            started_ms,
            readback,
            #[cfg(feature = "gpu")]
            gpu: if cpu_only { None } else { self.gpu.take() },
            #[cfg(feature = "gpu")]
            gpu_result: None,
        }))
    }

    /// Stores a frame's result: the GPU's if it has one and it holds, otherwise the CPU
    /// corrector's (the fallback rules are in the [module docs](super)).
    /// A frame of another session is refused (`invalid_argument` naming `frame`); being
    /// dropped, it gives its own session back.
    pub fn finish_frame(&mut self, frame: RanFrame) -> Result<&FrameReport> {
        let RanFrame(mut frame) = frame;
        if frame.session != self.id {
            return Err(Error::arg(
                "frame",
                "was begun by another session: finish it there",
            ));
        }
        frame.finished = true;
        lock(&self.slot).in_flight = false;
        #[cfg(feature = "gpu")]
        if self.finish_on_gpu(&mut frame)? {
            return Ok(self.report.as_ref().expect("a GPU frame stores its report"));
        }
        let s = self.cpu.solve(&frame.lattice, &frame.correction)?;
        let t = now_ms();
        let folds = self.cpu.fold_check(&s.lattice)?;
        let mut stages = s.report.times.stages();
        stages.folds_ms = now_ms() - t;
        let r = &s.report;
        self.report = Some(FrameReport::measured(
            Backend::Cpu,
            [
                r.rest_volume,
                r.reference_volume,
                r.plain_volume,
                r.corrected_volume,
            ],
            r.relative_error,
            Some(r.constraint_residual),
            frame.started_ms,
            Some(stages),
            Some(folds.folded.len() as u32),
        ));
        self.folded = Some(folds.folded);
        self.positions_on_gpu = false;
        self.normals = vertex_normals(&s.positions, &self.mesh.triangles);
        self.positions = s.positions;
        self.corrected = Some(s.lattice);
        Ok(self.report.as_ref().expect("just stored"))
    }

    /// The GPU half of [`Session::finish_frame`]: `true` when the GPU's result was stored,
    /// `false` when the CPU is to run the frame.
    #[cfg(feature = "gpu")]
    fn finish_on_gpu(&mut self, frame: &mut FrameInner) -> Result<bool> {
        let (Some(gpu), Some(result)) = (frame.gpu.take(), frame.gpu_result.take()) else {
            return Ok(false);
        };
        let result = match result {
            GpuOutcome::ReadBack(r) => *r,
            GpuOutcome::OnGpu(Ok(c)) => {
                self.report = Some(FrameReport::measured(
                    Backend::WebGpu,
                    [
                        c.rest_volume,
                        c.reference_volume,
                        c.plain_volume,
                        c.gpu_volume,
                    ],
                    c.relative_error,
                    None,
                    frame.started_ms,
                    None,
                    Some(c.folds),
                ));
                self.positions_on_gpu = true;
                self.corrected = None;
                self.folded = None;
                self.gpu = Some(gpu);
                return Ok(true);
            }
            GpuOutcome::OnGpu(Err(e)) => Err(e),
        };
        match result {
            Ok(s) => {
                let r = &s.report;
                self.report = Some(FrameReport::measured(
                    Backend::WebGpu,
                    [
                        r.rest_volume,
                        r.reference_volume,
                        r.plain_volume,
                        r.corrected_volume,
                    ],
                    r.relative_error,
                    Some(r.constraint_residual),
                    frame.started_ms,
                    r.stages,
                    Some(r.folds),
                ));
                self.positions_on_gpu = false;
                self.positions = s.positions;
                self.normals = s.normals;
                self.corrected = Some(s.lattice);
                self.folded = None;
                self.gpu = Some(gpu);
                Ok(true)
            }
            Err(Error::DeviceLost(m)) => {
                self.fall_back(format!(
                    "the WebGPU device was lost ({m}); continuing on the CPU"
                ));
                Ok(false)
            }
            // An input the f32 pipeline cannot keep to its bound will likely fail again on the
            // next frames of the same edit: stay on the exact CPU path.
            Err(e @ (Error::GpuInaccurate { .. } | Error::GpuLimit { .. }))
                if self.choice == BackendChoice::Auto =>
            {
                self.fall_back(format!("{e}; this frame and the next run on the CPU"));
                Ok(false)
            }
            Err(e) => {
                self.gpu = Some(gpu);
                Err(e)
            }
        }
    }

    /// Leaves the GPU for good.
    #[cfg(feature = "gpu")]
    pub(super) fn fall_back(&mut self, reason: String) {
        self.gpu = None;
        self.backend = Backend::Cpu;
        self.fell_back = true;
        self.reason = reason;
    }

    /// One whole frame: [`Session::begin_frame`], [`Frame::run`], [`Session::finish_frame`].
    pub async fn update(&mut self) -> Result<&FrameReport> {
        let frame = self.begin_frame()?.run().await;
        self.finish_frame(frame)
    }

    /// One frame kept on the GPU: [`Session::begin_frame_on_gpu`], [`Frame::run`],
    /// [`Session::finish_frame`].
    pub async fn update_on_gpu(&mut self) -> Result<&FrameReport> {
        let frame = self.begin_frame_on_gpu()?.run().await;
        self.finish_frame(frame)
    }
}
