//! The device buffers of one mesh and lattice: created and filled at set-up from the [`Plan`],
//! sized by role ([`Buf`]), and rewritten with each frame's inputs. Also the reduction's
//! per-level bind groups and the timestamp queries.

use wgpu::util::DeviceExt;

use super::kernels::{self, Buf, K};
use super::layout::{MAX_DRAGS, Params, ReduceParams, State};
use super::setup::Plan;
use crate::Result;
use crate::corrector::SolveInputs;
use crate::ffd::Lattice;

/// Timestamp queries (two per dispatch).
const TIMER_QUERIES: u32 = 256;
/// Parameter slots: one per pass (at most 3 drag-only + 3 volume), one for the final
/// measurement, one for measuring the plain FFD when no pass does.
pub(super) const SLOTS: usize = 8;

/// The device buffers of one mesh and lattice, by role ([`Buf`]).
pub(super) struct Buffers {
    pub(super) rest: wgpu::Buffer,
    pub(super) x: wgpu::Buffer,
    pub(super) vbase: wgpu::Buffer,
    pub(super) vweights: wgpu::Buffer,
    pub(super) disp: wgpu::Buffer,
    pub(super) tri: wgpu::Buffer,
    pub(super) inc_offset: wgpu::Buffer,
    pub(super) inc_face: wgpu::Buffer,
    pub(super) g: wgpu::Buffer,
    pub(super) chunks: wgpu::Buffer,
    pub(super) partial: wgpu::Buffer,
    pub(super) node_source: wgpu::Buffer,
    pub(super) alpha: wgpu::Buffer,
    pub(super) winv: wgpu::Buffer,
    pub(super) drag_rows: wgpu::Buffer,
    pub(super) drag_info: wgpu::Buffer,
    pub(super) drag_ids: wgpu::Buffer,
    pub(super) state: wgpu::Buffer,
    pub(super) delta: wgpu::Buffer,
    pub(super) normals: wgpu::Buffer,
    pub(super) world: wgpu::Buffer,
    pub(super) order: wgpu::Buffer,
    pub(super) rest_world: wgpu::Buffer,
    pub(super) out_positions: wgpu::Buffer,
    pub(super) out_normals: wgpu::Buffer,
    pub(super) out_indices: wgpu::Buffer,
    pub(super) vderivs: wgpu::Buffer,
    pub(super) jacobian: wgpu::Buffer,
    pub(super) folds: wgpu::Buffer,
    /// Per pass slot.
    pub(super) params: Vec<wgpu::Buffer>,
    /// The reduction's levels ping-pong between these two.
    pub(super) scratch: [wgpu::Buffer; 2],
}

