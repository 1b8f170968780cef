//! The renderer proper: takes `&Device, &Queue` and draws into any colour view, so the browser
//! binding (a canvas surface) and the native tests (an offscreen texture on lavapipe) share it.
//! It holds no geometry logic: the page hands it flat arrays (positions, normals, line vertices,
//! point instances) and a view-projection matrix.

use bytemuck::{Pod, Zeroable};
use wgpu::util::DeviceExt;

/// The shader of every pipeline (`www/viewer/shaders/viewer.wgsl`, beside this crate).
pub const SHADER: &str = include_str!("../shaders/viewer.wgsl");

/// Floats per line vertex: x, y, z, r, g, b, a.
pub const LINE_FLOATS: usize = 7;
/// Floats per point instance: x, y, z, diameter in pixels, r, g, b, a.
pub const POINT_FLOATS: usize = 8;

const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth24Plus;
/// Clear colour (display values): a dark slate, so grey meshes and white handles both read.
pub const BACKGROUND: [f64; 3] = [0.105, 0.115, 0.135];

/// Mirror of WGSL `Camera` (std140-compatible: a mat4 then two vec4).
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct CameraUniform {
    view_proj: [f32; 16],
    eye: [f32; 4],
    viewport: [f32; 4],
}
const _: () = assert!(std::mem::size_of::<CameraUniform>() == 96);

/// What the page can get wrong when it hands data over; named by field and length.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ViewerError {
    /// An array's length does not fit its layout (`field`, `len`, what was expected).
    Length {
        field: &'static str,
        len: usize,
        expected: String,
    },
    /// A triangle index points past the vertices.
    IndexOutOfRange { index: u32, vertices: usize },
}

impl std::fmt::Display for ViewerError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ViewerError::Length {
                field,
                len,
                expected,
            } => {
                write!(f, "{field}: length {len}, expected {expected}")
            }
            ViewerError::IndexOutOfRange { index, vertices } => {
                write!(
                    f,
                    "indices: {index} is out of range for {vertices} vertices"
                )
            }
        }
    }
}

impl std::error::Error for ViewerError {}

/// A vertex buffer that grows (never shrinks) to what is written into it.
struct Growable {
    buffer: wgpu::Buffer,
    capacity: u64,
    usage: wgpu::BufferUsages,
    label: &'static str,
}

impl Growable {
    fn new(device: &wgpu::Device, label: &'static str, usage: wgpu::BufferUsages) -> Self {
        let usage = usage | wgpu::BufferUsages::COPY_DST;
        Growable {
            buffer: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: 256,
                usage,
                mapped_at_creation: false,
            }),
            capacity: 256,
            usage,
            label,
        }
    }

    fn write(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, bytes: &[u8]) {
        // Buffer writes must be multiples of 4 bytes; every array here is f32/u32.
        let size = bytes.len() as u64;
        if size > self.capacity {
            let capacity = size.next_power_of_two().max(256);
            self.buffer = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(self.label),
                size: capacity,
                usage: self.usage,
                mapped_at_creation: false,
            });
            self.capacity = capacity;
        }
        if size > 0 {
            queue.write_buffer(&self.buffer, 0, bytes);
        }
    }
}

/// Draws the mesh, overlay lines and points.
pub struct Renderer {
    mesh_pipeline: wgpu::RenderPipeline,
    line_pipeline: wgpu::RenderPipeline,
    point_pipeline: wgpu::RenderPipeline,
    camera: wgpu::Buffer,
    camera_group: wgpu::BindGroup,
    positions: Growable,
    normals: Growable,
    flags: Growable,
    indices: Growable,
    lines: Growable,
    points: Growable,
    vertex_count: usize,
    index_count: u32,
    line_count: u32,
    point_count: u32,
    srgb: bool,
    depth: Option<(wgpu::TextureView, u32, u32)>,
    uniform: CameraUniform,
}

