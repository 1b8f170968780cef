//! The GPU pipeline on a real adapter (lavapipe in CI): parity with the f64 CPU corrector.
//! Without an adapter the tests fail, unless ISOVOL_ALLOW_NO_GPU=1 says skipping is fine.
#![cfg(all(feature = "gpu", not(target_arch = "wasm32")))]

mod common;

use common::*;
use isovol::ffd::{LatticeOptions, presets};
use isovol::gpu::{GpuContext, GpuDeformer, request_device};
use isovol::mesh::TriMesh;
use isovol::mesh::primitives::{icosphere, torus};
use isovol::spline::{BasisKind, KnotKind};
use isovol::volume::{Correction, Deformer, NodeWeights, PointConstraint, SurfacePoint};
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

/// GPU and CPU on the same inputs: positions within 1e-5 × diagonal, GPU volume error ≤ 1e-5
/// measured in f64.
fn parity(
    ctx: &GpuContext,
    mesh: &TriMesh,
    options: &LatticeOptions,
    preset: &str,
    correction: &Correction,
) {
    let mut lattice = fit(mesh, options);
    match preset {
        "twist" => presets::twist(&mut lattice, Axis::W, 100.0),
        "squash" => presets::squash(&mut lattice, Axis::W, 0.6),
        "bend" => presets::bend(&mut lattice, Axis::U, 60.0),
        _ => {
            presets::squash(&mut lattice, Axis::V, 0.7);
            presets::twist(&mut lattice, Axis::V, 80.0);
        }
    }
    let mut cpu = Deformer::new(mesh, &lattice).unwrap();
    let c = cpu.solve(&lattice, correction).unwrap();
    let mut gpu = GpuDeformer::new(&ctx.device, &ctx.queue, mesh, &lattice).unwrap();
    let g = pollster::block_on(gpu.solve(&lattice, correction)).unwrap();
    let diag = diagonal(mesh);
    let worst = max_distance(&c.positions, &g.positions);
    let v = isovol::mesh::signed_volume(&g.positions, &mesh.triangles, mesh.centroid());
    let err = (v - c.report.reference_volume).abs() / c.report.reference_volume.abs();
    eprintln!(
        "{preset:>7} {:?} V={} dims {:?}: max |gpu - cpu| = {:.2e} × diag, GPU volume error {err:.2e} (GPU's own {:.2e}), stages {:?}",
        correction.axes,
        mesh.vertex_count(),
        options.dims,
        worst / diag,
        (g.report.gpu_volume - c.report.reference_volume).abs() / c.report.reference_volume,
        g.report.stage_ms.len()
    );
    assert!(
        worst <= 1e-5 * diag,
        "{preset}: positions differ by {:e} × diag",
        worst / diag
    );
    if correction.axes.is_empty() {
        // No preservation: the GPU's volume matches the CPU's plain result instead.
        let d = (v - c.report.corrected_volume).abs() / c.report.reference_volume.abs();
        assert!(
            d <= 1e-5,
            "{preset}: GPU volume {v} vs CPU {}",
            c.report.corrected_volume
        );
    } else {
        assert!(err <= 1e-5, "{preset}: GPU relative volume error {err:e}");
    }
    assert!(
        (g.report.plain_volume - c.report.plain_volume).abs() <= 1e-5 * c.report.plain_volume.abs()
    );
    if !correction.constraints.is_empty() {
        assert!(
            g.report.constraint_residual <= 1e-5 * diag,
            "drag residual {:e}",
            g.report.constraint_residual
        );
    }
    for (p, q) in c.lattice.points().iter().zip(g.lattice.points()) {
        assert!(p.distance(*q) <= 1e-4 * diag, "lattice differs");
    }
}

