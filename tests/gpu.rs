//! The GPU pipeline on a real adapter (lavapipe in CI): the parity matrix against the f64 CPU
//! corrector (`common/parity.rs`), refused inaccurate frames, 2-D grids, limits, device loss.
//! Without an adapter the tests fail, unless ISOVOL_ALLOW_NO_GPU=1 says skipping is fine.
#![cfg(all(feature = "gpu", not(target_arch = "wasm32")))]

use crate::common::parity;

use crate::common::*;
use isovol::corrector::{Correction, Deformer, NodeWeights, PointConstraint, SurfacePoint};
use isovol::ffd::{Lattice, LatticeOptions, presets};
use isovol::gpu::{GpuContext, GpuDeformer, GpuFault, request_device};
use isovol::mesh::TriMesh;
use isovol::mesh::primitives::icosphere;
use isovol::{Axis, DVec3, Error};

fn context() -> Option<GpuContext> {
    match pollster::block_on(request_device()) {
        Ok(c) => {
            eprintln!(
                "GPU adapter: {} ({:?}, {:?})",
                c.adapter.name, c.adapter.backend, c.adapter.device_type
            );
            Some(c)
        }
        Err(e) if std::env::var_os("ISOVOL_ALLOW_NO_GPU").is_some() => {
            eprintln!("skipping GPU test: {e}");
            None
        }
        Err(e) => panic!(
            "no GPU adapter ({e}); install mesa-vulkan-drivers (lavapipe) or set ISOVOL_ALLOW_NO_GPU=1"
        ),
    }
}

/// A device on the default adapter with its limits changed by `limits` (lowered, to reach the
/// paths and refusals that big meshes reach on real hardware).
fn device_with(limits: impl FnOnce(wgpu::Limits) -> wgpu::Limits) -> (wgpu::Device, wgpu::Queue) {
    let instance =
        wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    let adapter =
        pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions::default()))
            .unwrap();
    pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        required_limits: limits(adapter.limits()),
        ..Default::default()
    }))
    .unwrap()
}

/// Meshes of `data/meshes/` in the parity matrix (fetched by `scripts/fetch-meshes.sh`).
fn real_meshes() -> Vec<(String, TriMesh)> {
    let Some(dir) = crate::common::real_mesh_dir() else {
        return Vec::new();
    };
    [
        "armadillo.off",
        "bunny00.off",
        "refined_elephant.off",
        "knot1.off",
    ]
    .iter()
    .map(|name| {
        let mesh = isovol::mesh::io::read_mesh(&dir.join(name)).unwrap();
        (name.to_string(), mesh)
    })
    .collect()
}

#[test]
fn gpu_gives_the_cpus_answer_on_every_case_of_the_parity_matrix() {
    let Some(ctx) = context() else { return };
    let cases = parity::cases(&real_meshes());
    let mut output_failures = Vec::new();
    let results = cases
        .iter()
        .map(|case| {
            let cpu = Deformer::new(&case.mesh, &case.lattice)
                .and_then(|mut d| d.solve(&case.lattice, &case.correction));
            let gpu = GpuDeformer::new(&ctx.device, &ctx.queue, &case.mesh, &case.lattice)
                .and_then(|mut g| {
                    let s = pollster::block_on(g.solve(&case.lattice, &case.correction))?;
                    if let Err(e) = outputs_match(&ctx, &g, &case.mesh, &s) {
                        output_failures.push(format!("{}: {e}", case.name));
                    }
                    Ok(s)
                });
            (case.name.clone(), parity::compare(case, cpu, gpu))
        })
        .collect();
    let backend = format!("{} ({:?})", ctx.adapter.name, ctx.adapter.backend);
    parity::finish(&backend, results, |s| eprintln!("{s}"));
    assert!(
        output_failures.is_empty(),
        "GPU output buffers differ from the read-back frame:\n{}",
        output_failures.join("\n")
    );
}