impl Buffers {
    pub(super) fn upload(
        device: &wgpu::Device,
        plan: &Plan,
        derivs: &[f32],
        nodes: usize,
    ) -> Buffers {
        let zeros = |n: usize| vec![0u8; 4 * n.max(1)];
        let vertices = plan.rest32.len();
        Buffers {
            rest: storage(device, "rest", bytemuck::cast_slice(&plan.rest32)),
            x: storage(device, "x", bytemuck::cast_slice(&plan.rest32)),
            vbase: storage(device, "vbase", bytemuck::cast_slice(&plan.bases)),
            vweights: storage(device, "vweights", bytemuck::cast_slice(&plan.weights)),
            disp: storage(device, "disp", &zeros(4 * nodes)),
            tri: storage(device, "tri", bytemuck::cast_slice(&plan.triangles)),
            inc_offset: storage(device, "inc_offset", bytemuck::cast_slice(&plan.inc_offset)),
            inc_face: storage(device, "inc_face", bytemuck::cast_slice(&plan.inc_face)),
            g: storage(device, "g", &zeros(vertices)),
            chunks: storage(device, "chunks", bytemuck::cast_slice(&plan.chunks)),
            partial: storage(device, "partial", &zeros(plan.vol_base + plan.chunks.len())),
            node_source: storage(
                device,
                "node_source",
                bytemuck::cast_slice(&plan.node_source),
            ),
            alpha: storage(device, "alpha", &zeros(nodes + 1)),
            winv: storage(device, "winv", &zeros(nodes)),
            drag_rows: storage(device, "drag_rows", &zeros(MAX_DRAGS * nodes)),
            drag_info: storage(device, "drag_info", &zeros(4 * 2 * MAX_DRAGS)),
            drag_ids: storage(device, "drag_ids", &zeros(4 * MAX_DRAGS)),
            state: storage(device, "state", bytemuck::bytes_of(&State::default())),
            delta: storage(device, "delta", &zeros(nodes)),
            normals: storage(device, "normals", &zeros(4 * vertices)),
            world: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("world"),
                contents: bytemuck::bytes_of(&plan.world),
                usage: wgpu::BufferUsages::UNIFORM,
            }),
            order: storage(device, "order", bytemuck::cast_slice(&plan.order)),
            rest_world: storage(device, "rest_world", bytemuck::cast_slice(&plan.rest_world)),
            out_positions: output(device, "positions", bytemuck::cast_slice(&plan.rest_world)),
            out_normals: output(
                device,
                "normals (world)",
                bytemuck::cast_slice(&plan.rest_normals),
            ),
            out_indices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("indices"),
                contents: padded(bytemuck::cast_slice(&plan.indices)),
                usage: wgpu::BufferUsages::INDEX
                    | wgpu::BufferUsages::STORAGE
                    | wgpu::BufferUsages::COPY_SRC,
            }),
            vderivs: storage(device, "vderivs", bytemuck::cast_slice(derivs)),
            jacobian: output(
                device,
                "jacobian",
                bytemuck::cast_slice(&vec![1.0f32; vertices]),
            ),
            folds: storage(device, "folds", &zeros(4)),
            params: (0..SLOTS)
                .map(|_| {
                    device.create_buffer(&wgpu::BufferDescriptor {
                        label: Some("params"),
                        size: std::mem::size_of::<Params>() as u64,
                        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                        mapped_at_creation: false,
                    })
                })
                .collect(),
            scratch: [
                storage(device, "reduce scratch a", &zeros(plan.scratch_len())),
                storage(device, "reduce scratch b", &zeros(plan.scratch_len())),
            ],
        }
    }

    /// The buffer bound as `role` by the kernels of pass slot `slot` (`None` for the
    /// reduction's per-level roles).
    pub(super) fn get(&self, role: Buf, slot: usize) -> Option<&wgpu::Buffer> {
        Some(match role {
            Buf::Params => self.params.get(slot)?,
            Buf::Rest => &self.rest,
            Buf::X => &self.x,
            Buf::VBase => &self.vbase,
            Buf::VWeights => &self.vweights,
            Buf::Disp => &self.disp,
            Buf::Tri => &self.tri,
            Buf::IncOffset => &self.inc_offset,
            Buf::IncFace => &self.inc_face,
            Buf::G => &self.g,
            Buf::Chunks => &self.chunks,
            Buf::Partial => &self.partial,
            Buf::Alpha => &self.alpha,
            Buf::WInv => &self.winv,
            Buf::DragRows => &self.drag_rows,
            Buf::DragInfo => &self.drag_info,
            Buf::DragIds => &self.drag_ids,
            Buf::State => &self.state,
            Buf::Delta => &self.delta,
            Buf::Normals => &self.normals,
            Buf::World => &self.world,
            Buf::Order => &self.order,
            Buf::RestWorld => &self.rest_world,
            Buf::OutPositions => &self.out_positions,
            Buf::OutNormals => &self.out_normals,
            Buf::VDerivs => &self.vderivs,
            Buf::Jacobian => &self.jacobian,
            Buf::Folds => &self.folds,
            Buf::NodeSource => &self.node_source,
            Buf::ReduceParams | Buf::Segments | Buf::ReduceIn | Buf::ReduceOut => return None,
        })
    }

    /// Uploads a frame's inputs: the lattice displacements, inverse weights, drag rows,
    /// sources and targets, and the reset frame state.
    pub(super) fn write_inputs(
        &self,
        queue: &wgpu::Queue,
        lattice: &Lattice,
        prepared: &SolveInputs,
        orientation: f64,
    ) {
        let nodes = prepared.nodes;
        let disp: Vec<[f32; 4]> = lattice
            .local_displacements()
            .iter()
            .map(|d| [d.x as f32, d.y as f32, d.z as f32, 0.0])
            .collect();
        let winv: Vec<f32> = prepared.inv_w.iter().map(|&w| w as f32).collect();
        let mut rows = vec![0f32; MAX_DRAGS * nodes];
        for (k, r) in prepared.rows.iter().enumerate() {
            for (d, &v) in rows[k * nodes..(k + 1) * nodes].iter_mut().zip(r) {
                *d = v as f32;
            }
        }
        let mut info = vec![[0f32; 4]; 2 * MAX_DRAGS];
        // Vertex ids as u32, never as f32 bit patterns (a GPU may flush subnormal ones to 0).
        let mut ids = vec![[0u32; 4]; MAX_DRAGS];
        for (k, (src, t)) in prepared.sources.iter().zip(&prepared.targets).enumerate() {
            info[2 * k] = [t.x as f32, t.y as f32, t.z as f32, 0.0];
            for (q, &(v, w)) in src.iter().take(3).enumerate() {
                info[2 * k + 1][q] = w as f32;
                ids[k][q] = v;
            }
            ids[k][3] = src.len().min(3) as u32;
        }
        let state = State {
            v_ref: (orientation * prepared.reference) as f32,
            ..Default::default()
        };
        let q = queue;
        q.write_buffer(&self.disp, 0, bytemuck::cast_slice(&disp));
        q.write_buffer(&self.winv, 0, bytemuck::cast_slice(&winv));
        q.write_buffer(&self.drag_rows, 0, bytemuck::cast_slice(&rows));
        q.write_buffer(&self.drag_info, 0, bytemuck::cast_slice(&info));
        q.write_buffer(&self.drag_ids, 0, bytemuck::cast_slice(&ids));
        q.write_buffer(&self.state, 0, bytemuck::bytes_of(&state));
        q.write_buffer(&self.folds, 0, &[0u8; 16]);
    }
}

