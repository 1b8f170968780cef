//! The pipeline in a real browser (wasm-bindgen-test in headless Chromium): the f64 CPU
//! corrector compiled to wasm, and the WebGPU pipeline on Chromium's SwiftShader adapter, with
//! parity against the CPU and device loss. Run by `.ci/run`:
//! `CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_RUNNER=wasm-bindgen-test-runner cargo test --target
//! wasm32-unknown-unknown --no-default-features --features gpu --test gpu_browser`.
#![cfg(all(feature = "gpu", target_arch = "wasm32"))]

mod common;

use common::*;
use isovol::ffd::{LatticeOptions, presets};
use isovol::gpu::{GpuDeformer, request_device};
use isovol::mesh::primitives::{icosphere, torus};
use isovol::volume::{Correction, Deformer, PointConstraint, SurfacePoint};
use isovol::{Axis, DVec3, Error};
use wasm_bindgen_test::*;

wasm_bindgen_test_configure!(run_in_browser);

fn log(s: &str) {
    wasm_bindgen_test::console_log!("{s}");
}

#[wasm_bindgen_test]
fn cpu_corrector_is_exact_in_wasm() {
    let mesh = torus(1.0, 0.35, 48, 24);
    let mut lattice = fit(&mesh, &LatticeOptions::default());
    presets::twist(&mut lattice, Axis::W, 100.0);
    presets::squash(&mut lattice, Axis::W, 0.6);
    let mut d = Deformer::new(&mesh, &lattice).unwrap();
    let s = d.solve(&lattice, &Correction::default()).unwrap();
    let v = isovol::mesh::signed_volume(&s.positions, &mesh.triangles, mesh.centroid());
    let err = (v / s.report.reference_volume - 1.0).abs();
    log(&format!("wasm CPU: relative volume error {err:e}"));
    assert!(err <= 1e-12);
}

#[wasm_bindgen_test]
async fn webgpu_matches_cpu() {
    let ctx = request_device()
        .await
        .expect("no WebGPU adapter: Chromium needs --enable-unsafe-webgpu (see webdriver.json)");
    log(&format!("WebGPU adapter: {:?}", ctx.adapter));
    for mesh in [
        icosphere(16, 1.0, DVec3::new(0.1, 0.0, -0.2)),
        torus(1.0, 0.35, 48, 24),
    ] {
        let mut lattice = fit(&mesh, &LatticeOptions::default());
        presets::squash(&mut lattice, Axis::V, 0.7);
        presets::twist(&mut lattice, Axis::V, 80.0);
        let mut c = Correction::default();
        c.constraints.push(PointConstraint {
            source: SurfacePoint::Vertex(7),
            target: mesh.positions[7] * 1.05,
        });
        let mut cpu = Deformer::new(&mesh, &lattice).unwrap();
        let want = cpu.solve(&lattice, &c).unwrap();
        let mut gpu = GpuDeformer::new(&ctx.device, &ctx.queue, &mesh, &lattice).unwrap();
        let got = gpu.solve(&lattice, &c).await.unwrap();
        let diag = diagonal(&mesh);
        let worst = max_distance(&want.positions, &got.positions);
        let v = isovol::mesh::signed_volume(&got.positions, &mesh.triangles, mesh.centroid());
        let err = (v / want.report.reference_volume - 1.0).abs();
        log(&format!(
            "WebGPU vs CPU: max |Δ| = {:.2e} × diag, volume error {err:.2e}, drag residual {:.2e}",
            worst / diag,
            got.report.constraint_residual / diag
        ));
        assert!(worst <= 1e-5 * diag);
        assert!(err <= 1e-5);
        assert!(got.report.constraint_residual <= 1e-5 * diag);
        let shown = gpu.read_volume().await.unwrap();
        assert!((shown / want.report.reference_volume - 1.0).abs() <= 1e-5);
    }
}

#[wasm_bindgen_test]
async fn webgpu_device_loss_is_reported() {
    let ctx = request_device().await.expect("no WebGPU adapter");
    let mesh = icosphere(8, 1.0, DVec3::ZERO);
    let mut lattice = fit(&mesh, &LatticeOptions::default());
    presets::squash(&mut lattice, Axis::W, 0.7);
    let mut gpu = GpuDeformer::new(&ctx.device, &ctx.queue, &mesh, &lattice).unwrap();
    assert!(gpu.solve(&lattice, &Correction::default()).await.is_ok());
    ctx.device.destroy();
    match gpu.solve(&lattice, &Correction::default()).await {
        Err(Error::DeviceLost(m)) => log(&format!("device lost as expected: {m}")),
        other => panic!("expected DeviceLost, got {:?}", other.map(|s| s.report)),
    }
}