/// `n` f32 of `buffer`, copied and mapped.
fn read_f32(ctx: (&wgpu::Device, &wgpu::Queue), buffer: &wgpu::Buffer, n: usize) -> Vec<f32> {
    let (device, queue) = ctx;
    let size = (4 * n).max(4) as u64;
    let staging = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("test read-back"),
        size,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut encoder = device.create_command_encoder(&Default::default());
    encoder.copy_buffer_to_buffer(buffer, 0, &staging, 0, size);
    queue.submit([encoder.finish()]);
    staging
        .slice(..)
        .map_async(wgpu::MapMode::Read, |r| r.unwrap());
    device.poll(wgpu::PollType::wait_indefinitely()).unwrap();
    let view = staging.slice(..).get_mapped_range().unwrap();
    let data: Vec<f32> = bytemuck::pod_collect_to_vec(&view);
    data[..n].to_vec()
}

/// The output buffers (world positions and normals in mesh order, the index list) against the
/// frame `s` read back and converted on the CPU: positions within f32 rounding of the
/// coordinates (≤ 1e-6 × diagonal + 4 ε|x|), normals within 1e-4 in direction.
fn outputs_match(
    ctx: &GpuContext,
    gpu: &GpuDeformer,
    mesh: &TriMesh,
    s: &isovol::gpu::GpuSolution,
) -> Result<(), String> {
    let out = gpu.outputs();
    let n = mesh.vertex_count();
    if out.vertex_count as usize != n || out.index_count as usize != 3 * mesh.face_count() {
        return Err(format!("counts {} / {}", out.vertex_count, out.index_count));
    }
    let positions = read_f32((&ctx.device, &ctx.queue), out.positions, 3 * n);
    let normals = read_f32((&ctx.device, &ctx.queue), out.normals, 3 * n);
    let indices: Vec<u32> = read_f32(
        (&ctx.device, &ctx.queue),
        out.indices,
        3 * mesh.face_count(),
    )
    .iter()
    .map(|x| x.to_bits())
    .collect();
    let flat: Vec<u32> = mesh.triangles.iter().flatten().copied().collect();
    if indices != flat {
        return Err("index buffer is not the mesh's triangles".into());
    }
    // The fold check: det J per vertex against the f64 Jacobian of the frame's corrected
    // lattice, and the fold count where no determinant is too close to 0 to call in f32.
    let jacobians = read_f32((&ctx.device, &ctx.queue), out.jacobians, n);
    let mut folds = 0;
    let mut ambiguous = false;
    for (v, &p) in mesh.positions.iter().enumerate() {
        let det = s.lattice.jacobian(p).determinant();
        let got = f64::from(jacobians[v]);
        if (got - det).abs() > 1e-3 * det.abs().max(1.0) {
            return Err(format!("det J at vertex {v}: {got} vs {det}"));
        }
        folds += usize::from(det <= 0.0);
        ambiguous |= det.abs() < 1e-3;
    }
    if !ambiguous && s.report.folds as usize != folds {
        return Err(format!(
            "{} folds reported, {folds} measured",
            s.report.folds
        ));
    }
    let diagonal = diagonal(mesh);
    for v in 0..n {
        let p = DVec3::new(
            f64::from(positions[3 * v]),
            f64::from(positions[3 * v + 1]),
            f64::from(positions[3 * v + 2]),
        );
        let tolerance =
            1e-6 * diagonal + 4.0 * f64::from(f32::EPSILON) * s.positions[v].abs().max_element();
        if p.distance(s.positions[v]) > tolerance {
            return Err(format!("position {v}: {p} vs {}", s.positions[v]));
        }
        let q = DVec3::new(
            f64::from(normals[3 * v]),
            f64::from(normals[3 * v + 1]),
            f64::from(normals[3 * v + 2]),
        );
        if q.distance(s.normals[v]) > 1e-4 {
            return Err(format!("normal {v}: {q} vs {}", s.normals[v]));
        }
    }
    Ok(())
}

/// An icosphere of `frequency` in a fitted lattice squashed to 0.7 along z, on the GPU, after
/// one good frame (relative volume error ≤ 1e-6, measured from its positions).
fn squashed_sphere(ctx: &GpuContext, frequency: u32) -> (TriMesh, Lattice, GpuDeformer) {
    let mesh = icosphere(frequency, 1.0, DVec3::ZERO);
    let mut lattice = fit(&mesh, &LatticeOptions::default());
    presets::squash(&mut lattice, Axis::W, 0.7);
    let mut gpu = GpuDeformer::new(&ctx.device, &ctx.queue, &mesh, &lattice).unwrap();
    let good = pollster::block_on(gpu.solve(&lattice, &Correction::default())).unwrap();
    let v = isovol::mesh::signed_volume(&good.positions, &mesh.triangles, mesh.centroid());
    assert!((v / mesh.signed_volume() - 1.0).abs() <= 1e-6);
    (mesh, lattice, gpu)
}