#[test]
fn gpu_matches_cpu_on_icosphere_and_torus() {
    let Some(ctx) = context() else { return };
    let sphere = icosphere(24, 1.0, DVec3::new(0.2, -0.1, 0.3));
    let ring = torus(1.0, 0.35, 64, 32);
    for mesh in [&sphere, &ring] {
        for preset in ["twist", "squash", "bend", "mixed"] {
            parity(
                &ctx,
                mesh,
                &LatticeOptions::default(),
                preset,
                &Correction::default(),
            );
        }
        for axes in ["xy", "z", "zx"] {
            parity(
                &ctx,
                mesh,
                &LatticeOptions::default(),
                "mixed",
                &Correction::default().with_axes(axes).unwrap(),
            );
        }
    }
}

#[test]
fn gpu_supports_every_basis_weights_masks_and_drags() {
    let Some(ctx) = context() else { return };
    let mesh = icosphere(16, 1.0, DVec3::ZERO);
    let mut bases = Vec::new();
    let mut o = LatticeOptions::default();
    o.dims = [6, 7, 8];
    o.basis = BasisKind::Bernstein;
    bases.push(o.clone());
    o.basis = BasisKind::BSpline(KnotKind::Clamped);
    o.degree = [2, 3, 5];
    bases.push(o.clone());
    o.degree = [1, 1, 1];
    bases.push(o);
    for o in &bases {
        parity(&ctx, &mesh, o, "mixed", &Correction::default());
    }
    // Weights (falloff and a fixed mask) and eight drags at once.
    let lattice = fit(&mesh, &LatticeOptions::default());
    let mut c = Correction::default();
    let mask: Vec<bool> = (0..lattice.node_count())
        .map(|n| lattice.ijk(n)[2] < 2)
        .collect();
    c.weights = Some(
        NodeWeights::falloff(&lattice, DVec3::new(0.0, 0.0, 1.0), 0.7)
            .unwrap()
            .with_fixed(&mask)
            .unwrap(),
    );
    for k in 0..8u32 {
        let v = k * 211 + 5;
        c.constraints.push(PointConstraint {
            source: SurfacePoint::Vertex(v),
            target: mesh.positions[v as usize] * 1.05,
        });
    }
    parity(&ctx, &mesh, &LatticeOptions::default(), "twist", &c);
    let mut none = c.clone();
    none.axes.clear();
    parity(&ctx, &mesh, &LatticeOptions::default(), "twist", &none);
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
    for (name, _, _) in isovol::gpu::shaders::KERNELS {
        let source = isovol::gpu::shaders::source(name).unwrap();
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

#[test]
fn gpu_matches_cpu_on_real_meshes() {
    let Some(ctx) = context() else { return };
    let dir = std::path::Path::new("data/meshes");
    if !dir.exists() {
        if std::env::var_os("ISOVOL_SKIP_REAL_MESHES").is_some() {
            return;
        }
        panic!("data/meshes is missing: run scripts/fetch-meshes.sh");
    }
    for name in [
        "armadillo.off",
        "bunny00.off",
        "refined_elephant.off",
        "knot1.off",
    ] {
        let mesh = isovol::mesh::io::read_mesh(&dir.join(name)).unwrap();
        for preset in ["twist", "mixed"] {
            parity(
                &ctx,
                &mesh,
                &LatticeOptions::default(),
                preset,
                &Correction::default(),
            );
        }
    }
}

#[test]
fn device_loss_is_an_error_the_caller_recovers_from() {
    let Some(ctx) = context() else { return };
    let mesh = icosphere(8, 1.0, DVec3::ZERO);
    let mut lattice = fit(&mesh, &LatticeOptions::default());
    presets::squash(&mut lattice, Axis::W, 0.7);
    let mut gpu = GpuDeformer::new(&ctx.device, &ctx.queue, &mesh, &lattice).unwrap();
    assert!(pollster::block_on(gpu.solve(&lattice, &Correction::default())).is_ok());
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
    let instance =
        wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    let adapter =
        pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions::default()))
            .unwrap();
    let limits = wgpu::Limits {
        max_storage_buffer_binding_size: 1 << 16,
        ..adapter.limits()
    };
    let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        required_limits: limits,
        ..Default::default()
    }))
    .unwrap();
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