/// One level of the segmented reduction: its segments, parameters and bindings.
pub(super) struct ReduceLevel {
    pub(super) segments: u32,
    // Kept alive for the bind group.
    _params: wgpu::Buffer,
    _segments: wgpu::Buffer,
    pub(super) bind_group: wgpu::BindGroup,
}

/// The bind groups of a reduction's `levels`: the first reads the partials through the node
/// lists, each next one the previous level's outputs (ping-pong scratch), and the last writes α
/// (and the volume after it) from `out_offset`, divided by 6.
pub(super) fn reduce_levels(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    b: &Buffers,
    levels: &[Vec<[u32; 2]>],
    out_offset: usize,
) -> Result<Vec<ReduceLevel>> {
    let last = levels.len().saturating_sub(1);
    levels
        .iter()
        .enumerate()
        .map(|(i, segments)| {
            let params = ReduceParams {
                segments: segments.len() as u32,
                gather: u32::from(i == 0),
                out_offset: if i == last { out_offset as u32 } else { 0 },
                scale: if i == last { 1.0 / 6.0 } else { 1.0 },
            };
            let params = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("reduce params"),
                contents: bytemuck::bytes_of(&params),
                usage: wgpu::BufferUsages::UNIFORM,
            });
            let segment_buffer = storage(device, "reduce segments", bytemuck::cast_slice(segments));
            let input = if i == 0 {
                &b.partial
            } else {
                &b.scratch[(i - 1) % 2]
            };
            let output = if i == last {
                &b.alpha
            } else {
                &b.scratch[i % 2]
            };
            let bind_group =
                kernels::bind_group(device, K::AlphaReduce.kernel(), layout, |role| match role {
                    Buf::ReduceParams => Some(&params),
                    Buf::Segments => Some(&segment_buffer),
                    Buf::ReduceIn => Some(input),
                    Buf::ReduceOut => Some(output),
                    other => b.get(other, 0),
                })?;
            Ok(ReduceLevel {
                segments: segments.len() as u32,
                _params: params,
                _segments: segment_buffer,
                bind_group,
            })
        })
        .collect()
}

pub(super) struct Timer {
    pub(super) queries: wgpu::QuerySet,
    pub(super) resolve: wgpu::Buffer,
    pub(super) capacity: u32,
    pub(super) period_ns: f64,
}

impl Timer {
    /// Timestamp queries where the device has them.
    pub(super) fn new(device: &wgpu::Device, queue: &wgpu::Queue) -> Option<Timer> {
        device
            .features()
            .contains(wgpu::Features::TIMESTAMP_QUERY)
            .then(|| Timer {
                queries: device.create_query_set(&wgpu::QuerySetDescriptor {
                    label: Some("stage timestamps"),
                    ty: wgpu::QueryType::Timestamp,
                    count: TIMER_QUERIES,
                }),
                resolve: device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("timestamp resolve"),
                    size: 8 * u64::from(TIMER_QUERIES),
                    usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                    mapped_at_creation: false,
                }),
                capacity: TIMER_QUERIES,
                period_ns: f64::from(queue.get_timestamp_period()),
            })
    }
}

/// `bytes`, or one zero word for empty contents (empty bindings are not allowed).
fn padded(bytes: &[u8]) -> &[u8] {
    const EMPTY: [u8; 16] = [0; 16];
    if bytes.is_empty() { &EMPTY } else { bytes }
}

fn storage(device: &wgpu::Device, label: &str, bytes: &[u8]) -> wgpu::Buffer {
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents: padded(bytes),
        usage: wgpu::BufferUsages::STORAGE
            | wgpu::BufferUsages::COPY_DST
            | wgpu::BufferUsages::COPY_SRC,
    })
}

/// An output buffer: written by the `world` kernel, bound as a vertex buffer by whoever draws.
fn output(device: &wgpu::Device, label: &str, bytes: &[u8]) -> wgpu::Buffer {
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents: padded(bytes),
        usage: wgpu::BufferUsages::STORAGE
            | wgpu::BufferUsages::VERTEX
            | wgpu::BufferUsages::COPY_SRC,
    })
}
