//! The bindings in headless Chromium, on whichever backend the browser offers: with WebGPU
//! (SwiftShader, `webdriver.json`) and without it (`webdriver-no-webgpu.json`); `.ci/run` runs
//! both. Checks the backend choice, the volume, typed errors, and the fall back to the CPU
//! after device loss.
#![cfg(target_arch = "wasm32")]

use isovol_wasm::WasmDeformer;
use wasm_bindgen::JsValue;
use wasm_bindgen_futures::JsFuture;
use wasm_bindgen_test::*;

wasm_bindgen_test_configure!(run_in_browser);

const BUNNY: &[u8] = include_bytes!("../../assets/bunny.off");

/// Whether this run must find a WebGPU adapter: `.ci/run` builds the run with WebGPU with
/// `ISOVOL_EXPECT_WEBGPU=1` and the one without it with `=0`, so a run that silently lost its
/// adapter fails instead of skipping the GPU checks. Unset (a local run): either is fine.
const EXPECT_WEBGPU: Option<&str> = option_env!("ISOVOL_EXPECT_WEBGPU");

async fn adapter_as_expected() -> bool {
    let has = adapter_available().await;
    match EXPECT_WEBGPU {
        Some("1") => assert!(has, "this run expects a WebGPU adapter and found none"),
        Some("0") => assert!(!has, "this run expects no WebGPU adapter and found one"),
        _ => {}
    }
    has
}

async fn adapter_available() -> bool {
    let nav = js_sys::Reflect::get(&js_sys::global(), &"navigator".into()).unwrap();
    let gpu = js_sys::Reflect::get(&nav, &"gpu".into()).unwrap();
    if gpu.is_undefined() {
        return false;
    }
    let request: js_sys::Function = js_sys::Reflect::get(&gpu, &"requestAdapter".into())
        .unwrap()
        .into();
    let promise: js_sys::Promise = request.call0(&gpu).unwrap().into();
    !JsFuture::from(promise).await.unwrap().is_null()
}

fn report(d: &WasmDeformer) -> serde_json::Value {
    serde_json::from_str(&d.report().unwrap()).unwrap()
}

fn code(e: &JsValue) -> String {
    js_sys::Reflect::get(e, &"code".into())
        .unwrap()
        .as_string()
        .unwrap_or_default()
}

#[wasm_bindgen_test]
async fn auto_backend_follows_the_adapter_and_keeps_the_volume() {
    let has_gpu = adapter_as_expected().await;
    let d = WasmDeformer::create_from_bytes(BUNNY, Some("bunny.off"), "{}")
        .await
        .unwrap();
    console_log!(
        "adapter: {has_gpu}; backend {} ({})",
        d.backend(),
        d.backend_reason()
    );
    assert_eq!(d.backend(), if has_gpu { "webgpu" } else { "cpu" });
    d.preset("squash", "y", 0.6).unwrap();
    d.preset("twist", "y", 90.0).unwrap();
    JsFuture::from(d.update(None)).await.unwrap();
    let r = report(&d);
    let err = r["relativeError"].as_f64().unwrap();
    let plain = r["plainFfd"].as_f64().unwrap() / r["reference"].as_f64().unwrap() - 1.0;
    console_log!("report: {r}");
    assert!(
        plain.abs() > 0.2,
        "the squash should lose volume before correction"
    );
    assert!(
        err <= if has_gpu { 1e-5 } else { 1e-12 },
        "relative error {err}"
    );
    assert_eq!(d.positions().length(), 3 * d.vertex_count());
    assert_eq!(d.normals().length(), 3 * d.vertex_count());
}

#[wasm_bindgen_test]
async fn cpu_backend_is_exact() {
    let d = WasmDeformer::create_from_bytes(BUNNY, None, r#"{"backend": "cpu", "dims": 6}"#)
        .await
        .unwrap();
    assert_eq!(d.backend(), "cpu");
    d.preset("bend", "x", 50.0).unwrap();
    JsFuture::from(d.update(None)).await.unwrap();
    assert!(report(&d)["relativeError"].as_f64().unwrap() <= 1e-12);
    let glb = d.export_mesh("glb").unwrap().to_vec();
    let back = WasmDeformer::create_from_bytes(&glb, None, r#"{"backend": "cpu"}"#)
        .await
        .unwrap();
    assert_eq!(back.vertex_count(), d.vertex_count());
}

#[wasm_bindgen_test]
async fn device_loss_falls_back_to_the_cpu_with_the_same_lattice() {
    if !adapter_as_expected().await {
        console_log!("no WebGPU adapter in this run (as expected): nothing to lose");
        return;
    }
    let d = WasmDeformer::create_from_bytes(BUNNY, None, r#"{"backend": "webgpu"}"#)
        .await
        .unwrap();
    d.preset("squash", "z", 0.7).unwrap();
    JsFuture::from(d.update(None)).await.unwrap();
    let before = d.lattice_points().to_vec();
    d.destroy_device_for_testing();
    d.preset("twist", "z", 45.0).unwrap();
    JsFuture::from(d.update(None)).await.unwrap();
    console_log!("after loss: {} ({})", d.backend(), d.backend_reason());
    assert_eq!(d.backend(), "cpu");
    assert!(d.backend_reason().contains("lost"));
    assert!(report(&d)["relativeError"].as_f64().unwrap() <= 1e-12);
    // The user's lattice is the squash plus the twist applied after the loss.
    assert_eq!(d.lattice_points().length() as usize, before.len());
    assert_ne!(d.lattice_points().to_vec(), before);
}

#[wasm_bindgen_test]
async fn bad_input_throws_the_documented_codes() {
    let e = WasmDeformer::create_from_bytes(b"\x00\x01garbage\xff", None, "{}")
        .await
        .err()
        .unwrap();
    assert!(
        matches!(code(&e).as_str(), "unsupported_format" | "parse"),
        "{}",
        code(&e)
    );
    let e = WasmDeformer::create_from_bytes(BUNNY, None, r#"{"colour": 1}"#)
        .await
        .err()
        .unwrap();
    assert_eq!(code(&e), "invalid_argument");
    let e = WasmDeformer::create_from_bytes(BUNNY, None, r#"{"dims": 99}"#)
        .await
        .err()
        .unwrap();
    assert_eq!(code(&e), "invalid_lattice");
    let d = WasmDeformer::create_from_bytes(BUNNY, None, r#"{"backend": "cpu"}"#)
        .await
        .unwrap();
    assert_eq!(
        code(&d.preset("spin", "x", 1.0).err().unwrap()),
        "invalid_argument"
    );
    assert_eq!(
        code(&d.set_lattice_points(vec![1.0, 2.0]).err().unwrap()),
        "invalid_argument"
    );
    assert_eq!(
        code(&d.set_preserve("xq").err().unwrap()),
        "invalid_argument"
    );
    assert_eq!(
        code(&d.export_mesh("fbx").err().unwrap()),
        "unsupported_format"
    );
}