fn vertex_layout(
    stride: usize,
    attributes: &'static [wgpu::VertexAttribute],
    step_mode: wgpu::VertexStepMode,
) -> wgpu::VertexBufferLayout<'static> {
    wgpu::VertexBufferLayout {
        array_stride: stride as u64,
        step_mode,
        attributes,
    }
}

const MESH_POSITION: [wgpu::VertexAttribute; 1] = wgpu::vertex_attr_array![0 => Float32x3];
const MESH_NORMAL: [wgpu::VertexAttribute; 1] = wgpu::vertex_attr_array![1 => Float32x3];
const MESH_FLAG: [wgpu::VertexAttribute; 1] = wgpu::vertex_attr_array![2 => Float32];
const LINE_ATTRS: [wgpu::VertexAttribute; 2] =
    wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x4];
const POINT_ATTRS: [wgpu::VertexAttribute; 2] =
    wgpu::vertex_attr_array![0 => Float32x4, 1 => Float32x4];

impl Renderer {
    /// Builds the pipelines for colour targets of `format`.
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Self {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("viewer.wgsl"),
            source: wgpu::ShaderSource::Wgsl(SHADER.into()),
        });
        let group_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("viewer camera"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("viewer"),
            bind_group_layouts: &[Some(&group_layout)],
            immediate_size: 0,
        });
        let camera = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("viewer camera"),
            contents: bytemuck::bytes_of(&CameraUniform::zeroed()),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        let camera_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("viewer camera"),
            layout: &group_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: camera.as_entire_binding(),
            }],
        });
        let blend = Some(wgpu::BlendState::ALPHA_BLENDING);
        let pipeline = |label: &str,
                        vs: &str,
                        fs: &str,
                        buffers: &[Option<wgpu::VertexBufferLayout<'_>>],
                        topology: wgpu::PrimitiveTopology,
                        depth_write: bool,
                        depth_compare: wgpu::CompareFunction,
                        blend: Option<wgpu::BlendState>| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some(vs),
                    compilation_options: Default::default(),
                    buffers,
                },
                primitive: wgpu::PrimitiveState {
                    topology,
                    ..Default::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(depth_write),
                    depth_compare: Some(depth_compare),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample: Default::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some(fs),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format,
                        blend,
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let mesh_pipeline = pipeline(
            "viewer mesh",
            "vs_mesh",
            "fs_mesh",
            &[
                Some(vertex_layout(
                    12,
                    &MESH_POSITION,
                    wgpu::VertexStepMode::Vertex,
                )),
                Some(vertex_layout(
                    12,
                    &MESH_NORMAL,
                    wgpu::VertexStepMode::Vertex,
                )),
                Some(vertex_layout(4, &MESH_FLAG, wgpu::VertexStepMode::Vertex)),
            ],
            wgpu::PrimitiveTopology::TriangleList,
            true,
            wgpu::CompareFunction::Less,
            None,
        );
        // Overlays are drawn over the mesh (the lattice surrounds it; hidden handles must stay
        // pickable and visible), with alpha from their colours.
        let line_pipeline = pipeline(
            "viewer lines",
            "vs_line",
            "fs_line",
            &[Some(vertex_layout(
                LINE_FLOATS * 4,
                &LINE_ATTRS,
                wgpu::VertexStepMode::Vertex,
            ))],
            wgpu::PrimitiveTopology::LineList,
            false,
            wgpu::CompareFunction::Always,
            blend,
        );
        let point_pipeline = pipeline(
            "viewer points",
            "vs_point",
            "fs_point",
            &[Some(vertex_layout(
                POINT_FLOATS * 4,
                &POINT_ATTRS,
                wgpu::VertexStepMode::Instance,
            ))],
            wgpu::PrimitiveTopology::TriangleList,
            false,
            wgpu::CompareFunction::Always,
            blend,
        );
        let vb = wgpu::BufferUsages::VERTEX;
        Renderer {
            mesh_pipeline,
            line_pipeline,
            point_pipeline,
            camera,
            camera_group,
            positions: Growable::new(device, "viewer positions", vb),
            normals: Growable::new(device, "viewer normals", vb),
            flags: Growable::new(device, "viewer flags", vb),
            indices: Growable::new(device, "viewer indices", wgpu::BufferUsages::INDEX),
            lines: Growable::new(device, "viewer lines", vb),
            points: Growable::new(device, "viewer points", vb),
            vertex_count: 0,
            index_count: 0,
            line_count: 0,
            point_count: 0,
            srgb: format.is_srgb(),
            depth: None,
            uniform: CameraUniform::zeroed(),
        }
    }

    /// Replaces the mesh: positions and normals x, y, z per vertex, three indices per triangle.
    /// Fold flags are reset to zero.
    pub fn set_mesh(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        positions: &[f32],
        normals: &[f32],
        indices: &[u32],
    ) -> Result<(), ViewerError> {
        if !positions.len().is_multiple_of(3) {
            return Err(ViewerError::Length {
                field: "positions",
                len: positions.len(),
                expected: "a multiple of 3".into(),
            });
        }
        if !indices.len().is_multiple_of(3) {
            return Err(ViewerError::Length {
                field: "indices",
                len: indices.len(),
                expected: "a multiple of 3".into(),
            });
        }
        let n = positions.len() / 3;
        if let Some(&bad) = indices.iter().find(|&&i| i as usize >= n) {
            return Err(ViewerError::IndexOutOfRange {
                index: bad,
                vertices: n,
            });
        }
        self.vertex_count = n;
        self.update_mesh(device, queue, positions, normals)?;
        self.indices
            .write(device, queue, bytemuck::cast_slice(indices));
        self.index_count = indices.len() as u32;
        self.set_flags(device, queue, &[])
    }

    /// The mesh's position and normal vertex buffers (three `f32` per vertex, `COPY_DST`), for
    /// a GPU-side copy of a frame computed on the same device; valid until the next
    /// [`Renderer::set_mesh`].
    pub fn mesh_buffers(&self) -> (&wgpu::Buffer, &wgpu::Buffer) {
        (&self.positions.buffer, &self.normals.buffer)
    }

    /// New positions and normals for the same vertices (one frame of the deformation).
    pub fn update_mesh(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        positions: &[f32],
        normals: &[f32],
    ) -> Result<(), ViewerError> {
        let expected = 3 * self.vertex_count;
        for (field, a) in [("positions", positions), ("normals", normals)] {
            if a.len() != expected {
                return Err(ViewerError::Length {
                    field,
                    len: a.len(),
                    expected: format!("{expected} (3 × {} vertices)", self.vertex_count),
                });
            }
        }
        self.positions
            .write(device, queue, bytemuck::cast_slice(positions));
        self.normals
            .write(device, queue, bytemuck::cast_slice(normals));
        Ok(())
    }

    /// Per-vertex highlight (fold-over), 0 or 1 per vertex; empty clears it.
    pub fn set_flags(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        flags: &[u8],
    ) -> Result<(), ViewerError> {
        if !flags.is_empty() && flags.len() != self.vertex_count {
            return Err(ViewerError::Length {
                field: "flags",
                len: flags.len(),
                expected: format!("0 or {} (one per vertex)", self.vertex_count),
            });
        }
        let values: Vec<f32> = if flags.is_empty() {
            vec![0.0; self.vertex_count]
        } else {
            flags.iter().map(|&f| f32::from(f.min(1))).collect()
        };
        self.flags
            .write(device, queue, bytemuck::cast_slice(&values));
        Ok(())
    }

    /// Overlay line segments: pairs of vertices of [`LINE_FLOATS`] floats.
    pub fn set_lines(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        data: &[f32],
    ) -> Result<(), ViewerError> {
        if !data.len().is_multiple_of(2 * LINE_FLOATS) {
            return Err(ViewerError::Length {
                field: "lines",
                len: data.len(),
                expected: format!(
                    "a multiple of {} (two vertices per segment)",
                    2 * LINE_FLOATS
                ),
            });
        }
        self.lines.write(device, queue, bytemuck::cast_slice(data));
        self.line_count = (data.len() / LINE_FLOATS) as u32;
        Ok(())
    }

    /// Point instances of [`POINT_FLOATS`] floats.
    pub fn set_points(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        data: &[f32],
    ) -> Result<(), ViewerError> {
        if !data.len().is_multiple_of(POINT_FLOATS) {
            return Err(ViewerError::Length {
                field: "points",
                len: data.len(),
                expected: format!("a multiple of {POINT_FLOATS}"),
            });
        }
        self.points.write(device, queue, bytemuck::cast_slice(data));
        self.point_count = (data.len() / POINT_FLOATS) as u32;
        Ok(())
    }

    /// The camera: a column-major view-projection matrix (clip z in 0..1) and the eye.
    pub fn set_camera(&mut self, view_proj: &[f32], eye: &[f32]) -> Result<(), ViewerError> {
        if view_proj.len() != 16 {
            return Err(ViewerError::Length {
                field: "viewProj",
                len: view_proj.len(),
                expected: "16".into(),
            });
        }
        if eye.len() != 3 {
            return Err(ViewerError::Length {
                field: "eye",
                len: eye.len(),
                expected: "3".into(),
            });
        }
        self.uniform.view_proj.copy_from_slice(view_proj);
        self.uniform.eye = [eye[0], eye[1], eye[2], 1.0];
        Ok(())
    }

    /// Draws one frame into `target` (`width` × `height` pixels).
    pub fn render(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        target: &wgpu::TextureView,
        width: u32,
        height: u32,
    ) {
        let (width, height) = (width.max(1), height.max(1));
        if !matches!(&self.depth, Some((_, w, h)) if *w == width && *h == height) {
            let texture = device.create_texture(&wgpu::TextureDescriptor {
                label: Some("viewer depth"),
                size: wgpu::Extent3d {
                    width,
                    height,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: DEPTH_FORMAT,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                view_formats: &[],
            });
            self.depth = Some((texture.create_view(&Default::default()), width, height));
        }
        self.uniform.viewport = [
            width as f32,
            height as f32,
            if self.srgb { 1.0 } else { 0.0 },
            0.0,
        ];
        queue.write_buffer(&self.camera, 0, bytemuck::bytes_of(&self.uniform));
        let depth = &self.depth.as_ref().expect("depth view created above").0;
        let clear = if self.srgb {
            BACKGROUND.map(|c| c.powf(2.2))
        } else {
            BACKGROUND
        };
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("viewer frame"),
        });
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("viewer"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: target,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color {
                            r: clear[0],
                            g: clear[1],
                            b: clear[2],
                            a: 1.0,
                        }),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: depth,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Store,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_bind_group(0, &self.camera_group, &[]);
            if self.index_count > 0 {
                pass.set_pipeline(&self.mesh_pipeline);
                pass.set_vertex_buffer(0, self.positions.buffer.slice(..));
                pass.set_vertex_buffer(1, self.normals.buffer.slice(..));
                pass.set_vertex_buffer(2, self.flags.buffer.slice(..));
                pass.set_index_buffer(self.indices.buffer.slice(..), wgpu::IndexFormat::Uint32);
                pass.draw_indexed(0..self.index_count, 0, 0..1);
            }
            if self.line_count > 0 {
                pass.set_pipeline(&self.line_pipeline);
                pass.set_vertex_buffer(0, self.lines.buffer.slice(..));
                pass.draw(0..self.line_count, 0..1);
            }
            if self.point_count > 0 {
                pass.set_pipeline(&self.point_pipeline);
                pass.set_vertex_buffer(0, self.points.buffer.slice(..));
                pass.draw(0..6, 0..self.point_count);
            }
        }
        queue.submit([encoder.finish()]);
    }
}
