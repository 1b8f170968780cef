//! The GPU volume pipeline: the whole frame (plain FFD, per-pass face terms, the α reduction,
//! the closed-form solve, lattice and vertex updates, the final volume, vertex normals) runs as
//! compute kernels on buffers that stay on the device. The CPU only uploads the user's lattice
//! and constraints, and reads results back when asked.
//!
//! Set-up reuses the CPU [`Deformer`] through its [`crate::corrector::WorkingMesh`] (inside
//! vertices sorted by lattice cell, then the outside ones): [`Plan`] turns `α = Bᵀ g` into a
//! segmented reduction — a workgroup per chunk of ≤ 64 same-cell vertices writes one partial per
//! node of its cell, and `alpha_reduce` sums each node's partials, through a precomputed list,
//! in ⌈log₆₄ n⌉ levels of segments of at most 64. The volume `Σ x_a g / 6` runs over every
//! vertex: vertices outside the lattice do not move, but their terms change with their
//! neighbours inside, so they get chunks of their own that carry a volume partial and no α. No
//! float atomics; results are deterministic. Pipelines and bind groups are built from the
//! kernel table in [`super::kernels`].

use std::sync::{Arc, Mutex};

use glam::DVec3;

use super::buffers::{Buffers, ReduceLevel, SLOTS, Timer, reduce_levels};
use super::checks::{check_frame, check_limits, check_volume, degenerate_status};
use super::kernels::{self, Buf, K, KERNELS};
use super::layout::{MAX_DRAGS, Params, State};
use super::readback::read_buffers;
use super::setup::{Plan, derivative_weights};
use super::{GpuFrameCheck, GpuOutputs, GpuReport, GpuSolution};
use crate::corrector::{Correction, Deformer, SolveInputs, StageTimes, relative_error};
use crate::ffd::Lattice;
use crate::mesh::TriMesh;
use crate::{Axis, Error, Result};

/// The uniform slots of the final measurement and of the plain FFD's own (the others hold one
/// pass each; [`SLOTS`] in all).
const FINAL_SLOT: usize = 6;
const PLAIN_SLOT: usize = 7;
/// The passes of a frame in order: (axis, carries the volume constraint).
type PassPlan = Vec<(Axis, bool)>;

/// The kernels of one frame: per pass (uniform slot, its parameters, whether it carries the
/// volume), whether the plain FFD's volume needs a measurement of its own, and the last volume
/// pass' axis.
struct FramePlan {
    passes: Vec<(usize, Params, bool)>,
    measure_plain: bool,
    last_volume_axis: Option<Axis>,
}
/// Workgroups for one invocation per item.
const CHUNK: usize = super::layout::CHUNK;

/// A deliberate error in the GPU's output, for testing that inaccurate frames are caught
/// ([`GpuDeformer::set_fault_for_testing`]): the update kernel moves `vertex` (a mesh vertex
/// index; no effect if it lies outside the lattice) along each pass' axis by `offset` × the
/// mesh's bounding-box diagonal.
#[doc(hidden)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GpuFault {
    /// The vertex moved.
    pub vertex: u32,
    /// Fraction of the bounding-box diagonal added per pass.
    pub offset: f64,
}

/// A mesh and lattice on the GPU. Work functions take the device and queue it was built with
/// (tests, the CLI and the browser share this one code path).
pub struct GpuDeformer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    cpu: Deformer,
    lost: Arc<Mutex<Option<String>>>,
    pipelines: Vec<wgpu::ComputePipeline>,
    /// `bind_groups[slot][kernel]` (`None` for `alpha_reduce`, bound per level).
    bind_groups: Vec<Vec<Option<wgpu::BindGroup>>>,
    b: Buffers,
    /// α of every node and the volume (`alpha_reduce` levels after a volume pass' partials).
    reduce_all: Vec<ReduceLevel>,
    /// The volume only (after a measurement's partials).
    reduce_volume: Vec<ReduceLevel>,
    base: Params,
    /// f32 rest coordinates as uploaded (for exact displacements at read-back).
    rest32: Vec<[f32; 4]>,
    timer: Option<Timer>,
    max_groups: u32,
    fault: Option<GpuFault>,
}

