//! The compute kernels as one table: each kernel's shader file and its bindings, in `@binding`
//! order, by buffer role. The bind-group layouts (explicit and labelled), the pipelines and the
//! bind groups are all built from it, and a test checks it against every shader's own
//! declarations (naga), so a binding cannot drift from its shader.

use super::shaders;

/// A buffer a kernel binds, by its role in the frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Buf {
    /// Per-dispatch parameters (`Params`, one uniform buffer per pass slot).
    Params,
    /// f32 rest coordinates (local, centred; `vec4` per working vertex).
    Rest,
    /// Current coordinates.
    X,
    /// Per inside vertex: the first node of its cell.
    VBase,
    /// Per inside vertex: its basis weights, `ou + ov + ow` of them.
    VWeights,
    /// Lattice displacements (local; `vec4` per node).
    Disp,
    /// Triangles in working indices.
    Tri,
    /// Vertex → incident faces (CSR offsets).
    IncOffset,
    /// Vertex → incident faces (face ids).
    IncFace,
    /// The pass axis' face terms `g_v`.
    G,
    /// `(first vertex, count)` per chunk.
    Chunks,
    /// α partials per (chunk, slot), then one volume partial per chunk.
    Partial,
    /// α per node, then the volume.
    Alpha,
    /// Inverse node weights.
    WInv,
    /// Drag rows, dense over nodes.
    DragRows,
    /// Drag targets and source weights.
    DragInfo,
    /// Drag source vertex ids.
    DragIds,
    /// The frame state (`State`).
    State,
    /// This pass' node offsets.
    Delta,
    /// Unit vertex normals.
    Normals,
    /// The lattice frame for the world-space outputs (`World`).
    World,
    /// Per inside vertex: its basis derivatives (over the box size), laid out as `VWeights`.
    VDerivs,
    /// Output: the Jacobian determinant per mesh vertex (f32).
    Jacobian,
    /// The number of folded vertices (`atomic<u32>`).
    Folds,
    /// Working vertex → mesh vertex.
    Order,
    /// f32 rest positions, world space, mesh order (three per vertex).
    RestWorld,
    /// Output: world positions, mesh order, three f32 per vertex (also a vertex buffer).
    OutPositions,
    /// Output: world unit normals, mesh order, three f32 per vertex (also a vertex buffer).
    OutNormals,
    /// `alpha_reduce`: this level's `ReduceParams`.
    ReduceParams,
    /// `alpha_reduce`: this level's segments.
    Segments,
    /// `alpha_reduce`: node → partials list (read on the first level).
    NodeSource,
    /// `alpha_reduce`: this level's inputs.
    ReduceIn,
    /// `alpha_reduce`: this level's outputs.
    ReduceOut,
}

/// How a kernel binds a buffer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Access {
    /// `var<uniform>`.
    Uniform,
    /// `var<storage, read>`.
    Read,
    /// `var<storage, read_write>`.
    ReadWrite,
}

/// One compute kernel: `src/gpu/shaders/<name>.wgsl`, entry point `main`, bind group 0.
#[derive(Debug)]
pub struct Kernel {
    /// File stem and pipeline label.
    pub name: &'static str,
    /// The [`StageTimes`](crate::corrector::StageTimes) stage its timestamps count towards.
    pub stage: &'static str,
    /// The kernel's own WGSL (without the shared prelude).
    pub body: &'static str,
    /// Whether it reads the frame state (`state.wgsl` is prepended).
    pub state: bool,
    /// Its bindings; `@binding(i)` is entry `i`.
    pub bindings: &'static [(Buf, Access)],
}

use Access::{Read, ReadWrite, Uniform};

/// Kernel indices into [`KERNELS`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum K {
    Ffd = 0,
    Gradient = 1,
    AlphaPartial = 2,
    AlphaReduce = 3,
    Solve = 4,
    Offsets = 5,
    Update = 6,
    Normals = 7,
    World = 8,
    Jacobian = 9,
}

impl K {
    pub(crate) fn kernel(self) -> &'static Kernel {
        &KERNELS[self as usize]
    }
}