#[test]
fn an_inaccurate_gpu_frame_is_refused_with_the_measured_error() {
    let Some(ctx) = context() else { return };
    let (mesh, lattice, mut gpu) = squashed_sphere(&ctx, 12);
    // One vertex pushed out by 5 % of the diagonal per pass, after the kernels' solve.
    let v = 100u32;
    gpu.set_fault_for_testing(Some(GpuFault {
        vertex: v,
        offset: 0.05,
    }));
    match pollster::block_on(gpu.solve(&lattice, &Correction::default())) {
        Err(e @ Error::GpuInaccurate { .. }) => {
            let Error::GpuInaccurate {
                measured, bound, ..
            } = &e
            else {
                unreachable!()
            };
            assert!(*measured > *bound && *bound == isovol::gpu::GPU_VOLUME_TOLERANCE);
            assert_eq!(e.code(), "gpu_inaccurate");
            assert!(e.to_string().contains("relative volume error"), "{e}");
            eprintln!("refused, as expected: {e}");
        }
        other => panic!("expected GpuInaccurate, got {:?}", other.map(|s| s.report)),
    }
    // The perturbed vertex dragged, without volume axes: only the drag residual catches it.
    let mut c = Correction::default();
    c.axes.clear();
    c.constraints.push(PointConstraint {
        source: SurfacePoint::Vertex(v),
        target: mesh.positions[v as usize] * 1.05,
    });
    match pollster::block_on(gpu.solve(&lattice, &c)) {
        Err(Error::GpuInaccurate { what, .. }) => assert!(what.contains("drag 0"), "{what}"),
        other => panic!("expected GpuInaccurate, got {:?}", other.map(|s| s.report)),
    }
    gpu.set_fault_for_testing(None);
    assert!(pollster::block_on(gpu.solve(&lattice, &Correction::default())).is_ok());
}

/// A device whose compute grids hold 32 workgroups per dimension: every kernel of a
/// 10,242-vertex mesh (161 vertex workgroups, ~300 chunks) runs on the 2-D grid path; a mesh
/// that would need more than 32² workgroups (81,002 vertices: 1,266 per vertex dispatch) is refused
/// by name.
#[test]
fn kernels_past_the_per_dimension_workgroup_limit_run_on_a_2d_grid() {
    let Some(ctx) = context() else { return };
    drop(ctx);
    let (device, queue) = device_with(|l| wgpu::Limits {
        max_compute_workgroups_per_dimension: 32,
        ..l
    });
    let mesh = icosphere(32, 1.0, DVec3::new(0.1, 0.2, 0.0));
    let mut lattice = fit(&mesh, &LatticeOptions::default());
    presets::twist(&mut lattice, Axis::V, 70.0);
    presets::squash(&mut lattice, Axis::W, 0.8);
    let mut c = Correction::default();
    c.constraints.push(PointConstraint {
        source: SurfacePoint::Vertex(9000),
        target: mesh.positions[9000] * 1.04,
    });
    let want = Deformer::new(&mesh, &lattice)
        .unwrap()
        .solve(&lattice, &c)
        .unwrap();
    let mut gpu = GpuDeformer::new(&device, &queue, &mesh, &lattice).unwrap();
    let got = pollster::block_on(gpu.solve(&lattice, &c)).unwrap();
    let diag = diagonal(&mesh);
    let worst = max_distance(&want.positions, &got.positions) / diag;
    let v = isovol::mesh::signed_volume(&got.positions, &mesh.triangles, mesh.centroid());
    let err = (v / want.report.reference_volume - 1.0).abs();
    eprintln!("2-D grids: max |gpu - cpu| {worst:.2e} × diag, volume error {err:.2e}");
    assert!(worst <= parity::POSITION_TOLERANCE, "{worst:e}");
    assert!(err <= parity::VOLUME_TOLERANCE, "{err:e}");
    let big = icosphere(90, 1.0, DVec3::ZERO);
    match GpuDeformer::new(
        &device,
        &queue,
        &big,
        &fit(&big, &LatticeOptions::default()),
    ) {
        Err(e @ Error::GpuLimit { .. }) => {
            assert!(
                e.to_string()
                    .contains("max_compute_workgroups_per_dimension"),
                "{e}"
            )
        }
        Err(e) => panic!("{e}"),
        Ok(_) => panic!("accepted a mesh past the workgroup grid"),
    }
}