/// Records device loss and uncaptured errors into the returned slot (read by every call).
fn watch(device: &wgpu::Device) -> Arc<Mutex<Option<String>>> {
    let lost = Arc::new(Mutex::new(None));
    let l = lost.clone();
    device.set_device_lost_callback(move |reason, message| {
        if let Ok(mut slot) = l.lock() {
            *slot = Some(format!("{reason:?}: {message}"));
        }
    });
    let l = lost.clone();
    device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
        if let Ok(mut slot) = l.lock() {
            slot.get_or_insert_with(|| format!("GPU error: {e}"));
        }
    }));
    lost
}

impl GpuDeformer {
    /// Uploads `mesh` embedded in `lattice`'s box. Checks every buffer against the adapter's
    /// limits before allocating; refuses what cannot fit with [`Error::GpuLimit`].
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        mesh: &TriMesh,
        lattice: &Lattice,
    ) -> Result<Self> {
        let cpu = Deformer::new(mesh, lattice)?;
        let dims = lattice.dims();
        let nodes = lattice.node_count();
        let plan = Plan::new(&cpu.working(), dims);
        check_limits(device, &plan, nodes)?;
        let lost = watch(device);
        let derivs = derivative_weights(&cpu.working(), lattice);
        let b = Buffers::upload(device, &plan, &derivs, nodes);

        let layouts: Vec<wgpu::BindGroupLayout> = KERNELS
            .iter()
            .map(|k| kernels::bind_group_layout(device, k))
            .collect();
        let pipelines = KERNELS
            .iter()
            .zip(&layouts)
            .map(|(k, layout)| kernels::pipeline(device, k, layout))
            .collect();
        let mut bind_groups = Vec::with_capacity(SLOTS);
        for slot in 0..SLOTS {
            let mut groups = Vec::with_capacity(KERNELS.len());
            for (k, layout) in KERNELS.iter().zip(&layouts) {
                groups.push(if k.bindings.first().map(|b| b.0) == Some(Buf::Params) {
                    Some(kernels::bind_group(device, k, layout, |role| {
                        b.get(role, slot)
                    })?)
                } else {
                    None
                });
            }
            bind_groups.push(groups);
        }
        let reduce_layout = &layouts[K::AlphaReduce as usize];
        let reduce_all = reduce_levels(device, reduce_layout, &b, &plan.levels_all, 0)?;
        let reduce_volume = reduce_levels(device, reduce_layout, &b, &plan.levels_volume, nodes)?;

        let base = Params {
            inside: cpu.embedding().inside().len() as u32,
            vertices: mesh.vertex_count() as u32,
            faces: mesh.face_count() as u32,
            nodes: nodes as u32,
            chunks: plan.chunks.len() as u32,
            alpha_chunks: plan.alpha_chunks as u32,
            vol_base: plan.vol_base as u32,
            fault_vertex: u32::MAX,
            ou: plan.orders[0] as u32,
            ov: plan.orders[1] as u32,
            ow: plan.orders[2] as u32,
            nu: dims[0] as u32,
            nv: dims[1] as u32,
            slots: plan.slots as u32,
            ..Default::default()
        };
        let gpu = GpuDeformer {
            device: device.clone(),
            queue: queue.clone(),
            cpu,
            lost,
            pipelines,
            bind_groups,
            b,
            reduce_all,
            reduce_volume,
            base,
            rest32: plan.rest32,
            timer: Timer::new(device, queue),
            max_groups: device.limits().max_compute_workgroups_per_dimension,
            fault: None,
        };
        gpu.check_lost()?;
        Ok(gpu)
    }

    /// Testing hook: perturbs the update kernel's output from the next frame on (`None`
    /// restores it), so that tests can check that inaccurate frames are refused.
    #[doc(hidden)]
    pub fn set_fault_for_testing(&mut self, fault: Option<GpuFault>) {
        self.fault = fault;
    }

    /// The device and queue this deformer runs on.
    pub fn device_queue(&self) -> (wgpu::Device, wgpu::Queue) {
        (self.device.clone(), self.queue.clone())
    }

    fn check_lost(&self) -> Result<()> {
        match self.lost.lock().ok().and_then(|s| s.clone()) {
            Some(message) => Err(Error::DeviceLost(message)),
            None => Ok(()),
        }
    }

    /// `(x, y)` workgroup counts for `groups` workgroups within the per-dimension limit.
    fn grid(&self, groups: u32) -> (u32, u32) {
        let groups = groups.max(1);
        if groups <= self.max_groups {
            (groups, 1)
        } else {
            (self.max_groups, groups.div_ceil(self.max_groups))
        }
    }

    /// Uploads the user's lattice and the correction, and runs the whole frame on the GPU
    /// without reading anything back. Returns the stage labels written to the timer.
    pub fn submit(
        &mut self,
        lattice: &Lattice,
        correction: &Correction,
    ) -> Result<Vec<&'static str>> {
        Ok(self.submit_frame(lattice, correction)?.0)
    }

    /// The outputs the frames write (see [`GpuOutputs`]).
    pub fn outputs(&self) -> GpuOutputs<'_> {
        GpuOutputs {
            device: &self.device,
            positions: &self.b.out_positions,
            normals: &self.b.out_normals,
            indices: &self.b.out_indices,
            jacobians: &self.b.jacobian,
            vertex_count: self.base.vertices,
            index_count: 3 * self.base.faces,
        }
    }

    /// Runs a frame that stays on the GPU: the outputs ([`GpuDeformer::outputs`]) are written
    /// and only the frame state (144 bytes) is read back. Degenerate systems are refused as by
    /// [`GpuDeformer::solve`]; so is a volume past [`GPU_VOLUME_TOLERANCE`](super::GPU_VOLUME_TOLERANCE) by the GPU's own f32
    /// measurement (`GpuInaccurate`). Drags and the f64 volume are checked by `solve` only,
    /// which reads the positions back.
    pub async fn solve_on_gpu(
        &mut self,
        lattice: &Lattice,
        correction: &Correction,
    ) -> Result<GpuFrameCheck> {
        let (_, passes) = self.submit_frame(lattice, correction)?;
        let sources = [(&self.b.state, 144), (&self.b.folds, 4)];
        let bytes = read_buffers(&self.device, &self.queue, &sources).await?;
        self.check_lost()?;
        let state: State = bytemuck::pod_read_unaligned(&bytes[0]);
        degenerate_status(&state, &passes)?;
        let w = self.cpu.working();
        let reference = correction.reference_volume.unwrap_or(w.rest_volume);
        let gpu_volume = w.orientation * f64::from(state.v_final);
        let relative_error = relative_error(gpu_volume, reference);
        check_volume(
            correction,
            "relative volume error (GPU, f32)",
            relative_error,
        )?;
        Ok(GpuFrameCheck {
            rest_volume: w.rest_volume,
            reference_volume: reference,
            plain_volume: w.orientation * f64::from(state.v_plain),
            gpu_volume,
            relative_error,
            folds: bytemuck::pod_read_unaligned(&bytes[1][..4]),
        })
    }

    /// [`GpuDeformer::submit`], also returning the pass plan (axis, carries the volume) that
    /// [`GpuDeformer::solve`] needs to name a degenerate pass.
    fn submit_frame(
        &mut self,
        lattice: &Lattice,
        correction: &Correction,
    ) -> Result<(Vec<&'static str>, PassPlan)> {
        self.check_lost()?;
        let prepared = self.cpu.prepare(lattice, correction)?;
        let objects = match correction.volume {
            crate::corrector::VolumeScope::Each if !correction.axes.is_empty() => {
                self.cpu.object_count()
            }
            _ => 1,
        };
        if objects > 1 {
            // The kernels carry one volume row per pass; refused, never the total instead.
            return Err(Error::arg(
                "volume",
                format!(
                    "`each` on a mesh of {objects} objects runs on the CPU corrector only (the \
                     GPU pipeline keeps the total volume)"
                ),
            ));
        }
        if prepared.rows.len() > MAX_DRAGS {
            return Err(Error::GpuLimit {
                what: "drag constraints per solve".into(),
                needed: prepared.rows.len() as u64,
                limit: MAX_DRAGS as u64,
            });
        }
        self.b.write_inputs(
            &self.queue,
            lattice,
            &prepared,
            self.cpu.working().orientation,
        );
        let plan = self.write_plan(&prepared);
        let labels = self.encode_frame(&plan);
        self.check_lost()?;
        Ok((labels, prepared.passes))
    }

    /// Writes each pass' parameters (and the plain and final measurements') to their uniform
    /// slots; returns what [`GpuDeformer::encode_frame`] dispatches.
    fn write_plan(&self, prepared: &SolveInputs) -> FramePlan {
        let q = &self.queue;
        // The plan: (slot, params) per pass, then the final measurement.
        let drags = prepared.rows.len() as u32;
        let volume_passes = prepared.passes.iter().filter(|p| p.1).count() as u32;
        let mut left = volume_passes;
        let mut plan = Vec::new();
        let (fault_vertex, fault_offset) = match self.fault {
            Some(f) => {
                let diagonal = self
                    .cpu
                    .mesh()
                    .bounds()
                    .map_or(0.0, |(lo, hi)| lo.distance(hi));
                let working = self.cpu.working().rank.get(f.vertex as usize).copied();
                (working.unwrap_or(u32::MAX), (f.offset * diagonal) as f32)
            }
            None => (u32::MAX, 0.0),
        };
        for (i, &(axis, volume)) in prepared.passes.iter().enumerate() {
            let p = Params {
                axis: axis.index() as u32,
                volume: u32::from(volume),
                passes_left: left.max(1),
                drags,
                // The first pass' volume is the plain FFD's when no drag-only pass precedes it.
                first_volume: u32::from(volume && i == 0),
                pass_index: i as u32,
                fault_vertex,
                fault_offset,
                ..self.base
            };
            if volume {
                left -= 1;
            }
            plan.push((i, p, volume));
        }
        // Without a volume pass first, the plain FFD's volume is measured on its own.
        let measure_plain = !prepared.passes.first().is_some_and(|p| p.1);
        let last_volume_axis = prepared.passes.iter().rev().find(|p| p.1).map(|p| p.0);
        let measure_axis = last_volume_axis.unwrap_or(Axis::W);
        let measure = Params {
            axis: measure_axis.index() as u32,
            mode: 1,
            ..self.base
        };
        let plain = Params {
            axis: measure_axis.index() as u32,
            mode: 2,
            ..self.base
        };
        q.write_buffer(&self.b.params[PLAIN_SLOT], 0, bytemuck::bytes_of(&plain));
        if plan.is_empty() {
            // The plain FFD and the normals read slot 0, which no pass fills.
            q.write_buffer(&self.b.params[0], 0, bytemuck::bytes_of(&self.base));
        }
        for (slot, p, _) in &plan {
            q.write_buffer(&self.b.params[*slot], 0, bytemuck::bytes_of(p));
        }
        q.write_buffer(&self.b.params[FINAL_SLOT], 0, bytemuck::bytes_of(&measure));

        FramePlan {
            passes: plan,
            measure_plain,
            last_volume_axis,
        }
    }

    /// Encodes and submits the frame's kernels; returns the stage labels written to the timer.
    fn encode_frame(&self, plan: &FramePlan) -> Vec<&'static str> {
        let (measure_plain, last_volume_axis) = (plan.measure_plain, plan.last_volume_axis);
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("isovol frame"),
            });
        let mut labels = Vec::new();
        let vgroups = (self.base.vertices as usize).div_ceil(64) as u32;
        let igroups = (self.base.inside as usize).div_ceil(64) as u32;
        let ngroups = (self.base.nodes as usize).div_ceil(64) as u32;
        let cgroups = self.base.chunks;
        self.dispatch(&mut encoder, &mut labels, K::Ffd, 0, vgroups);
        if measure_plain && self.base.faces > 0 {
            self.dispatch(&mut encoder, &mut labels, K::Gradient, PLAIN_SLOT, vgroups);
            self.dispatch(
                &mut encoder,
                &mut labels,
                K::AlphaPartial,
                PLAIN_SLOT,
                cgroups,
            );
            self.reduce(&mut encoder, &mut labels, false);
            self.dispatch(&mut encoder, &mut labels, K::Solve, PLAIN_SLOT, 1);
        }
        for &(slot, _, volume) in &plan.passes {
            if volume {
                self.dispatch(&mut encoder, &mut labels, K::Gradient, slot, vgroups);
                self.dispatch(&mut encoder, &mut labels, K::AlphaPartial, slot, cgroups);
                self.reduce(&mut encoder, &mut labels, true);
            }
            self.dispatch(&mut encoder, &mut labels, K::Solve, slot, 1);
            self.dispatch(&mut encoder, &mut labels, K::Offsets, slot, ngroups);
            self.dispatch(&mut encoder, &mut labels, K::Update, slot, igroups);
        }
        // The last volume pass' g does not depend on its own axis, so after the update the
        // chunk kernel measures the final volume with it; without volume passes, recompute it.
        if last_volume_axis.is_none() && self.base.faces > 0 {
            self.dispatch(&mut encoder, &mut labels, K::Gradient, FINAL_SLOT, vgroups);
        }
        self.dispatch(
            &mut encoder,
            &mut labels,
            K::AlphaPartial,
            FINAL_SLOT,
            cgroups,
        );
        self.reduce(&mut encoder, &mut labels, false);
        self.dispatch(&mut encoder, &mut labels, K::Solve, FINAL_SLOT, 1);
        self.dispatch(&mut encoder, &mut labels, K::Normals, 0, vgroups);
        self.dispatch(&mut encoder, &mut labels, K::World, 0, vgroups);
        self.dispatch(&mut encoder, &mut labels, K::Jacobian, 0, vgroups);
        if let Some(t) = &self.timer {
            let n = (2 * labels.len() as u32).min(t.capacity);
            if n > 0 {
                encoder.resolve_query_set(&t.queries, 0..n, &t.resolve, 0);
            }
        }
        self.queue.submit([encoder.finish()]);
        labels
    }

    /// The `alpha_reduce` levels: α of every node and the volume (`all`), or the volume only.
    fn reduce(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        labels: &mut Vec<&'static str>,
        all: bool,
    ) {
        let levels = if all {
            &self.reduce_all
        } else {
            &self.reduce_volume
        };
        for level in levels {
            self.dispatch_with(
                encoder,
                labels,
                K::AlphaReduce,
                &level.bind_group,
                level.segments.div_ceil(CHUNK as u32),
            );
        }
    }

    fn dispatch(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        labels: &mut Vec<&'static str>,
        kernel: K,
        slot: usize,
        groups: u32,
    ) {
        if let Some(bind_group) = &self.bind_groups[slot][kernel as usize] {
            self.dispatch_with(encoder, labels, kernel, bind_group, groups);
        }
    }

    fn dispatch_with(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        labels: &mut Vec<&'static str>,
        kernel: K,
        bind_group: &wgpu::BindGroup,
        groups: u32,
    ) {
        let name = kernel.kernel().name;
        let index = labels.len() as u32;
        let timestamp_writes = self.timer.as_ref().and_then(|t| {
            (2 * index + 1 < t.capacity).then_some(wgpu::ComputePassTimestampWrites {
                query_set: &t.queries,
                beginning_of_pass_write_index: Some(2 * index),
                end_of_pass_write_index: Some(2 * index + 1),
            })
        });
        labels.push(kernel.kernel().stage);
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some(name),
            timestamp_writes,
        });
        pass.set_pipeline(&self.pipelines[kernel as usize]);
        pass.set_bind_group(0, bind_group, &[]);
        let (x, y) = self.grid(groups);
        pass.dispatch_workgroups(x, y, 1);
    }

    /// The GPU's own measurement of the current volume (f32, world orientation), read back
    /// asynchronously — for display, without touching positions.
    pub async fn read_volume(&self) -> Result<f64> {
        let bytes = read_buffers(&self.device, &self.queue, &[(&self.b.state, 144)]).await?;
        self.check_lost()?;
        let state: State = bytemuck::pod_read_unaligned(&bytes[0]);
        Ok(self.cpu.working().orientation * f64::from(state.v_final))
    }

    /// Runs a frame ([`GpuDeformer::submit`]) and reads the results back: world positions, the
    /// corrected lattice, and a report whose corrected volume is measured on the CPU in f64.
    pub async fn solve(
        &mut self,
        lattice: &Lattice,
        correction: &Correction,
    ) -> Result<GpuSolution> {
        let (labels, prepared_passes) = self.submit_frame(lattice, correction)?;
        let vertices = self.base.vertices as u64;
        let nodes = self.base.nodes as u64;
        let mut sources = vec![
            (&self.b.x, 16 * vertices),
            (&self.b.state, 144),
            (&self.b.disp, 16 * nodes),
            (&self.b.normals, 16 * vertices),
            (&self.b.folds, 4),
        ];
        if let Some(t) = &self.timer {
            sources.push((
                &t.resolve,
                8 * u64::from((2 * labels.len() as u32).min(t.capacity)),
            ));
        }
        let bytes = read_buffers(&self.device, &self.queue, &sources).await?;
        self.check_lost()?;
        let state: State = bytemuck::pod_read_unaligned(&bytes[1]);
        degenerate_status(&state, &prepared_passes)?;
        let positions = self.world_positions(&bytemuck::pod_collect_to_vec(&bytes[0]));
        let corrected = self.corrected_lattice(lattice, &bytemuck::pod_collect_to_vec(&bytes[2]));
        let w = self.cpu.working();
        let reference = correction.reference_volume.unwrap_or(w.rest_volume);
        let checked = check_frame(w.mesh, &positions, correction, reference)?;
        let normals = self.world_normals(&bytemuck::pod_collect_to_vec(&bytes[3]));
        let stages = self.stage_times(&labels, bytes.get(5));
        let sum_alpha2 = prepared_passes
            .iter()
            .enumerate()
            .filter(|(_, p)| p.1)
            .map(|(i, _)| f64::from(state.sum_alpha2[i.min(7)]))
            .collect();
        Ok(GpuSolution {
            positions,
            normals,
            lattice: corrected,
            report: GpuReport {
                rest_volume: w.rest_volume,
                reference_volume: reference,
                plain_volume: w.orientation * f64::from(state.v_plain),
                gpu_volume: w.orientation * f64::from(state.v_final),
                corrected_volume: checked.corrected_volume,
                relative_error: checked.relative_error,
                constraint_residual: checked.constraint_residual,
                sum_alpha2,
                folds: bytemuck::pod_read_unaligned(&bytes[4][..4]),
                stages,
            },
        })
    }

    /// World positions in the mesh's vertex order from the read-back working coordinates
    /// (vertices outside the lattice keep their rest position exactly).
    fn world_positions(&self, x: &[[f32; 4]]) -> Vec<DVec3> {
        let w = self.cpu.working();
        let mut positions = w.mesh.positions.clone();
        for v in 0..self.base.inside as usize {
            let d = DVec3::new(
                f64::from(x[v][0] - self.rest32[v][0]),
                f64::from(x[v][1] - self.rest32[v][1]),
                f64::from(x[v][2] - self.rest32[v][2]),
            );
            positions[w.order[v] as usize] += w.rotation * d;
        }
        positions
    }

    /// `lattice` plus the correction's offsets, from the read-back total displacements.
    fn corrected_lattice(&self, lattice: &Lattice, disp: &[[f32; 4]]) -> Lattice {
        let r = self.cpu.working().rotation;
        let user = lattice.local_displacements();
        let mut corrected = lattice.clone();
        for ((p, d), u) in corrected.points_mut().iter_mut().zip(disp).zip(&user) {
            let offset = DVec3::new(
                f64::from(d[0]) - f64::from(u.x as f32),
                f64::from(d[1]) - f64::from(u.y as f32),
                f64::from(d[2]) - f64::from(u.z as f32),
            );
            *p += r * offset;
        }
        corrected
    }

    /// Unit world normals in the mesh's vertex order.
    fn world_normals(&self, gpu_normals: &[[f32; 4]]) -> Vec<DVec3> {
        let w = self.cpu.working();
        let mut normals = vec![DVec3::Z; gpu_normals.len()];
        for (v, n) in gpu_normals.iter().enumerate() {
            let local = DVec3::new(f64::from(n[0]), f64::from(n[1]), f64::from(n[2]));
            // A mirrored frame mirrors normals too; outward stays outward after the rotation.
            normals[w.order[v] as usize] = w.rotation * (local * w.orientation);
        }
        normals
    }

    /// GPU time per stage from the resolved timestamps (`None` without timestamp queries).
    fn stage_times(&self, labels: &[&'static str], raw: Option<&Vec<u8>>) -> Option<StageTimes> {
        let (t, raw) = (self.timer.as_ref()?, raw?);
        let ticks: Vec<u64> = bytemuck::pod_collect_to_vec(raw);
        let mut stages = StageTimes::default();
        for (i, stage) in labels.iter().enumerate() {
            if let (Some(&a), Some(&b)) = (ticks.get(2 * i), ticks.get(2 * i + 1)) {
                let known = stages.add(stage, b.saturating_sub(a) as f64 * t.period_ns / 1e6);
                debug_assert!(known, "kernel stage `{stage}` is not a StageTimes stage");
            }
        }
        Some(stages)
    }
}