/// Every kernel, in pipeline order.
pub const KERNELS: [Kernel; 10] = [
    Kernel {
        name: "ffd",
        stage: "ffd",
        body: include_str!("shaders/ffd.wgsl"),
        state: false,
        bindings: &[
            (Buf::Params, Uniform),
            (Buf::Rest, Read),
            (Buf::X, ReadWrite),
            (Buf::VBase, Read),
            (Buf::VWeights, Read),
            (Buf::Disp, Read),
        ],
    },
    Kernel {
        name: "gradient",
        stage: "gradient",
        body: include_str!("shaders/gradient.wgsl"),
        state: false,
        bindings: &[
            (Buf::Params, Uniform),
            (Buf::X, Read),
            (Buf::Tri, Read),
            (Buf::IncOffset, Read),
            (Buf::IncFace, Read),
            (Buf::G, ReadWrite),
        ],
    },
    Kernel {
        name: "alpha_partial",
        stage: "alpha",
        body: include_str!("shaders/alpha_partial.wgsl"),
        state: false,
        bindings: &[
            (Buf::Params, Uniform),
            (Buf::Chunks, Read),
            (Buf::VWeights, Read),
            (Buf::G, Read),
            (Buf::X, Read),
            (Buf::Partial, ReadWrite),
        ],
    },
    Kernel {
        name: "alpha_reduce",
        stage: "alpha",
        body: include_str!("shaders/alpha_reduce.wgsl"),
        state: false,
        bindings: &[
            (Buf::ReduceParams, Uniform),
            (Buf::Segments, Read),
            (Buf::NodeSource, Read),
            (Buf::ReduceIn, Read),
            (Buf::ReduceOut, ReadWrite),
        ],
    },
    Kernel {
        name: "solve",
        stage: "solve",
        body: include_str!("shaders/solve.wgsl"),
        state: true,
        bindings: &[
            (Buf::Params, Uniform),
            (Buf::Alpha, Read),
            (Buf::WInv, Read),
            (Buf::DragRows, Read),
            (Buf::DragInfo, Read),
            (Buf::DragIds, Read),
            (Buf::X, Read),
            (Buf::State, ReadWrite),
        ],
    },
    Kernel {
        name: "offsets",
        stage: "solve",
        body: include_str!("shaders/offsets.wgsl"),
        state: true,
        bindings: &[
            (Buf::Params, Uniform),
            (Buf::Alpha, Read),
            (Buf::DragRows, Read),
            (Buf::WInv, Read),
            (Buf::State, Read),
            (Buf::Delta, ReadWrite),
            (Buf::Disp, ReadWrite),
        ],
    },
    Kernel {
        name: "update",
        stage: "update",
        body: include_str!("shaders/update.wgsl"),
        state: false,
        bindings: &[
            (Buf::Params, Uniform),
            (Buf::VBase, Read),
            (Buf::VWeights, Read),
            (Buf::Delta, Read),
            (Buf::X, ReadWrite),
        ],
    },
    Kernel {
        name: "normals",
        stage: "output",
        body: include_str!("shaders/normals.wgsl"),
        state: false,
        bindings: &[
            (Buf::Params, Uniform),
            (Buf::X, Read),
            (Buf::Tri, Read),
            (Buf::IncOffset, Read),
            (Buf::IncFace, Read),
            (Buf::Normals, ReadWrite),
        ],
    },
    Kernel {
        name: "world",
        stage: "output",
        body: include_str!("shaders/world.wgsl"),
        state: false,
        bindings: &[
            (Buf::Params, Uniform),
            (Buf::World, Uniform),
            (Buf::Order, Read),
            (Buf::RestWorld, Read),
            (Buf::Rest, Read),
            (Buf::X, Read),
            (Buf::Normals, Read),
            (Buf::OutPositions, ReadWrite),
            (Buf::OutNormals, ReadWrite),
        ],
    },
    Kernel {
        name: "jacobian",
        stage: "folds",
        body: include_str!("shaders/jacobian.wgsl"),
        state: false,
        bindings: &[
            (Buf::Params, Uniform),
            (Buf::Order, Read),
            (Buf::VBase, Read),
            (Buf::VWeights, Read),
            (Buf::VDerivs, Read),
            (Buf::Disp, Read),
            (Buf::Jacobian, ReadWrite),
            (Buf::Folds, ReadWrite),
        ],
    },
];

/// The kernel's explicit bind-group layout, labelled with its name.
pub(crate) fn bind_group_layout(device: &wgpu::Device, kernel: &Kernel) -> wgpu::BindGroupLayout {
    let entries: Vec<wgpu::BindGroupLayoutEntry> = kernel
        .bindings
        .iter()
        .enumerate()
        .map(|(i, &(_, access))| wgpu::BindGroupLayoutEntry {
            binding: i as u32,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty: match access {
                    Uniform => wgpu::BufferBindingType::Uniform,
                    Read => wgpu::BufferBindingType::Storage { read_only: true },
                    ReadWrite => wgpu::BufferBindingType::Storage { read_only: false },
                },
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        })
        .collect();
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some(kernel.name),
        entries: &entries,
    })
}

/// The kernel's pipeline on `layout` (from [`bind_group_layout`]).
pub(crate) fn pipeline(
    device: &wgpu::Device,
    kernel: &Kernel,
    layout: &wgpu::BindGroupLayout,
) -> wgpu::ComputePipeline {
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(kernel.name),
        source: wgpu::ShaderSource::Wgsl(shaders::source(kernel).into()),
    });
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(kernel.name),
        bind_group_layouts: &[Some(layout)],
        immediate_size: 0,
    });
    device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(kernel.name),
        layout: Some(&pipeline_layout),
        module: &module,
        entry_point: Some("main"),
        compilation_options: Default::default(),
        cache: None,
    })
}

/// A bind group for `kernel`, each binding's buffer given by `buffer(role)`.
pub(crate) fn bind_group<'a>(
    device: &wgpu::Device,
    kernel: &Kernel,
    layout: &wgpu::BindGroupLayout,
    buffer: impl Fn(Buf) -> Option<&'a wgpu::Buffer>,
) -> crate::Result<wgpu::BindGroup> {
    let mut entries = Vec::with_capacity(kernel.bindings.len());
    for (i, &(role, _)) in kernel.bindings.iter().enumerate() {
        let b = buffer(role).ok_or_else(|| {
            crate::Error::Internal(format!(
                "{} binds {role:?}, which has no buffer",
                kernel.name
            ))
        })?;
        entries.push(wgpu::BindGroupEntry {
            binding: i as u32,
            resource: b.as_entire_binding(),
        });
    }
    Ok(device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some(kernel.name),
        layout,
        entries: &entries,
    }))
}

#[cfg(test)]
mod tests {
    use super::KERNELS;
    use crate::corrector::StageTimes;

    #[test]
    fn every_kernel_counts_towards_a_named_stage() {
        for k in &KERNELS {
            assert!(
                StageTimes::NAMES.contains(&k.stage),
                "kernel {} has stage {}",
                k.name,
                k.stage
            );
        }
    }
}