#[test]
fn gpu_reports_degenerate_systems_and_limits() {
    let Some(ctx) = context() else { return };
    let mesh = icosphere(8, 1.0, DVec3::ZERO);
    let lattice = fit(&mesh, &LatticeOptions::default());
    let mut gpu = GpuDeformer::new(&ctx.device, &ctx.queue, &mesh, &lattice).unwrap();
    let mut c = Correction::default();
    c.weights = Some(
        NodeWeights::uniform(lattice.node_count())
            .with_fixed(&vec![true; lattice.node_count()])
            .unwrap(),
    );
    match pollster::block_on(gpu.solve(&lattice, &c)) {
        Err(Error::Degenerate { axis: Axis::U, .. }) => {}
        other => panic!("{:?}", other.map(|s| s.report)),
    }
    let mut c = Correction::default();
    for _ in 0..9 {
        c.constraints.push(PointConstraint {
            source: SurfacePoint::Vertex(3),
            target: DVec3::ZERO,
        });
    }
    assert!(matches!(
        pollster::block_on(gpu.solve(&lattice, &c)),
        Err(Error::GpuLimit { .. })
    ));
    // The same GpuDeformer still works after errors.
    assert!(pollster::block_on(gpu.solve(&lattice, &Correction::default())).is_ok());
}

#[test]
fn every_shader_validates_with_naga() {
    for (name, source) in isovol::gpu::shaders::sources() {
        let module = naga::front::wgsl::parse_str(&source)
            .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(&source)));
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::empty(),
        )
        .validate(&module)
        .unwrap_or_else(|e| panic!("{name}: {e:?}"));
    }
}

/// The kernel table (`isovol::gpu::kernels::KERNELS`) builds every layout and bind group: each
/// entry must be exactly the shader's `@group(0) @binding(i)` with the same address space and
/// access, and the shader must declare nothing else.
#[test]
fn the_kernel_table_matches_every_shaders_bindings() {
    use isovol::gpu::kernels::{Access, KERNELS};
    use naga::{AddressSpace, StorageAccess};
    for kernel in &KERNELS {
        let source = isovol::gpu::shaders::source(kernel);
        let module = naga::front::wgsl::parse_str(&source).unwrap();
        let mut declared: Vec<(u32, Access)> = module
            .global_variables
            .iter()
            .filter_map(|(_, g)| {
                let binding = g.binding.as_ref()?;
                assert_eq!(binding.group, 0, "{}: group {}", kernel.name, binding.group);
                let access = match g.space {
                    AddressSpace::Uniform => Access::Uniform,
                    AddressSpace::Storage { access } if access.contains(StorageAccess::STORE) => {
                        Access::ReadWrite
                    }
                    AddressSpace::Storage { .. } => Access::Read,
                    other => panic!("{}: binding in {other:?}", kernel.name),
                };
                Some((binding.binding, access))
            })
            .collect();
        declared.sort_by_key(|d| d.0);
        let table: Vec<(u32, Access)> = kernel
            .bindings
            .iter()
            .enumerate()
            .map(|(i, &(_, access))| (i as u32, access))
            .collect();
        assert_eq!(
            declared, table,
            "{}: shader bindings vs the table",
            kernel.name
        );
    }
}

#[test]
fn device_loss_is_an_error_the_caller_recovers_from() {
    let Some(ctx) = context() else { return };
    let (mesh, lattice, mut gpu) = squashed_sphere(&ctx, 8);
    ctx.device.destroy();
    match pollster::block_on(gpu.solve(&lattice, &Correction::default())) {
        Err(Error::DeviceLost(message)) => eprintln!("device lost, as expected: {message}"),
        other => panic!("expected DeviceLost, got {:?}", other.map(|s| s.report)),
    }
    // Nothing the caller made is lost: the CPU path continues with the same lattice.
    let mut cpu = Deformer::new(&mesh, &lattice).unwrap();
    assert!(
        cpu.solve(&lattice, &Correction::default())
            .unwrap()
            .report
            .relative_error
            < 1e-12
    );
}

