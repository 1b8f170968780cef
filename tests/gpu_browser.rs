//! The pipeline in a real browser (wasm-bindgen-test in headless Chromium and Firefox): the f64
//! CPU corrector compiled to wasm, and the WebGPU pipeline (Chromium's SwiftShader adapter,
//! Firefox's wgpu on lavapipe) with the parity matrix against the CPU, refused inaccurate
//! frames and device loss. Run by `.ci/run`:
//! `CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_RUNNER=wasm-bindgen-test-runner cargo test --target
//! wasm32-unknown-unknown -p isovol --features gpu --test gpu_browser`.
#![cfg(all(feature = "gpu", target_arch = "wasm32"))]

// This binary runs the parity matrix and a few GPU cases; the native tests' other helpers in
// `common` are compiled here but not called.
#[allow(dead_code, reason = "helpers of the native test binary")]
mod common;

use common::parity;
use common::*;
use isovol::corrector::{Correction, Deformer};
use isovol::ffd::{LatticeOptions, presets};
use isovol::gpu::{GpuDeformer, GpuFault, request_device};
use isovol::mesh::primitives::{icosphere, torus};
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

/// The parity matrix of `tests/common/parity.rs` (the table `tests/gpu.rs` runs natively), on
/// this browser's WebGPU: SwiftShader in Chromium, wgpu-in-Firefox on lavapipe in Firefox.
#[wasm_bindgen_test]
async fn webgpu_gives_the_cpus_answer_on_every_case_of_the_parity_matrix() {
    let ctx = request_device()
        .await
        .expect("no WebGPU adapter: the browser needs WebGPU enabled (see webdriver*.json)");
    log(&format!("WebGPU adapter: {:?}", ctx.adapter));
    let mut results = Vec::new();
    for case in parity::cases(&[]) {
        let cpu = Deformer::new(&case.mesh, &case.lattice)
            .and_then(|mut d| d.solve(&case.lattice, &case.correction));
        let gpu = match GpuDeformer::new(&ctx.device, &ctx.queue, &case.mesh, &case.lattice) {
            Ok(mut g) => g.solve(&case.lattice, &case.correction).await,
            Err(e) => Err(e),
        };
        results.push((case.name.clone(), parity::compare(&case, cpu, gpu)));
    }
    let navigator = js_sys::Reflect::get(&js_sys::global(), &"navigator".into()).ok();
    let agent = navigator
        .and_then(|n| js_sys::Reflect::get(&n, &"userAgent".into()).ok())
        .and_then(|a| a.as_string())
        .unwrap_or_default();
    let backend = format!(
        "WebGPU in {agent} (adapter {:?} {:?})",
        ctx.adapter.name, ctx.adapter.device_type
    );
    parity::finish(&backend, results, log);
}

#[wasm_bindgen_test]
async fn webgpu_volume_read_back_matches_the_positions() {
    let ctx = request_device().await.expect("no WebGPU adapter");
    let mesh = torus(1.0, 0.35, 48, 24);
    let mut lattice = fit(&mesh, &LatticeOptions::default());
    presets::squash(&mut lattice, Axis::V, 0.7);
    presets::twist(&mut lattice, Axis::V, 80.0);
    let mut gpu = GpuDeformer::new(&ctx.device, &ctx.queue, &mesh, &lattice).unwrap();
    let got = gpu.solve(&lattice, &Correction::default()).await.unwrap();
    let v = isovol::mesh::signed_volume(&got.positions, &mesh.triangles, mesh.centroid());
    let shown = gpu.read_volume().await.unwrap();
    log(&format!("read_volume {shown} vs positions' {v}"));
    assert!((shown / v - 1.0).abs() <= parity::PLAIN_VOLUME_TOLERANCE);
}

#[wasm_bindgen_test]
async fn an_inaccurate_webgpu_frame_is_refused() {
    let ctx = request_device().await.expect("no WebGPU adapter");
    let mesh = icosphere(12, 1.0, DVec3::ZERO);
    let mut lattice = fit(&mesh, &LatticeOptions::default());
    presets::squash(&mut lattice, Axis::W, 0.7);
    let mut gpu = GpuDeformer::new(&ctx.device, &ctx.queue, &mesh, &lattice).unwrap();
    gpu.set_fault_for_testing(Some(GpuFault {
        vertex: 100,
        offset: 0.05,
    }));
    match gpu.solve(&lattice, &Correction::default()).await {
        Err(e @ Error::GpuInaccurate { .. }) => log(&format!("refused as expected: {e}")),
        other => panic!("expected GpuInaccurate, got {:?}", other.map(|s| s.report)),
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