#[test]
fn meshes_past_the_binding_limit_are_refused_by_name() {
    let Some(ctx) = context() else { return };
    drop(ctx);
    // A device whose storage bindings hold 64 KiB: a 10K-vertex mesh (160 KiB of positions)
    // must be refused before anything is allocated.
    let (device, queue) = device_with(|l| wgpu::Limits {
        max_storage_buffer_binding_size: 1 << 16,
        ..l
    });
    let mesh = icosphere(32, 1.0, DVec3::ZERO);
    let lattice = fit(&mesh, &LatticeOptions::default());
    match GpuDeformer::new(&device, &queue, &mesh, &lattice) {
        Err(e @ Error::GpuLimit { .. }) => {
            let text = e.to_string();
            assert!(
                text.contains("max_storage_buffer_binding_size") && text.contains("65536"),
                "{text}"
            );
        }
        Err(e) => panic!("{e}"),
        Ok(_) => panic!("accepted a mesh past the binding limit"),
    }
}

/// A session on the default adapter (`auto` or `webgpu`), a 5³ lattice squashed and twisted.
fn gpu_session(backend: &str) -> Option<isovol::session::Session> {
    use isovol::session::{Session, SessionOptions};
    context()?;
    let mesh = icosphere(8, 1.0, DVec3::new(0.1, 0.2, -0.1));
    let options =
        SessionOptions::from_json(&format!(r#"{{"dims": 5, "backend": "{backend}"}}"#)).unwrap();
    let mut s = pollster::block_on(Session::open(mesh, &options)).unwrap();
    s.apply_preset(presets::Preset::Squash, Axis::V, 0.7)
        .unwrap();
    s.apply_preset(presets::Preset::Twist, Axis::V, 60.0)
        .unwrap();
    Some(s)
}

fn session_volume_error(s: &isovol::session::Session) -> f64 {
    let m = s.mesh();
    let rest = isovol::mesh::signed_volume(&m.positions, &m.triangles, DVec3::ZERO);
    let now = isovol::mesh::signed_volume(s.positions(), &m.triangles, DVec3::ZERO);
    ((now - rest) / rest).abs()
}

#[test]
fn a_gpu_frame_dropped_unfinished_puts_the_pipeline_back() {
    use isovol::session::Backend;
    let Some(mut s) = gpu_session("webgpu") else {
        return;
    };
    drop(s.begin_frame().unwrap());
    assert!(!s.in_flight());
    pollster::block_on(s.update()).unwrap();
    assert_eq!(s.backend(), Backend::WebGpu);
    assert_eq!(
        s.report().unwrap().backend,
        Backend::WebGpu,
        "the next frame ran on the GPU the dropped one held"
    );
    assert!(session_volume_error(&s) < 1e-6);
}

#[test]
fn a_session_runs_on_the_gpu_and_auto_redoes_a_refused_frame_on_the_cpu_for_good() {
    use isovol::session::Backend;
    let Some(mut s) = gpu_session("auto") else {
        return;
    };
    assert_eq!(s.backend(), Backend::WebGpu, "{}", s.backend_reason());
    pollster::block_on(s.update()).unwrap();
    assert_eq!(s.report().unwrap().backend, Backend::WebGpu);
    assert!(session_volume_error(&s) < 1e-6);
    s.gpu_mut().unwrap().set_fault_for_testing(Some(GpuFault {
        vertex: 3,
        offset: 0.05,
    }));
    pollster::block_on(s.update()).unwrap();
    assert_eq!(s.report().unwrap().backend, Backend::Cpu);
    assert_eq!(s.backend(), Backend::Cpu);
    assert!(
        s.backend_reason().contains("refused"),
        "{}",
        s.backend_reason()
    );
    assert!(session_volume_error(&s) < 1e-12);
}

#[test]
fn a_webgpu_session_returns_a_refused_frame_and_stays_on_the_gpu() {
    use isovol::session::Backend;
    let Some(mut s) = gpu_session("webgpu") else {
        return;
    };
    let before = s.positions().to_vec();
    s.gpu_mut().unwrap().set_fault_for_testing(Some(GpuFault {
        vertex: 3,
        offset: 0.05,
    }));
    assert!(matches!(
        pollster::block_on(s.update()),
        Err(Error::GpuInaccurate { .. })
    ));
    assert_eq!(s.backend(), Backend::WebGpu);
    assert!(!s.in_flight());
    assert_eq!(
        s.positions(),
        &before[..],
        "a refused frame changes nothing"
    );
    s.gpu_mut().unwrap().set_fault_for_testing(None);
    pollster::block_on(s.update()).unwrap();
    assert!(session_volume_error(&s) < 1e-6);
}

#[test]
fn a_session_whose_device_is_lost_continues_on_the_cpu_with_the_same_lattice() {
    use isovol::session::Backend;
    for backend in ["auto", "webgpu"] {
        let Some(mut s) = gpu_session(backend) else {
            return;
        };
        let lattice = s.lattice().clone();
        s.gpu_mut().unwrap().device_queue().0.destroy();
        pollster::block_on(s.update()).unwrap();
        assert_eq!(s.backend(), Backend::Cpu, "{backend}");
        assert!(
            s.backend_reason().contains("lost"),
            "{}",
            s.backend_reason()
        );
        assert_eq!(s.lattice().points(), lattice.points());
        assert!(session_volume_error(&s) < 1e-12);
    }
}

#[test]
fn past_the_gpus_drag_limit_auto_takes_the_cpu_and_webgpu_names_the_limit() {
    use isovol::session::Backend;
    for backend in ["auto", "webgpu"] {
        let Some(mut s) = gpu_session(backend) else {
            return;
        };
        for k in 0..9 {
            let a = k as f64 * 0.7;
            let p = DVec3::new(a.cos(), a.sin(), 0.0);
            s.pin(p).unwrap();
        }
        let result = pollster::block_on(s.update()).map(|r| r.backend);
        match backend {
            "auto" => {
                assert_eq!(result.unwrap(), Backend::Cpu);
                assert!(session_volume_error(&s) < 1e-12);
            }
            _ => assert!(matches!(result, Err(Error::GpuLimit { .. })), "{result:?}"),
        }
    }
}

#[test]
fn a_frame_that_stays_on_the_gpu_writes_the_outputs_and_checks_its_own_volume() {
    let Some(ctx) = context() else { return };
    let (mesh, mut lattice, mut gpu) = squashed_sphere(&ctx, 8);
    presets::twist(&mut lattice, Axis::W, 50.0);
    let correction = Correction::default();
    let check = pollster::block_on(gpu.solve_on_gpu(&lattice, &correction)).unwrap();
    // The outputs, measured here in f64, keep the volume to the f32 bound.
    let out = gpu.outputs();
    let flat = read_f32(
        (&ctx.device, &ctx.queue),
        out.positions,
        3 * mesh.vertex_count(),
    );
    let positions: Vec<DVec3> = flat
        .chunks_exact(3)
        .map(|c| DVec3::new(f64::from(c[0]), f64::from(c[1]), f64::from(c[2])))
        .collect();
    let rest = mesh.signed_volume();
    let measured = isovol::mesh::signed_volume(&positions, &mesh.triangles, DVec3::ZERO);
    assert!(
        ((measured - rest) / rest).abs() < 1e-5,
        "{measured} vs {rest}"
    );
    assert!(((check.gpu_volume - measured) / rest).abs() < 1e-5);
    assert!(check.relative_error < 1e-5);
    assert_eq!(check.folds, 0);
    // The same frame read back gives the same outputs.
    let s = pollster::block_on(gpu.solve(&lattice, &correction)).unwrap();
    outputs_match(&ctx, &gpu, &mesh, &s).unwrap();
    // A frame that fails the GPU's own volume check is refused.
    gpu.set_fault_for_testing(Some(GpuFault {
        vertex: 3,
        offset: 0.05,
    }));
    assert!(matches!(
        pollster::block_on(gpu.solve_on_gpu(&lattice, &correction)),
        Err(Error::GpuInaccurate { .. })
    ));
}

#[test]
fn a_session_frame_kept_on_the_gpu_reports_the_f32_volume_and_leaves_positions_to_a_read_back() {
    use isovol::session::Backend;
    let Some(mut s) = gpu_session("auto") else {
        return;
    };
    let (device, queue) = s.gpu_mut().unwrap().device_queue();
    let rest_positions = s.positions().to_vec();
    let r = pollster::block_on(s.update_on_gpu()).unwrap().clone();
    assert_eq!(
        (r.backend, r.exact, r.constraint_residual),
        (Backend::WebGpu, false, None)
    );
    assert!(r.relative_error < 1e-5);
    assert!(!s.positions_current());
    assert_eq!(s.positions(), &rest_positions[..], "nothing was read back");
    assert!(matches!(
        s.pin(DVec3::Z),
        Err(Error::InvalidArgument { .. })
    ));
    // The outputs hold the frame: their volume, measured here, is the report's to f32.
    let out = s.gpu_outputs().unwrap();
    let flat = read_f32(
        (&device, &queue),
        out.positions,
        3 * s.mesh().vertex_count(),
    );
    let positions: Vec<DVec3> = flat
        .chunks_exact(3)
        .map(|c| DVec3::new(f64::from(c[0]), f64::from(c[1]), f64::from(c[2])))
        .collect();
    let m = s.mesh();
    let v = isovol::mesh::signed_volume(&positions, &m.triangles, DVec3::ZERO);
    assert!(
        ((v - r.corrected) / r.rest).abs() < 1e-5,
        "{v} vs {}",
        r.corrected
    );
    // A read-back frame makes everything current and exact again.
    let r = pollster::block_on(s.update()).unwrap().clone();
    assert!(r.exact && s.positions_current());
    assert!(session_volume_error(&s) < 1e-6);
    s.pin(DVec3::Z).unwrap();
}

#[test]
fn the_gpu_fold_check_counts_the_vertices_a_folded_lattice_turns_inside_out() {
    let Some(ctx) = context() else { return };
    let mesh = icosphere(8, 1.0, DVec3::ZERO);
    let mut lattice = fit(&mesh, &LatticeOptions::default());
    // Push one inner layer of nodes far through its neighbours along z.
    let [nu, nv, _] = lattice.dims();
    for j in 0..nv {
        for i in 0..nu {
            let n = lattice.index(i, j, 5);
            lattice.points_mut()[n].z -= 1.5;
        }
    }
    let folds = lattice.fold_count(&mesh.positions);
    assert!(folds > 0, "the lattice should fold");
    let mut gpu = GpuDeformer::new(&ctx.device, &ctx.queue, &mesh, &lattice).unwrap();
    let plain = Correction::default().with_axes("none").unwrap();
    let check = pollster::block_on(gpu.solve_on_gpu(&lattice, &plain)).unwrap();
    let dets: Vec<f64> = mesh
        .positions
        .iter()
        .map(|&p| lattice.jacobian(p).determinant())
        .collect();
    let near_zero = dets.iter().filter(|d| d.abs() < 1e-3).count();
    assert!(
        (check.folds as usize).abs_diff(folds) <= near_zero,
        "GPU {} vs CPU {folds} folds ({near_zero} determinants near 0)",
        check.folds
    );
    let s = pollster::block_on(gpu.solve(&lattice, &plain)).unwrap();
    outputs_match(&ctx, &gpu, &mesh, &s).unwrap_or_else(|e| {
        // Only determinants near 0 may disagree in sign.
        assert!(near_zero > 0, "{e}");
    });
}

#[test]
fn volume_each_on_several_objects_is_refused_by_the_gpu_naming_the_field() {
    let Some(ctx) = context() else { return };
    let mut mesh = icosphere(4, 1.0, DVec3::new(-1.2, 0.0, 0.0));
    let other = icosphere(4, 0.5, DVec3::new(1.0, 0.0, 0.0));
    let offset = mesh.positions.len() as u32;
    mesh.positions.extend(other.positions);
    mesh.triangles
        .extend(other.triangles.iter().map(|t| t.map(|i| i + offset)));
    let mut lattice = fit(&mesh, &LatticeOptions::default());
    presets::twist(&mut lattice, Axis::W, 60.0);
    let mut gpu = GpuDeformer::new(&ctx.device, &ctx.queue, &mesh, &lattice).unwrap();
    let mut each = Correction::default();
    each.volume = isovol::corrector::VolumeScope::Each;
    match pollster::block_on(gpu.solve(&lattice, &each)) {
        Err(Error::InvalidArgument { name, message }) => {
            assert_eq!(name, "volume");
            assert!(message.contains("2 objects"), "{message}");
        }
        other => panic!("{:?}", other.map(|s| s.report.relative_error)),
    }
    // The total runs there, and one object with `each` is the total.
    assert!(pollster::block_on(gpu.solve(&lattice, &Correction::default())).is_ok());
}
